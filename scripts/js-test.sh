#!/usr/bin/env bash
# The JavaScript package's tests: build js/pkg/ (its two wasm modules, `wallwheel` and
# `wallwheel/files`; wasm-bindgen, the first build on a machine installs wasm-bindgen-cli, about
# 4 minutes), then node's test runner over js/test/: every scene gives the native runner's hash
# and CSV, the API, named errors, both entries loading in node and through esbuild, their
# TypeScript types, and the three.js example page in headless Chromium
# (playwright-core with Debian's chromium; SCREENSHOT=FILE saves the page).
# Needs: node + npm, chromium (apt-get install -y chromium).
set -euo pipefail
cd "$(dirname "$0")/.."
npm --prefix js ci --no-audit --no-fund --loglevel=error
npm --prefix js run build
cargo build --release -q -p wallwheel-cli
npm --prefix js test
