#!/usr/bin/env bash
# Every check quadlab has, in the order CI runs them: set-up, fmt, clippy
# (-D warnings), native tests, the diagnosis of independently generated logs,
# the numerics as wasm in Node, and the page in headless Chromium.
# Usage: scripts/check.sh [--quick]  (--quick: no browser test)
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$HOME/.cargo/bin:$PATH"
quick=0
[ "${1:-}" = "--quick" ] && quick=1

step() { printf '\n=== %s\n' "$*"; }

step "set-up"
if [ "$quick" = 1 ]; then scripts/setup.sh --no-browser --no-trunk; else scripts/setup.sh; fi

step "cargo fmt --check"
cargo fmt --all -- --check

step "cargo clippy -D warnings (CLI and numerics)"
cargo clippy --workspace --all-targets -- -D warnings

step "cargo clippy -D warnings (the page, for wasm32)"
cargo clippy -p quadlab --target wasm32-unknown-unknown -- -D warnings

step "native tests (numerics, CLI, page logic)"
cargo test --workspace --features quadlab/desktop

step "diagnosis of logs made independently from docs/FORMATS.md (tests/independent, Python)"
target=${CARGO_TARGET_DIR:-target}
python3 tests/independent/test_gen.py
QUADLAB="$target/debug/quadlab" python3 tests/independent/xcheck.py
python3 tests/independent/run.py --quadlab "$target/debug/quadlab" --groups all

step "numerics as wasm in Node (wasm-bindgen-test)"
CARGO_TARGET_WASM32_UNKNOWN_UNKNOWN_RUNNER=wasm-bindgen-test-runner \
  cargo test --target wasm32-unknown-unknown -p quadlab-core

if [ "$quick" = 0 ]; then
  step "the page in headless Chromium"
  scripts/e2e.sh
fi
step "all checks passed"
