#!/usr/bin/env bash
# Fails when a C++ file of the tree is not formatted as .clang-format says, with Debian 12's
# clang-format-14 (pinned: other versions format some constructs differently). Lists the files and
# the command that fixes them. Usage: scripts/check-format.sh [--fix]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
formatter="$(command -v clang-format-14 || true)"
if [ -z "$formatter" ]; then
  echo "kinema: clang-format-14 is missing (apt install clang-format-14)" >&2
  exit 1
fi
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  mapfile -t files < <(git ls-files --cached --others --exclude-standard '*.cpp' '*.hpp' '*.h' '*.cpp.in' | while read -r f; do [ -f "$f" ] && echo "$f"; done)
else
  mapfile -t files < <(find apps bench examples fuzz include src tests \( -name '*.cpp' -o -name '*.hpp' -o -name '*.h' -o -name '*.cpp.in' \) -type f)
fi
if [ "${1:-}" = "--fix" ]; then
  "$formatter" -i "${files[@]}"
  exit 0
fi
# One run over every file: clang-format names each unformatted one in an "error:" line.
mapfile -t bad < <("$formatter" --dry-run --Werror "${files[@]}" 2>&1 |
  sed -n 's/^\([^:]*\):[0-9]*:[0-9]*: error: code should be clang-formatted.*/\1/p' | sort -u)
if [ ${#bad[@]} -gt 0 ]; then
  echo "kinema: ${#bad[@]} file(s) not formatted with clang-format-14 (.clang-format):" >&2
  printf '  %s\n' "${bad[@]}" >&2
  echo "kinema: fix them with scripts/check-format.sh --fix" >&2
  exit 1
fi
echo "kinema: ${#files[@]} files formatted"
