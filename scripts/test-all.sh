#!/usr/bin/env bash
# All the tests: the Rust test suite, then the end-to-end checks. Installs what it needs.
set -euo pipefail
cd "$(dirname "$0")/.."

# `wallwheel repro` draws the figures' text from a TrueType font (plotters' ab_glyph backend,
# crates/wallwheel-cli/src/repro/plot.rs); its test renders a figure, so install DejaVu if absent.
if [ ! -f /usr/share/fonts/truetype/dejavu/DejaVuSans.ttf ] && [ -z "${WALLWHEEL_FONT:-}" ]; then
  echo "== apt-get install fonts-dejavu-core"
  (apt-get update && apt-get install -y --no-install-recommends fonts-dejavu-core) >/dev/null
fi

echo "== cargo test --workspace"
cargo test --workspace
echo "== native and wasm32 give the same trajectory hashes"
bash scripts/wasm-determinism.sh
