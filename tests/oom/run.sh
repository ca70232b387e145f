#!/bin/sh
# Allocation-failure sweep (`make oom`, `make oom-asan`): for each command, a counting
# run gives K, its number of allocations (tests/oom/oom_wrap.c); then for k = 1..K the
# k-th allocation fails. Every such run must exit 0 with the reference output (the
# allocation was optional), or 2 or 3 with a message on stderr, never on a signal;
# the ASan build also fails on a leak or a memory error (distinct exit codes below).
# Prints `N passed, N failed`.
# A line "every N COMMAND" fails only allocations 1, 1 + N, 1 + 2N, ... (the long
# commands: study, run; their K runs in full would take hours).
# VC_OOM_ONLY=WORD restricts the sweep to the commands whose line contains WORD;
# VC_OOM_CJSON=1 also fails cJSON's allocations (the CLI's JSON trees).
BUILD=${1:-build}
V="$BUILD/oom/vcoil"
[ -x "$V" ] || { echo "tests/oom/run.sh: $V not built" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
export ASAN_OPTIONS="exitcode=99:detect_leaks=1${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
export LSAN_OPTIONS="exitcode=98:suppressions=$(pwd)/tests/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="exitcode=97:print_stacktrace=1"
D=data/designs/grand_key.ini
# one command a line; @ is replaced by the temporary directory. The commands that solve
# the FEM do it on a coarse mesh (fem.size_scale=4): the same allocations in the same
# order, a quarter of the solve's time (the transient's 818 runs took 421 s on the default
# mesh).
cmds="model $D --json
size $D --json
mesh $D -o @/a.msh --set fem.size_scale=4
fem $D --set fem.size_scale=4 --json
transient $D --profile data/profiles/soft.csv --set fem.size_scale=4 --json
firmware $D -o @/fw.h --set fem.size_scale=4
haptic $D --drive press --velocity 0.5 --set fem.size_scale=4 --json
fit kf data/bench/kf.csv --json
fit r data/bench/r.csv --json
fit l data/bench/l_step.csv --json
fit dynamic data/bench/dynamic.csv --json
fit kfx data/bench/kfx.csv --json
fit hall data/bench/hall_slow.csv --json
profile check data/profiles/soft.csv --json
profile gen soft -o @/soft.csv
every 8 study $D --vary magnet.br=normal(1.3T,0.013T) --samples 2 --set fem.size_scale=4 -o @/study
study merge tests/oom/shard -o @/merged
every 250 run $D --set fem.size_scale=4 --as-is -o @/run"
# outputs equal but for timings (wall-clock fields and lines, the study's solves per second)
same_output() {
    pat='"[a-z_]*(time|mesh|solve)_s"|update_time|sample_time|loop time|worst of each|solves/s'
    grep -v -E "$pat" "$1" >"$tmp/a"
    grep -v -E "$pat" "$2" >"$tmp/b"
    cmp -s "$tmp/a" "$tmp/b"
}
pass=0
fail=0
nomem=0
echo "$cmds" | {
while IFS= read -r line; do
    [ -n "$VC_OOM_ONLY" ] && case "$line" in *"$VC_OOM_ONLY"*) ;; *) continue ;; esac
    step=1
    case "$line" in "every "*) step=$(echo "$line" | cut -d' ' -f2); line=$(echo "$line" | cut -d' ' -f3-) ;; esac
    cmd=$(echo "$line" | sed "s|@|$tmp|g")
    # shellcheck disable=SC2086
    VC_OOM_COUNT="$tmp/count" "$V" $cmd >"$tmp/ref" 2>"$tmp/err"
    rc=$?
    if [ $rc -ne 0 ]; then
        echo "FAIL oom: vcoil $line exits $rc without a failed allocation"
        head -5 "$tmp/err"
        fail=$((fail + 1))
        continue
    fi
    K=$(cat "$tmp/count")
    bad=0
    optional=0
    changed=0
    k=1
    while [ "$k" -le "$K" ]; do
        # shellcheck disable=SC2086
        VC_OOM_FAIL=$k "$V" $cmd >"$tmp/out" 2>"$tmp/err"
        rc=$?
        why=
        case $rc in
        0)
            optional=$((optional + 1))
            # optional only if nothing visible changes: an output that differs from
            # the reference (timings aside) is a silently wrong result
            if ! same_output "$tmp/ref" "$tmp/out"; then
                changed=$((changed + 1))
                why="exit 0 with a different output"
            fi ;;
        2 | 3) [ -s "$tmp/err" ] || why="no message" ;;
        97) why="undefined behaviour" ;;
        98) why="leak" ;;
        99) why="memory error" ;;
        *) why="exit $rc" ;;
        esac
        [ $rc -gt 128 ] && why="signal $((rc - 128))"
        grep -q "out of memory" "$tmp/err" && nomem=$((nomem + 1))
        if [ -n "$why" ]; then
            echo "FAIL oom: vcoil $line, allocation $k of $K failed: $why"
            if grep -q "Sanitizer" "$tmp/err"; then
                # the first frames outside the hook and the sanitizer
                grep -E '^ +#[0-9]+ ' "$tmp/err" | grep -v -E 'oom_wrap|sanitizer|interceptor' |
                    head -4
            else
                grep -v '^ *$' "$tmp/err" | head -12
            fi
            bad=$((bad + 1))
        fi
        k=$((k + step))
    done
    tag="ok  "
    [ "$bad" -gt 0 ] && tag=FAIL
    n=$(( (K + step - 1) / step ))
    echo "$tag oom: $line: $K allocations ($n failed in turn), $((n - optional)) refused with a message, $optional optional ($changed with a changed output), $bad bad" |
        sed 's/, 0 bad$//; s/ (0 with a changed output)//; s/ ([0-9]* failed in turn)\(.*\)$/&/'
    pass=$((pass + n - bad))
    fail=$((fail + bad))
done
echo "$nomem runs said \"out of memory\""
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
}
