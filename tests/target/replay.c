/* replay.c - see replay.h. The loop's parameters come from the generated header only
 * (actuator_params.h), as on the key's controller; with FWT_ACTION also the action
 * model's (fw_action_params.h, tests/target/haptic_trace.c), and F_mod is then the
 * real-time action model's (vc_fw_action_fmod) instead of the trace's. */
#include "replay.h"

#include "actuator_params.h"
#include "vc_fw.h"
#ifdef FWT_ACTION
#include "fw_action_params.h"
static const vc_fw_action_params AP = VC_FW_ACTION_PARAMS_INIT;
#endif

static const vc_fw_params P = VC_FW_PARAMS_INIT;

static uint32_t fnv(uint32_t h, const void *p, size_t n)
{
    const unsigned char *b = p;
    for (size_t i = 0; i < n; i++)
        h = (h ^ b[i]) * 16777619u; /* FNV-1a, 32 bit */
    return h;
}

static int hexval(char c)
{
    if (c >= '0' && c <= '9')
        return c - '0';
    if (c >= 'a' && c <= 'f')
        return c - 'a' + 10;
    if (c >= 'A' && c <= 'F')
        return c - 'A' + 10;
    return -1;
}

/* IEEE 754 binary64 built from its fields: value = m 2^e exactly, with m < 2^53 after
 * the digits are read, so no rounding is ever needed (printf's %a of a double). */
const char *fwt_hex_double(const char *s, double *v)
{
    int neg = 0;
    if (*s == '-' || *s == '+')
        neg = *s++ == '-';
    if (s[0] != '0' || (s[1] != 'x' && s[1] != 'X'))
        return NULL;
    s += 2;
    uint64_t m = 0;
    int e = 0, digits = 0, point = 0;
    for (;; s++) {
        if (*s == '.' && !point) {
            point = 1;
            continue;
        }
        int h = hexval(*s);
        if (h < 0)
            break;
        if (m >> 56)
            return NULL; /* more than 60 bits of digits: not a double's %a */
        m = m << 4 | (uint64_t)h;
        if (point)
            e -= 4;
        digits++;
    }
    if (!digits || (*s != 'p' && *s != 'P'))
        return NULL;
    s++;
    int eneg = 0, ex = 0, ed = 0;
    if (*s == '-' || *s == '+')
        eneg = *s++ == '-';
    for (; *s >= '0' && *s <= '9' && ed < 6; s++, ed++)
        ex = ex * 10 + (*s - '0');
    if (!ed)
        return NULL;
    e += eneg ? -ex : ex;
    uint64_t bits = (uint64_t)neg << 63;
    if (m) {
        int msb = 63;
        while (!(m >> msb))
            msb--;
        if (msb > 52 && (m & ((UINT64_C(1) << (msb - 52)) - 1)))
            return NULL; /* more than 53 significant bits */
        int be = e + msb + 1023; /* biased exponent of the leading bit */
        if (be < 1 || be > 2046)
            return NULL; /* subnormal or overflow: never in a trace */
        uint64_t frac = msb > 52 ? m >> (msb - 52) : m << (52 - msb);
        bits |= (uint64_t)be << 52 | (frac & ((UINT64_C(1) << 52) - 1));
    }
    __builtin_memcpy(v, &bits, sizeof bits);
    return s;
}

static const char *skip(const char *s)
{
    while (*s == ' ' || *s == '\t')
        s++;
    return s;
}

static const char *dec_int(const char *s, int *v)
{
    int neg = 0, n = 0, d = 0;
    s = skip(s);
    if (*s == '-')
        neg = 1, s++;
    for (; *s >= '0' && *s <= '9' && d < 9; s++, d++)
        n = n * 10 + (*s - '0');
    if (!d)
        return NULL;
    *v = neg ? -n : n;
    return s;
}

#ifndef FWT_ACTION
static vc_fw_real replay_fmod(vc_fw_real t, vc_fw_real x, vc_fw_real v, vc_fw_real a, void *user)
{
    (void)t;
    (void)x;
    (void)v;
    (void)a;
    return (vc_fw_real) * (const double *)user;
}
#endif

