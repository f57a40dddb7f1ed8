#!/usr/bin/env bash
# Proves a pose-only consumer stays lean: the binary links none of the named libraries (no
# NEEDED entry) and carries none of their code (no symbol of them, defined or undefined).
# Usage: link_check.sh BINARY LIBRARY_PATTERN SYMBOL_PATTERN
set -euo pipefail
bin=$1 libs=$2 syms=$3
needed=$(readelf -d "$bin" | awk '/NEEDED/ {print $5}')
if echo "$needed" | grep -Eq "$libs"; then
  echo "FAIL: $bin needs $(echo "$needed" | grep -E "$libs" | tr '\n' ' ')"
  exit 1
fi
found=$(nm -C "$bin" | grep -E "$syms" | head -5 || true)
if [ -n "$found" ]; then
  echo "FAIL: $bin carries symbols of what it must not link:"
  echo "$found"
  exit 1
fi
echo "ok: $bin links none of /$libs/ and has no symbol matching /$syms/"
echo "NEEDED: $(echo "$needed" | tr '\n' ' ')"
