/* replay.h - the trace replay shared by the Cortex-M4F harness (target_main.c) and its
 * host twin (host_main.c): one source, so the two builds differ only in the compiler,
 * the FPU and the C library, never in the replay. No libc, no libm: the trace's hex
 * floats are decoded with integer operations only (exact on any machine). */
#ifndef FWT_REPLAY_H
#define FWT_REPLAY_H

#include <stddef.h>
#include <stdint.h>

/* A tick counter (counting up, modulo mask + 1), or NULL: no timing. */
typedef uint32_t (*fwt_now_fn)(void);

typedef struct {
    long updates, samples, positions;   /* trace events replayed */
    long mismatches;                    /* updates with |u - u_sim| > tol (tol 0: u != u_sim) */
    double max_diff;                    /* largest |u - u_sim| */
    uint32_t input_hash;                /* FNV-1a of every decoded input's bits */
    uint32_t output_hash;               /* FNV-1a of every command's bits */
    /* ticks, when timed: sums and worst single call */
    uint32_t upd_sum, upd_max, smp_sum, smp_max;
    /* with the action model (FWT_ACTION): largest |F_mod - F_mod_sim| (N), the action's
     * sub-steps in all and in the largest update; 0 without */
    double max_fdiff, sum_fdiff2;        /* and the sum of its squares */
    long substeps, substep_max;
    long bad_line;                      /* 0, or the first malformed line (1-based) */
} fwt_stats;

/* Decode a C99 hex float ("-0x1.8p-3", "0x0p+0") at s into *v; returns the character
 * after it, or NULL when malformed, subnormal or wider than a double. */
const char *fwt_hex_double(const char *s, double *v);

/* Replay the trace text[0..len) (vcoil transient --trace) through the loop built
 * with the generated header. Each command's bits go to out as "%08x\n" (float) or
 * "%016x\n" (double) when out is not NULL (out_cap bytes; stops when full).
 * With FWT_ACTION each line also holds the rendered F_mod's bits after a space.
 * Returns the bytes written to out, or -1 for a malformed trace (st->bad_line; 0: the
 * action model's rest was not found). */
long fwt_replay(const char *text, size_t len, double tol, fwt_now_fn now, uint32_t mask,
                char *out, size_t out_cap, fwt_stats *st);

/* The statistics as one line (the same text from both builds, so they compare with
 * cmp): counts, max_diff as the bits of a double, hashes, ticks. Returns its length. */
size_t fwt_format(const fwt_stats *st, char *buf, size_t cap);

#endif
