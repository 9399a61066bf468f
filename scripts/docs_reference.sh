#!/usr/bin/env bash
# Writes the manual's generated reference pages from the built binary:
#   docs/reference/scene-keys.md  (gouge keys --format markdown)
#   docs/reference/cli.md         (gouge help --format markdown)
# Usage: bash scripts/docs_reference.sh [GOUGE_BINARY]           regenerate the pages in place
#        bash scripts/docs_reference.sh --check [GOUGE_BINARY]   exit 1 with a diff if a page is stale
# GOUGE_BINARY defaults to build/apps/gouge. CTest runs the --check form (test docs_reference_current).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
check=0
if [ "${1:-}" = "--check" ]; then check=1; shift; fi
gouge="${1:-$root/build/apps/gouge}"
if [ ! -x "$gouge" ]; then
  echo "docs_reference: $gouge is not an executable; build gouge first (bash scripts/build.sh)" >&2
  exit 2
fi
pages=(scene-keys.md cli.md)
generate() {  # generate DIR
  "$gouge" keys --format markdown > "$1/scene-keys.md"
  "$gouge" help --format markdown > "$1/cli.md"
}
if [ "$check" -eq 0 ]; then
  generate "$root/docs/reference"
  echo "docs_reference: wrote ${pages[*]/#/docs/reference/}"
  exit 0
fi
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
generate "$tmp"
stale=0
for p in "${pages[@]}"; do
  if ! diff -u "$root/docs/reference/$p" "$tmp/$p" > "$tmp/$p.diff" 2>&1; then
    cat "$tmp/$p.diff"
    echo "docs_reference: docs/reference/$p is not what the binary prints" >&2
    stale=1
  fi
done
if [ "$stale" -ne 0 ]; then
  echo "docs_reference: regenerate with: bash scripts/docs_reference.sh $gouge   (then commit docs/reference/)" >&2
  exit 1
fi
echo "docs_reference: ${pages[*]} are current"
