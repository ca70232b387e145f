#!/bin/sh
# run.sh TB "TRACES" DESIGN "HTRACES" ["PTRACES"] - the QEMU replays and the figures of `make target`
# (mk/target.mk, docs/firmware.md). For each trace: the host float build, the Cortex-M4F
# float build (every command bit for bit with the host's), the double build on the target
# (bit for bit with the double simulation that wrote the trace), and the float build with
# R one float ulp up (must differ from the host somewhere). The same with the real-time
# action model on the haptic traces HTRACES (the last one also for the double build and
# the one-ulp change). Then sizes, stack and the instruction counts against the budgets,
# written to TB/figures.txt for `vcoil firmware`.
set -eu
TB=$1
TRACES=$2
DESIGN=$3
HTRACES=$4
PTRACES=${5:-}             # the haptic traces with Stein's PZM in the action model (fw_p, host_p)
HSHORT=$(echo $HTRACES | awk '{ print $NF }') # the double build, the ulp and the mix
HMIX=65                   # updates of HSHORT in the action's mix: through let-off and
                          # string contact (57 and 58 ms on the press)
TOL=0x1.0624dd2f1a9fcp-10  # 1e-3 of the command (15 mV of 15 V): float against double
CLOCK_MHZ=120              # a common Cortex-M4F clock (docs/firmware.md)
CPI_LO=1.0                 # every M4 instruction takes at least one cycle
CPI_HI=3.0                 # assumed worst: loads, branches and flash wait states (docs/firmware.md)
UPDATE_US=1000             # control update period
SAMPLE_US=43.5             # sensor sample period at 23 kHz
fail() { echo "make target: $*" >&2; exit 1; }

qemu() { # ELF TRACE OUT TOL -> statistics on stdout; QEMU exits 1 when the harness fails
    rm -f "$3.log"
    rc=0
    timeout 300 qemu-system-arm -M "${QEMU_M:-mps2-an386}" -nographic -monitor none -serial none \
        -icount shift=0 -chardev file,id=semi,path="$3.log" \
        -semihosting-config enable=on,target=native,chardev=semi,arg="$1",arg="$2",arg="$3",arg="$4" \
        -kernel "$1" || rc=$?
    tr '\n' ' ' < "$3.log"
    return $rc
}
field() { # LINE KEY [N]: the N-th (default 1) value after KEY
    echo "$1" | awk -v k="$2" -v n="${3:-1}" '{ for (i = 1; i < NF; i++) if ($i == k) { print $(i + n); exit } }'
}

LOG=$TB/replay.log
: > "$LOG"
for tr in $TRACES; do
    T=$TB/$tr.lr.trace
    H=$("$TB/host_f" "$T" "$TB/$tr.host_f.u" $TOL) || fail "$tr: host float build off the simulation: $H"
    F=$(qemu "$TB/fw_f.elf" "$T" "$TB/$tr.f.u" $TOL) || fail "$tr: target float run failed: $F"
    D=$(qemu "$TB/fw_d.elf" "$T" "$TB/$tr.d.u" 0x0p+0) || fail "$tr: target double build differs from the simulation: $D"
    M=$(qemu "$TB/fw_m.elf" "$T" "$TB/$tr.m.u" $TOL) || fail "$tr: target run (R + 1 ulp) failed: $M"
    printf '%s host_f  %s\n%s fw_f    %s\n%s fw_d    %s\n%s fw_m    %s\n' "$tr" "$H" "$tr" "$F" "$tr" "$D" "$tr" "$M" >> "$LOG"
    # same inputs decoded, same number of commands, same command bits
    hs=$(echo "$H" | awk '{ for (i = 1; i <= 14; i++) printf "%s ", $i }')
    fs=$(echo "$F" | awk '{ for (i = 1; i <= 14; i++) printf "%s ", $i }')
    [ "$hs" = "$fs" ] || fail "$tr: target and host float differ: $fs / $hs"
    cmp -s "$TB/$tr.host_f.u" "$TB/$tr.f.u" || fail "$tr: target commands differ from the host float build"
    n=$(field "$H" updates)
    [ "$n" -gt 0 ] && [ "$(wc -l < "$TB/$tr.f.u")" -eq "$n" ] || fail "$tr: no commands compared"
    nm=$(paste -d' ' "$TB/$tr.host_f.u" "$TB/$tr.m.u" | awk '$1 != $2' | wc -l)
    [ "$nm" -gt 0 ] || fail "$tr: R + 1 float ulp changed no command: the comparison is blind"
    eval "N_$(echo $tr | tr - _)=$n; NM_$(echo $tr | tr - _)=$nm"
    echo "$tr: $n commands, target float = host float bit for bit; target double = simulation bit for bit; R + 1 ulp: $nm differ" >> "$LOG"
    # the Kalman filter's header and trace: float on the target = host float
    T=$TB/$tr.kalman.trace
    # (float Kalman is not held to 1e-3 of the double one: it is not, docs/firmware.md;
    # the count beyond is reported, and the target must match the host bit for bit)
    rc=0
    H=$("$TB/host_k" "$T" "$TB/$tr.host_k.u" $TOL) || rc=$?
    [ $rc -le 1 ] || fail "$tr: host float (Kalman) failed: $H"
    eval "NKT_$(echo $tr | tr - _)=$(field "$H" mismatches)"
    K=$(qemu "$TB/fw_k.elf" "$T" "$TB/$tr.k.u" 0x1p+0) || fail "$tr: target float run (Kalman) failed: $K"
    printf '%s host_k  %s\n%s fw_k    %s\n' "$tr" "$H" "$tr" "$K" >> "$LOG"
    hs=$(echo "$H" | awk '{ for (i = 1; i <= 14; i++) if (i != 7 && i != 8) printf "%s ", $i }')
    ks=$(echo "$K" | awk '{ for (i = 1; i <= 14; i++) if (i != 7 && i != 8) printf "%s ", $i }')
    [ "$hs" = "$ks" ] || fail "$tr: target and host float (Kalman) differ: $ks / $hs"
    cmp -s "$TB/$tr.host_k.u" "$TB/$tr.k.u" || fail "$tr: target commands (Kalman) differ from the host float build"
    eval "NK_$(echo $tr | tr - _)=$(field "$K" updates)"
    echo "$tr (Kalman): target float = host float bit for bit" >> "$LOG"
