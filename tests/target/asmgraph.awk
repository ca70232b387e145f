# asmgraph.awk - a call graph in the form stack.awk reads, from a disassembly
# (arm-none-eabi-objdump -d --no-show-raw-insn ELF), for the functions GCC gave no frame
# size (libgcc's soft-float helpers, libc). A frame is the sum of every push, vpush and
# "sub sp" in the function (a bound: pops are not subtracted); the edges are bl/blx
# targets, branches into another function (tail calls, shared code) and the fall-through into
# the next symbol when the last instruction is not a return or branch.
# Usage: awk -v skip="f g ..." -f asmgraph.awk NM DISASM > asm.ci, skip naming the
# functions the .ci files already describe (their frames and edges are GCC's own), NM
# the `arm-none-eabi-nm` listing: a second name at a function's address (an alias such as
# __aeabi_dadd of __adddf3) becomes a 0-byte node calling the function objdump names.
function regs(ops,    l, n, i, it, a, b) {
    l = ops; sub(/^[^{]*\{/, "", l); sub(/\}.*/, "", l)
    n = 0; split(l, it, ",")
    for (i in it) {
        gsub(/ /, "", it[i])
        if (it[i] ~ /-/) {
            split(it[i], a, "-"); b = a[2]; sub(/^[a-z]+/, "", a[1]); sub(/^[a-z]+/, "", b)
            n += (b - a[1] + 1) * (it[i] ~ /^d/ ? 8 : 4)
        } else if (it[i] != "") n += it[i] ~ /^d/ ? 8 : 4
    }
    return n
}
BEGIN { n = split(skip, sk, " "); for (i = 1; i <= n; i++) known[sk[i]] = 1 }
FNR == NR { if ($2 ~ /^[Tt]$/) { a = $1; sub(/^0+/, "", a); names[a] = names[a] " " $3 } next }
function close_fn() {
    if (fn == "" || (fn in known)) { pending = ""; return }
    printf "node: { title: \"%s\" label: \"%s\\nasm\\n%d bytes (static)\" }\n", fn, fn, frame
    na = split(names[fnaddr], al, " ")
    for (i = 1; i <= na; i++)
        if (al[i] != fn && !(al[i] in known))
            printf "node: { title: \"%s\" label: \"%s\\nalias\\n0 bytes (static)\" }\nedge: { sourcename: \"%s\" targetname: \"%s\" }\n", al[i], al[i], al[i], fn
    if (last !~ /^(b|bx|pop|ldmia)$/ || (last ~ /^(pop|ldmia)/ && lastops !~ /pc/)) pending = fn
    else pending = ""
}
/^[0-9a-f]+ <[^>]+>:$/ {
    close_fn()
    name = $2; gsub(/[<>:]/, "", name); fnaddr = $1; sub(/^0+/, "", fnaddr)
    if (pending != "") printf "edge: { sourcename: \"%s\" targetname: \"%s\" }\n", pending, name
    pending = ""; fn = name; frame = 0; last = ""
    next
}
/^ *[0-9a-f]+:\t/ && fn != "" && !(fn in known) {
    split($0, t, "\t"); m = t[2]; ops = t[3]
    if (m == "" || m ~ /^\./) next
    sub(/\.(w|n)$/, "", m)
    if (m ~ /^(push|stmdb)/ && (m ~ /^push/ || ops ~ /^sp!/)) frame += regs(ops)
    if (m ~ /^vpush/ || (m ~ /^vstmdb/ && ops ~ /^sp!/)) frame += regs(ops)
    if (m ~ /^sub/ && ops ~ /^sp, (sp, )?#/) { v = ops; sub(/.*#/, "", v); sub(/[^0-9].*/, "", v); frame += v }
    if (m ~ /^(bl|blx|b)$/ && ops ~ /<[^>]+>/) { # into another function, at its start or not
        d = ops; sub(/.*</, "", d); sub(/[+>].*/, "", d)
        if (d != fn) printf "edge: { sourcename: \"%s\" targetname: \"%s\" }\n", fn, d
    }
    if (m != "nop") { last = m; lastops = ops }
}
END { close_fn() }
