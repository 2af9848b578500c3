#!/usr/bin/env bash
# Build the page and serve it: prints the URL to open.
#
#   scripts/serve.sh            build (release, Trunk.toml) into dist/ and serve it
#   scripts/serve.sh --watch    trunk serve: rebuild and reload on changes
#
# Environment: PORT (default 8080), ADDRESS (default 127.0.0.1; 0.0.0.0 to
# let the class's machines in), CARGO_TARGET_DIR (honoured by Trunk).
# Needs python3 (the server) and npm (the page's wasm-opt, npm's binaryen):
# says so in one line when either is missing. Installs what cargo and npm
# can: the wasm32 target, wasm-bindgen-cli and Trunk at the versions of
# scripts/versions.sh (each only when missing or at another version) and
# npm's binaryen (tests/e2e/package.json). Nothing for the browser test.
#
# The first run on a fresh 2-core machine takes about 20 minutes (an
# estimate from its parts: Trunk about 7 min, wasm-bindgen-cli about 4, the
# page's first release build about 10); later runs rebuild the page only.
# dist/ is then a static folder any web server (or GitHub Pages) can serve
# as it is.
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$HOME/.cargo/bin:$PATH"
PORT=${PORT:-8080}
ADDRESS=${ADDRESS:-127.0.0.1}

for tool in python3 npm cargo; do
  if ! command -v "$tool" >/dev/null 2>&1; then
    case "$tool" in
      python3) why="it serves dist/ (Debian: apt-get install python3)" ;;
      npm) why="it installs the page's wasm-opt, npm's binaryen (Debian: apt-get install npm)" ;;
      cargo) why="it builds the page (https://rustup.rs)" ;;
    esac
    echo "serve.sh: $tool not found: $why" >&2
    exit 1
  fi
done
source scripts/versions.sh

if command -v rustup >/dev/null && ! rustup target list --installed 2>/dev/null | grep -q wasm32-unknown-unknown; then
  rustup target add wasm32-unknown-unknown
fi
need_wasm_bindgen serve.sh
need_trunk serve.sh

# wasm-opt -Oz (web/index.html): npm's binaryen only (tests/e2e/package.json).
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
