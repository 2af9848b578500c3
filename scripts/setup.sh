#!/usr/bin/env bash
# Installs what quadlab's build and tests need, each only when missing or at
# another version (so a second run takes seconds): the wasm target, rustfmt and
# clippy, wasm-bindgen-cli at the version Cargo.lock pins, Trunk, Debian's
# Chromium for the browser test, npm's binaryen (wasm-opt) and playwright-core.
# Usage: scripts/setup.sh [--no-browser] [--no-trunk]
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$HOME/.cargo/bin:$PATH"

want_browser=1
want_trunk=1
for a in "$@"; do
  case "$a" in
    --no-browser) want_browser=0 ;;
    --no-trunk) want_trunk=0 ;;
  esac
done

say() { echo "setup: $*"; }

if ! rustup target list --installed 2>/dev/null | grep -qx wasm32-unknown-unknown; then
  say "adding the wasm32-unknown-unknown target"
  rustup target add wasm32-unknown-unknown
fi
for c in rustfmt clippy; do
  if ! rustup component list --installed 2>/dev/null | grep -q "^$c"; then
    say "adding $c"
    rustup component add "$c"
  fi
done

# wasm-bindgen-cli must match the wasm-bindgen crate that Cargo.lock pins.
wb=$(awk '/^name = "wasm-bindgen"$/ {getline; gsub(/version = |"/, ""); print; exit}' Cargo.lock)
have=$(wasm-bindgen --version 2>/dev/null | awk '{print $2}' || true)
if [ -n "$wb" ] && [ "$have" != "$wb" ]; then
  say "installing wasm-bindgen-cli $wb (found: ${have:-none})"
  # Without --locked: its lockfile wants a crate this registry lacks.
  cargo install wasm-bindgen-cli --version "$wb"
fi

if [ "$want_trunk" = 1 ]; then
  trunk_want=0.21.14
  have=$(trunk --version 2>/dev/null | awk '{print $2}' || true)
  if [ "$have" != "$trunk_want" ]; then
    say "installing trunk $trunk_want (found: ${have:-none}); this takes about 11 minutes once"
    cargo install --locked trunk --version "$trunk_want"
  fi
fi

if [ "$want_browser" = 1 ] && ! command -v chromium >/dev/null 2>&1; then
  say "installing Debian's chromium for the browser test"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq chromium >/dev/null
fi

if ! command -v python3 >/dev/null 2>&1; then
  say "installing python3 for the independent diagnosis logs (tests/independent)"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq python3 >/dev/null
fi

# The page's wasm-opt (npm's binaryen 132) and the browser test's driver
# (playwright-core): tests/e2e/package.json. Debian's binaryen (wasm-opt 108)
# breaks the page; Trunk.toml pins version_132, so it is never used.
if [ "$(tests/e2e/node_modules/.bin/wasm-opt --version 2>/dev/null || true)" != "wasm-opt version 132 (version_132)" ] \
   || [ ! -d tests/e2e/node_modules/playwright-core ]; then
  say "installing the npm packages of tests/e2e (binaryen 132, playwright-core)"
  (cd tests/e2e && npm ci --no-audit --no-fund --loglevel=error)
fi
say "ready"
