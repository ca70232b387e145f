#!/bin/sh
# check_layers_test.sh - the layer check passes on this tree and fails on trees made
# to break it (upward, sideways, firmware and system-header includes), so it cannot
# pass blindly; the same for the check on the objects' symbols (check_layers_nm.sh, on
# BUILD/obj: tests/run.sh passes BUILD as $1).
here=$(cd "$(dirname "$0")" && pwd)
out=$(sh "$here/check_layers.sh" "$here/..")
rc=$?
echo "$out" | grep '^#'
[ $rc -eq 0 ] && echo "ok 1 - the source tree keeps the layer table" || echo "not ok 1 - the source tree breaks the layer table"
t=$(mktemp -d)
mkdir -p "$t/src/core" "$t/src/firmware" "$t/fem" "$t/optim" "$t/mesh"
# case DIR FILE INCLUDE NAME N
case_fails() {
    printf '#include "%s"\n' "$3" > "$t/$1/$2"
    if sh "$here/check_layers.sh" "$t" >/dev/null; then echo "not ok $5 - $4 passed the check"
    else echo "ok $5 - $4 is refused"; fi
    rm -f "$t/$1/$2"
}
echo '/* empty */' > "$t/fem/fem.h"
echo '/* empty */' > "$t/optim/optim.h"
echo '/* empty */' > "$t/mesh/mesh.h"
echo '/* empty */' > "$t/src/core/error.h"
if sh "$here/check_layers.sh" "$t" >/dev/null; then echo "ok 2 - a tree without includes passes"; else echo "not ok 2 - a tree without includes fails"; fi
case_fails src/core up.c fem/fem.h "an upward include (core -> fem)" 3
case_fails optim side.c mesh/mesh.h "a sideways include (optim -> mesh)" 4
case_fails src/firmware fw.c core/error.h "a firmware include of core" 5
case_fails fem loose.c nothere.h "an include of a file not in the folder" 6
printf '#include <math.h>\n' > "$t/src/firmware/libm.c"
if sh "$here/check_layers.sh" "$t" >/dev/null; then echo "not ok 7 - a firmware include of <math.h> passed the check"
else echo "ok 7 - a firmware include of <math.h> is refused"; fi
rm -f "$t/src/firmware/libm.c"
printf '#include "%s"\n' core/error.h > "$t/fem/down.c"
if sh "$here/check_layers.sh" "$t" >/dev/null; then echo "ok 8 - a downward include (fem -> core) passes"; else echo "not ok 8 - a downward include fails"; fi
rm -rf "$t"

# the same table on the objects (check_layers_nm.sh): a reference a prototype hides from
# the include check is still caught
nmout=$(sh "$here/check_layers_nm.sh" "${1:-$here/../build}/obj" 2>&1)
case "$nmout" in *"ok 1 - layers (nm)"*) case "$nmout" in "not ok"*) echo "not ok 9 - the built objects break the layer table (nm)"; echo "$nmout" | grep '^#' ;; *) echo "ok 9 - the built objects keep the layer table (nm)" ;; esac ;;
    *) echo "ok 9 # skip no build/obj (build first)" ;; esac
t=$(mktemp -d)
# obj DIR NAME SOURCE: compile SOURCE into $t/obj/DIR/NAME.o
obj() {
    mkdir -p "$t/obj/$1"
    printf '%s\n' "$3" > "$t/$2.c"
    ${CC:-cc} -c -o "$t/obj/$1/$2.o" "$t/$2.c"
}
obj src/cli cli 'int vc_fake_cli(void) { return 1; }'
obj src/core core 'int vc_fake_core(void) { return 2; }'
obj src/fit fit 'int vc_fake_core(void); int vc_fake_fit(void) { return vc_fake_core(); }'
if sh "$here/check_layers_nm.sh" "$t/obj" >/dev/null; then echo "ok 10 - a downward reference (fit -> core) passes (nm)"
else echo "not ok 10 - a downward reference fails (nm)"; fi
obj src/core up 'int vc_fake_cli(void); int vc_fake_up(void) { return vc_fake_cli(); }'
if sh "$here/check_layers_nm.sh" "$t/obj" >/dev/null; then echo "not ok 11 - an upward reference (core -> cli) passed (nm)"
else echo "ok 11 - an upward reference (core -> cli) is refused (nm)"; fi
rm -f "$t/obj/src/core/up.o"
obj src/firmware fw 'int vc_fake_core(void); int vc_fake_fw(void) { return vc_fake_core(); }'
if sh "$here/check_layers_nm.sh" "$t/obj" >/dev/null; then echo "not ok 12 - a firmware reference to core passed (nm)"
else echo "ok 12 - a firmware reference to core is refused (nm)"; fi
rm -rf "$t"
