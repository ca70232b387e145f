#!/bin/sh
# run_one.sh BUILD NAME DIR - one unit-test binary for tests/run.sh, which runs several at
# once: the TAP output goes to DIR/NAME.log, the exit status to DIR/NAME.rc and the
# seconds to DIR/NAME.secs (a skipped binary writes DIR/NAME.skip instead); the result
# line (and a failure's lines) is printed in one write when the binary ends, so lines of
# binaries running side by side do not interleave.
# VC_VALGRIND=1 runs it under valgrind (leaks and errors fail it).
BUILD=$1
name=$2
dir=$3
t="$BUILD/tests/$name"
log="$dir/$name.log"
# Under memcheck, the FEM-in-the-loop sizing (flat and round), the study and the round FEM
# oracles and run (tens of in-process FEM solves each, or refined meshes: minutes under
# valgrind) are left to `make asan`, which runs them with ASan + LSan + UBSan.
VALGRIND_SKIP="test_size_fem test_size_wire test_study test_study_fem test_round_fem test_round_run test_round_size test_fem_stroke test_fem_incremental test_large_signal test_magnet_safety test_haptic test_round"
# The ASan pass of CI (`make asan`, BUILD=build-asan) leaves the allocation-failure sweep to
# `make oom-asan` (the same sweep under ASan); `make test` runs the sweep itself.
ASAN_SKIP="test_oom"
skip() {
    echo "skip $name ($1)" | tee "$dir/$name.skip"
    exit 0
}
case " $VALGRIND_SKIP " in *" $name "*) [ -n "$VC_VALGRIND" ] && skip "under valgrind: make asan covers it" ;; esac
case "$BUILD" in *asan*) case " $ASAN_SKIP " in *" $name "*) skip "under ASan: make oom-asan runs it" ;; esac ;; esac
t0=$(date +%s)
if [ -n "$VC_VALGRIND" ]; then
    VC_TEST_LIGHT=1 valgrind -q --error-exitcode=99 --leak-check=full --errors-for-leak-kinds=definite \
        --suppressions=tests/valgrind.supp "$t" >"$log" 2>&1
else
    "$t" >"$log" 2>&1
fi
rc=$?
secs=$(($(date +%s) - t0))
echo "$rc" >"$dir/$name.rc"
echo "$secs" >"$dir/$name.secs"
n_ok=$(grep '^ok ' "$log" | grep -vc '# SKIP')
n_skip=$(grep -c '^\(not \)\{0,1\}ok .*# SKIP' "$log")
if [ "$rc" -ne 0 ] || grep '^not ok ' "$log" | grep -qv '# SKIP'; then
    { echo "FAIL $name (exit $rc, ${secs} s)"; grep -v '^ok ' "$log" | head -40; } >"$dir/$name.out"
else
    tally="$n_ok tests"
    [ "$n_skip" -gt 0 ] && tally="$tally, $n_skip skipped"
    { echo "ok   $name ($tally, ${secs} s)"; grep '# SKIP' "$log" | sed 's/^/     /'; } >"$dir/$name.out"
fi
cat "$dir/$name.out"
