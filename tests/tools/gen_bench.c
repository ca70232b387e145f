/* gen_bench.c - seeded synthetic bench records (known truth + noise + outliers) for
 * the fit tests and the sample files in data/bench/.
 *
 * The truth is the paper's prototype (Table 2, 3.1): Kf = 35.72 N/A, R = 12.6 ohm,
 * L = 10.64 mH, coil mass 65 g. Every generator draws from a gsl_rng the caller
 * seeds, so records are reproducible. The dynamic record is exact: the coil circuit
 * L di/dt + R i = V - Kf v with V and v sums of sinusoids and i(0) = 0 has the
 * closed form i = sum_k A_k/|Z_k| sin(w_k t + phi_k - atan2(w_k L, R)) + C exp(-t R/L).
 *
 * Used two ways: test_fit.c includes this file for the generator functions, and
 *   make
 *   cc -DVC_GEN_BENCH_MAIN -Isrc -I. tests/tools/gen_bench.c build/libvcoil.a \
 *      $(pkg-config --cflags --libs gsl inih libcjson plplot) -lm -o build/gen_bench
 *   build/gen_bench data/bench
 * rewrites the sample records; test_fit (test_samples_match_generator) writes them
 * again into a temporary folder and checks that the bytes are the same. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <gsl/gsl_errno.h>

#include "core/csv.h"

#define GB_PI 3.14159265358979323846

typedef struct {
    double kf_N_per_A, f0_N, r_ohm, v0_V, l_H, alpha_per_K;
} gb_truth;

static const gb_truth GB_PAPER = {35.72, -0.64, 12.6, 0.02, 10.64e-3, 0.00393};

typedef struct {
    int n, ncol;
    const char *names[4];
    double *d; /* row-major n x ncol */
} gb_record;

static void gb_free(gb_record *r)
{
    free(r->d);
    r->d = NULL;
}

static int gb_alloc(gb_record *r, int n, int ncol)
{
    r->n = n;
    r->ncol = ncol;
    r->d = calloc((size_t)n * (size_t)ncol, sizeof(double));
    return r->d ? 0 : -1;
}

/* kf: currents evenly from -1.5 A to 1.5 A; two gross outliers when asked. */
static int gb_kf(gsl_rng *g, const gb_truth *t, int n, double sigma_N, int outliers,
                 gb_record *r)
{
    if (gb_alloc(r, n, 2))
        return -1;
    r->names[0] = "i_A";
    r->names[1] = "F_N";
    for (int j = 0; j < n; j++) {
        double i = -1.5 + 3.0 * j / (n - 1);
        r->d[2 * j] = i;
        r->d[2 * j + 1] = t->kf_N_per_A * i + t->f0_N + gsl_ran_gaussian(g, sigma_N);
    }
    if (outliers) {
        r->d[2 * (n / 3) + 1] += 8.0;
        r->d[2 * (2 * n / 3) + 1] -= 6.0;
    }
    return 0;
}

/* r: DC points from 0.05 A to 1 A; with_t: the coil warms from 20 to 35 degC. */
static int gb_r(gsl_rng *g, const gb_truth *t, int n, double sigma_V, int with_t, gb_record *r)
{
    if (gb_alloc(r, n, with_t ? 3 : 2))
        return -1;
    r->names[0] = "i_A";
    r->names[1] = "V_V";
    r->names[2] = "T_degC";
    for (int j = 0; j < n; j++) {
        double i = 0.05 + 0.95 * j / (n - 1);
        double T = with_t ? 20.0 + 15.0 * j / (n - 1) : 20.0;
        double R = t->r_ohm * (1.0 + t->alpha_per_K * (T - 20.0));
        double *row = r->d + (long)j * r->ncol;
        row[0] = i;
        row[1] = R * i + t->v0_V + gsl_ran_gaussian(g, sigma_V);
        if (with_t)
            row[2] = T;
    }
    return 0;
}

/* l: 100 kHz, 100 samples before a 5 V step that falls between two samples. */
static int gb_l(gsl_rng *g, const gb_truth *t, int n, double sigma_V, double sigma_A,
                gb_record *r)
{
    if (gb_alloc(r, n, 3))
        return -1;
    r->names[0] = "t_s";
    r->names[1] = "V_V";
    r->names[2] = "i_A";
    double h = 1e-5, t0 = -0.3 * h, vs = 5.0;
    for (int j = 0; j < n; j++) {
        double tj = (j - 100) * h;
        double on = tj > t0;
        double i = on ? vs / t->r_ohm * (1.0 - exp(-(tj - t0) * t->r_ohm / t->l_H)) : 0.0;
        r->d[3 * j] = tj;
        r->d[3 * j + 1] = on * vs + gsl_ran_gaussian(g, sigma_V);
        r->d[3 * j + 2] = i + gsl_ran_gaussian(g, sigma_A);
    }
    return 0;
}

