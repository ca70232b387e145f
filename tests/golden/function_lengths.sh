#!/bin/sh
# function_lengths.sh [TREE] [TOP] - the function-length table of a source tree (default:
# the working directory's): the TOP (default 15) longest functions, how many are 100 lines
# or longer and 80 or longer, and the median. A function's length is its line count from
# the line of its name to its closing brace, inclusive (ctags' line: and end:, end-line+1),
# over every C, C++ and header file git tracks in TREE (library, app, CLI, tests, benches).
# Needs universal-ctags and git. Compare two trees by running it on each: e.g. on a
# worktree of an older commit (git worktree add /tmp/old COMMIT).
set -eu
TREE=${1:-.}
TOP=${2:-15}
cd "$TREE"
T=$(mktemp)
trap 'rm -f "$T"' EXIT
git ls-files '*.c' '*.cpp' '*.h' |
    xargs ctags --c-kinds=f --c++-kinds=f --fields=+ne -o - 2>/dev/null |
    awk -F'\t' '{
        l = 0; e = 0
        for (i = 4; i <= NF; i++) {
            if ($i ~ /^line:/) l = substr($i, 6) + 0
            if ($i ~ /^end:/) e = substr($i, 5) + 0
        }
        if (l > 0 && e >= l) printf "%d\t%s\t%s:%d\n", e - l + 1, $1, $2, l
    }' | sort -k1,1nr -k2,2 >"$T"
n=$(wc -l <"$T")
echo "tree: $(pwd) ($(git log -1 --format=%h 2>/dev/null || echo '?'))"
echo "| lines | function | where |"
echo "| ---: | --- | --- |"
head -n "$TOP" "$T" | awk -F'\t' '{ printf "| %d | %s | %s |\n", $1, $2, $3 }'
awk -F'\t' -v n="$n" '
    $1 >= 100 { c100++ }
    $1 >= 80 { c80++ }
    { v[NR] = $1 }
    END {
        # v is sorted descending: the median is the middle one (or the mean of two)
        m = (n % 2) ? v[(n + 1) / 2] : (v[n / 2] + v[n / 2 + 1]) / 2
        printf "functions: %d; >= 100 lines: %d; >= 80 lines: %d; median: %g lines\n",
               n, c100 + 0, c80 + 0, m
    }' "$T"