done

# with the real-time action model: F_mod is the stepper's (vc_fw_action_fmod) in both
# builds; each output line holds the command's and F_mod's bits. Float against the double
# simulation is reported, not held to TOL: the stepper's 40 steps per update in float
# do not reproduce double to 1e-3 (docs/firmware.md)
for tr in $HTRACES; do
    T=$TB/$tr.haptic.trace
    rc=0
    H=$("$TB/host_a" "$T" "$TB/$tr.host_a.u" $TOL) || rc=$?
    [ $rc -le 1 ] || fail "$tr: host float (action model) failed: $H"
    A=$(qemu "$TB/fw_a.elf" "$T" "$TB/$tr.a.u" 0x1p+0) || fail "$tr: target float run (action model) failed: $A"
    printf '%s host_a  %s\n%s fw_a    %s\n' "$tr" "$H" "$tr" "$A" >> "$LOG"
    hs=$(echo "$H" | awk '{ for (i = 1; i <= 14; i++) if (i != 7 && i != 8) printf "%s ", $i }')
    as=$(echo "$A" | awk '{ for (i = 1; i <= 14; i++) if (i != 7 && i != 8) printf "%s ", $i }')
    [ "$hs" = "$as" ] || fail "$tr: target and host float (action model) differ: $as / $hs"
    cmp -s "$TB/$tr.host_a.u" "$TB/$tr.a.u" || fail "$tr: target commands or F_mod (action model) differ from the host float build"
    n=$(field "$H" updates)
    [ "$n" -gt 0 ] && [ "$(wc -l < "$TB/$tr.a.u")" -eq "$n" ] || fail "$tr: no commands compared (action model)"
    [ "$(field "$A" substeps)" -gt 0 ] || fail "$tr: the action model took no sub-step"
    echo "$tr (action model): $n commands and F_mod, target float = host float bit for bit" >> "$LOG"
done
# Stein's PZM in the same stepper: target float = host float, bit for bit
for tr in $PTRACES; do
    T=$TB/$tr.haptic.trace
    rc=0
    H=$("$TB/host_p" "$T" "$TB/$tr.host_p.u" $TOL) || rc=$?
    [ $rc -le 1 ] || fail "$tr: host float (Stein's action) failed: $H"
    A=$(qemu "$TB/fw_p.elf" "$T" "$TB/$tr.p.u" 0x1p+0) || fail "$tr: target float run (Stein's action) failed: $A"
    printf '%s host_p  %s\n%s fw_p    %s\n' "$tr" "$H" "$tr" "$A" >> "$LOG"
    hs=$(echo "$H" | awk '{ for (i = 1; i <= 14; i++) if (i != 7 && i != 8) printf "%s ", $i }')
    as=$(echo "$A" | awk '{ for (i = 1; i <= 14; i++) if (i != 7 && i != 8) printf "%s ", $i }')
    [ "$hs" = "$as" ] || fail "$tr: target and host float (Stein's action) differ: $as / $hs"
    cmp -s "$TB/$tr.host_p.u" "$TB/$tr.p.u" || fail "$tr: target commands or F_mod (Stein's action) differ from the host float build"
    n=$(field "$H" updates)
    [ "$n" -gt 0 ] && [ "$(wc -l < "$TB/$tr.p.u")" -eq "$n" ] || fail "$tr: no commands compared (Stein's action)"
    echo "$tr (Stein's action): $n commands and F_mod, target float = host float bit for bit" >> "$LOG"
done
# the Cortex-M7 build (mps2-an500) of the action model: bit for bit with the host float
for tr in $HTRACES; do
    T=$TB/$tr.haptic.trace
    S7=$(QEMU_M=mps2-an500 qemu "$TB/fw_7.elf" "$T" "$TB/$tr.7.u" 0x1p+0) || fail "$tr: Cortex-M7 run (action model) failed: $S7"
    printf '%s fw_7    %s\n' "$tr" "$S7" >> "$LOG"
    cmp -s "$TB/$tr.host_a.u" "$TB/$tr.7.u" || fail "$tr: Cortex-M7 commands or F_mod differ from the host float build"
    echo "$tr (action model, Cortex-M7): target float = host float bit for bit" >> "$LOG"
