# mix.awk - cycles of the executed instructions, from their mix, with the Cortex-M4's
# timings (ARM Cortex-M4 Technical Reference Manual r0p1, Table 3-1 "Cortex-M4
# instruction set summary" and Table 7-1 for the FPU). Two inputs: the disassembly
# (arm-none-eabi-objdump -d --no-show-raw-insn ELF), then QEMU's execution log of
# translation blocks (-d exec,nochain: one line per block executed, its start address),
# read from a file or a FIFO. A block is rebuilt from the disassembly as QEMU's Thumb
# translator (QEMU 7.2) cuts it: up to and including the first instruction
# that may write the pc, or before the 1 kB page boundary (the M-profile's page; a 32-bit
# instruction 2 bytes before it also stops), at most 512 instructions (not for a log of
# -singlestep: its blocks are single instructions). Checked: the same counts as a
# -singlestep log, and within the SysTick brackets' own instructions of the SysTick count.
# Usage: awk -v groups="update:f1,f2 sample:f3" [-v start=f] -f mix.awk DISASM LOG
# start: count nothing before the first block of function f (an initialisation sharing
# the measured functions).
# Each instruction gets a least and a most cycle count: loads and stores 1-2 (1 when
# pipelined behind another), taken branches 2-4 (refill P = 1..3), push/pop/ldm/stm 1+N,
# VLDR/VSTR 1-2, VLDM/VSTM 1+N, multiply-accumulate 2 (FPU 3), VDIV/VSQRT 14, integer
# divide 2-12, everything else 1; zero-wait-state memory (no flash wait states).
# -v core=m7: a Cortex-M7 (dual-issue, branch prediction): the least count halves every
# single-cycle instruction (two issued per cycle), a taken branch 1 (predicted), a
# multiple load/store 1 + N/2 (64-bit path), divide and square root as the M4; the most
# count keeps the M4's (single issue with the M4's costs: an assumption, the M7's manual
# gives no cycle table; mispredicted branches beyond the M4's refill are not modelled).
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
    order[++na] = addr; at[addr] = na
    mn[addr] = m; op[addr] = ops
    next
}
# may this instruction write the pc (so QEMU ends the block after it)?
function ends_block(addr,    m, ops) {
    m = mn[addr]; ops = op[addr]
    if (m ~ /^(b|bl|blx|bx)(eq|ne|cs|cc|hs|lo|mi|pl|vs|vc|hi|ls|ge|lt|gt|le)?(\.n|\.w)?$/ || m ~ /^cbn?z/) return 1
    if (m ~ /^tb[bh]/ || m ~ /^(bkpt|svc|udf|wfi|wfe|isb)/) return 1
    if (m ~ /^(pop|ldm)/ && ops ~ /pc/) return 1
    if (m ~ /^(ldr|mov|add|sub)/ && ops ~ /^pc[ ,]/) return 1
    return 0
}
# the block starting at pc: instructions, cycles lo/hi, its last instruction (cached)
function build(pc,    i, a, nx, page, n, l, h) {
    i = at[pc]; page = pc - pc % 1024; n = 0; l = 0; h = 0
    while (1) {
        a = order[i]; classify(a); n++; l += lo; h += hi
        if (ends_block(a) || n >= 512 || i >= na) break
        nx = order[i + 1]
        if (nx - page >= 1024 || (nx - page >= 1021 && i + 2 <= na && order[i + 2] - nx == 4)) break
        i++
    }
    bn[pc] = n; blo[pc] = l; bhi[pc] = h; blast[pc] = a
    # the last instruction's cycles when it is a branch that may fall through (not bl)
    bbr[pc] = isbr && !(mn[a] ~ /^bl/); bblo[pc] = lo; bbhi[pc] = hi
}
function strtoaddr(h,    i, v) { v = 0; h = tolower(h)
    for (i = 1; i <= length(h); i++) v = v * 16 + index("0123456789abcdef", substr(h, i, 1)) - 1
    return v }
function classify(addr) { # sets lo, hi, isbr (may be taken), for the core
    classify_m4(addr)
    if (core != "m7") return
    if (isbr) lo = 1
    else if (mn[addr] ~ /^(v?push|v?pop|v?ldm|v?stm)/) lo = 1 + (lo - 1) / 2
    else if (lo == 1) lo = 0.5
}
function classify_m4(addr,    m, ops, base, cond, n) {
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
    # "Trace 0: HOSTPTR [CSBASE/PC/FLAGS/CFLAGS] SYMBOL": PC's value, once per address
    split($4, tb, "/"); s = tb[2]
    if (s in hexpc) pc = hexpc[s]; else pc = hexpc[s] = strtoaddr(s)
    sym = $NF
    if (start != "" && !started) { if (sym != start) next; started = 1 }
    if (have_prev) account(ppc, psym, pc)
    ppc = pc; psym = sym; have_prev = 1
    next
}
function account(pc, sym, next_pc,    gname_, a, l, h) {
    if (!(pc in mn)) { unknown++; return }
    if (!(pc in bn)) build(pc)
    a = blast[pc]; l = blo[pc]; h = bhi[pc]
    # a branch not taken when the next executed block follows it (sizes from the listing)
    if (bbr[pc] && next_pc > a && next_pc <= a + 4) { l += (core == "m7" ? 0.5 : 1) - bblo[pc]; h += 1 - bbhi[pc] }
    gname_ = (sym in grp) ? grp[sym] : "other"
    ins[gname_] += bn[pc]; clo[gname_] += l; chi[gname_] += h
}
END {
    if (have_prev) account(ppc, psym, -1)
    for (k = 1; k <= ng; k++) printf "mix %s %d %.0f %.0f\n", gname[k], ins[gname[k]], clo[gname[k]], chi[gname[k]]
    printf "mix other %d %.0f %.0f\n", ins["other"], clo["other"], chi["other"]
    if (unknown) printf "unknown %d\n", unknown
}
