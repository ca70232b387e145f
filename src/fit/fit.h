/* fit.h - bench fits of a built actuator (paper 3.1, Table 2, Figs. 6, 7, 15, 16):
 * Kf, R, L, joint (R, L, Kf), Kf(x) and the Hall-pair calibration, each with 95 %
 * intervals, outlier handling, and the write-back of fitted values into a design.
 *
 * Every fit reads a record (columns borrowed from a vc_csv or from arrays), checks
 * that it has enough points and that the regressors are excited, and fills a
 * vc_fit_result: parameters with standard errors and t intervals, residual RMS,
 * R^2, points used, outliers rejected (with their source lines), and the series a
 * plot of data, fit and residuals needs. The library never prints: warnings (a
 * poorly conditioned dynamic record) go to the options' logger and to flags. */
#ifndef VC_FIT_FIT_H
#define VC_FIT_FIT_H

#include "core/csv.h"
#include "core/error.h"

typedef enum {
    VC_FIT_KF = 0,   /* i_A,F_N            F = Kf i + F0 (robust) */
    VC_FIT_R,        /* i_A,V_V [T_degC]   V = R i + V0 (robust), R at 20 degC with T */
    VC_FIT_L,        /* t_s,V_V,i_A        blocked-coil step, i = (V/R)(1 - exp(-(t-t0)R/L)) */
    VC_FIT_DYNAMIC,  /* t_s,V_V,i_A,x_m    V = R i + L di/dt + Kf dx/dt (eq. 4) */
    VC_FIT_KFX,      /* x_m,i_A,F_N        F = i Kf(x) [+ F0], Kf(x) polynomial (BIC order) */
    VC_FIT_HALL,     /* x_m,U_front_V,U_rear_V  x = k (U_f^2 - U_r^2) + x0 (eq. 2) */
    VC_FIT_KIND_COUNT_
} vc_fit_kind;
const char *vc_fit_kind_str(vc_fit_kind k);
/* Kind by name ("kf"), -1 when unknown. */
int vc_fit_kind_parse(const char *name);
/* Required column names of a kind, NULL-terminated, in vc_fit_data.col order. */
const char *const *vc_fit_columns(vc_fit_kind k);

enum { VC_FIT_MAX_PARAMS = 10, VC_FIT_MAX_ORDER = 8, VC_FIT_MAX_OUTLIERS_SHOWN = 16 };

typedef struct {
    double confidence;   /* interval level, 0.95 */
    int robust;          /* 1: bisquare detection of outliers (kf, r, kfx, hall) */
    double tune;         /* bisquare tuning constant, 4.685 (95 % Gaussian efficiency) */
    double outlier_alpha; /* chance that a record of good Gaussian points loses one, 0.001 */
    int max_iter;        /* cap of the robust and the nonlinear iterations, 200 */
    double alpha_per_K;  /* r: temperature coefficient of the wire, copper 0.00393 */
    double t_ref_K;      /* r: reference temperature, 293.15 K */
    int filter_window;   /* dynamic: regression-filter window in samples (odd), 0: ~1 ms */
    double cond_warn;    /* dynamic: warn above this condition number, 30 */
    int kfx_max_order;   /* kfx: highest polynomial order tried, 6 */
    double kfx_limit;    /* kfx: stroke limit where Kf falls to this fraction of the centre, 0.82 */
    int hall_order;      /* hall: order of the higher-order map, 0: BIC over 2..5 */
    vc_log_fn log;       /* warnings (may be NULL) */
    void *log_user;
} vc_fit_options;
void vc_fit_options_default(vc_fit_options *o);

/* A record: column k holds col[k][j * stride], j = 0..n-1 (borrowed). line[j] is
 * the source line of row j (NULL: rows are numbered from header_line + 1). temp
 * (fit r only, may be NULL) is the coil temperature in kelvin. */
typedef struct {
    const char *file;
    int header_line;
    int n;
    int stride;
    const double *col[4];
    const double *temp;
    const int *line;
} vc_fit_data;

/* Borrow the kind's columns from a CSV (order free, extra columns allowed); for
 * r an optional `T_degC` column becomes temp via tbuf (n values, caller frees). */
vc_status vc_fit_data_from_csv(vc_fit_kind k, const vc_csv *c, vc_fit_data *d, double **tbuf,
                               vc_error *err);

