#!/bin/sh
# study_parallel.sh - a study in N shards through GNU parallel, then merged: the files a
# single `vcoil study` run writes (docs/study.md).
#   sh study_parallel.sh N JOBS OUT DESIGN [study options...]
# e.g. sh data/studies/study_parallel.sh 4 2 out/kb data/designs/grand_key.ini \
#        --tolerances data/studies/keyboard_tolerances.ini --samples 1000
set -e
N=$1 J=$2 OUT=$3
shift 3
VCOIL=${VCOIL:-vcoil}
mkdir -p "$OUT"
# -q: the options (normal(...)) reach vcoil unquoted by a shell
seq 0 $((N - 1)) | parallel -q -j "$J" "$VCOIL" study "$@" --shard "{}/$N" -o "$OUT/shard{}" 2>/dev/null
dirs=""
for k in $(seq 0 $((N - 1))); do dirs="$dirs $OUT/shard$k"; done
# shellcheck disable=SC2086
"$VCOIL" study merge $dirs -o "$OUT"
