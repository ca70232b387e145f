/* fit_int.h - internals shared by the fit files: the linear least-squares engine,
 * intervals, result assembly. Not part of the public API (fit.h). */
#ifndef VC_FIT_INT_H
#define VC_FIT_INT_H

#include "fit/fit.h"

enum { FIT_MAXP = VC_FIT_MAX_ORDER + 2, FIT_MAX_OUT = VC_FIT_MAX_OUTLIERS_SHOWN };

/* A linear fit y = X c on the rows marked used. cov = s^2 (X'X)^-1 (classical) unless
 * a caller replaces it (HAC). */
typedef struct {
    int p, n_used;
    double coef[FIT_MAXP];
    double cov[FIT_MAXP * FIT_MAXP];
    double ssr, sst, r2, s, dof;
    double cond;                 /* condition number of X with unit-norm columns */
    /* the outlier screening of a robust call (kept by later plain calls on its rows) */
    int screened;                /* 1: a robust call screened the rows */
    double scale_robust;         /* 1.4826 MAD of the M-estimate's residuals */
    double crit;                 /* rejection limit in prediction standard deviations */
    double alpha;                /* the family-wise chance crit stands for */
    int n_out;                   /* rows rejected (the first FIT_MAX_OUT kept below) */
    int out_row[FIT_MAX_OUT];
    double out_resid[FIT_MAX_OUT], out_score[FIT_MAX_OUT];
} linfit;

/* X is row-major n x p. used[j] on input: 1 for candidate rows; on output 1 for the
 * rows kept. robust: the outlier screening of fit_core.c (a bisquare M-estimate,
 * candidates beyond 2.5 robust sigmas of its residuals, each rejected only when the
 * fit of the other rows predicts it worse than the Bonferroni t limit), then
 * ordinary least squares on the rest gives the estimate and its classical covariance.
 * VC_ERR_INPUT when fewer than p + 2 rows remain or the columns are dependent. */
vc_status fit_linear(const double *X, const double *y, int n, int p, int robust,
                     const vc_fit_options *o, int *used, linfit *lf, vc_error *err);
/* Condition number of X (n x p, row-major) after scaling columns to unit norm. */
double fit_cond(const double *X, int n, int p);
/* Two-sided t quantile for the confidence level and dof. */
double fit_tq(double confidence, double dof);

double fit_at(const vc_fit_data *d, int k, int j);
int fit_line(const vc_fit_data *d, int j);
/* Allocate a result with plot arrays of n rows (yfit2 only if with_fit2). */
vc_fit_result *fit_result_new(vc_fit_kind k, int n, int with_fit2);
/* Append a parameter with value, standard error and t quantile. */
void fit_add_param(vc_fit_result *r, const char *name, const char *unit, double v, double se,
                   double tq);
/* Record the statistics of lf, the used flags and the outlier lines (rows with
 * used == 0). */
vc_status fit_finish(vc_fit_result *r, const vc_fit_data *d, const linfit *lf, const int *used,
                     vc_error *err);
/* Range of column k and its mean (any pointer may be NULL). */
void fit_range(const vc_fit_data *d, int k, double *lo, double *hi, double *mean);
/* Number of distinct values in v[0..n-1] (tmp: n doubles of scratch). */
int fit_distinct(const double *v, int n, double *tmp);

vc_status fit_kf_r(vc_fit_kind k, const vc_fit_data *d, const vc_fit_options *o,
                   vc_fit_result **out, vc_error *err);
vc_status fit_step_l(const vc_fit_data *d, const vc_fit_options *o, vc_fit_result **out,
                     vc_error *err);
vc_status fit_dynamic(const vc_fit_data *d, const vc_fit_options *o, vc_fit_result **out,
                      vc_error *err);
vc_status fit_kfx(const vc_fit_data *d, const vc_fit_options *o, vc_fit_result **out,
                  vc_error *err);
vc_status fit_hall(const vc_fit_data *d, const vc_fit_options *o, vc_fit_result **out,
                   vc_error *err);

#endif
