/* study.h - the study engine behind `vcoil study` (docs/study.md): many-point
 * tolerance and design studies of a design (Monte-Carlo, Latin hypercube, full-factorial
 * grids), on threads and in shards, each point's FEM Kf, L and field and its transient
 * check; the point table (study.csv), its statistics (study.json) and plots, and the
 * merge of shard folders. Prints nothing. */
#ifndef VC_STUDY_H
#define VC_STUDY_H

#include <stddef.h>

#include <cjson/cJSON.h>

#include "core/design.h"
#include "core/error.h"

/* VC_STUDY_MAX_PROFILES: the design's optim.profiles a point checks (as the sizing's cap) */
enum {
    VC_STUDY_MAX_VARS = 16,
    VC_STUDY_MAX_LIST = 32,
    VC_STUDY_MAX_POINTS = 1000000,
    VC_STUDY_MAX_PROFILES = 8
};

typedef enum {
    VC_STUDY_NORMAL = 0,  /* normal(MEAN, SD) */
    VC_STUDY_UNIFORM = 1, /* uniform(A, B) */
    VC_STUDY_LIST = 2,    /* list(V1, V2, ...): each value equally likely */
    VC_STUDY_GRID = 3     /* A:B:N, N equally spaced values (full factorial) */
} vc_study_dist;

typedef struct {
    char key[128];          /* "section.name" */
    int index;              /* schema index */
    vc_study_dist dist;
    double a, b;            /* normal: mean, SD; uniform and grid: from, to (SI) */
    int n;                  /* list: values; grid: steps */
    double list[VC_STUDY_MAX_LIST];
} vc_study_var;

/* "KEY=normal(1.3 T, 0.013 T)" / "KEY=uniform(A,B)" / "KEY=list(a,b,..)" (grid 0) or
 * "KEY=A:B:N" (grid 1); values with the key's units. */
vc_status vc_study_parse_var(const char *spec, int grid, vc_study_var *v, vc_error *err);
/* A tolerance file: `KEY = normal(...)` lines ('#' comments, [sections] ignored);
 * appends to vars (*n in/out, at most max). */
vc_status vc_study_read_tolerances(const char *path, vc_study_var *vars, int *n, int max,
                                       vc_error *err);

/* The file a design's study.tolerances names: a path with a '/' (relative: to the
 * design's folder), else DATA/studies/NAME.ini. */
vc_status vc_study_tolerance_path(const vc_design *d, char *buf, size_t size, vc_error *err);

typedef void (*vc_study_progress_fn)(int done, int total, double elapsed_s, void *user);

typedef struct {
    int n_vars;
    vc_study_var var[VC_STUDY_MAX_VARS];
    int samples;        /* Monte-Carlo points (no grid variable) */
    int lhs;            /* 1: Latin hypercube of `samples` points over the random variables */
    unsigned long long seed;
    int jobs;           /* threads, >= 1 */
    int shard_k, shard_n; /* compute only points i = k (mod n); n 1: all */
    double stroke_m;    /* Kf at +-stroke (8 mm, as run's stroke) */
    const char *out;    /* the folder (created) */
    vc_study_progress_fn progress; /* may be NULL; called from worker threads, serialised */
    void *progress_user;
} vc_study_opts;
void vc_study_opts_default(vc_study_opts *o);

/* The per-point columns after the index and the variables (worst_check: the check
 * with the worst margin, 0..7 in vc_tran_check's order: voltage_peak, current_peak,
 * j_peak, j_rms, temperature_rise, force_rms_error, force_peak_error, latency). */
#define VC_STUDY_OUTPUTS(X)                                                            \
    X(B_gap_mean_T) X(Kf_N_per_A) X(Kf_end_N_per_A) X(L_H) X(R_ohm) X(mass_kg) X(pass)    \
    X(margin) X(worst_check) X(Kf_fit_N_per_A) X(force_err_nominal) X(force_err_calibrated) X(mesh_reused)

typedef struct vc_study_result_s {
    int n_points, n_cols, n_vars;
    char names[VC_STUDY_MAX_VARS + 16][128]; /* column names */
    double *rows;       /* n_points x n_cols, point order (a shard: its points only) */
    int n_rows;
    int complete;       /* every point (not a shard) */
    double elapsed_s;
    int solves, reused; /* FEM solves, of which on a reused mesh */
    cJSON *summary;     /* complete runs: the statistics (what study.json holds) */
    char meta[256];     /* the CSV's first line */
} vc_study_result;

/* Run (or a shard of) a study of df's design, in memory; writes out/study.csv and,
 * complete, out/study.json, out/study_hist.png and out/study_tornado.png. */
vc_status vc_study_run(const vc_design_file *df, const vc_study_opts *o, vc_study_result *r,
                       vc_error *err);
/* Join shard folders into out: the files a single run writes, byte for byte. */
vc_status vc_study_merge(const char *const *dirs, int n_dirs, const char *out,
                             vc_study_result *r, vc_error *err);
void vc_study_free(vc_study_result *r);

#endif
