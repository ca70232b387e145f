# stack.awk - worst stack depth from GCC's call graphs (-fcallgraph-info=su: one .ci per
# object, VCG text with each function's frame in its label and its calls as edges).
# Usage: awk -v roots="f g" -v indirect="caller:callee ..." -f stack.awk *.ci
# Indirect calls (the loop's F_mod callback, the harness's clock) are resolved by caller
# through `indirect`; a static function's title "file:name" is read as name. A callee with
# no frame size (libc, libgcc) counts 0 bytes and is named on the "unsized" line.
# Prints "stack ROOT BYTES PATH" per root. Recursion is reported, not followed.
BEGIN {
    m = split(indirect, ind, " ")
    for (k = 1; k <= m; k++) { split(ind[k], pr, ":"); via[pr[1]] = pr[2] }
}
function short(t) { sub(/.*:/, "", t); return t }
/^node:/ {
    t = $0; sub(/.*title: "/, "", t); sub(/".*/, "", t); t = short(t)
    if (match($0, /\\n[0-9]+ bytes \((static|dynamic[^)]*)\)/)) {
        b = substr($0, RSTART + 2, RLENGTH); sub(/ bytes.*/, "", b)
        size[t] = b + 0
        if ($0 ~ /dynamic/) dyn[t] = 1
    }
    next
}
/^edge:/ {
    s = $0; sub(/.*sourcename: "/, "", s); sub(/".*/, "", s); s = short(s)
    d = $0; sub(/.*targetname: "/, "", d); sub(/".*/, "", d); d = short(d)
    if (d == "__indirect_call") d = (s in via) ? via[s] : "__indirect_call"
    key = s SUBSEP d
    if (!(key in seen)) { seen[key] = 1; ncall[s]++; callee[s, ncall[s]] = d }
}
function worst(f, depth,    i, c, w, best, bp) {
    if (f in memo) return memo[f]
    if (depth > 64 || (f in onpath)) { recursion = recursion " " f; return 0 }
    onpath[f] = 1
    best = 0; bp = ""
    for (i = 1; i <= ncall[f]; i++) {
        c = callee[f, i]
        w = worst(c, depth + 1)
        if (w > best || bp == "") { best = w; bp = path[c] }
    }
    delete onpath[f]
    if (!(f in size)) unsized[f] = 1
    memo[f] = (f in size ? size[f] : 0) + best
    path[f] = f (bp != "" ? " > " bp : "")
    return memo[f]
}
END {
    n = split(roots, r, " ")
    for (k = 1; k <= n; k++) printf "stack %s %d %s\n", r[k], worst(r[k], 0), path[r[k]]
    u = ""
    for (f in unsized) u = u " " f
    printf "unsized%s\n", u
    for (f in dyn) printf "dynamic %s\n", f
    if (recursion != "") printf "recursion%s\n", recursion
}