static size_t put_hex(char *out, size_t pos, size_t cap, uint64_t bits, int nibbles, char end)
{
    if (!out || pos + (size_t)nibbles + 1 > cap)
        return pos;
    for (int k = nibbles - 1; k >= 0; k--)
        out[pos++] = "0123456789abcdef"[(bits >> (4 * k)) & 15];
    out[pos++] = end;
    return pos;
}

/* An "S front rear" line: the sample, timed. */
static int replay_sample(vc_fw *s, const char *l, fwt_now_fn now, uint32_t mask, fwt_stats *st)
{
    int a, b;
    const char *q;
    if (!(q = dec_int(l + 1, &a)) || !(q = dec_int(q, &b)))
        return -1;
    st->input_hash = fnv(fnv(st->input_hash, &a, sizeof a), &b, sizeof b);
    uint32_t t0 = now ? now() : 0;
    vc_fw_sample(s, a, b);
    if (now) {
        uint32_t d = (now() - t0) & mask;
        st->smp_sum += d;
        st->smp_max = d > st->smp_max ? d : st->smp_max;
    }
    st->samples++;
    return 0;
}

long fwt_replay(const char *text, size_t len, double tol, fwt_now_fn now, uint32_t mask,
                char *out, size_t out_cap, fwt_stats *st)
{
    static vc_fw s; /* 4 kB: static placement, as on the controller */
    fwt_stats z = {0};
    *st = z;
    st->input_hash = st->output_hash = 2166136261u;
    vc_fw_init(&s, &P);
#ifdef FWT_ACTION
    static vc_fw_action act; /* 0.5 kB, static as well */
    if (vc_fw_action_init(&act, &AP) != 0)
        return -1; /* the rest is not bracketed (bad_line 0) */
    long sub0 = 0;
#endif
    size_t pos = 0, i = 0;
    long line = 0;
    while (i < len) {
        const char *l = text + i, *q = l;
        size_t j = i;
        while (j < len && text[j] != '\n')
            j++;
        i = j + 1;
        line++;
        if (*l == 'S') {
            if (replay_sample(&s, l, now, mask, st) != 0)
                goto bad;
        } else if (*l == 'L') {
            /* the action model's lead (vcoil haptic's record of the finger drive) */
            double lead;
            if (!(q = fwt_hex_double(skip(l + 1), &lead)))
                goto bad;
            st->input_hash = fnv(st->input_hash, &lead, sizeof lead);
#ifdef FWT_ACTION
            act.lead_s = (vc_fw_real)lead;
#endif
        } else if (*l == 'P') {
            double x;
            if (!(q = fwt_hex_double(skip(l + 1), &x)))
                goto bad;
            st->input_hash = fnv(st->input_hash, &x, sizeof x);
            vc_fw_sample_position(&s, (vc_fw_real)x);
            st->positions++;
        } else if (*l == 'U') {
            double t, F, u_sim;
            if (!(q = fwt_hex_double(skip(l + 1), &t)) || !(q = fwt_hex_double(skip(q), &F)) ||
                !(q = fwt_hex_double(skip(q), &u_sim)))
                goto bad;
            st->input_hash = fnv(fnv(fnv(st->input_hash, &t, 8), &F, 8), &u_sim, 8);
            uint32_t t0 = now ? now() : 0;
#ifdef FWT_ACTION
            vc_fw_out o;
            vc_fw_real u = vc_fw_update(&s, (vc_fw_real)t, vc_fw_action_fmod, &act, &o);
#else
            vc_fw_real u = vc_fw_update(&s, (vc_fw_real)t, replay_fmod, &F, NULL);
#endif
            if (now) {
                uint32_t d = (now() - t0) & mask;
                st->upd_sum += d;
                st->upd_max = d > st->upd_max ? d : st->upd_max;
            }
            double du = (double)u, d = du > u_sim ? du - u_sim : u_sim - du;
            st->max_diff = d > st->max_diff ? d : st->max_diff;
            if (tol == 0.0 ? du != u_sim : !(d <= tol)) /* a NaN command is a mismatch */
                st->mismatches++;
            uint64_t b = 0; /* the command's bits (little-endian on both machines) */
            __builtin_memcpy(&b, &u, sizeof u);
            st->output_hash = fnv(st->output_hash, &b, sizeof u);
#ifdef FWT_ACTION
            /* the rendered force beside the command: F_mod's bits and its distance from
             * the double simulation's */
            double dF = (double)o.F_mod_N - F;
            dF = dF < 0 ? -dF : dF;
            st->max_fdiff = dF > st->max_fdiff || dF != dF ? dF : st->max_fdiff;
            st->sum_fdiff2 += dF * dF;
            uint64_t bf = 0;
            __builtin_memcpy(&bf, &o.F_mod_N, sizeof o.F_mod_N);
            st->output_hash = fnv(st->output_hash, &bf, sizeof o.F_mod_N);
            pos = put_hex(out, pos, out_cap, b, 2 * (int)sizeof u, ' ');
            pos = put_hex(out, pos, out_cap, bf, 2 * (int)sizeof u, '\n');
            long ds = act.substeps - sub0;
            sub0 = act.substeps;
            st->substeps += ds;
            st->substep_max = ds > st->substep_max ? ds : st->substep_max;
#else
            pos = put_hex(out, pos, out_cap, b, 2 * (int)sizeof u, '\n');
#endif
            st->updates++;
        } else if (*l != '#' && *l != '\n' && *l != '\r' && l < text + len) {
            goto bad;
        }
        continue;
    bad:
        st->bad_line = line;
        return -1;
    }
    return (long)pos;
}

