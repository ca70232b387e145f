#!/bin/sh
# test_study_shards.sh - 4 shards of a study run by GNU parallel (data/studies/
# study_parallel.sh) and merged give byte for byte the files of one run (TAP).
BUILD=${1:-build}
V=$(cd "$(dirname "${VCOIL:-$BUILD/vcoil}")" && pwd)/$(basename "${VCOIL:-$BUILD/vcoil}")
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
set -- data/designs/grand_key.ini --vary "magnet.br=normal(1.3 T,0.013 T)" \
    --vary "coil.clearance=uniform(0.95 mm,1.05 mm)" --samples 8 --seed 5 --set fem.size_scale=2
echo "1..3"
if ! command -v parallel >/dev/null 2>&1; then
    echo "not ok 1 GNU parallel is not installed (Debian package parallel; make deps)"
    exit 0
fi
"$V" study "$@" -o "$T/single" >/dev/null 2>&1
if VCOIL="$V" sh data/studies/study_parallel.sh 4 2 "$T/merged" "$@" >"$T/log" 2>&1; then
    echo "ok 1 four shards through parallel and merged"
else
    echo "not ok 1 four shards through parallel and merged"; sed 's/^/# /' "$T/log"
fi
n=2
for f in study.csv study.json; do
    if cmp -s "$T/single/$f" "$T/merged/$f"; then echo "ok $n $f identical"; else echo "not ok $n $f differs"; fi
    n=$((n + 1))
done
