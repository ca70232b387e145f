/* keymotion.c - imposed key-front motion from smoothstep velocity segments. */
#include "profiles/action.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

/* Segment i covers [t0, t0 + dur]; with u = (t - t0) / dur and s(u) = 3u^2 - 2u^3:
 *   v = v0 + (v1 - v0) s(u)
 *   x = x0 + v0 dur u + (v1 - v0) dur (u^3 - u^4 / 2)      (integral of s is u^3 - u^4/2)
 *   a = (v1 - v0) / dur * 6 u (1 - u)
 * so velocity is C1 and acceleration continuous (zero at every segment joint). */

const char *vc_touch_str(vc_touch t)
{
    switch (t) {
    case VC_TOUCH_PRESSED: return "pressed";
    case VC_TOUCH_STRUCK: return "struck";
    case VC_TOUCH_MASS: return "mass";
    }
    return "unknown";
}

vc_status vc_touch_parse(const char *s, vc_touch *t, vc_error *err)
{
    for (int i = VC_TOUCH_PRESSED; i <= VC_TOUCH_MASS; i++)
        if (!strcmp(s, vc_touch_str((vc_touch)i))) {
            *t = (vc_touch)i;
            return VC_OK;
        }
    return vc_error_set(err, VC_ERR_USAGE, NULL, 0,
                        "unknown touch '%s' (expected pressed, struck or mass)", s);
}

void vc_keymotion_init(vc_keymotion *k)
{
    k->n = 0;
}

double vc_keymotion_end(const vc_keymotion *k)
{
    if (k->n == 0)
        return 0.0;
    return k->t0[k->n - 1] + k->dur[k->n - 1];
}

static void seg_eval(const vc_keymotion *k, int i, double t, double *x, double *v, double *a)
{
    double dur = k->dur[i], u = (t - k->t0[i]) / dur;
    if (u < 0.0)
        u = 0.0;
    if (u > 1.0)
        u = 1.0;
    double dv = k->v1[i] - k->v0[i];
    *v = k->v0[i] + dv * u * u * (3.0 - 2.0 * u);
    *x = k->x0[i] + k->v0[i] * dur * u + dv * dur * (u * u * u - 0.5 * u * u * u * u);
    *a = dv / dur * 6.0 * u * (1.0 - u);
}

vc_status vc_keymotion_add(vc_keymotion *k, double dur_s, double v_end, vc_error *err)
{
    if (k->n >= VC_KEYMOTION_MAX_SEG)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "key motion has more than %d segments",
                            VC_KEYMOTION_MAX_SEG);
    if (!(dur_s > 0.0) || !isfinite(dur_s) || !isfinite(v_end))
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "key motion segment of %g s to %g m/s (expected > 0 s)", dur_s,
                            v_end);
    int i = k->n;
    double t0 = 0.0, x0 = 0.0, v0 = 0.0;
    if (i > 0) {
        double a;
        t0 = vc_keymotion_end(k);
        seg_eval(k, i - 1, t0, &x0, &v0, &a);
    }
    k->t0[i] = t0;
    k->dur[i] = dur_s;
    k->x0[i] = x0;
    k->v0[i] = v0;
    k->v1[i] = v_end;
    k->n++;
    return VC_OK;
}

vc_status vc_keymotion_move_to(vc_keymotion *k, double dip, double v, double ramp_s,
                               double stop_s, vc_error *err)
{
    double x = 0.0, vc = 0.0, a = 0.0;
    if (k->n > 0)
        seg_eval(k, k->n - 1, vc_keymotion_end(k), &x, &vc, &a);
    if (fabs(vc) > 1e-12)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "move_to needs the key at rest (it moves at %g m/s)", vc);
    if (!(v > 0.0) || !(ramp_s > 0.0) || !(stop_s > 0.0))
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "key speed %g m/s, ramp %g s, stop %g s (all expected > 0)", v,
                            ramp_s, stop_s);
    double dist = fabs(dip - x);
    if (dist <= 0.0)
        return VC_OK;
    double s = dip > x ? 1.0 : -1.0;
    double cruise = dist - 0.5 * v * (ramp_s + stop_s);
    if (cruise < 0.0) {
        v = 2.0 * dist / (ramp_s + stop_s);
        cruise = 0.0;
    }
    vc_status st = vc_keymotion_add(k, ramp_s, s * v, err);
    if (st == VC_OK && cruise > 0.0)
        st = vc_keymotion_add(k, cruise / v, s * v, err);
    if (st == VC_OK)
        st = vc_keymotion_add(k, stop_s, 0.0, err);
    return st;
}

void vc_keymotion_eval(const vc_keymotion *k, double t, double *x, double *v, double *a)
{
    if (k->n == 0) {
        *x = *v = *a = 0.0;
        return;
    }
    if (t <= k->t0[0]) {
        seg_eval(k, 0, k->t0[0], x, v, a);
        return;
    }
    double end = vc_keymotion_end(k);
    if (t >= end) {
        seg_eval(k, k->n - 1, end, x, v, a);
        *x += *v * (t - end);
        *a = 0.0;
        return;
    }
    int lo = 0, hi = k->n - 1;
    for (int it = 0; it < 32 && lo < hi; it++) {
        int mid = (lo + hi + 1) / 2;
        if (k->t0[mid] <= t)
            lo = mid;
        else
            hi = mid - 1;
    }
    seg_eval(k, lo, t, x, v, a);
}