typedef struct {
    double amp, w, phi;
} gb_sine;

/* i(t) of L i' + Rp i = sum u_k, i(0) = 0. */
static double gb_current(const gb_sine *u, int nu, double Rp, double L, double t)
{
    double ip = 0.0, ip0 = 0.0;
    for (int k = 0; k < nu; k++) {
        double z = hypot(Rp, u[k].w * L), th = atan2(u[k].w * L, Rp);
        ip += u[k].amp / z * sin(u[k].w * t + u[k].phi - th);
        ip0 += u[k].amp / z * sin(u[k].phi - th);
    }
    return ip - ip0 * exp(-t * Rp / L);
}

/* dynamic: fs Hz for n samples; the key is moved (x sum of two sines) while a
 * two-tone voltage drives the coil. collinear != 0: the coil velocity follows its
 * current (v = 0.2 m/s per A plus a small independent motion): poorly conditioned. */
static int gb_dynamic(gsl_rng *g, const gb_truth *t, int n, double fs, double sigma_V,
                      double sigma_A, double sigma_m, int collinear, gb_record *r)
{
    if (gb_alloc(r, n, 4))
        return -1;
    r->names[0] = "t_s";
    r->names[1] = "V_V";
    r->names[2] = "i_A";
    r->names[3] = "x_m";
    gb_sine V[2] = {{3.0, 2 * GB_PI * 37.0, 0.0}, {1.5, 2 * GB_PI * 173.0, 1.0}};
    gb_sine X[2] = {{4e-3, 2 * GB_PI * 2.5, 0.3}, {1e-3, 2 * GB_PI * 7.1, -0.7}};
    double c = collinear ? 0.2 : 0.0;
    if (collinear) {
        X[0].amp = 0.05e-3;
        X[1].amp = 0.02e-3;
    }
    /* forcing u = V - Kf x' ; x' = sum amp w cos(w t + phi) = amp w sin(w t + phi + pi/2) */
    gb_sine u[4];
    for (int k = 0; k < 2; k++) {
        u[k] = V[k];
        u[2 + k].amp = -t->kf_N_per_A * X[k].amp * X[k].w;
        u[2 + k].w = X[k].w;
        u[2 + k].phi = X[k].phi + 0.5 * GB_PI;
    }
    double Rp = t->r_ohm + c * t->kf_N_per_A, h = 1.0 / fs, xint = 0.0;
    enum { SUB = 16 };
    for (int j = 0; j < n; j++) {
        double tj = j * h;
        if (j > 0 && collinear) { /* x = c * integral of i (Simpson over SUB substeps) */
            double a = tj - h, s = 0.0;
            for (int q = 0; q <= SUB; q++) {
                double wq = (q == 0 || q == SUB) ? 1.0 : (q % 2 ? 4.0 : 2.0);
                s += wq * gb_current(u, 4, Rp, t->l_H, a + q * h / SUB);
            }
            xint += c * s * h / SUB / 3.0;
        }
        double i = gb_current(u, 4, Rp, t->l_H, tj), vt = 0.0, xt = xint;
        for (int k = 0; k < 2; k++) {
            vt += V[k].amp * sin(V[k].w * tj + V[k].phi);
            xt += X[k].amp * sin(X[k].w * tj + X[k].phi);
        }
        r->d[4 * j] = tj;
        r->d[4 * j + 1] = vt + gsl_ran_gaussian(g, sigma_V);
        r->d[4 * j + 2] = i + gsl_ran_gaussian(g, sigma_A);
        r->d[4 * j + 3] = xt + gsl_ran_gaussian(g, sigma_m);
    }
    return 0;
}

/* kfx truth: Kf(x) = Kf (1 - 0.035 u^2 - 0.025 u^4), u = (x - 0.3 mm) / 6 mm. */
static double gb_kfx_truth(const gb_truth *t, double x)
{
    double u = (x - 0.3e-3) / 6e-3;
    return t->kf_N_per_A * (1.0 - 0.035 * u * u - 0.025 * u * u * u * u);
}

