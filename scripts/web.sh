#!/usr/bin/env bash
# Play in the browser: build the wasm version and serve it on http://127.0.0.1:8080/
# (PORT=... to change). Needs the Rust toolchain and node (or python3 as a fallback server).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build-web.sh
port=${PORT:-8080}
echo "open http://127.0.0.1:$port/ in a browser"
if command -v node >/dev/null; then
  exec node crates/racer/e2e/serve.mjs target/web "$port"
else
  exec python3 -m http.server "$port" --bind 127.0.0.1 --directory target/web
fi