/* Reading a bench record as instruments write it (docs/fit.md, "Bench files"). */
typedef struct {
    char sep;              /* ',', ';' or '\t'; 0: detected from the header */
    const char *columns;   /* "i_A=Current,F_N=Force" (NULL: none); a key with another
                            * unit ("i_mA=Current") or a name with one in brackets
                            * ("Current (mA)") scales the column */
    int header_row;        /* the header's line (1-based); 0: found after any metadata */
} vc_fit_record_opts;
/* Read `path` leniently (core/csv vc_csv_opts) and return a table with exactly the
 * kind's columns under their canonical names, in canonical units (optional ones,
 * T_degC for r, when found), source lines kept. A record without a column names
 * the columns the kind needs and the ones the header has. o may be NULL. */
vc_status vc_fit_record_read(vc_fit_kind k, const char *path, const vc_fit_record_opts *o,
                             vc_csv **out, vc_error *err);
/* The same from text in memory (NULL: read path); path names it in messages. */
vc_status vc_fit_record_parse(vc_fit_kind k, const char *text, const char *path,
                              const vc_fit_record_opts *o, vc_csv **out, vc_error *err);

/* One fitted quantity. name and unit form the JSON key (`Kf` + `N_per_A`). */
typedef struct {
    char name[16];
    char unit[16];
    double value, se, lo, hi;
} vc_fit_param;

typedef struct {
    vc_fit_kind kind;
    int n_rows;            /* rows in the record */
    int n_points;          /* rows used in the final fit */
    int n_outliers;        /* rows rejected as outliers */
    int *outlier_line;     /* their source lines (n_outliers) */
    /* why (robust linear kinds): each outlier's residual from the fit of the kept
     * rows (resid_unit) and that residual in prediction standard deviations, for
     * the first VC_FIT_MAX_OUTLIERS_SHOWN; the limit it exceeded; the robust scale */
    int n_outliers_shown;
    double outlier_resid[VC_FIT_MAX_OUTLIERS_SHOWN], outlier_score[VC_FIT_MAX_OUTLIERS_SHOWN];
    int outlier_shown_line[VC_FIT_MAX_OUTLIERS_SHOWN];
    int screened;          /* 1: the rows were screened for outliers */
    double outlier_crit;   /* the limit, in prediction standard deviations */
    double outlier_alpha;  /* the family-wise chance it stands for */
    double scale_robust;   /* 1.4826 MAD of the robust fit's residuals (resid_unit) */
    double r2;             /* coefficient of determination of the final fit */
    double rms;            /* residual RMS, in resid_unit */
    double dof;            /* residual degrees of freedom */
    char resid_unit[16];
    int n_params;
    vc_fit_param param[VC_FIT_MAX_PARAMS];
    struct { int have_temp; double t_mean_K; } r;
    struct { double v_step_V, tau_s; int iterations; } l;
    struct {
        int window;              /* regression-filter window (samples) */
        double cond;             /* condition number of [E[i], D[i], D[x]], unit-norm columns */
        int ill_conditioned;     /* cond > cond_warn */
        double sigma_i_A, sigma_x_m; /* white-noise levels estimated from the record */
        double noise_ratio;      /* residual RMS / what that noise explains (about 1) */
    } dyn;
    struct {
        int order, order_max, offset_fitted; /* chosen and highest order tried */
        double coef[VC_FIT_MAX_ORDER + 1];   /* Kf(x) = sum coef[j] (x - x_mid)^j */
        double x_mid, bic[VC_FIT_MAX_ORDER + 1];
        double x_min, x_max, x_center, i_mean_A;
        double limit;                         /* fraction of the centre value */
        int limit_lo_found, limit_hi_found;   /* 0: beyond the measured stroke */
        double x_limit_lo, x_limit_hi;
    } kfx;
    struct {
        double range_m;             /* x_max - x_min of the reference */
        double max_dev_pct;         /* linear map, % of range */
        int order;                  /* higher-order map x = sum coef[j] s^j */
        double coef[VC_FIT_MAX_ORDER + 1];
        double max_dev_hi_pct;      /* higher-order map, % of range */
    } hall;
    /* Plot series, n_rows each in row order: abscissa, observation, fit (fit2: the
     * hall higher-order map, else NULL), 1 for rows used. */
    double *x, *y, *yfit, *yfit2;
    int *used;
    const char *xlabel, *ylabel;
} vc_fit_result;

/* Run a fit. *out owned by the caller (vc_fit_result_free). VC_ERR_INPUT (with the
 * file and line) for too few points or a regressor that is not excited;
 * VC_ERR_NUMERIC for a fit that did not converge within max_iter. */
