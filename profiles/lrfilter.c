/* lrfilter.c - sliding least-squares line/parabola and constant-acceleration Kalman filter. */
#include "profiles/lrfilter.h"

#include <math.h>
#include <stddef.h>

/* Method. For n equally spaced samples with abscissae u_j = j - m, m = (n - 1) / 2
 * (in samples, so the odd moments vanish), the least-squares polynomial
 * p(u) = c0 + c1 u + c2 u^2 has the normal equations
 *     [ n  0  M2 ] [c0]   [S0]
 *     [ 0  M2 0  ] [c1] = [S1]        S_k = sum u_j^k x_j,  M_k = sum u_j^k,
 *     [ M2 0  M4 ] [c2]   [S2]
 * with M2 = n (n^2 - 1) / 12 and M4 = n (n^2 - 1)(3 n^2 - 7) / 240 (sums of even
 * powers of a centred integer/half-integer sequence). Hence c1 = S1 / M2,
 * c2 = (n S2 - M2 S0) / (n M4 - M2^2), c0 = (S0 - M2 c2) / n, and at u_e:
 * value p(u_e), dx/dt = (c1 + 2 c2 u_e) / h, d2x/dt2 = 2 c2 / h^2. Data are taken
 * relative to the first sample of the window to limit cancellation. */

const char *vc_lrf_degree_str(vc_lrf_degree d)
{
    switch (d) {
    case VC_LRF_LINE: return "line";
    case VC_LRF_PARABOLA: return "parabola";
    }
    return "unknown";
}

static double moment2(int n)
{
    double dn = n;
    return dn * (dn * dn - 1.0) / 12.0;
}

static double moment4(int n)
{
    double dn = n;
    return dn * (dn * dn - 1.0) * (3.0 * dn * dn - 7.0) / 240.0;
}

/* Fit samples buf[(start + j) % cap], j = 0..n-1, evaluate at sample position
 * j_e (0 = first). degree is lowered to what n supports. */
static void fit_eval(const double *buf, int cap, int start, int n, int degree, double h,
                     double j_e, vc_lrf_out *out)
{
    if (n <= 1) {
        out->x = n == 1 ? buf[start % cap] : 0.0;
        out->v = 0.0;
        out->a = 0.0;
        return;
    }
    if (degree > n - 1)
        degree = n - 1;
    double m = 0.5 * (n - 1);
    double ref = buf[start % cap];
    double s0 = 0.0, s1 = 0.0, s2 = 0.0;
    for (int j = 0; j < n; j++) {
        double u = j - m;
        double y = buf[(start + j) % cap] - ref;
        s0 += y;
        s1 += u * y;
        s2 += u * u * y;
    }
    double m2 = moment2(n);
    double c1 = s1 / m2, c2 = 0.0, c0;
    if (degree >= 2) {
        double m4 = moment4(n);
        c2 = (n * s2 - m2 * s0) / (n * m4 - m2 * m2);
        c0 = (s0 - m2 * c2) / n;
    } else {
        c0 = s0 / n;
    }
    double ue = j_e - m;
    out->x = ref + c0 + c1 * ue + c2 * ue * ue;
    out->v = (c1 + 2.0 * c2 * ue) / h;
    out->a = 2.0 * c2 / (h * h);
}

vc_status vc_lrf_init(vc_lrf *f, int window, vc_lrf_degree degree, double h_s, vc_error *err)
{
    if (degree != VC_LRF_LINE && degree != VC_LRF_PARABOLA)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "filter degree %d (expected 1 or 2)",
                            (int)degree);
    if (window < (int)degree + 2 || window > VC_LRF_MAX_WINDOW)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "filter window %d samples (expected %d to %d for a %s)", window,
                            (int)degree + 2, VC_LRF_MAX_WINDOW, vc_lrf_degree_str(degree));
    if (!(h_s > 0.0) || !isfinite(h_s))
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "filter step %g s (expected > 0)", h_s);
    f->window = window;
    f->degree = (int)degree;
    f->h_s = h_s;
    vc_lrf_reset(f);
    return VC_OK;
}

void vc_lrf_reset(vc_lrf *f)
{
    f->count = 0;
    f->head = 0;
    for (int i = 0; i < VC_LRF_MAX_WINDOW; i++)
        f->buf[i] = 0.0;
}

int vc_lrf_push(vc_lrf *f, double x, vc_lrf_out *out)
{
    f->buf[f->head] = x;
    f->head = (f->head + 1) % f->window;
    if (f->count < f->window)
        f->count++;
    int start = (f->head - f->count + f->window) % f->window;
    fit_eval(f->buf, f->window, start, f->count, f->degree, f->h_s, f->count - 1, out);
    return f->count;
}

