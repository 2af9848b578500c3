# Sourced by scripts/serve.sh and scripts/e2e.sh (from the repository's top):
# puts npm's binaryen 132 (tests/e2e/package.json) first on PATH for Trunk's
# wasm-opt -Oz, installing the npm packages when it is missing. Trunk.toml
# pins `wasm_opt = "version_132"` with `offline = true`, so Trunk fails rather
# than run any other wasm-opt it finds (Debian's binaryen 108 breaks the page
# at load with `WebAssembly.Table.set(): Argument 1 is invalid for table`).
WASM_OPT_WANT="wasm-opt version 132 (version_132)"
if [ "$(tests/e2e/node_modules/.bin/wasm-opt --version 2>/dev/null || true)" != "$WASM_OPT_WANT" ]; then
  echo "$(basename "$0"): installing the npm packages of tests/e2e (binaryen 132, playwright-core)" >&2
  (cd tests/e2e && npm ci --no-audit --no-fund --loglevel=error)
fi
export PATH="$PWD/tests/e2e/node_modules/.bin:$PATH"
if [ "$(wasm-opt --version 2>/dev/null || true)" != "$WASM_OPT_WANT" ]; then
  echo "$(basename "$0"): wasm-opt on PATH is '$(command -v wasm-opt)' ($(wasm-opt --version 2>&1 || true)), not npm's binaryen 132" >&2
  exit 2
fi
