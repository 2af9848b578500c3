# Sourced (from the repository's top) by scripts/setup.sh, serve.sh, e2e.sh
# and bench.sh: the one place each tool's version is pinned, and the one way
# each is installed.
#
#   TRUNK_VERSION         Trunk, the page's bundler: pinned here.
#   WASM_BINDGEN_VERSION  wasm-bindgen-cli must match the wasm-bindgen crate
#                         the page links: read from Cargo.lock (Cargo.toml
#                         pins the crate with `=`; Trunk reads Cargo.lock too).
#   BINARYEN_VERSION      npm's binaryen, the page's wasm-opt: read from
#                         tests/e2e/package.json (npm installs it from there);
#                         Trunk.toml's `wasm_opt = "version_N"` must agree,
#                         which is checked here.
#
# Functions: need_trunk, need_wasm_bindgen (install when missing or at
# another version; `cargo install` into ~/.cargo/bin, or CARGO_INSTALL_ROOT).

TRUNK_VERSION=0.21.14
WASM_BINDGEN_VERSION=$(awk '/^name = "wasm-bindgen"$/ {getline; gsub(/version = |"/, ""); print; exit}' Cargo.lock)
BINARYEN_VERSION=$(sed -n 's/.*"binaryen": *"\([0-9]*\)[.0-9]*".*/\1/p' tests/e2e/package.json)
WASM_OPT_WANT="wasm-opt version $BINARYEN_VERSION (version_$BINARYEN_VERSION)"

if [ -z "$WASM_BINDGEN_VERSION" ] || [ -z "$BINARYEN_VERSION" ]; then
  echo "versions.sh: cannot read wasm-bindgen's version from Cargo.lock or binaryen's from tests/e2e/package.json" >&2
  exit 2
fi
if ! grep -q "^wasm_opt = \"version_$BINARYEN_VERSION\"" Trunk.toml; then
  echo "versions.sh: Trunk.toml's wasm_opt is not version_$BINARYEN_VERSION (tests/e2e/package.json's binaryen)" >&2
  exit 2
fi
# Trunk finds wasm-bindgen's version in Cargo.lock itself; said here too
# (the variable overrides Trunk.toml), so the scripts' Trunk always asks for
# the wasm-bindgen-cli that need_wasm_bindgen installs.
export TRUNK_TOOLS_WASM_BINDGEN="$WASM_BINDGEN_VERSION"

# Trunk without its TLS and update-check features (it builds and serves
# plain http, and Trunk.toml sets `offline = true`: it never downloads a
# tool) and without its release profile's fat LTO and single codegen unit
# (opt-level 1): about 7 min on 2 idle cores (10.7 min of CPU) against about
# 11 for the default build. The Trunk it gives builds and serves the same
# page: Trunk only drives cargo, wasm-bindgen and wasm-opt.
trunk_install_cmd() {
  env CARGO_PROFILE_RELEASE_LTO=false CARGO_PROFILE_RELEASE_CODEGEN_UNITS=16 \
    CARGO_PROFILE_RELEASE_OPT_LEVEL=1 \
    cargo install --locked trunk --version "$TRUNK_VERSION" --no-default-features "$@"
}

# need_trunk WHO: install Trunk $TRUNK_VERSION when `trunk --version` differs.
need_trunk() {
  if [ "$(trunk --version 2>/dev/null || true)" != "trunk $TRUNK_VERSION" ]; then
    echo "$1: installing trunk $TRUNK_VERSION (found: $(trunk --version 2>/dev/null || echo none); a lean build: about 7 min on 2 cores)" >&2
    trunk_install_cmd
  fi
}

# need_wasm_bindgen WHO: install wasm-bindgen-cli $WASM_BINDGEN_VERSION when
# `wasm-bindgen --version` differs.
need_wasm_bindgen() {
  if [ "$(wasm-bindgen --version 2>/dev/null || true)" != "wasm-bindgen $WASM_BINDGEN_VERSION" ]; then
    echo "$1: installing wasm-bindgen-cli $WASM_BINDGEN_VERSION (found: $(wasm-bindgen --version 2>/dev/null || echo none); about 4 min on 2 cores)" >&2
    # Without --locked: its lockfile wants a crate this registry lacks.
    cargo install wasm-bindgen-cli --version "$WASM_BINDGEN_VERSION"
  fi
}
