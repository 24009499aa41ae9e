#!/usr/bin/env bash
# Native and wasm32 give the same trajectory hash for every scene: builds the runner and the
# wasm module, runs each scene in both (the wasm one under node), and compares.
set -euo pipefail
cd "$(dirname "$0")/.."
rustup target add wasm32-unknown-unknown >/dev/null 2>&1 || true
cargo build --release -q -p wallwheel-cli
cargo build --release -q -p wallwheel-wasm --target wasm32-unknown-unknown
target="${CARGO_TARGET_DIR:-target}"
wasm="$target/wasm32-unknown-unknown/release/wallwheel_wasm.wasm"
scenes=(scenes/*.toml scenes/repro/*.toml)
native=$(for s in "${scenes[@]}"; do printf '%s  %s\n' "$("$target/release/wallwheel" hash "$s")" "$s"; done)
web=$(node scripts/wasm-hash.mjs "$wasm" "${scenes[@]}")
if [ "$native" != "$web" ]; then
  echo "native and wasm32 hashes differ:"
  diff <(echo "$native") <(echo "$web") || true
  exit 1
fi
echo "$native"
echo "wasm-determinism: ${#scenes[@]} passed, 0 failed"