done
T=$TB/$HSHORT.haptic.trace
B=$(qemu "$TB/fw_b.elf" "$T" "$TB/$HSHORT.b.u" 0x0p+0) || fail "$HSHORT: target double build (action model) differs from the double simulation: $B"
N=$(qemu "$TB/fw_n.elf" "$T" "$TB/$HSHORT.n.u" 0x1p+0) || fail "$HSHORT: target run (capstan felt + 1 ulp) failed: $N"
printf '%s fw_b    %s\n%s fw_n    %s\n' "$HSHORT" "$B" "$HSHORT" "$N" >> "$LOG"
NMA=$(paste -d' ' "$TB/$HSHORT.host_a.u" "$TB/$HSHORT.n.u" | awk '$1 != $3 || $2 != $4' | wc -l)
[ "$NMA" -gt 0 ] || fail "$HSHORT: the capstan felt's stiffness + 1 float ulp changed nothing: the comparison is blind"
echo "$HSHORT (action model): target double = double simulation bit for bit; capstan felt K + 1 ulp: $NMA differ" >> "$LOG"
# the FPU's square root (vsqrt.f32; the host's sqrtss) for the stepper's Newton iteration:
# IEEE sqrt is correctly rounded on both, so bit for bit again
rc=0
HS=$("$TB/host_s" "$T" "$TB/$HSHORT.host_s.u" $TOL) || rc=$?
[ $rc -le 1 ] || fail "$HSHORT: host float (action model, hardware sqrt) failed: $HS"
FS=$(qemu "$TB/fw_s.elf" "$T" "$TB/$HSHORT.s.u" 0x1p+0) || fail "$HSHORT: target float run (hardware sqrt) failed: $FS"
printf '%s host_s  %s\n%s fw_s    %s\n' "$HSHORT" "$HS" "$HSHORT" "$FS" >> "$LOG"
hs=$(echo "$HS" | awk '{ for (i = 1; i <= 14; i++) if (i != 7 && i != 8) printf "%s ", $i }')
ss=$(echo "$FS" | awk '{ for (i = 1; i <= 14; i++) if (i != 7 && i != 8) printf "%s ", $i }')
[ "$hs" = "$ss" ] || fail "$HSHORT: target and host float (hardware sqrt) differ: $ss / $hs"
cmp -s "$TB/$HSHORT.host_s.u" "$TB/$HSHORT.s.u" || fail "$HSHORT: target commands or F_mod (hardware sqrt) differ from the host float build"
! cmp -s "$TB/$HSHORT.s.u" "$TB/$HSHORT.a.u" || fail "$HSHORT: the hardware sqrt build computed what the Newton one did (not built with it?)"
echo "$HSHORT (action model, vsqrt.f32): target float = host float (sqrtss) bit for bit" >> "$LOG"
# the prefix for the mix (the action's whole press would log 50 M instructions)
awk -v n=$HMIX '{ print } /^U/ && ++u >= n { exit }' "$T" > "$TB/$HSHORT.mix.trace"
head -n $HMIX "$TB/$HSHORT.a.u" > "$TB/$HSHORT.mix.a.u"
AP=$(qemu "$TB/fw_a.elf" "$TB/$HSHORT.mix.trace" "$TB/$HSHORT.mixq.a.u" 0x1p+0) || fail "$HSHORT prefix: target float run (action model) failed"
cmp -s "$TB/$HSHORT.mixq.a.u" "$TB/$HSHORT.mix.a.u" || fail "$HSHORT prefix: other commands than the whole run's"
head -n $HMIX "$TB/$HSHORT.s.u" > "$TB/$HSHORT.mix.s.u"
APS=$(qemu "$TB/fw_s.elf" "$TB/$HSHORT.mix.trace" "$TB/$HSHORT.mixq.s.u" 0x1p+0) || fail "$HSHORT prefix: target float run (hardware sqrt) failed"
cmp -s "$TB/$HSHORT.mixq.s.u" "$TB/$HSHORT.mix.s.u" || fail "$HSHORT prefix: other commands than the whole run's (hardware sqrt)"