/* kfx: n positions from -6 mm to 6 mm at 0.5 A, two gross outliers when asked. */
static int gb_kfx(gsl_rng *g, const gb_truth *t, int n, double sigma_N, int outliers,
                  gb_record *r)
{
    if (gb_alloc(r, n, 3))
        return -1;
    r->names[0] = "x_m";
    r->names[1] = "i_A";
    r->names[2] = "F_N";
    for (int j = 0; j < n; j++) {
        double x = -6e-3 + 12e-3 * j / (n - 1), i = 0.5;
        r->d[3 * j] = x;
        r->d[3 * j + 1] = i;
        r->d[3 * j + 2] = i * gb_kfx_truth(t, x) + gsl_ran_gaussian(g, sigma_N);
    }
    if (outliers) {
        r->d[3 * (n / 4) + 2] += 3.0;
        r->d[3 * (3 * n / 5) + 2] -= 4.0;
    }
    return 0;
}

/* Hall pair in opposition: U = 2.5 V +- a x + b x^2 +- c x^3. */
static void gb_hall_u(double x, double *uf, double *ur)
{
    const double a = 100.0, b = 5000.0, c = -5e5;
    *uf = 2.5 + a * x + b * x * x + c * x * x * x;
    *ur = 2.5 - a * x + b * x * x - c * x * x * x;
}

/* hall: fast != 0: 8 Hz up-and-down movements of 5.5 mm sampled at 2 kHz for n
 * samples, the laser reference lagging by a first-order 3 ms response (hysteresis,
 * paper Fig. 7); else a slow monotone sweep of -6..6 mm (Fig. 6). */
static int gb_hall(gsl_rng *g, int n, int fast, double sigma_U, double sigma_m, gb_record *r)
{
    if (gb_alloc(r, n, 3))
        return -1;
    r->names[0] = "x_m";
    r->names[1] = "U_front_V";
    r->names[2] = "U_rear_V";
    double h = 1.0 / 2000.0, tau = 3e-3, xl = 0.0, w = 2 * GB_PI * 8.0, A = 5.5e-3;
    double decay = exp(-h / tau);
    for (int j = 0; j < n; j++) {
        double x, xref;
        if (fast) {
            x = A * sin(w * j * h);
            /* exact first-order lag of a sine, advanced one step (zero-order hold) */
            xl = decay * xl + (1.0 - decay) * x;
            xref = xl;
        } else {
            x = -6e-3 + 12e-3 * j / (n - 1);
            xref = x;
        }
        double uf, ur;
        gb_hall_u(x, &uf, &ur);
        r->d[3 * j] = xref + gsl_ran_gaussian(g, sigma_m);
        r->d[3 * j + 1] = uf + gsl_ran_gaussian(g, sigma_U);
        r->d[3 * j + 2] = ur + gsl_ran_gaussian(g, sigma_U);
    }
    return 0;
}

/* hall_linear: an ideal pair U = 2.5 V +- a (x - x0), a = 100 V/m, for which eq. 2 is
 * exact: s = U_f^2 - U_r^2 = 10 a (x - x0), so k = 1 / (10 a) = 1e-3 m/V^2 and the
 * offset is x0; a slow sweep of n points over -6..6 mm. */
static const double GB_HALL_K = 1e-3;
static int gb_hall_linear(gsl_rng *g, int n, double x0_m, double sigma_U, double sigma_m,
                          gb_record *r)
{
    if (gb_alloc(r, n, 3))
        return -1;
    r->names[0] = "x_m";
    r->names[1] = "U_front_V";
    r->names[2] = "U_rear_V";
    const double a = 0.1 / GB_HALL_K;
    for (int j = 0; j < n; j++) {
        double x = -6e-3 + 12e-3 * j / (n - 1);
        r->d[3 * j] = x + gsl_ran_gaussian(g, sigma_m);
        r->d[3 * j + 1] = 2.5 + a * (x - x0_m) + gsl_ran_gaussian(g, sigma_U);
        r->d[3 * j + 2] = 2.5 - a * (x - x0_m) + gsl_ran_gaussian(g, sigma_U);
    }
    return 0;
}

/* One sample file: its description, then how to make it again. */
static int gb_write(const char *dir, const char *name, const char *comment, const gb_record *r)
{
    char path[1024], text[1024];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    snprintf(text, sizeof text,
             "%s\nmade by tests/tools/gen_bench.c (see its first comment for the command); "
             "do not edit",
             comment);
    vc_error err;
    vc_error_clear(&err);
    if (vc_csv_write(path, text, r->names, r->ncol, r->d, r->n, &err) != VC_OK) {
        fprintf(stderr, "gen_bench: %s: %s\n", path, err.msg);
        return -1;
    }
    return 0;
}

