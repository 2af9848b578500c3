#!/usr/bin/env bash
# The page's wasm size, raw and gzipped (gzip -9), from dist/ (build first:
# scripts/serve.sh or trunk build). Prints one line per file and a JSON line.
set -euo pipefail
cd "$(dirname "$0")/.."
shopt -s nullglob
files=(dist/*.wasm)
[ ${#files[@]} -gt 0 ] || { echo "wasm-size.sh: no dist/*.wasm (run trunk build first)" >&2; exit 2; }
for f in "${files[@]}" dist/*.js; do
  raw=$(stat -c %s "$f")
  gz=$(gzip -9 -c "$f" | wc -c)
  awk -v n="$(basename "$f")" -v r="$raw" -v g="$gz" 'BEGIN { printf "%-48s raw %9d B (%5.2f MB)  gzip %9d B (%5.2f MB)\n", n, r, r / 1048576, g, g / 1048576 }'
done
w=${files[0]}
printf '{"wasm_raw_bytes": %d, "wasm_gzip_bytes": %d}\n' "$(stat -c %s "$w")" "$(gzip -9 -c "$w" | wc -c)"
