#!/usr/bin/env bash
# Points every citation of the project's interface contract, a file outside
# the repository (../shared/spec/CONTRACT.md), at docs/FORMATS.md, which
# keeps the contract's section numbers §1..§6. Run once, from anywhere:
#
#   scripts/cite-formats.sh --dry-run   list the lines it would change
#   scripts/cite-formats.sh             change them (in the tracked files)
#   scripts/cite-formats.sh --check     exit 1 if any citation is left
#
# The replacements, in this order, over the tracked *.rs, *.md, *.py, *.sh,
# *.html, *.mjs, *.js and *.json files (docs/FORMATS.md and this script
# excepted):
#   "the interface contract (CONTRACT.md, kept in `../shared/spec/`)"
#                                   -> "docs/FORMATS.md" (README's wording)
#   ../shared/spec/CONTRACT.md, shared/spec/CONTRACT.md -> docs/FORMATS.md
#   CONTRACT.md                     -> docs/FORMATS.md
#   CONTRACT v2 §n, CONTRACT §n     -> FORMATS §n
#   CONTRACT section n              -> FORMATS §n
#   CONTRACT (a word left, e.g. at the end of a wrapped comment line)
#                                   -> FORMATS
set -euo pipefail
cd "$(dirname "$0")/.."

mode=apply
case "${1:-}" in
  --dry-run) mode=dry ;;
  --check) mode=check ;;
  "") ;;
  *) echo "cite-formats.sh: unknown option $1 (--dry-run, --check)" >&2; exit 2 ;;
esac

files() {
  git ls-files -z -- '*.rs' '*.md' '*.py' '*.sh' '*.html' '*.mjs' '*.js' '*.json' \
    | grep -zv -e '^docs/FORMATS\.md$' -e '^scripts/cite-formats\.sh$' -e 'node_modules/' -e 'LICENSE'
}

# Every form the replacements catch (the preview and the check).
PATTERN='CONTRACT'

case "$mode" in
  dry)
    files | xargs -0 grep -n --color=never "$PATTERN" || true
    echo "cite-formats.sh: $(files | xargs -0 grep -l "$PATTERN" | wc -l) files would change" >&2
    ;;
  check)
    if files | xargs -0 grep -n "$PATTERN"; then
      echo "cite-formats.sh: citations of CONTRACT left (above)" >&2
      exit 1
    fi
    ;;
  apply)
    files | xargs -0 grep -lZ "$PATTERN" | xargs -0 -r sed -i -E \
      -e 's#the interface contract \(CONTRACT\.md, kept in `\.\./shared/spec/`\)#docs/FORMATS.md#g' \
      -e 's#(\.\./)*shared/spec/CONTRACT\.md#docs/FORMATS.md#g' \
      -e 's#CONTRACT\.md#docs/FORMATS.md#g' \
      -e 's#CONTRACT v[0-9]+ §#FORMATS §#g' \
      -e 's#CONTRACT §#FORMATS §#g' \
      -e 's#CONTRACT sections? ([0-9])#FORMATS §\1#g' \
      -e 's#\bCONTRACT\b#FORMATS#g'
    echo "cite-formats.sh: done; left:" >&2
    files | xargs -0 grep -n "$PATTERN" || echo "  none" >&2
    ;;
esac