vc_status vc_lrf_centred(const double *x, int n, double h_s, int window, vc_lrf_degree degree,
                         double *xs, double *v, double *a, vc_error *err)
{
    if (degree != VC_LRF_LINE && degree != VC_LRF_PARABOLA)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "filter degree %d (expected 1 or 2)",
                            (int)degree);
    if (window < (int)degree + 2 || window > VC_LRF_MAX_WINDOW)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "filter window %d samples (expected %d to %d)", window,
                            (int)degree + 2, VC_LRF_MAX_WINDOW);
    if (n < window)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "%d samples, fewer than the filter window of %d", n, window);
    if (!(h_s > 0.0))
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "filter step %g s (expected > 0)", h_s);
    int half = (window - 1) / 2;
    for (int i = 0; i < n; i++) {
        int start = i - half;
        if (start < 0)
            start = 0;
        if (start + window > n)
            start = n - window;
        vc_lrf_out o;
        fit_eval(x, n, start, window, (int)degree, h_s, (double)(i - start), &o);
        if (xs)
            xs[i] = o.x;
        if (v)
            v[i] = o.v;
        if (a)
            a[i] = o.a;
    }
    return VC_OK;
}

double vc_lrf_line_lag_s(int window, double h_s)
{
    return 0.5 * (window - 1) * h_s;
}

double vc_lrf_noise_gain_v(int window, vc_lrf_degree degree, double h_s)
{
    int n = window;
    double m = 0.5 * (n - 1), m2 = moment2(n), m4 = moment4(n);
    double d = n * m4 - m2 * m2, ue = m, sum = 0.0;
    for (int j = 0; j < n; j++) {
        double u = j - m;
        double w = u / m2;
        if (degree == VC_LRF_PARABOLA)
            w += 2.0 * ue * (n * u * u - m2) / d;
        sum += w * w;
    }
    return sqrt(sum) / h_s;
}

/* Kalman filter: x_k+1 = F x_k + w, z = x + e, with
 *   F = [1 h h^2/2; 0 1 h; 0 0 1],
 *   Q = q [h^5/20 h^4/8 h^3/6; h^4/8 h^3/3 h^2/2; h^3/6 h^2/2 h]  (white jerk),
 * then the standard predict / update (H = [1 0 0], scalar innovation). */
vc_status vc_lrf_kalman_init(vc_lrf_kalman *k, double h_s, double q, double r, vc_error *err)
{
    if (!(h_s > 0.0) || !(q > 0.0) || !(r > 0.0) || !isfinite(h_s) || !isfinite(q) ||
        !isfinite(r))
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "Kalman filter h = %g s, q = %g, r = %g (all expected > 0)", h_s, q,
                            r);
    k->h_s = h_s;
    k->q = q;
    k->r = r;
    for (int i = 0; i < 3; i++) {
        k->s[i] = 0.0;
        for (int j = 0; j < 3; j++)
            k->P[i][j] = 0.0;
    }
    k->started = 0;
    return VC_OK;
}

void vc_lrf_kalman_push(vc_lrf_kalman *k, double x, vc_lrf_out *out)
{
    double h = k->h_s;
    if (!k->started) {
        /* First sample: position known to r, velocity and acceleration unknown
         * (large but finite prior so the filter settles within a few samples). */
        k->s[0] = x;
        k->s[1] = 0.0;
        k->s[2] = 0.0;
        k->P[0][0] = k->r;
        k->P[1][1] = 1e6 * k->r / (h * h);
        k->P[2][2] = 1e6 * k->r / (h * h * h * h);
        k->started = 1;
        out->x = x;
        out->v = 0.0;
        out->a = 0.0;
        return;
    }
    double F[3][3] = {{1.0, h, 0.5 * h * h}, {0.0, 1.0, h}, {0.0, 0.0, 1.0}};
    double h2 = h * h, h3 = h2 * h, h4 = h3 * h, h5 = h4 * h;
    double Q[3][3] = {{h5 / 20.0, h4 / 8.0, h3 / 6.0},
                      {h4 / 8.0, h3 / 3.0, h2 / 2.0},
                      {h3 / 6.0, h2 / 2.0, h}};
    double sp[3], FP[3][3], Pp[3][3];
    for (int i = 0; i < 3; i++) {
        sp[i] = 0.0;
        for (int j = 0; j < 3; j++)
            sp[i] += F[i][j] * k->s[j];
    }
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            FP[i][j] = 0.0;
            for (int l = 0; l < 3; l++)
                FP[i][j] += F[i][l] * k->P[l][j];
        }
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            Pp[i][j] = k->q * Q[i][j];
            for (int l = 0; l < 3; l++)
                Pp[i][j] += FP[i][l] * F[j][l];
        }
    double S = Pp[0][0] + k->r;
    double K[3] = {Pp[0][0] / S, Pp[1][0] / S, Pp[2][0] / S};
    double innov = x - sp[0];
    for (int i = 0; i < 3; i++)
        k->s[i] = sp[i] + K[i] * innov;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            k->P[i][j] = Pp[i][j] - K[i] * Pp[0][j];
    /* keep P symmetric against round-off */
    for (int i = 0; i < 3; i++)
        for (int j = i + 1; j < 3; j++) {
            double s = 0.5 * (k->P[i][j] + k->P[j][i]);
            k->P[i][j] = s;
            k->P[j][i] = s;
        }
    out->x = k->s[0];
    out->v = k->s[1];
    out->a = k->s[2];
}
