#!/usr/bin/env bash
# Every C++ file of the tree is as .clang-format writes it (issue 15, item 12).
# usage: format_check.sh CLANG_FORMAT SOURCE_DIR
set -euo pipefail
clang_format=$1
cd "$2"
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  mapfile -t files < <(git ls-files '*.cpp' '*.hpp' '*.h')
else
  mapfile -t files < <(find . -path ./build -prune -o \( -name '*.cpp' -o -name '*.hpp' -o -name '*.h' \) -print)
fi
if ! "$clang_format" --dry-run --Werror "${files[@]}"; then
  echo "format_check: run: git ls-files '*.cpp' '*.hpp' '*.h' | xargs $clang_format -i" >&2
  exit 1
fi
echo "format_check: ${#files[@]} files as .clang-format has them"
