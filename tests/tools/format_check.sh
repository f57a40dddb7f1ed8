#!/usr/bin/env bash
# Every C++ source is clang-formatted (.clang-format at the top). To fix: tools/format.sh
set -euo pipefail
src=$1
cd "$src"
files=$(find runtime platform tools tests -name '*.cpp' -o -name '*.hpp' | sort)
if clang-format --dry-run --Werror $files 2>/tmp/berann_format_check.$$; then
  echo "format check: $(echo "$files" | wc -l) files clean"
  rm -f /tmp/berann_format_check.$$
else
  head -40 /tmp/berann_format_check.$$
  rm -f /tmp/berann_format_check.$$
  echo "format check: run tools/format.sh"
  exit 1
fi
