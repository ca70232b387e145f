#!/bin/sh
# Runs every unit-test binary (cmocka, TAP output), the include-layer check and the
# installed-binary test, then
# prints one closing line `N passed, M skipped, F failed`. A test that cannot run here
# (no chromium for the report; a binary left out under valgrind) is skipped, never
# counted as passed: cmocka's skip() writes `not ok N # SKIP name`, counted as skipped.
# Exit status 1 when anything failed.
# VC_VALGRIND=1 runs the unit tests under valgrind (leaks and errors fail the run).
BUILD=${1:-build}
export VCOIL="$BUILD/vcoil"
export CMOCKA_MESSAGE_OUTPUT=tap
# ASan builds: third-party font caches are not our leaks (tests/lsan.supp)
export LSAN_OPTIONS="suppressions=$(pwd)/tests/lsan.supp:print_suppressions=0${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
# The binaries run side by side, VC_TEST_JOBS at once (default: one per core; each is
# single-threaded but for the FEM's --jobs tests), the longest first: the seconds of the
# last run in $BUILD/tests/seconds.txt (seconds_valgrind.txt) order them (a new binary counts as long), and on a
# fresh build the list below does. Each binary's output goes to its own files
# (tests/run_one.sh); the result lines print as the binaries end, the tally at the end.
JOBS=${VC_TEST_JOBS:-$(nproc 2>/dev/null || echo 1)}
LONG_FIRST="test_oom test_run_designs test_bad_cases test_golden test_size_fem test_profiles_cli test_size_wire"
pass=0
skipped=0
fail=0
dir=$(mktemp -d)
log="$dir/script.log"
trap 'rm -rf "$dir"' EXIT
# TAP lines of the last run: passed, skipped (`# SKIP`), failed
n_ok() { grep '^ok ' "$log" | grep -vc '# SKIP'; }
n_skip() { grep -c '^\(not \)\{0,1\}ok .*# SKIP' "$log"; }
failed() { grep '^not ok ' "$log" | grep -v '# SKIP'; }
count() {
    np=$(n_ok)
    ns=$(n_skip)
    nf=$(failed | grep -c .)
    pass=$((pass + np))
    skipped=$((skipped + ns))
    fail=$((fail + nf))
}
# "12 tests" or "11 tests, 1 skipped"
tally() {
    ns=$(n_skip)
    if [ "$ns" -gt 0 ]; then echo "$(n_ok) tests, $ns skipped"; else echo "$(n_ok) tests"; fi
}
names=""
for t in "$BUILD"/tests/test_*; do
    [ -x "$t" ] && names="$names $(basename "$t")"
done
secs_file="$BUILD/tests/seconds${VC_VALGRIND:+_valgrind}.txt"
# "SECONDS NAME" a line, longest first: last run's seconds, else the list's order
for n in $names; do
    s=$(awk -v n="$n" '$2 == n { print $1 }' "$secs_file" 2>/dev/null)
    if [ -z "$s" ]; then
        i=0
        s=100000
        for l in $LONG_FIRST; do
            i=$((i + 1))
            [ "$l" = "$n" ] && s=$((200000 - i))
        done
        [ -f "$secs_file" ] && s=200000
    fi
    echo "$s $n"
done | sort -k1,1nr -k2 | awk '{ print $2 }' >"$dir/order"
echo "running $(wc -l <"$dir/order") test binaries, $JOBS at a time"
xargs -P "$JOBS" -I{} sh tests/run_one.sh "$BUILD" {} "$dir" <"$dir/order"
# the tally, and the failures again together at the end
failures=""
: >"$dir/seconds"
for n in $names; do
    if [ -f "$dir/$n.skip" ]; then
        skipped=$((skipped + 1))
        continue
    fi
    if [ ! -f "$dir/$n.rc" ]; then
        echo "FAIL $n (did not run)"
        fail=$((fail + 1))
        continue
    fi
    cp "$dir/$n.log" "$log"
    count
    echo "$(cat "$dir/$n.secs") $n" >>"$dir/seconds"
    if [ "$(cat "$dir/$n.rc")" -ne 0 ] || failed | grep -q .; then
        failures="$failures $n"
        # a crash before TAP lines would otherwise count as nothing
        if ! failed | grep -q .; then fail=$((fail + 1)); fi
    fi
done
cp "$dir/seconds" "$secs_file" 2>/dev/null
for n in $failures; do cat "$dir/$n.out"; done
# the include layers (docs/architecture.md) and `make install` run from /
if [ -z "$VC_VALGRIND" ]; then
    for s in check_layers_test test_install test_study_shards; do
        sh "tests/$s.sh" "$BUILD" >"$log" 2>&1
        count
        if failed | grep -q .; then
            echo "FAIL $s"
            grep -v '^ok ' "$log" | head -40
        else
            echo "ok   $s ($(tally))"
        fi
    done
fi
echo "$pass passed, $skipped skipped, $fail failed"
[ "$fail" -eq 0 ]
