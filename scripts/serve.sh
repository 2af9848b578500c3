#!/usr/bin/env bash
# Build the page and serve it: prints the URL to open.
#
#   scripts/serve.sh            build (release, Trunk.toml) into dist/ and serve it
#   scripts/serve.sh --watch    trunk serve: rebuild and reload on changes
#
# Environment: PORT (default 8080), ADDRESS (default 127.0.0.1; 0.0.0.0 to
# let the class's machines in), CARGO_TARGET_DIR (honoured by Trunk).
# Installs what is missing: the wasm32 target, wasm-bindgen-cli 0.2.130,
# Trunk 0.21.14 (only when `trunk --version` differs; about 11 min) and npm's
# binaryen 132 for wasm-opt (tests/e2e/package.json).
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$HOME/.cargo/bin:$PATH"
PORT=${PORT:-8080}
ADDRESS=${ADDRESS:-127.0.0.1}
TRUNK_VERSION=0.21.14

if command -v rustup >/dev/null && ! rustup target list --installed 2>/dev/null | grep -q wasm32-unknown-unknown; then
  rustup target add wasm32-unknown-unknown
fi
if [ "$(wasm-bindgen --version 2>/dev/null || true)" != "wasm-bindgen 0.2.130" ]; then
  echo "serve.sh: installing wasm-bindgen-cli 0.2.130 (about 3 min)" >&2
  cargo install wasm-bindgen-cli --version 0.2.130
fi
if [ "$(trunk --version 2>/dev/null || true)" != "trunk $TRUNK_VERSION" ]; then
  echo "serve.sh: installing trunk $TRUNK_VERSION (about 11 min on 2 cores)" >&2
  cargo install --locked trunk --version "$TRUNK_VERSION"
fi

# wasm-opt -Oz (web/index.html): npm's binaryen 132 only.
source scripts/wasm-opt-path.sh

URL="http://$ADDRESS:$PORT/"
[ "$ADDRESS" = 0.0.0.0 ] && URL="http://$(hostname -I 2>/dev/null | awk '{print $1}'):$PORT/"

if [ "${1:-}" = "--watch" ]; then
  echo "quadlab: $URL  (trunk serve: rebuilds on change)"
  exec trunk serve --config Trunk.toml --address "$ADDRESS" --port "$PORT"
fi

trunk build --config Trunk.toml
echo
echo "quadlab: $URL"
echo "(serving dist/; Ctrl-C stops)"
exec python3 -m http.server "$PORT" --bind "$ADDRESS" --directory dist
