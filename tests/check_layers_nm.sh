#!/bin/sh
# check_layers_nm.sh - the layer table (tests/check_layers.sh, docs/architecture.md) on
# the objects: every undefined symbol of a module's object that another module of the
# project defines must be defined by a module of a lower rank (or the object's own
# module). An angle-bracket include or a hand-written prototype gets past the include
# check, not past this. The freestanding firmware may reference nothing of the project.
# Strong definitions only (nm T, D, B, R): C++ template instances (weak) are nobody's.
# Prints TAP; exit 1 on a violation.
# Usage: tests/check_layers_nm.sh [OBJDIR [TABLE_SCRIPT]]
#   OBJDIR: the objects' root, mirroring the source tree (default build/obj)
#   TABLE_SCRIPT: the script holding TABLE='rank module folder ...' (default
#   tests/check_layers.sh next to this one)
OBJ=${1:-build/obj}
here=$(cd "$(dirname "$0")" && pwd)
TS=${2:-$here/check_layers.sh}
NM=${NM:-nm}
TABLE=$(awk "/^TABLE='/ { on = 1; sub(/^TABLE='/, \"\") } on { line = \$0; if (sub(/'\$/, \"\", line)) { print line; exit } print line }" "$TS")
[ -n "$TABLE" ] || { echo "not ok 1 - layers (nm): no TABLE in $TS"; exit 1; }
[ -d "$OBJ" ] || { echo "not ok 1 - layers (nm): no object folder $OBJ (build first)"; exit 1; }

defs=$(mktemp)
refs=$(mktemp)
map=$(mktemp)
trap 'rm -f "$defs" "$refs" "$map"' EXIT
# object -> module rank, then one nm call for the definitions and one for the references
for row in $(echo "$TABLE" | awk '{ print $1 ":" $2 ":" $3 }'); do
    rank=${row%%:*}
    rest=${row#*:}
    mod=${rest%%:*}
    dir=${rest#*:}
    for o in "$OBJ/$dir"/*.o; do
        [ -f "$o" ] && echo "$o $mod $rank" >> "$map"
    done
done
n=$(wc -l < "$map")
if [ "$n" -gt 0 ]; then
    # nm -A: "FILE: VALUE TYPE NAME" (undefined: "FILE:  U NAME")
    awk '{ print $1 }' "$map" | xargs "$NM" -A -g --defined-only 2>/dev/null |
        awk 'NR == FNR { mod[$1] = $2; rank[$1] = $3; next }
             { f = $1; sub(/:[^:]*$/, "", f) } (f in mod) && $(NF - 1) ~ /^[TDBR]$/ { print $NF, mod[f], rank[f] }' "$map" - > "$defs"
    awk '{ print $1 }' "$map" | xargs "$NM" -A -u 2>/dev/null |
        awk 'NR == FNR { mod[$1] = $2; rank[$1] = $3; next }
             { f = $1; sub(/:[^:]*$/, "", f) } (f in mod) { print f, mod[f], rank[f], $NF }' "$map" - > "$refs"
fi
[ -n "$VC_NM_DEBUG" ] && echo "# $(wc -l < "$defs") definitions, $(wc -l < "$refs") references" >&2
if [ "$n" -eq 0 ]; then
    echo "not ok 1 - layers (nm): no object under $OBJ"
    exit 1
fi
bad=$(awk 'NR == FNR { mod[$1] = $2; rank[$1] = $3; next }
    ($4 in mod) && mod[$4] != $2 {
        if ($2 == "firmware")
            printf "# %s: the freestanding firmware references %s (%s)\n", $1, $4, mod[$4]
        else if (rank[$4] > $3)
            printf "# %s: upward reference to %s (%s, rank %d -> %s, rank %d)\n", $1, $4, $2, $3, mod[$4], rank[$4]
        else if (rank[$4] == $3)
            printf "# %s: sideways reference to %s (%s -> %s, both rank %d)\n", $1, $4, $2, mod[$4], $3
    }' "$defs" "$refs")
if [ -n "$bad" ]; then
    echo "$bad"
    echo "not ok 1 - layers (nm): $(echo "$bad" | wc -l) reference(s) against the layer table in $n objects"
    exit 1
fi
echo "ok 1 - layers (nm): $n objects reference only down the table"
