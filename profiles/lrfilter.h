/* lrfilter.h - allocation-free derivative filters for uniformly sampled positions:
 * the paper's sliding linear-regression filter (seed 000, 2.3 and 3.3) and a
 * constant-acceleration Kalman filter (its suggested improvement, ref. [27]).
 *
 * Linear-regression filter: a least-squares line (degree 1) or parabola (degree 2)
 * through the last `window` samples, evaluated at the newest sample (causal: the
 * firmware loop) or at any point of the window (offline: centred, which is the
 * Savitzky-Golay filter; Savitzky & Golay, Anal. Chem. 36 (1964) 1627). Polynomials
 * up to the fit degree are reproduced exactly (value and derivatives). State is a
 * fixed ring buffer inside the struct: no allocation, usable in an interrupt. */
#ifndef VC_PROFILES_LRFILTER_H
#define VC_PROFILES_LRFILTER_H

#include "core/error.h"

#define VC_LRF_MAX_WINDOW 255

typedef enum { VC_LRF_LINE = 1, VC_LRF_PARABOLA = 2 } vc_lrf_degree;
const char *vc_lrf_degree_str(vc_lrf_degree d);

/* One filter output: smoothed value, first and second time derivatives (the
 * second is 0 for a line fit). */
typedef struct {
    double x;
    double v;
    double a;
} vc_lrf_out;

/* Causal filter state. Plain struct so firmware can place it statically; only
 * vc_lrf_* functions touch its fields. */
typedef struct {
    int window;           /* samples in a full window, degree + 2 .. VC_LRF_MAX_WINDOW */
    int degree;           /* 1 or 2 */
    double h_s;           /* sample step */
    int count;            /* samples held, <= window */
    int head;             /* ring index of the next write */
    double buf[VC_LRF_MAX_WINDOW];
} vc_lrf;

/* Set up; VC_ERR_INPUT for a window outside [degree + 2, VC_LRF_MAX_WINDOW], a
 * degree other than 1 or 2, or h_s <= 0. err may be NULL. */
vc_status vc_lrf_init(vc_lrf *f, int window, vc_lrf_degree degree, double h_s, vc_error *err);
/* Forget the samples (keeps the settings). */
void vc_lrf_reset(vc_lrf *f);
/* Add one sample and return the fit at the newest sample. Until the window is
 * full the fit uses the samples held (a line from 2 samples, a parabola from 3;
 * one sample gives v = a = 0). Returns the number of samples used. O(window). */
int vc_lrf_push(vc_lrf *f, double x, vc_lrf_out *out);

/* Offline: fit over a sliding window of `window` samples of x[0..n-1] (step h_s)
 * centred on each sample, shifted inwards at the ends so that every fit has a full
 * window. Any of xs, v, a may be NULL. n >= window required. */
vc_status vc_lrf_centred(const double *x, int n, double h_s, int window, vc_lrf_degree degree,
                         double *xs, double *v, double *a, vc_error *err);

/* Expected lag of the causal filter on a constant-acceleration input: a line fit
 * over `window` samples estimates the velocity (window - 1) h / 2 in the past,
 * i.e. v_est = v(t) - acc * (window - 1) h / 2. Provided for tests and the firmware
 * documentation. */
double vc_lrf_line_lag_s(int window, double h_s);

/* White-noise gain: RMS velocity error per unit RMS position noise for the causal
 * fit of `degree` over `window` samples of step h_s (sqrt of the sum of squared
 * derivative weights), in 1/s. */
double vc_lrf_noise_gain_v(int window, vc_lrf_degree degree, double h_s);

/* Constant-acceleration Kalman filter, state (x, v, a), white-jerk process noise of
 * spectral density q (m^2/s^5) and position noise variance r (m^2); Bar-Shalom,
 * Li & Kirubarajan, Estimation with Applications to Tracking and Navigation (2001),
 * 6.2.3 (discrete Wiener process acceleration model). Fixed size, no allocation. */
typedef struct {
    double h_s, q, r;
    double s[3];          /* state estimate */
    double P[3][3];       /* covariance */
    int started;
} vc_lrf_kalman;

vc_status vc_lrf_kalman_init(vc_lrf_kalman *k, double h_s, double q, double r, vc_error *err);
/* Predict one step and update with measurement x; returns the new estimate. */
void vc_lrf_kalman_push(vc_lrf_kalman *k, double x, vc_lrf_out *out);

#endif