# instruction mix: every executed block of the loop's functions (-d exec,nochain, only
# their address ranges), streamed through a FIFO into mix.awk, which rebuilds each block
# from the disassembly and applies the M4's cycle timings -> "insns cyc_lo cyc_hi" per group
UPD_FN="vc_fw_update vc_fw_kinematics replay_fmod __aeabi_d2f __truncdfsf2" # (two names of one routine)
SMP_FN="vc_fw_sample vc_fw_hall_position vc_fw_sample_position"
mix() { # VARIANT TRACE REF_U [START [MACHINE CORE]] -> "upd_insn upd_lo upd_hi smp_insn smp_lo smp_hi"
    elf=$TB/fw_$1.elf
    ranges=$(arm-none-eabi-nm -S "$elf" | awk -v fns="$UPD_FN $SMP_FN" '
        BEGIN { n = split(fns, f, " "); for (i = 1; i <= n; i++) want[f[i]] = 1 }
        ($4 in want) { printf "%s0x%s+0x%s", c, $1, $2; c = "," }')
    arm-none-eabi-objdump -d --no-show-raw-insn "$elf" > "$TB/fw_$1.dis"
    fifo=$TB/exec_$1.fifo
    rm -f "$fifo"; mkfifo "$fifo"
    awk -v groups="update:$(echo $UPD_FN | tr ' ' ,) sample:$(echo $SMP_FN | tr ' ' ,)" -v start="${4:-}" -v core="${6:-m4}" \
        -f tests/target/mix.awk "$TB/fw_$1.dis" "$fifo" > "$TB/mix_$1.txt" &
    mpid=$!
    timeout 600 qemu-system-arm -M "${5:-mps2-an386}" -nographic -monitor none -serial none \
        -d exec,nochain -dfilter "$ranges" -D "$fifo" -chardev file,id=semi,path="$TB/mix_$1.log" \
        -semihosting-config enable=on,target=native,chardev=semi,arg="$elf",arg="$2",arg="$TB/mix_$1.u",arg=0x1p+0 \
        -kernel "$elf" || fail "instruction-mix run of fw_$1 failed"
    wait $mpid || fail "mix.awk failed on fw_$1"
    rm -f "$fifo"
    cmp -s "$TB/mix_$1.u" "$3" || fail "the logged run of fw_$1 computed other commands"
    awk '$1 == "mix" && $2 == "update" { u = $3 " " $4 " " $5 } $1 == "mix" && $2 == "sample" { s = $3 " " $4 " " $5 }
         $1 == "unknown" { bad = 1 } END { if (bad || u == "" || s == "") exit 1; print u, s }' "$TB/mix_$1.txt" ||
        fail "mix.awk: instructions outside the disassembly (fw_$1)"
}
NU=$(field "$(grep '^soft fw_f ' "$LOG")" updates)
NS=$(field "$(grep '^soft fw_f ' "$LOG")" samples)
set -- $(mix f "$TB/soft.lr.trace" "$TB/soft.f.u"); XUF=$1 XUF_LO=$2 XUF_HI=$3 XSF=$4 XSF_LO=$5 XSF_HI=$6
set -- $(mix k "$TB/soft.kalman.trace" "$TB/soft.k.u"); XUK=$1 XUK_LO=$2 XUK_HI=$3 XSK=$4 XSK_LO=$5 XSK_HI=$6
# the two counts agree: SysTick brackets also hold the clock reads (about a dozen instructions)
agree() { # NAME EXEC_TOTAL CALLS SYSTICK_TICKS
    awk -v x="$2" -v n="$3" -v t="$4" -v name="$1" 'BEGIN { d = t * 40 / n - x / n
        if (d < -2 || d > 24) { printf "%s: exec log %.1f and SysTick %.1f instructions per call disagree\n", name, x / n, t * 40 / n; exit 1 } }' ||
        fail "instruction counts disagree ($1)"
}
# the action model's functions (every one of vc_fw_action.o) join the update; its
# initialisation shares them, so nothing counts before the first vc_fw_update
UPD_FN="vc_fw_update vc_fw_kinematics __aeabi_d2f __truncdfsf2 $(arm-none-eabi-nm "$TB/a/vc_fw_action.o" | awk '$2 ~ /^[tT]$/ { printf "%s ", $3 }')"
set -- $(mix a "$TB/$HSHORT.mix.trace" "$TB/$HSHORT.mix.a.u" vc_fw_update); XUA=$1 XUA_LO=$2 XUA_HI=$3
agree "update (action)" $XUA $HMIX "$(field "$AP" upd_ticks)"
set -- $(mix s "$TB/$HSHORT.mix.trace" "$TB/$HSHORT.mix.s.u" vc_fw_update); XUS=$1 XUS_LO=$2 XUS_HI=$3
UPD_FN_A=$UPD_FN
UPD_FN="vc_fw_update vc_fw_kinematics $(arm-none-eabi-nm "$TB/7/vc_fw_action.o" | awk '$2 ~ /^[tT]$/ { printf "%s ", $3 }')"
set -- $(mix 7 "$TB/$HSHORT.mix.trace" "$TB/$HSHORT.mix.a.u" vc_fw_update mps2-an500 m7); XU7=$1 XU7_LO=$2 XU7_HI=$3
UPD_FN=$UPD_FN_A
agree "update (action, vsqrt)" $XUS $HMIX "$(field "$APS" upd_ticks)"
agree "update (float)" $XUF $NU "$(field "$(grep '^soft fw_f ' "$LOG")" upd_ticks)"
agree "sample (float)" $XSF $NS "$(field "$(grep '^soft fw_f ' "$LOG")" smp_ticks)"
agree "update (Kalman)" $XUK $NU "$(field "$(grep '^soft fw_k ' "$LOG")" upd_ticks)"
agree "sample (Kalman)" $XSK $NS "$(field "$(grep '^soft fw_k ' "$LOG")" smp_ticks)"

# cost: the instruction counts of all traces pooled, worst single call; ticks -> insns
pool() { # VARIANT -> "insn_per_tick upd_mean upd_worst smp_mean smp_worst stack"
    grep " $1 " "$LOG" | sed 's/^[^ ]* [^ ]* *//' | awk '
        { for (i = 1; i < NF; i++) {
            if ($i == "updates") nu += $(i + 1); if ($i == "samples") ns += $(i + 1)
            if ($i == "upd_ticks") { su += $(i + 1); if ($(i + 2) > mu) mu = $(i + 2) }
            if ($i == "smp_ticks") { ss += $(i + 1); if ($(i + 2) > ms) ms = $(i + 2) }
            if ($i == "cal_ticks_per_1e6_insn") cal = $(i + 1)
            if ($i == "stack_bytes" && $(i + 1) > st) st = $(i + 1) } }
        END { k = 1e6 / cal
              # a call of N instructions reads floor or ceil of N/k ticks: worst <= (ticks + 1) k
              printf "%g %.0f %.0f %.1f %.0f %d\n", k, su * k / nu, (mu + 1) * k, ss * k / ns, (ms + 1) * k, st }'
}
set -- $(pool fw_f); KF=$1 UF=$2 UFW=$3 SF=$4 SFW=$5 STF=$6
set -- $(pool fw_d); UD=$2 UDW=$3 SD=$4 SDW=$5 STD=$6
set -- $(pool fw_k); UK=$2 UKW=$3 SK=$4 SKW=$5 STK=$6
set -- $(pool fw_a); UA=$2 UAW=$3 SA_=$4 SAW=$5 STA=$6
set -- $(pool fw_b); UB=$2 UBW=$3 STB=$6
set -- $(pool fw_s); US=$2 USW=$3
[ -z "$PTRACES" ] || { set -- $(pool fw_p); UP=$2 UPW=$3 STP=$6; }
set -- $(pool fw_7); U7=$2 U7W=$3 ST7=$6
# the action's sub-steps per update (all the haptic traces) and in the largest update
SUBS=$(grep ' fw_a ' "$LOG" | awk '{ for (i = 1; i < NF; i++) { if ($i == "updates") nu += $(i + 1)
    if ($i == "substeps") { n += $(i + 1); if ($(i + 2) > mx) mx = $(i + 2) } } } END { printf "%.1f %d\n", n / nu, mx }')
