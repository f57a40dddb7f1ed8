#!/usr/bin/env bash
# Formats every C++ source with clang-format (the style is .clang-format at the top).
set -euo pipefail
cd "$(dirname "$0")/.."
find runtime platform tools tests -name '*.cpp' -o -name '*.hpp' | sort | xargs clang-format -i
