#!/bin/sh
# test_install.sh BUILD - `make install` into a temporary prefix, then the installed
# binary run from / (nothing of the source tree reachable by relative paths): it finds
# its data, gives the source tree's numbers, honours VCOIL_DATA, resolves a design's
# relative paths against the design's folder, and has its man page. TAP on stdout.
BUILD=${1:-build}
SRC=$(pwd)
t=$(mktemp -d)
trap 'rm -rf "$t"' EXIT
n=0
ok() { n=$((n + 1)); if [ "$1" -eq 0 ]; then echo "ok $n - $2"; else echo "not ok $n - $2"; fi; }
kf() { sed -n 's/^[[:space:]]*"Kf_N_per_A":[[:space:]]*\([-0-9.e+]*\),*$/\1/p'; }

make --no-print-directory -f mk/build.mk BUILD="$BUILD" PREFIX="$t/prefix" install >"$t/install.log" 2>&1
ok $? "make install PREFIX=$t/prefix"
bin="$t/prefix/bin/vcoil"
share="$t/prefix/share/vcoil"
[ -x "$bin" ] && [ -f "$share/materials/1010.csv" ] && [ -f "$share/wires/iec60317_grade1.csv" ] \
    && [ -f "$share/actions/grand.ini" ]
ok $? "binary and data installed"

# the FEM from /: the material found under PREFIX/share/vcoil, the same Kf as the source tree
FAST="--set fem.size_scale=3 --json"
want=$("$SRC/$BUILD/vcoil" fem "$SRC/data/designs/grand_key.ini" $FAST 2>/dev/null | kf)
got=$(cd / && "$bin" fem "$share/designs/grand_key.ini" $FAST 2>"$t/fem.err" | kf)
[ -n "$want" ] && [ "$got" = "$want" ]
ok $? "fem from / finds the installed material (Kf $got, source tree $want N/A)"

# a built-in profile from /: the action parameters from the install, byte for byte
(cd "$SRC" && "$BUILD/vcoil" profile gen soft -o "$t/soft_src.csv") >/dev/null 2>&1
(cd / && "$bin" profile gen soft -o "$t/soft_inst.csv") >/dev/null 2>&1
# the first line names the action file (data/... here, PREFIX/share/vcoil/... there)
tail -n +2 "$t/soft_src.csv" > "$t/a"
tail -n +2 "$t/soft_inst.csv" > "$t/b"
grep -q "action model: $t/prefix/bin/../share/vcoil/actions/grand.ini" "$t/soft_inst.csv" && cmp -s "$t/a" "$t/b"
ok $? "profile gen soft from / equals the source tree's"

# VCOIL_DATA overrides: a data folder without the material fails naming it
mkdir -p "$t/data2/materials"
(cd / && VCOIL_DATA="$t/data2" "$bin" fem "$share/designs/grand_key.ini" $FAST) >/dev/null 2>"$t/d2.err"
rc=$?
[ $rc -eq 2 ] && grep -q "$t/data2/materials/1010.csv" "$t/d2.err"
ok $? "VCOIL_DATA is where the material is looked for (exit $rc: $(head -1 "$t/d2.err"))"
(cd / && VCOIL_DATA="$t/nonexistent" "$bin" fem "$share/designs/grand_key.ini" $FAST) >/dev/null 2>"$t/d3.err"
rc=$?
[ $rc -eq 2 ] && grep -q "VCOIL_DATA" "$t/d3.err"
ok $? "a VCOIL_DATA that is no directory is refused (exit $rc)"

# a design naming its material by a relative path: against the design's folder, not /
mkdir -p "$t/proj/mats"
cp "$SRC/data/materials/1010.csv" "$t/proj/mats/steel.csv"
sed 's/^material *=.*/material = mats\/steel.csv/' "$SRC/data/designs/grand_key.ini" > "$t/proj/key.ini"
got2=$(cd / && "$bin" fem "$t/proj/key.ini" $FAST 2>"$t/proj.err" | kf)
[ -n "$want" ] && [ "$got2" = "$want" ]
ok $? "material = mats/steel.csv resolves beside the design (Kf $got2)"
rm "$t/proj/mats/steel.csv"
(cd / && "$bin" fem "$t/proj/key.ini" $FAST) >/dev/null 2>"$t/proj2.err"
grep -q "$t/proj/mats/steel.csv" "$t/proj2.err"
ok $? "a missing design-relative file is named with the design's folder"

# a profile CSV named in the design (optim.profiles) is found beside the design too
mkdir -p "$t/proj/prof"
cp "$SRC/data/profiles/soft.csv" "$t/proj/prof/soft.csv"
cp "$SRC/data/materials/1010.csv" "$t/proj/mats/steel.csv"
printf '\n[optim]\nprofiles = prof/soft.csv\nmax_eval = 300\n' >> "$t/proj/key.ini"
(cd / && "$bin" size "$t/proj/key.ini" --optimizer ipopt --json) >"$t/size.json" 2>"$t/size.err"
rc=$?
[ $rc -eq 0 ] && grep -q '"E_j_J"' "$t/size.json"
ok $? "size from / reads optim.profiles = prof/soft.csv beside the design (exit $rc)"

# the man page, generated from --help
man1="$t/prefix/share/man/man1/vcoil.1"
grep -q '^\.TH VCOIL 1' "$man1" && grep -q 'VCOIL_DATA' "$man1" \
    && grep -q "$("$bin" fem --help 2>&1 | head -1 | sed 's/[].[*^$\\]/./g')" "$man1"
ok $? "man page vcoil(1) carries the --help texts"
