#!/usr/bin/env bash
# The C sources are formatted by the checked-in .clang-format (clang-format from Debian 12, which
# tools/bootstrap installs). Format a file with `clang-format -i FILE`, or the whole tree with
#   git ls-files '*.c' '*.h' | xargs clang-format -i
# Run by ctest as: bash cli_format.sh path-to-limber source-dir (the binary is not used).
set -u
src=$2
if ! command -v clang-format >/dev/null; then
    echo "FAIL: clang-format is not installed (tools/bootstrap deps installs it)"
    exit 1
fi
cd "$src" || exit 1
# The sources of the project: those git tracks, or, outside a checkout, every .c and .h but the
# build folders.
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
    files=$(git ls-files '*.c' '*.h')
else
    files=$(find . -path './build*' -prune -o \( -name '*.c' -o -name '*.h' \) -print)
fi
[ -n "$files" ] || { echo "FAIL: no C sources found under $src"; exit 1; }
n=$(echo "$files" | wc -w)
# One clang-format for the whole tree; file by file only to name what differs.
if clang-format --dry-run --Werror $files >/dev/null 2>&1; then
    echo "cli_format: $n files formatted"
    exit 0
fi
bad=0
for f in $files; do
    if ! clang-format --dry-run --Werror "$f" >/dev/null 2>&1; then
        echo "FAIL: $f is not formatted (clang-format -i $f):"
        clang-format "$f" | diff -u "$f" - | head -n 12
        bad=$((bad + 1))
    fi
done
echo "cli_format: $bad of $n files differ from clang-format"
exit 1
