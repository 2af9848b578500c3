#!/usr/bin/env bash
# Installs what quadlab's build and tests need, each only when missing or at
# another version (so a second run takes seconds): the wasm target, rustfmt and
# clippy, wasm-bindgen-cli at the version Cargo.lock pins, Trunk, Debian's
# Chromium for the browser test and python3, npm's binaryen (wasm-opt) and
# playwright-core. The versions: scripts/versions.sh.
# Usage: scripts/setup.sh [--no-browser] [--no-trunk]
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$HOME/.cargo/bin:$PATH"
source scripts/versions.sh

want_browser=1
want_trunk=1
for a in "$@"; do
  case "$a" in
    --no-browser) want_browser=0 ;;
    --no-trunk) want_trunk=0 ;;
  esac
done

say() { echo "setup: $*"; }

# A build from a clean clone (native and wasm32, debug and release) takes
# about 7 GB in target/: say so up front, rather than "No space left on
# device" in the middle of a compile.
free_kb=$(df -Pk "${CARGO_TARGET_DIR:-.}" 2>/dev/null | awk 'NR == 2 {print $4}')
if [ -n "${free_kb:-}" ] && [ "$free_kb" -lt $((8 * 1024 * 1024)) ]; then
  say "warning: $((free_kb / 1024 / 1024)) GB free where the build goes; a clean build takes about 7 GB" >&2
fi

# Debian's packages: apt-get as root, or through sudo; otherwise one line
# that names what to install by hand.
apt_install() {
  local sudo=""
  if [ "$(id -u)" != 0 ]; then
    if command -v sudo >/dev/null 2>&1 && sudo -n true 2>/dev/null; then
      sudo="sudo"
    else
      echo "setup: cannot run apt-get (not root, no sudo): install $* yourself, then run setup.sh again" >&2
      exit 1
    fi
  fi
  if ! command -v apt-get >/dev/null 2>&1; then
    echo "setup: no apt-get on this machine: install $* yourself, then run setup.sh again" >&2
    exit 1
  fi
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -qq
  $sudo apt-get install -y -qq "$@" >/dev/null
}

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
need_wasm_bindgen setup
if [ "$want_trunk" = 1 ]; then
  need_trunk setup
fi

if [ "$want_browser" = 1 ] && ! command -v chromium >/dev/null 2>&1; then
  say "installing Debian's chromium for the browser test"
  apt_install chromium
fi

if ! command -v python3 >/dev/null 2>&1; then
  say "installing python3 for the independent diagnosis logs (tests/independent) and the page's server"
  apt_install python3
fi

if ! command -v npm >/dev/null 2>&1; then
  say "installing npm for the page's wasm-opt and the browser test's driver"
  apt_install npm
fi

# The page's wasm-opt (npm's binaryen) and the browser test's driver
# (playwright-core): tests/e2e/package.json. Debian's binaryen (wasm-opt 108)
# breaks the page; Trunk.toml pins npm's version, so it is never used.
if [ "$(tests/e2e/node_modules/.bin/wasm-opt --version 2>/dev/null || true)" != "$WASM_OPT_WANT" ] \
   || [ ! -d tests/e2e/node_modules/playwright-core ]; then
  say "installing the npm packages of tests/e2e (binaryen $BINARYEN_VERSION, playwright-core)"
  (cd tests/e2e && npm ci --no-audit --no-fund --loglevel=error)
fi
say "ready"