[ "$KF" = 40 ] || fail "SysTick calibration: $KF instructions per tick, expected 40 (25 MHz at 1 ns per instruction)"

# stack: GCC's call graphs of each build (the loop's F_mod callback is the replay's),
# with libc and libgcc frames read from the disassembly (asmgraph.awk)
stack_of() { # VARIANT [CALLBACK] -> TB/stack_V.txt, "update sample whole"
    [ "$TB/fw_$1.dis" -nt "$TB/fw_$1.elf" ] || arm-none-eabi-objdump -d --no-show-raw-insn "$TB/fw_$1.elf" > "$TB/fw_$1.dis"
    known=$(cat "$TB"/$1/*.ci | awk '/^node:/ && /bytes/ { t = $0; sub(/.*title: "/, "", t); sub(/".*/, "", t); sub(/.*:/, "", t); printf "%s ", t }')
    arm-none-eabi-nm "$TB/fw_$1.elf" > "$TB/fw_$1.nm"
    awk -v skip="$known" -f tests/target/asmgraph.awk "$TB/fw_$1.nm" "$TB/fw_$1.dis" > "$TB/asm_$1.ci"
    awk -v roots="vc_fw_update vc_fw_sample Reset_Handler" -v indirect="vc_fw_update:${2:-replay_fmod} fwt_replay:now" \
        -f tests/target/stack.awk "$TB/asm_$1.ci" "$TB"/$1/*.ci > "$TB/stack_$1.txt"
    grep -q '^unsized$' "$TB/stack_$1.txt" || fail "stack of fw_$1: functions without a frame size: $(grep '^unsized' "$TB/stack_$1.txt")"
    ! grep -q '^recursion' "$TB/stack_$1.txt" || fail "stack of fw_$1: $(grep '^recursion' "$TB/stack_$1.txt")"
    awk '$2 == "vc_fw_update" { u = $3 } $2 == "vc_fw_sample" { s = $3 } $2 == "Reset_Handler" { w = $3 } END { print u, s, w }' "$TB/stack_$1.txt"
}
set -- $(stack_of f); SU=$1 SS=$2 SA=$3
set -- $(stack_of k); SUK=$1 SSK=$2 SAK=$3
set -- $(stack_of d); SUD=$1 SSD=$2 SAD=$3
set -- $(stack_of a vc_fw_action_fmod); SUA=$1 SAA=$3
set -- $(stack_of b vc_fw_action_fmod); SUB=$1 SAB=$3
[ "$STA" -le "$SAA" ] || fail "measured stack (action model) $STA B above the call-graph bound $SAA B"
[ "$STB" -le "$SAB" ] || fail "measured stack (action model, double) $STB B above the call-graph bound $SAB B"
[ "$STF" -le "$SA" ] || fail "measured stack $STF B above the call-graph bound $SA B"
[ "$STK" -le "$SAK" ] || fail "measured stack (Kalman) $STK B above the call-graph bound $SAK B"
[ "$STD" -le "$SAD" ] || fail "measured stack (double) $STD B above the call-graph bound $SAD B"
[ "$STF" -le "$SA" ] || fail "measured stack $STF B above the call-graph bound $SA B"

# sizes: the loop alone (vc_fw.o) and its constant parameters and state
sz() { arm-none-eabi-size "$1" | awk 'NR == 2 { print $1, $2, $3 }'; }
set -- $(sz "$TB/f/vc_fw.o"); CODE_F=$1
set -- $(sz "$TB/d/vc_fw.o"); CODE_D=$1
# the action model (vc_fw_action.o), its parameters (AP) and state (fwt_replay's act)
set -- $(sz "$TB/a/vc_fw_action.o"); CODE_A=$1
set -- $(sz "$TB/b/vc_fw_action.o"); CODE_B=$1
set -- $(sz "$TB/fw_a.elf"); ELF_TEXT_A=$1
APSZ=$(arm-none-eabi-nm -S -t d "$TB/fw_a.elf" | awk '$4 == "AP" { print $2 + 0 }')
ASSZ=$(arm-none-eabi-nm -S -t d "$TB/fw_a.elf" | awk '$4 ~ /^act\.[0-9]+$/ { print $2 + 0 }')
set -- $(sz "$TB/fw_f.elf"); ELF_TEXT=$1 ELF_DATA=$2
PSZ=$(arm-none-eabi-nm -S -t d "$TB/fw_f.elf" | awk '$4 == "P" { print $2 + 0 }')
SSZ=$(arm-none-eabi-nm -S -t d "$TB/fw_f.elf" | awk '$4 ~ /^s\.[0-9]+$/ { print $2 + 0 }')
# the float build's largest |u - u_double| over the traces, from the bits of a double
maxdiff() { grep " $1 " "$LOG" | awk '
    function hexv(h,    i, v) { v = 0; for (i = 1; i <= length(h); i++) v = v * 16 + index("0123456789abcdef", substr(h, i, 1)) - 1; return v }
    { for (i = 1; i < NF; i++) if ($i == "max_diff_bits") {
        b = $(i + 1); e = hexv(substr(b, 1, 3)) % 2048; m = hexv(substr(b, 4))
        v = e ? (1 + m / 2^52) * 2^(e - 1023) : 0; if (v > md) md = v } }
    END { printf "%.2e\n", md }'; }
MD=$(maxdiff fw_f)
MDK=$(maxdiff fw_k)
# the same for any KEY of the statistics line: largest, or the sum over the lines
# the finger's record comes from vcoil haptic's own loop (averaged bridge, no dead-time
# compensation), not from the header's double simulation: left out of float-vs-double
hexstat() { grep " $1 " "$LOG" | grep -v '^finger ' | awk -v key="$2" -v op="$3" '
    function hexv(h,    i, v) { v = 0; for (i = 1; i <= length(h); i++) v = v * 16 + index("0123456789abcdef", substr(h, i, 1)) - 1; return v }
    { for (i = 1; i < NF; i++) if ($i == key) {
        b = $(i + 1); e = hexv(substr(b, 1, 3)) % 2048; m = hexv(substr(b, 4))
        v = e ? (1 + m / 2^52) * 2^(e - 1023) : 0; if (op == "sum") r += v; else if (v > r) r = v } }
    END { printf "%.6g\n", r }'; }
MDA=$(hexstat host_a max_diff_bits max)
MFA=$(hexstat host_a max_fdiff_bits max)
SFA=$(hexstat host_a sum_fdiff2_bits sum)
NBA=$(grep ' host_a ' "$LOG" | grep -v '^finger ' | awk '{ for (i = 1; i < NF; i++) if ($i == "mismatches") n += $(i + 1) } END { print n + 0 }')
NUD=$(grep ' host_a ' "$LOG" | grep -v '^finger ' | awk '{ for (i = 1; i < NF; i++) if ($i == "updates") { printf "%s%s", c, $(i + 1); c = " and " } }')
NUA=$(grep ' host_a ' "$LOG" | awk '{ for (i = 1; i < NF; i++) if ($i == "updates") { printf "%s%s", c, $(i + 1); c = " and " } }')
HMAX=$(awk '$2 == "VC_FWA_H_MAX" { print $3 }' "$TB/gen_a/fw_action_params.h")

awk -v clk=$CLOCK_MHZ -v lo=$CPI_LO -v hi=$CPI_HI -v bu=$UPDATE_US -v bs=$SAMPLE_US \
    -v uf=$UF -v ufw=$UFW -v sf=$SF -v sfw=$SFW -v ud=$UD -v udw=$UDW -v sd=$SD -v sdw=$SDW \
    -v uk=$UK -v ukw=$UKW -v sk=$SK -v skw=$SKW -v nu=$NU -v nsmp=$NS \
    -v xuf="$XUF $XUF_LO $XUF_HI" -v xsf="$XSF $XSF_LO $XSF_HI" -v xuk="$XUK $XUK_LO $XUK_HI" -v xsk="$XSK $XSK_LO $XSK_HI" \
    -v su=$SU -v ss=$SS -v sa=$SA -v stf=$STF -v std=$STD -v sud=$SUD -v ssd=$SSD -v sad=$SAD -v cf=$CODE_F -v cd=$CODE_D \
    -v et=$ELF_TEXT -v psz=${PSZ:-0} -v ssz=${SSZ:-0} -v traces="$TRACES" -v design="$DESIGN" \
    -v ns="${N_soft:-0}" -v nd="${N_double_blow:-0}" -v md_u=$MD -v md_k=$MDK -v suk=$SUK -v ssk=$SSK \
    -v nks="${NK_soft:-0}" -v nkd="${NK_double_blow:-0}" -v nkt=$((${NKT_soft:-0} + ${NKT_double_blow:-0})) \
    -v ms="${NM_soft:-0}" -v md="${NM_double_blow:-0}" '
function us(insn, cpi) { return insn * cpi / clk }
# NAME, mean (SysTick), worst (SysTick bound), "insns cyc_lo cyc_hi" from the mix of
# CALLS calls (or "" for none: CPI lo..hi assumed), budget
function line(name, mean, worst, x, calls, budget,    f, c1, c2, xm) {
    if (x != "") { split(x, f, " "); xm = f[1] / calls; c1 = f[2] / f[1]; c2 = f[3] / f[1]
        printf "  %-16s %6.1f insn mean (SysTick %6.0f), <= %5.0f worst; CPI %.2f-%.2f (mix): <= %5.2f us; budget %g us, margin x%.1f (x%.1f at CPI %.0f)\n",
            name, xm, mean, worst, c1, c2, us(worst, c2), budget, budget / us(worst, c2), budget / us(worst, hi), hi
    } else
        printf "  %-16s %6.0f insn mean (SysTick), <= %5.0f worst; CPI %.0f-%.0f (assumed): <= %5.1f us; budget %g us, margin x%.1f\n",
            name, mean, worst, lo, hi, us(worst, hi), budget, budget / us(worst, hi)
}
function load(xu, xs,    a, b) { # one update and bu/bs samples per update period, at the upper CPI of the mix
    split(xu, a, " "); split(xs, b, " ")
    return 100 * (a[3] / nu + bu / bs * b[3] / nsmp) / clk / bu
}
BEGIN {
    print "# vcoil target figures (make target): printed by `vcoil firmware`"
    printf "Cortex-M4F target (make target on %s: gcc -O3, QEMU mps2-an386, %d MHz assumed):\n", design, clk
    printf "  replays          %s: %d and %d commands, 0 differ from the host float build (bit for bit)\n",
        traces, ns, nd
    printf "                   float within %s of the double simulation (tolerance %.0e); double build bit for bit with it; R + 1 float ulp changes %d and %d\n",
        md_u, 1e-3, ms, md
    printf "  size             loop %d B code (double build %d B), parameters %d B const, state %d B RAM; harness image %d B\n",
        cf, cd, psz, ssz, et
    printf "  stack            update %d B, sample %d B (call graph); whole harness %d B bound, %d B measured\n",
        su, ss, sa, stf
    printf "                   double build: update %d B, sample %d B; whole harness %d B bound, %d B measured\n",
        sud, ssd, sad, std
    line("update (float)", uf, ufw, xuf, nu, bu)
    line("sample (float)", sf, sfw, xsf, nsmp, bs)
    printf "  CPU load         %.1f%% (%.0f samples and one update per ms, upper CPI)\n", load(xuf, xsf), bu / bs
    printf "  Kalman filter    %d and %d commands bit for bit with the host float build; float within %s of the double simulation (%d beyond 1e-03); stack update %d B, sample %d B\n",
        nks, nkd, md_k, nkt, suk, ssk
    line("update (Kalman)", uk, ukw, xuk, nu, bu)
    line("sample (Kalman)", sk, skw, xsk, nsmp, bs)
    printf "  CPU load         %.1f%% with the Kalman filter\n", load(xuk, xsk)
    line("update (double)", ud, udw, "", 0, bu)
    line("sample (double)", sd, sdw, "", 0, bs)
    printf "  double / float   x%.1f per update, x%.1f per sample (no double FPU on the M4: soft-float)\n", ud / uf, sd / sf
}' > "$TB/figures.txt.tmp"

# with the real-time action model
awk -v clk=$CLOCK_MHZ -v lo=$CPI_LO -v hi=$CPI_HI -v bu=$UPDATE_US -v bs=$SAMPLE_US \
    -v htraces="$HTRACES" -v hshort=$HSHORT -v nua="$NUA" -v nud="$NUD" -v mda=$MDA -v mfa=$MFA -v sfa=$SFA -v nba=$NBA \
    -v nma=$NMA -v nshort="$(field "$B" updates)" -v hmix=$HMIX -v ca=$CODE_A -v cb=$CODE_B -v cf=$CODE_F \
    -v apsz=${APSZ:-0} -v assz=${ASSZ:-0} -v eta=$ELF_TEXT_A -v sua=$SUA -v saa=$SAA -v sta=$STA \
    -v sub_=$SUB -v sab=$SAB -v stb=$STB -v subs="$SUBS" -v hmax=$HMAX \
    -v ua=$UA -v uaw=$UAW -v ub=$UB -v ubw=$UBW -v xua="$XUA $XUA_LO $XUA_HI" \
    -v sf=$SF -v xsf="$XSF $XSF_LO $XSF_HI" -v nsmp=$NS -v ufw=$UFW -v xuf="$XUF $XUF_LO $XUF_HI" \
    -v us_=$US -v usw=$USW -v xus="$XUS $XUS_LO $XUS_HI" -v mds=$(hexstat host_s max_diff_bits max) \
    -v mfs=$(hexstat host_s max_fdiff_bits max) \
    -v uap=$(grep "^$HSHORT fw_a " "$LOG" | awk '{ for (i = 1; i < NF; i++) { if ($i == "updates") n = $(i + 1); if ($i == "upd_ticks") t = $(i + 1) } } END { printf "%.0f", t * 40 / n }') '
function us(insn, cpi) { return insn * cpi / clk }
function verdict(t, budget) { # "margin xN" when t fits budget, else "OVER budget xN"
    return t <= budget ? sprintf("margin x%.1f", budget / t) : sprintf("OVER budget x%.2f", t / budget) }
BEGIN {
    split(xua, x, " "); c1 = x[2] / x[1]; c2 = x[3] / x[1]
    split(xsf, y, " "); cs = y[3] / y[1]
    split(xuf, z, " "); cl = z[3] / z[1]
    split(subs, sb, " "); na = ua + 0
    nu_all = 0; n = split(nud, q, " and "); for (i = 1; i <= n; i++) nu_all += q[i]
    printf "With the real-time action model (F_mod from vc_fw_action_fmod; vcoil haptic'"'"'s dip at 0.01 m/s, finger 5 N, press at 0.3 m/s):\n"
    printf "  replays          %s: %s commands with their F_mod, 0 differ from the host float build (bit for bit)\n", htraces, nua
    printf "                   float against the double simulation (not the finger: its record is the loop of vcoil haptic): u within %.2e (%d of %d beyond 1e-03), F_mod within %.3g N (RMS %.2g N); double build bit for bit with it (%s)\n",
        mda, nba, nu_all, mfa, sqrt(sfa / nu_all), hshort
    printf "                   capstan felt stiffness + 1 float ulp changes %d of %d commands or F_mod (%s)\n", nma, nshort, hshort
    printf "  size             action model %d B code (double build %d B), parameters %d B const, state %d B RAM; loop + action %d B; harness image %d B\n",
        ca, cb, apsz, assz, ca + cf, eta
    printf "  stack            update %d B (call graph); whole harness %d B bound, %d B measured; double build: update %d B, whole %d B bound, %d B measured\n",
        sua, saa, sta, sub_, sab, stb
    printf "  steps            %.1f per update (largest update %d) of h <= %.3f us (linearly implicit; the semi-implicit bound was 5.73 us, docs/haptic.md)\n",
        sb[1], sb[2], 1e6 * hmax
    t2 = us(uaw, c2); t1 = us(uaw, c1)
    printf "  update (float)   %6.0f insn mean (SysTick), <= %6.0f worst, %.0f per step; CPI %.2f-%.2f (mix of %s to string contact, %d updates): %4.0f-%4.0f us; budget %g us, %s\n",
        ua, uaw, uaw / sb[2], c1, c2, hshort, hmix, t1, t2, bu, verdict(t2, bu)
    # what fits: the clock for the worst update at the upper CPI; or the sub-steps at this clock
    loopc = ufw * cl; per = (uaw * c2 - loopc) / sb[2]
    nfit = int((bu * clk - loopc) / per)
    printf "  fits 1 ms        at >= %.0f MHz (worst update, upper CPI; %.0f MHz at the lower), or at %d MHz with <= %d steps per update (h >= %.1f us: %.1fx the default step)\n",
        uaw * c2 / bu, uaw * c1 / bu, clk, nfit, 1e3 * bu / 1e3 / (nfit > 0 ? nfit : 1), (bu / (nfit > 0 ? nfit : 1)) / (1e6 * hmax)
    printf "  CPU load         %.0f%% at %d MHz (one update and %.0f samples per ms, mean, upper CPI)\n",
        100 * (ua * c2 + bu / bs * sf * cs) / clk / bu, clk, bu / bs
    split(xus, w, " "); d1 = w[2] / w[1]; d2 = w[3] / w[1]
    printf "  with vsqrt.f32   %6.0f insn mean (SysTick, %s; Newton %.0f), <= %6.0f worst; CPI %.2f-%.2f (mix): %4.0f-%4.0f us; budget %g us, %s; fits at >= %.0f MHz\n",
        us_, hshort, uap, usw, d1, d2, us(usw, d1), us(usw, d2), bu, verdict(us(usw, d2), bu), usw * d2 / bu
    printf "                   (the FPU'"'"'s square root for the Newton iteration: bit for bit with the host float build'"'"'s sqrtss; u within %.2e, F_mod within %.3g N of double)\n",
        mds, mfs
    printf "  update (double)  %6.0f insn mean (SysTick), <= %6.0f worst; CPI %.0f-%.0f (assumed): <= %6.0f us; budget %g us, %s\n",
        ub, ubw, lo, hi, us(ubw, hi), bu, verdict(us(ubw, hi), bu)
    printf "  double / float   x%.1f per update with the action model (soft-float)\n", ub / ua
}' >> "$TB/figures.txt.tmp"
# the whole keyboard on one Cortex-M7: cycles per key update (worst update, the mix's CPI
# range with the M7 timings of mix.awk) and keys per 1 ms at 600 MHz with 25 % headroom
awk -v u7=$U7 -v u7w=$U7W -v st7=$ST7 -v x7="$XU7 $XU7_LO $XU7_HI" -v hshort=$HSHORT -v nua="$NUA" '
BEGIN { split(x7, x, " "); c1 = x[2] / x[1]; c2 = x[3] / x[1]; clk = 600; head = 0.25; goal = 88
    k1 = u7w * c1; k2 = u7w * c2
    printf "Cortex-M7 (make target: the action model'"'"'s float build, QEMU mps2-an500, %d MHz assumed):\n", clk
    printf "  replays          %s commands with their F_mod, 0 differ from the host float build (bit for bit)\n", nua
    printf "  key update       %6.0f insn mean (SysTick), <= %6.0f worst; CPI %.2f-%.2f (mix of %s, M7 timings of mix.awk): %.0f-%.0f cycles, %.0f-%.0f us at %d MHz; stack %d B measured\n",
        u7, u7w, c1, c2, hshort, k1, k2, k1 / clk, k2 / clk, clk, st7
    n1 = int((1 - head) * clk * 1000 / k2); n2 = int((1 - head) * clk * 1000 / k1)
    printf "  keys per 1 ms    %d-%d at %d MHz with %.0f %% headroom (goal %d: %s; %.0f cycles per key would fit %d)\n",
        n1, n2, clk, 100 * head, goal, (n1 >= goal ? "met" : "not met"), (1 - head) * clk * 1000 / goal, goal
}' >> "$TB/figures.txt.tmp"
# Stein's PZM: SysTick counts; its CPI taken as the grand action's mix (not logged apart)
if [ -n "$PTRACES" ]; then
    NUP=$(grep ' host_p ' "$LOG" | awk '{ for (i = 1; i < NF; i++) if ($i == "updates") { printf "%s%s", c, $(i + 1); c = " and " } }')
    SUBP=$(grep ' fw_p ' "$LOG" | awk '{ for (i = 1; i < NF; i++) { if ($i == "updates") nu += $(i + 1)
        if ($i == "substeps") { n += $(i + 1); if ($(i + 2) > mx) mx = $(i + 2) } } } END { printf "%.1f %d\n", n / nu, mx }')
    awk -v clk=$CLOCK_MHZ -v bu=$UPDATE_US -v pt="$PTRACES" -v nup="$NUP" -v up=$UP -v upw=$UPW -v stp=$STP \
        -v subp="$SUBP" -v xua="$XUA $XUA_LO $XUA_HI" '
    BEGIN { split(xua, x, " "); c1 = x[2] / x[1]; c2 = x[3] / x[1]; split(subp, sb, " ")
        t1 = upw * c1 / clk; t2 = upw * c2 / clk
        printf "With Stein'"'"'s Prellzungenmechanik in the action model (data/actions/stein.ini; the same drives):\n"
        printf "  replays          %s: %s commands with their F_mod, 0 differ from the host float build (bit for bit)\n", pt, nup
        printf "  update (float)   %6.0f insn mean (SysTick), <= %6.0f worst, %.1f steps per update (largest %d); at the grand'"'"'s CPI %.2f-%.2f: %4.0f-%4.0f us; budget %g us, %s; stack %d B measured\n",
            up, upw, sb[1], sb[2], c1, c2, t1, t2, bu, (t2 <= bu ? sprintf("margin x%.1f", bu / t2) : sprintf("OVER budget x%.2f", t2 / bu)), stp
    }' >> "$TB/figures.txt.tmp"
fi
mv "$TB/figures.txt.tmp" "$TB/figures.txt"
grep -v '^#' "$TB/figures.txt"
