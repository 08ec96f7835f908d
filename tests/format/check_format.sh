#!/usr/bin/env bash
# Every C++ source and header of the project is formatted with the repository's .clang-format, as Debian 12's
# clang-format (version 14) writes it: run `git ls-files '*.cc' '*.h' | xargs clang-format -i` to fix.
# Skipped (exit 77) where that clang-format is missing (scripts/install-deps installs it) or another version
# is first on PATH (other versions lay some constructs out differently).
set -euo pipefail
root=$1
cf=$(command -v clang-format-14 || command -v clang-format || true)
if [ -z "$cf" ]; then
  echo "SKIP: clang-format is not installed (scripts/install-deps installs Debian's clang-format)"
  exit 77
fi
version=$("$cf" --version | sed -n 's/.*version \([0-9][0-9]*\).*/\1/p')
if [ "$version" != 14 ]; then
  echo "SKIP: $cf is version $version; the project's format is clang-format 14's"
  exit 77
fi
cd "$root"
mapfile -t files < <(find rfu dataset simgen eval study cli bench fuzz tests -type f \( -name '*.cc' -o -name '*.h' \) | sort)
if ! out=$("$cf" --dry-run --Werror "${files[@]}" 2>&1); then
  echo "$out" | grep -E '^[^ ].*(warning|error):' | head -20
  echo "clang-format: $(echo "$out" | grep -cE '(warning|error):') places differ from .clang-format in ${#files[@]} files; fix with:"
  echo "  git ls-files '*.cc' '*.h' | xargs clang-format -i"
  exit 1
fi
echo "ok: ${#files[@]} files formatted"