/* Tiny formatter (the target build has no printf): unsigned decimal or hex. */
static size_t put_str(char *b, size_t pos, size_t cap, const char *s)
{
    while (*s && pos + 1 < cap)
        b[pos++] = *s++;
    return pos;
}

static size_t put_num(char *b, size_t pos, size_t cap, uint64_t v, unsigned base, int width)
{
    char tmp[24];
    int n = 0;
    do {
        tmp[n++] = "0123456789abcdef"[v % base];
        v /= base;
    } while (v && n < 24);
    while (n < width && n < 24)
        tmp[n++] = '0';
    while (n > 0 && pos + 1 < cap)
        b[pos++] = tmp[--n];
    return pos;
}

size_t fwt_format(const fwt_stats *st, char *b, size_t cap)
{
    uint64_t md;
    __builtin_memcpy(&md, &st->max_diff, 8);
    size_t p = 0;
    p = put_str(b, p, cap, "updates ");
    p = put_num(b, p, cap, (uint64_t)st->updates, 10, 1);
    p = put_str(b, p, cap, " samples ");
    p = put_num(b, p, cap, (uint64_t)st->samples, 10, 1);
    p = put_str(b, p, cap, " positions ");
    p = put_num(b, p, cap, (uint64_t)st->positions, 10, 1);
    p = put_str(b, p, cap, " mismatches ");
    p = put_num(b, p, cap, (uint64_t)st->mismatches, 10, 1);
    p = put_str(b, p, cap, " max_diff_bits ");
    p = put_num(b, p, cap, md, 16, 16);
    p = put_str(b, p, cap, " input ");
    p = put_num(b, p, cap, st->input_hash, 16, 8);
    p = put_str(b, p, cap, " output ");
    p = put_num(b, p, cap, st->output_hash, 16, 8);
    p = put_str(b, p, cap, " upd_ticks ");
    p = put_num(b, p, cap, st->upd_sum, 10, 1);
    p = put_str(b, p, cap, " ");
    p = put_num(b, p, cap, st->upd_max, 10, 1);
    p = put_str(b, p, cap, " smp_ticks ");
    p = put_num(b, p, cap, st->smp_sum, 10, 1);
    p = put_str(b, p, cap, " ");
    p = put_num(b, p, cap, st->smp_max, 10, 1);
    __builtin_memcpy(&md, &st->max_fdiff, 8);
    p = put_str(b, p, cap, " max_fdiff_bits ");
    p = put_num(b, p, cap, md, 16, 16);
    __builtin_memcpy(&md, &st->sum_fdiff2, 8);
    p = put_str(b, p, cap, " sum_fdiff2_bits ");
    p = put_num(b, p, cap, md, 16, 16);
    p = put_str(b, p, cap, " substeps ");
    p = put_num(b, p, cap, (uint64_t)st->substeps, 10, 1);
    p = put_str(b, p, cap, " ");
    p = put_num(b, p, cap, (uint64_t)st->substep_max, 10, 1);
    p = put_str(b, p, cap, "\n");
    if (cap)
        b[p < cap ? p : cap - 1] = '\0';
    return p;
}
