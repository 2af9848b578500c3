#!/usr/bin/env bash
# End-to-end test of the page: build it with Trunk into dist/, serve dist/ on
# 127.0.0.1, run tests/e2e/e2e.mjs in headless Chromium (Debian's), stop the
# server. Self-contained and idempotent; exits non-zero on any failure.
#
#   scripts/e2e.sh [--no-build] [--screenshot docs/screenshot.png] [--measure FILE.json]
#
# Fails too when the gzipped wasm exceeds WASM_MAX_GZIP bytes (default
# 2500000, i.e. 2.5 MB).
#
# Environment: CARGO_TARGET_DIR (honoured by Trunk), CHROMIUM (default
# /usr/bin/chromium), E2E_PORT (default: a free port), WASM_MAX_GZIP,
# QUADLAB_BIN (the CLI that reads the downloads back; default: the debug
# build, built here).
set -euo pipefail
cd "$(dirname "$0")/.."

BUILD=1
PASS=()
while [ $# -gt 0 ]; do
  case "$1" in
    --no-build) BUILD=0 ;;
    --screenshot|--measure) PASS+=("$1" "$(realpath -m "$2")"); shift ;;
    *) echo "e2e.sh: unknown option $1" >&2; exit 2 ;;
  esac
  shift
done

export PATH="$HOME/.cargo/bin:$PATH"
source scripts/versions.sh

# Tools: Trunk and wasm-bindgen-cli (only when missing or at another
# version: scripts/versions.sh), Chromium, npm deps.
if [ "$BUILD" = 1 ]; then
  need_trunk e2e.sh
  need_wasm_bindgen e2e.sh
fi
CHROMIUM=${CHROMIUM:-/usr/bin/chromium}
if [ ! -x "$CHROMIUM" ]; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
    echo "e2e.sh: installing Debian's chromium" >&2
    apt-get update -qq && apt-get install -y -qq chromium >/dev/null
  else
    echo "e2e.sh: no Chromium at $CHROMIUM (install Debian's chromium, or set CHROMIUM)" >&2
    exit 2
  fi
fi
export CHROMIUM
if [ ! -d tests/e2e/node_modules/playwright-core ]; then
  (cd tests/e2e && npm ci --no-audit --no-fund --loglevel=error)
fi
# wasm-opt -Oz (web/index.html): npm's binaryen only, first on PATH.
source scripts/wasm-opt-path.sh

# Build, then hold the bundle to its budget (scripts/wasm-size.sh --max-gzip).
if [ "$BUILD" = 1 ]; then
  trunk build --config Trunk.toml
fi
[ -f dist/index.html ] || { echo "e2e.sh: dist/index.html missing (build first)" >&2; exit 2; }
# The CLI that reads the page's downloads back (quadlab simulate --inputs).
QUADLAB_BIN=${QUADLAB_BIN:-${CARGO_TARGET_DIR:-target}/debug/quadlab}
if [ "$BUILD" = 1 ] || [ ! -x "$QUADLAB_BIN" ]; then
  cargo build --quiet -p quadlab-cli
fi
export QUADLAB_BIN
scripts/wasm-size.sh --max-gzip "${WASM_MAX_GZIP:-2500000}"

# Serve dist/ and stop the server whatever happens.
PORT=${E2E_PORT:-$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])')}
python3 -m http.server "$PORT" --bind 127.0.0.1 --directory dist >/tmp/quadlab-e2e-http.$$.log 2>&1 &
SERVER=$!
trap 'kill $SERVER 2>/dev/null || true; rm -f /tmp/quadlab-e2e-http.$$.log' EXIT
for _ in $(seq 50); do
  python3 -c "import urllib.request; urllib.request.urlopen('http://127.0.0.1:$PORT/')" 2>/dev/null && break
  sleep 0.1
done

node tests/e2e/e2e.mjs "http://127.0.0.1:$PORT/" "${PASS[@]}"
