#!/usr/bin/env bash
# Regenerate the book's generated reference pages (docs/book/src/reference/)
# from the code, then build the book and check its links.
set -euo pipefail
cd "$(dirname "$0")/.."
AUVTRACK_WRITE_BOOK=1 cargo test -p auvtrack --test book
AUVTRACK_BLESS=1 cargo test -p auvtrack-sim --test keys
if command -v mdbook >/dev/null; then
  mdbook build docs/book
fi
python3 scripts/check-links.py
