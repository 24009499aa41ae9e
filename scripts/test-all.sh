#!/usr/bin/env bash
# All the tests: the Rust test suite, the native/wasm32 determinism check, and the game's
# end-to-end tests (native under Xvfb, and the wasm build in headless Chromium).
# Installs what it needs itself (Debian packages, the wasm target, playwright-core).
set -euo pipefail
cd "$(dirname "$0")/.."

# Debian packages: DejaVu for the figures' text (`wallwheel repro` renders a figure in its
# tests), Xvfb + Mesa + xdotool for the native game, Chromium for the browser game.
need=()
[ -f /usr/share/fonts/truetype/dejavu/DejaVuSans.ttf ] || [ -n "${WALLWHEEL_FONT:-}" ] || need+=(fonts-dejavu-core)
command -v Xvfb >/dev/null || need+=(xvfb)
command -v xauth >/dev/null || need+=(xauth)
command -v xdotool >/dev/null || need+=(xdotool)
command -v chromium >/dev/null || need+=(chromium)
dpkg -s libgl1-mesa-dri >/dev/null 2>&1 || need+=(libgl1-mesa-dri)
dpkg -s libx11-dev libxi-dev libgl1-mesa-dev >/dev/null 2>&1 || need+=(libx11-dev libxi-dev libgl1-mesa-dev)
if [ ${#need[@]} -gt 0 ]; then
  echo "== apt-get install ${need[*]}"
  SUDO=""
  if [ "$(id -u)" != 0 ]; then SUDO=sudo; fi
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${need[@]}" >/dev/null
fi
rustup target add wasm32-unknown-unknown >/dev/null 2>&1 || true

echo "== cargo test --workspace"
cargo test --workspace
echo "== native and wasm32 give the same trajectory hashes"
bash scripts/wasm-determinism.sh
echo "== game end-to-end: native (Xvfb)"
scripts/e2e-native.sh
echo "== game end-to-end: browser (headless Chromium, playwright-core)"
scripts/e2e-web.sh
