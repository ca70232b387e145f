#!/bin/sh
# compare.sh REF NEW - diff two corpora of run_corpus.sh. Each corpus's own folder
# name is replaced by @OUT@, and the wall-clock figures (mesh_s, solve_s, time_s,
# update_time_*, sample_time_mean_s, cpu_s, "in 0.2 s", "3.8 s CPU", the loop-time and
# triangles/s lines) and the UTC date-times a fit --update writes into its notes are
# masked: they are the only outputs that differ between two runs of the same binary.
# Exit 0 when equal.
set -u
REF=$1
NEW=$2
norm() { # norm FILE ROOT
    sed -e "s|$2|@OUT@|g" \
        -e 's/"\(mesh_s\|solve_s\|time_s\|cpu_s\|update_time_worst_s\|update_time_worst_raw_s\|update_time_mean_s\|sample_time_mean_s\)":[[:space:]]*[-0-9.eE+]*/"\1": T/g' \
        -e 's/\(in\|mesh\|solve\|meshed in\|solved in\) [0-9.]\+ \?[mu]\?s\b/\1 T s/g' \
        -e 's/[0-9.]\+ [mu]\?s \(worst\|mean\|CPU\)/T s \1/g' \
        -e 's/20[0-9][0-9]-[01][0-9]-[0-3][0-9]T[0-2][0-9]:[0-5][0-9]:[0-6][0-9]Z/DATE/g' \
        -e '/loop time\|replays;\|triangles\/s\|_per_s_wall/s/[0-9][0-9.e+-]*/N/g' "$1"
}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
status=0
(cd "$REF" && find . -type f | sort) >"$T/ref.list"
(cd "$NEW" && find . -type f | sort) >"$T/new.list"
if ! diff "$T/ref.list" "$T/new.list" >"$T/list.diff"; then
    echo "== file lists differ"
    cat "$T/list.diff"
    status=1
fi
while read -r f; do
    [ -f "$NEW/$f" ] || continue
    if cmp -s "$REF/$f" "$NEW/$f"; then continue; fi
    case "$f" in
    *.png|*.pdf|*.svg) echo "== $f differs (binary)"; status=1; continue ;;
    esac
    norm "$REF/$f" "$REF" >"$T/a"
    norm "$NEW/$f" "$NEW" >"$T/b"
    if ! diff "$T/a" "$T/b" >"$T/d"; then
        echo "== $f"
        head -20 "$T/d"
        status=1
    fi
done <"$T/ref.list"
[ $status = 0 ] && echo "corpora agree"
exit $status
