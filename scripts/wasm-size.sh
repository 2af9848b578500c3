#!/usr/bin/env bash
# The page's wasm size, raw and gzipped (gzip -9), from dist/ (build first:
# scripts/serve.sh or trunk build). Prints one line per file and a JSON line.
# MB here are 10^6 bytes.
#
#   scripts/wasm-size.sh [--max-gzip BYTES]   exit 1 if the gzipped wasm is larger
set -euo pipefail
cd "$(dirname "$0")/.."
MAX=
while [ $# -gt 0 ]; do
  case "$1" in
    --max-gzip) MAX=${2:?--max-gzip needs a number of bytes}; shift ;;
    *) echo "wasm-size.sh: unknown option $1" >&2; exit 2 ;;
  esac
  shift
done
shopt -s nullglob
files=(dist/*.wasm)
[ ${#files[@]} -eq 1 ] || { echo "wasm-size.sh: expected one dist/*.wasm, found ${#files[@]} (run trunk build first)" >&2; exit 2; }
for f in "${files[@]}" dist/*.js; do
  raw=$(stat -c %s "$f")
  gz=$(gzip -9 -c "$f" | wc -c)
  awk -v n="$(basename "$f")" -v r="$raw" -v g="$gz" 'BEGIN { printf "%-48s raw %9d B (%5.2f MB)  gzip %9d B (%5.2f MB)\n", n, r, r / 1e6, g, g / 1e6 }'
done
w=${files[0]}
raw=$(stat -c %s "$w")
gz=$(gzip -9 -c "$w" | wc -c)
printf '{"wasm_raw_bytes": %d, "wasm_gzip_bytes": %d}\n' "$raw" "$gz"
if [ -n "$MAX" ] && [ "$gz" -gt "$MAX" ]; then
  echo "wasm-size.sh: the gzipped wasm is $gz bytes, over the budget of $MAX bytes" >&2
  exit 1
fi
