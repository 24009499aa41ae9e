#!/usr/bin/env bash
# Build the browser version of the game into target/web/ (index.html, gl.js, racer.wasm).
# Serve that folder with any static file server, e.g. `python3 -m http.server -d target/web`.
set -euo pipefail
cd "$(dirname "$0")/.."
rustup target add wasm32-unknown-unknown >/dev/null 2>&1 || true
# No debug info in the shipped wasm (the release profile keeps it for native profiling).
CARGO_PROFILE_RELEASE_DEBUG=false CARGO_PROFILE_RELEASE_STRIP=true \
  cargo build --release -p racer --target wasm32-unknown-unknown
# miniquad's JS loader must match the miniquad crate the game was built with.
ver=$(grep -A1 '^name = "miniquad"$' Cargo.lock | sed -n 's/^version = "\(.*\)"$/\1/p')
gljs=$(ls "${CARGO_HOME:-$HOME/.cargo}"/registry/src/*/miniquad-"$ver"/js/gl.js | head -n1)
mkdir -p target/web
cp "$gljs" target/web/gl.js
cp crates/racer/web/index.html target/web/index.html
cp target/wasm32-unknown-unknown/release/racer.wasm target/web/racer.wasm
echo "built target/web (miniquad $ver, $(du -h target/web/racer.wasm | cut -f1) wasm)"
