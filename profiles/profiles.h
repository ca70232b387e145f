/* profiles.h - force profiles: the force the piano action puts on the key at the
 * actuator, with the coil kinematics (seed 000, 2.1-2.2, Fig. 10, eq. 8).
 *
 * File format (CSV, core/csv.h): columns `t_s,x_m,F_N` required, `v_m_per_s` and
 * `a_m_per_s2` optional, any order, extra columns ignored. x is the coil
 * displacement from rest, positive when the key is pressed ("down" in key-front
 * terms); v, a are its derivatives; F is the force the action applies to the key
 * at the attachment point, positive when it opposes the press. Time strictly
 * increasing, every value finite, at least VC_PROFILE_MIN_SAMPLES rows.
 *
 * In memory a profile is always on a uniform grid t_i = t_0 + i dt with all five
 * series present: the loader resamples non-uniform input (Steffen's monotone cubic,
 * M. Steffen, Astron. Astrophys. 239 (1990) 443, through GSL: no overshoot, so no
 * invented force peaks) onto the median input step, and derives missing v and a
 * with the centred linear-regression filter (lrfilter.h). */
#ifndef VC_PROFILES_PROFILES_H
#define VC_PROFILES_PROFILES_H

#include "core/consts.h"
#include "core/error.h"
#include "profiles/lrfilter.h"

#define VC_PROFILE_MIN_SAMPLES 8
#define VC_PROFILE_MAX_SAMPLES 20000000
#define VC_GRAVITY_M_PER_S2 VC_G0 /* standard gravity, the one value (core/consts.h) */

typedef struct {
    int n;                /* samples */
    double dt_s;          /* uniform step */
    double *t_s;          /* n each, owned by the profile */
    double *x_m;
    double *v_m_per_s;
    double *a_m_per_s2;
    double *F_N;
    int resampled;        /* 1 when the input was not uniform */
    int derived_v;        /* 1 when v came from the filter */
    int derived_a;        /* 1 when a came from the filter */
    int src_n;            /* rows in the source */
} vc_profile;

typedef struct {
    double dt_s;            /* resampling step; 0: the median input step */
    double uniform_rtol;    /* input steps within this relative deviation of the
                               median count as uniform (no resampling); 1e-6 */
    double deriv_window_s;  /* filter window for derived v, a; 2 ms */
    int deriv_window;       /* in samples (odd); overrides deriv_window_s when > 0 */
    vc_lrf_degree deriv_degree; /* parabola by default */
} vc_profile_opts;

void vc_profile_opts_default(vc_profile_opts *o);

/* An empty profile of n samples on t_i = t0 + i dt (all series zero). Caller frees. */
vc_status vc_profile_new(int n, double t0_s, double dt_s, vc_profile **out, vc_error *err);
void vc_profile_free(vc_profile **p);

/* Build from samples (copied). v and a may be NULL (derived); name is used in
 * messages and line[] (may be NULL) gives each sample's source line. */
vc_status vc_profile_from_samples(const double *t, const double *x, const double *v,
                                  const double *a, const double *F, int n,
                                  const vc_profile_opts *opts, const char *name,
                                  const int *line, vc_profile **out, vc_error *err);

/* Read and validate a CSV file (opts may be NULL for the defaults). */
vc_status vc_profile_load(const char *path, const vc_profile_opts *opts, vc_profile **out,
                          vc_error *err);
/* Same from text in memory (tests, fuzzing). */
vc_status vc_profile_parse(const char *text, const char *name, const vc_profile_opts *opts,
                           vc_profile **out, vc_error *err);
/* Write atomically (`%.17g`); comment may be NULL. */
vc_status vc_profile_write(const vc_profile *p, const char *path, const char *comment,
                           vc_error *err);

/* Resample y(t) (n points, t strictly increasing) at m points tq (inside
 * [t0, t_n-1]) with Steffen's monotone cubic (linear when n < 3). */
vc_status vc_profile_resample(const double *t, const double *y, int n, const double *tq,
                              int m, double *yq, vc_error *err);

/* The figures `profile check` prints. F_act = F - m_coil (a + g) is the actuator
 * force of seed 000 eq. (8) with a along x and g the gravity component opposing
 * the press (eq. 8 as printed: the paper's coil behind the balance pivot, which
 * rises as the key is pressed, so g = +9.81; a coil in front of the pivot takes
 * g = -9.81). E_j = (R / Kf^2) F_act_sq_integral (docs/architecture.md). Peaks are of
 * absolute values; the force rate is the largest |F_i+1 - F_i| / dt; integrals
 * by the trapezoidal rule. */
typedef struct {
    double duration_s, sample_rate_Hz;
    double stroke_m;                 /* max x - min x */
    double x_max_m;
    double F_peak_N, F_rms_N, F_mean_N;
    double dFdt_peak_N_per_s;
    double v_peak_m_per_s, a_peak_m_per_s2;
    double F_act_peak_N, F_act_rms_N;
    double F_act_sq_integral_N2s;
} vc_profile_summary;

void vc_profile_summarize(const vc_profile *p, double m_coil_kg, double g_m_per_s2,
                          vc_profile_summary *s);

/* The travel of n profiles: the least and the largest x_m over all their samples (the
 * coil's displacement from rest, positive as the key goes down; both 0 without a
 * sample). The one computation of it: the device's rest offset and magnet layout, the
 * sizing's stroke grid and the plant's L(x, i) table (as y = -x) all take it. */
void vc_profile_travel(const vc_profile *const *p, int n, double *lo_m, double *hi_m);

#endif
