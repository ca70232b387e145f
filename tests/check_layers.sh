#!/bin/sh
# check_layers.sh - every #include "dir/file.h" of the library, the app and the CLI
# goes down the layer table (docs/architecture.md, docs/layout.md):
# a module includes its own folder and lower ranks only, never a module of its own
# rank (sideways) or above (upward). The firmware loop is freestanding: it includes
# nothing of the project but its own header, and no system header (no libc).
# Prints TAP; exit 1 on a violation.
# Usage: tests/check_layers.sh [ROOT]   (ROOT: the source tree, default .)
ROOT=${1:-.}
cd "$ROOT" || exit 2

# rank module folder
TABLE='0 core src/core
0 firmware src/firmware
1 plot src/plot
1 actuator src/actuator
1 profiles profiles
2 mesh mesh
2 optim optim
2 fit src/fit
2 proftool src/proftool
3 fem fem
4 device src/device
5 size src/size
5 transient src/transient
6 control src/control
7 haptic src/haptic
7 study src/study
8 app src/app
9 cli src/cli'

rank_of() { echo "$TABLE" | awk -v m="$1" '$2 == m { print $1 }'; }
module_of_dir() { echo "$TABLE" | awk -v d="$1" '$3 == d { print $2 }'; }
# The module an include names: its first path component as a folder of the table.
module_of_include() {
    first=${1%%/*}
    [ "$first" = "$1" ] && { echo "."; return; }      # "file.h": same folder
    echo "$TABLE" | awk -v f="$first" '$2 == f || $3 == f || $3 == "src/" f { print $2; exit }'
}

bad=0
n=0
for dir in $(echo "$TABLE" | awk '{ print $3 }'); do
    [ -d "$dir" ] || continue
    mod=$(module_of_dir "$dir")
    r=$(rank_of "$mod")
    for f in "$dir"/*.c "$dir"/*.h "$dir"/*.cpp; do
        [ -f "$f" ] || continue
        n=$((n + 1))
        if [ "$mod" = firmware ] && grep -q '^[[:space:]]*#[[:space:]]*include[[:space:]]*<' "$f"; then
            echo "# $f: the freestanding firmware includes a system header"; bad=$((bad + 1))
        fi
        for inc in $(sed -n 's/^[[:space:]]*#[[:space:]]*include[[:space:]]*"\([^"]*\)".*/\1/p' "$f"); do
            to=$(module_of_include "$inc")
            if [ "$to" = "." ]; then
                [ -f "$dir/$inc" ] && continue
                echo "# $f: \"$inc\" is not a file of $dir"; bad=$((bad + 1)); continue
            fi
            if [ -z "$to" ]; then
                echo "# $f: \"$inc\" is in no layer of the table"; bad=$((bad + 1)); continue
            fi
            [ "$to" = "$mod" ] && continue
            if [ "$mod" = firmware ]; then
                echo "# $f: the freestanding firmware includes \"$inc\""; bad=$((bad + 1)); continue
            fi
            rt=$(rank_of "$to")
            if [ "$rt" -gt "$r" ]; then
                echo "# $f: upward include \"$inc\" ($mod, rank $r -> $to, rank $rt)"; bad=$((bad + 1))
            elif [ "$rt" -eq "$r" ]; then
                echo "# $f: sideways include \"$inc\" ($mod -> $to, both rank $r)"; bad=$((bad + 1))
            fi
        done
    done
done
if [ "$n" -eq 0 ]; then
    echo "not ok 1 - layers: no source file found under $ROOT"
    exit 1
fi
if [ "$bad" -ne 0 ]; then
    echo "not ok 1 - layers: $bad include(s) against the layer table in $n files"
    exit 1
fi
echo "ok 1 - layers: $n files include only down the table"