/* The sample records: file name, seed and how each is made. */
static int gb_sample(int which, gb_record *r, const char **name, const char **comment)
{
    gsl_rng *g = gsl_rng_alloc(gsl_rng_mt19937);
    if (!g)
        return -1;
    gsl_rng_set(g, 1000u + (unsigned long)which);
    int rc = -1;
    const gb_truth *t = &GB_PAPER;
    switch (which) {
    case 0:
        *name = "kf.csv";
        *comment = "force-current pairs at the rest position (paper Fig. 15); synthetic: "
                   "Kf 35.72 N/A, F0 -0.64 N, noise 0.15 N, two gross outliers; seed 1000";
        rc = gb_kf(g, t, 31, 0.15, 1, r);
        break;
    case 1:
        *name = "r.csv";
        *comment = "DC voltage-current pairs while the coil warms; synthetic: R 12.6 ohm at "
                   "20 degC, copper 0.00393/K, V0 20 mV, noise 5 mV; seed 1001";
        rc = gb_r(g, t, 20, 5e-3, 1, r);
        break;
    case 2:
        *name = "l_step.csv";
        *comment = "5 V step on the blocked coil at 100 kHz; synthetic: R 12.6 ohm, L 10.64 mH, "
                   "noise 5 mV and 0.5 mA; seed 1002";
        rc = gb_l(g, t, 1200, 5e-3, 0.5e-3, r);
        break;
    case 3:
        *name = "dynamic.csv";
        *comment = "key moved by hand while a two-tone voltage drives the coil, 10 kHz; "
                   "synthetic: R 12.6 ohm, L 10.64 mH, Kf 35.72 N/A, noise 10 mV, 0.5 mA, "
                   "1 um; seed 1003";
        rc = gb_dynamic(g, t, 4000, 1e4, 10e-3, 0.5e-3, 1e-6, 0, r);
        break;
    case 4:
        *name = "kfx.csv";
        *comment = "force-position at 0.5 A (paper Fig. 16); synthetic: Kf(x) = 35.72 "
                   "(1 - 0.035 u^2 - 0.025 u^4), u = (x - 0.3 mm)/6 mm, noise 0.03 N, two "
                   "gross outliers; seed 1004";
        rc = gb_kfx(g, t, 49, 0.03, 1, r);
        break;
    case 5:
        *name = "hall_slow.csv";
        *comment = "Hall pair against the laser, one slow movement (paper Fig. 6); synthetic: "
                   "U = 2.5 V +- 100 x + 5000 x^2 -+ 5e5 x^3, noise 2 mV and 5 um; seed 1005";
        rc = gb_hall(g, 121, 0, 2e-3, 5e-6, r);
        break;
    case 6:
        *name = "hall_fast.csv";
        *comment = "Hall pair against the laser, fast up-and-down movements (paper Fig. 7); "
                   "synthetic: 8 Hz, 5.5 mm, laser lag 3 ms, noise 2 mV and 5 um; seed 1006";
        rc = gb_hall(g, 1000, 1, 2e-3, 5e-6, r);
        break;
    case 7:
        *name = "dynamic_free_coil.csv";
        *comment = "the coil moves with its own current (v = 0.2 m/s per A plus a 0.05 mm "
                   "wobble), 10 kHz: a poorly conditioned record; synthetic: as dynamic.csv; "
                   "seed 1007";
        rc = gb_dynamic(g, t, 1500, 1e4, 10e-3, 0.5e-3, 1e-6, 1, r);
        break;
    case 8:
        *name = "hall_ideal.csv";
        *comment = "an ideal linear Hall pair against the laser, slow sweep; synthetic: "
                   "U = 2.5 V +- 100 (x - 0.2 mm), so k = 1 mm/V^2 and x0 = 0.2 mm exactly, "
                   "noise 2 mV and 5 um; seed 1008";
        rc = gb_hall_linear(g, 121, 0.2e-3, 2e-3, 5e-6, r);
        break;
    default: break;
    }
    gsl_rng_free(g);
    return rc;
}

enum { GB_N_SAMPLES = 9 };

#ifdef VC_GEN_BENCH_MAIN
int main(int argc, char **argv)
{
    gsl_set_error_handler_off(); /* the library's precondition (docs/architecture.md) */
    const char *dir = argc > 1 ? argv[1] : "data/bench";
    for (int k = 0; k < GB_N_SAMPLES; k++) {
        gb_record r = {0};
        const char *name = NULL, *comment = NULL;
        if (gb_sample(k, &r, &name, &comment) || gb_write(dir, name, comment, &r)) {
            gb_free(&r);
            return 1;
        }
        printf("wrote %s/%s (%d rows)\n", dir, name, r.n);
        gb_free(&r);
    }
    return 0;
}
#endif