vc_status vc_fit_run(vc_fit_kind k, const vc_fit_data *d, const vc_fit_options *o,
                     vc_fit_result **out, vc_error *err);
void vc_fit_result_free(vc_fit_result **r);
/* Parameter by name, NULL if absent. */
const vc_fit_param *vc_fit_param_get(const vc_fit_result *r, const char *name);
/* kfx: the fitted Kf at position x (N/A). */
double vc_fit_kfx_eval(const vc_fit_result *r, double x_m);

/* Kf from force (fit kf) against Kf from back-EMF (fit dynamic): 1 N/A = 1 V s/m. */
typedef struct {
    double diff, diff_se, lo, hi;   /* force minus back-EMF, N/A, with its interval */
    double rel_diff;                /* diff / mean of the two */
    double z, p_value;              /* two-sided test of equality (normal) */
    int agree;                      /* p_value >= 1 - confidence */
} vc_fit_comparison;
void vc_fit_compare(const vc_fit_param *force, const vc_fit_param *emf, double confidence,
                    vc_fit_comparison *out);

/* Write-back: the design keys a fit sets, each measured value twice: plant.* (the
 * real actuator the transient check simulates) and control.* (what the controller
 * and the firmware header use). Fills up to VC_FIT_MAX_DESIGN_KEYS "section.key"
 * names and values (SI) and returns their count (0: none). */
enum { VC_FIT_MAX_DESIGN_KEYS = 6 };
int vc_fit_design_keys(const vc_fit_result *r, const char *keys[VC_FIT_MAX_DESIGN_KEYS],
                       double values[VC_FIT_MAX_DESIGN_KEYS]);
/* Return a malloc'd copy of INI text with each key set to its value (replaced in
 * place, or added to its section, which is created at the end when missing);
 * every other line and comment is kept. note becomes the changed lines' comment. */
char *vc_fit_update_ini(const char *text, int n, const char *const *keys,
                        const double *values, const char *note);
/* The value text and inline comment of "section.key" in INI text (the first
 * assignment; the design reader refuses duplicates). 1 when found, else 0. */
int vc_fit_ini_lookup(const char *text, const char *key, char *value, int vsize, char *note,
                      int nsize);
/* `dir/name.ini` -> `dir/name.fitted.ini` into buf; a `.fitted.ini` copy names
 * itself (it is updated in place, so kf, r and l records combine into one copy). */
void vc_fit_update_path(const char *design, char *buf, int size);

/* What `fit --update` wrote (fit_writeback.c). */
typedef struct {
    char fitted[1100];     /* the .fitted.ini written */
    int merged;            /* 1: merged into an existing .fitted.ini */
    int n_keys;            /* the design keys it set */
    const char *keys[VC_FIT_MAX_DESIGN_KEYS];
    double values[VC_FIT_MAX_DESIGN_KEYS];
    int n_replaced;        /* keys that held a value before, with it and its source */
    char replaced[VC_FIT_MAX_DESIGN_KEYS][400];
    char kfx_table[1100];  /* kfx: the Kf(x) table written, plant.kfx names it */
} vc_fit_writeback;
/* Write r's design keys into design's fitted copy (vc_fit_update_path; merged into it
 * when it exists), under an exclusive flock on its folder (the file is replaced by
 * rename, so a lock on it would go with the old inode); csv: the record, named in each
 * key's comment with date_stamp (NULL: now, UTC, ISO 8601) and the confidence
 * interval; kfx: the fitted Kf(x) on 33 points over the measured stroke beside it,
 * named by plant.kfx. The updated text must load as a design before it is written
 * (atomically; the design itself is an input and is never replaced). */
vc_status vc_fit_write_update(const char *design, const char *csv, const char *date_stamp,
                              double confidence, const vc_fit_result *r, vc_fit_writeback *wb,
                              vc_error *err);
/* A parameter in the unit a bench user reads (N/A, mH, mm, us, mm/V^2, % for a ratio):
 * value * scale in unit. */
void vc_fit_param_display(const vc_fit_param *p, double *scale, const char **unit);

/* The fit's figure into png (PLplot): the record, the fit and the outliers above, the
 * residuals of the points used below (hall: both maps' deviations in % of range;
 * milli-units when small, so the unit is in the label), titled with the kind and path. */
vc_status vc_fit_plot(const char *png, const char *path, const vc_fit_result *r, vc_error *err);

#endif
