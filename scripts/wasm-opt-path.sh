# Sourced by scripts/serve.sh and scripts/e2e.sh (from the repository's top,
# after scripts/versions.sh): puts npm's binaryen (tests/e2e/package.json)
# first on PATH for Trunk's wasm-opt -Oz, installing the npm packages when it
# is missing. Trunk.toml pins `wasm_opt = "version_N"` with `offline = true`
# (scripts/versions.sh checks N is package.json's), so Trunk fails rather
# than run any other wasm-opt it finds (Debian's binaryen 108 breaks the page
# at load with `WebAssembly.Table.set(): Argument 1 is invalid for table`).
[ -n "${WASM_OPT_WANT:-}" ] || source scripts/versions.sh
if [ "$(tests/e2e/node_modules/.bin/wasm-opt --version 2>/dev/null || true)" != "$WASM_OPT_WANT" ]; then
  echo "$(basename "$0"): installing the npm packages of tests/e2e (binaryen $BINARYEN_VERSION, playwright-core)" >&2
  (cd tests/e2e && npm ci --no-audit --no-fund --loglevel=error)
fi
export PATH="$PWD/tests/e2e/node_modules/.bin:$PATH"
if [ "$(wasm-opt --version 2>/dev/null || true)" != "$WASM_OPT_WANT" ]; then
  echo "$(basename "$0"): wasm-opt on PATH is '$(command -v wasm-opt)' ($(wasm-opt --version 2>&1 || true)), not npm's binaryen $BINARYEN_VERSION" >&2
  exit 2
fi
