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
VALGRIND_SKIP="test_size_fem test_size_wire test_study test_study_fem test_round_fem test_round_run test_round_size test_fem_stroke test_fem_incremental test_large_signal test_magnet_safety test_haptic test_round"
# The ASan pass of CI (`make asan`, BUILD=build-asan) leaves the allocation-failure sweep to
# `make oom-asan` (the same sweep under ASan, 401 s there since it covers study and run);
# `make test` runs the sweep itself. CI keeps to its 35 minutes.
ASAN_SKIP="test_oom"
pass=0
skipped=0
fail=0
log=$(mktemp)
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
for t in "$BUILD"/tests/test_*; do
    [ -x "$t" ] || continue
    name=$(basename "$t")
    # Under memcheck, the FEM-in-the-loop sizing (flat and round), the study and the round
    # FEM oracles and run (tens of in-process FEM solves each, or refined meshes: minutes
    # under valgrind)
    # are left to `make asan`, which runs them with ASan + LSan + UBSan: CI stays within
    # its 25 minutes.
    case " $VALGRIND_SKIP " in *" $name "*) [ -n "$VC_VALGRIND" ] && { echo "skip $name (under valgrind: make asan covers it)"; skipped=$((skipped + 1)); continue; } ;; esac
    case "$BUILD" in *asan*) case " $ASAN_SKIP " in *" $name "*) echo "skip $name (under ASan: make oom-asan runs it)"; skipped=$((skipped + 1)); continue ;; esac ;; esac
    t0=$(date +%s)
    if [ -n "$VC_VALGRIND" ]; then
        VC_TEST_LIGHT=1 valgrind -q --error-exitcode=99 --leak-check=full --errors-for-leak-kinds=definite \
            --suppressions=tests/valgrind.supp "$t" >"$log" 2>&1
    else
        "$t" >"$log" 2>&1
    fi
    rc=$?
    secs=$(($(date +%s) - t0))
    count
    if [ $rc -ne 0 ] || failed | grep -q .; then
        echo "FAIL $name (exit $rc)"
        grep -v '^ok ' "$log" | head -40
        # a crash before TAP lines would otherwise count as nothing
        if ! failed | grep -q .; then fail=$((fail + 1)); fi
    else
        echo "ok   $name ($(tally), ${secs} s)"
        grep '# SKIP' "$log" | sed 's/^/     /'
    fi
done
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
rm -f "$log"
echo "$pass passed, $skipped skipped, $fail failed"
[ "$fail" -eq 0 ]
