#!/usr/bin/env bash
# All the tests: the Rust test suite, then the end-to-end checks. Installs what it needs.
set -euo pipefail
cd "$(dirname "$0")/.."
echo "== cargo test --workspace"
cargo test --workspace
echo "== native and wasm32 give the same trajectory hashes"
bash scripts/wasm-determinism.sh
