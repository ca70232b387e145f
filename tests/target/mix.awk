# mix.awk - cycles of the executed instructions, from their mix, with the Cortex-M4's
# timings (ARM Cortex-M4 Technical Reference Manual r0p1, Table 3-1 "Cortex-M4
# instruction set summary" and Table 7-1 for the FPU). Two inputs: the disassembly
# (arm-none-eabi-objdump -d --no-show-raw-insn ELF), then QEMU's one-instruction-per-
# block execution log (-singlestep -d exec,nochain), read from a file or a FIFO.
# Usage: awk -v groups="update:f1,f2 sample:f3" -f mix.awk DISASM LOG
# Each instruction gets a least and a most cycle count: loads and stores 1-2 (1 when
# pipelined behind another), taken branches 2-4 (refill P = 1..3), push/pop/ldm/stm 1+N,
# VLDR/VSTR 1-2, VLDM/VSTM 1+N, multiply-accumulate 2 (FPU 3), VDIV/VSQRT 14, integer
# divide 2-12, everything else 1; zero-wait-state memory (no flash wait states).
# Prints "mix GROUP insns cyc_lo cyc_hi" per group (functions in no group: "other").
BEGIN {
    ng = split(groups, g, " ")
    for (k = 1; k <= ng; k++) {
        split(g[k], pr, ":"); gname[k] = pr[1]
        nf = split(pr[2], fs, ",")
        for (j = 1; j <= nf; j++) grp[fs[j]] = pr[1]
    }
}
function nregs(ops,    l, n, i, it, a, b) { # registers in {r4, r5-r7, lr}; d registers count 2
    l = ops; sub(/^[^{]*\{/, "", l); sub(/\}.*/, "", l)
    n = 0
    split(l, it, ",")
    for (i in it) {
        gsub(/ /, "", it[i])
        if (it[i] ~ /-/) {
            split(it[i], a, "-"); b = a[2]; sub(/^[a-z]+/, "", a[1]); sub(/^[a-z]+/, "", b)
            n += (b - a[1] + 1) * (it[i] ~ /^d/ ? 2 : 1)
        } else if (it[i] != "") n += it[i] ~ /^d/ ? 2 : 1
    }
    return n
}
FNR == NR {
    if ($0 !~ /^ *[0-9a-f]+:\t/) next
    a = $1; sub(/:$/, "", a); addr = strtoaddr(a)
    split($0, t, "\t"); m = t[2]; ops = t[3]
    if (m == "" || m ~ /^\./) next
    order[++na] = addr
    mn[addr] = m; op[addr] = ops
    next
}
function strtoaddr(h,    i, v) { v = 0; h = tolower(h)
    for (i = 1; i <= length(h); i++) v = v * 16 + index("0123456789abcdef", substr(h, i, 1)) - 1
    return v }
function classify(addr,    m, ops, base, cond, n) { # sets lo, hi, isbr (may be taken)
    m = mn[addr]; ops = op[addr]; isbr = 0
    sub(/\.(n|w)$/, "", m); sub(/\.(f32|f64|s32|u32|f32\.s32|s32\.f32)+$/, "", m)
    base = m
    if (m ~ /^(vpush|vpop|vldm|vstm)/) { n = nregs(ops); lo = 1 + n; hi = 1 + n; return }
    if (m ~ /^(push|pop|ldm|stm)/) {
        n = nregs(ops); lo = 1 + n; hi = 1 + n
        if (m ~ /^(pop|ldm)/ && ops ~ /pc/) { lo += 1; hi += 3 }
        return
    }
    if (m ~ /^(b|bl|blx|bx)(eq|ne|cs|cc|hs|lo|mi|pl|vs|vc|hi|ls|ge|lt|gt|le)?$/ || m ~ /^cbn?z$/) {
        isbr = 1; lo = 2; hi = 4; return
    }
    if (m ~ /^tb[bh]/) { lo = 3; hi = 5; return }
    if (m ~ /^vdiv|^vsqrt/) { lo = 14; hi = 14; return }
    if (m ~ /^v(n?ml[as]|f[n]?m[as])/) { lo = 3; hi = 3; return }
    if (m ~ /^v(ldr|str)/) { lo = 1; hi = 2; return }
    if (m ~ /^vmov/ && ops ~ /r[0-9].*r[0-9]|r[0-9].*d[0-9]|d[0-9].*r[0-9]/) { lo = 2; hi = 2; return }
    if (m ~ /^(ldrd|strd)/) { lo = 3; hi = 3; return }
    if (m ~ /^(ldr|str)/) { lo = 1; hi = 2; return }
    if (m ~ /^[su]div/) { lo = 2; hi = 12; return }
    if (m ~ /^(mla|mls)/) { lo = 2; hi = 2; return }
    lo = 1; hi = 1
}
FNR != NR && /^Trace / {
    s = $0; sub(/^[^[]*\[[^\/]*\//, "", s); sub(/\/.*/, "", s); pc = strtoaddr(s)
    sym = $NF
    if (have_prev) account(ppc, psym, pc)
    ppc = pc; psym = sym; have_prev = 1
    next
}
function account(pc, sym, next_pc,    gname_) {
    if (!(pc in mn)) { unknown++; return }
    classify(pc)
    if (isbr) {
        # not taken when the next executed instruction follows it (sizes from the listing)
        if (next_pc > pc && next_pc <= pc + 4 && !(mn[pc] ~ /^bl/)) { lo = 1; hi = 1 }
    }
    gname_ = (sym in grp) ? grp[sym] : "other"
    ins[gname_]++; clo[gname_] += lo; chi[gname_] += hi
}
END {
    if (have_prev) account(ppc, psym, -1)
    for (k = 1; k <= ng; k++) printf "mix %s %d %d %d\n", gname[k], ins[gname[k]], clo[gname[k]], chi[gname[k]]
    printf "mix other %d %d %d\n", ins["other"], clo["other"], chi["other"]
    if (unknown) printf "unknown %d\n", unknown
}
