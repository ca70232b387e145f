/* proftool.h - the profile tools' engines (`vcoil profile gen`, `regulate`, `check`; the
 * app layer renders their results): a built-in force profile from the reduced actions
 * (profiles/action.h) written as CSV with its contact intervals and figures, the PZM's
 * pawl-stop regulation sweep (seed 001 4.2.1), and the check of profile files: the
 * summary, integral F_act^2 dt of paper eq. 8, E_j = R/Kf^2 int F_act^2 dt and the
 * paper's Table 1 beside it (docs/profiles.md). Writes the files its options name,
 * prints nothing. */
#ifndef VC_PROFTOOL_H
#define VC_PROFTOOL_H

#include "core/error.h"
#include "profiles/action.h"
#include "profiles/profiles.h"

/* The paper's actuator (paper Tables 1-2) and its 70 g coil. */
#define VC_PROFTOOL_PAPER_R_OHM 10.78
#define VC_PROFTOOL_PAPER_KF_N_PER_A 32.7
#define VC_PROFTOOL_PAPER_M_COIL_KG 0.070

/* ---- gen ---- */

typedef struct {
    vc_profile_kind kind;
    vc_gen_opts go;
    const char *action;     /* action model file; NULL: DATA/actions/grand.ini if present,
                               else the built-in copy of it */
    const char *data_dir;   /* the shipped data directory DATA (NULL: "data") */
    const char *out, *plot; /* the CSV to write; the plot (NULL: none) */
    const char *events;     /* the contact intervals' CSV (NULL: none); with plot, the
                               plot is the time-event diagram */
} vc_proftool_gen_opts;

typedef struct {
    vc_profile_kind kind;
    vc_touch touch;         /* custom: the touch */
    const char *out;
    vc_action_params ap;
    vc_action_result *r;    /* r->profile: the profile written */
    vc_profile_summary s;   /* with the paper's 70 g coil */
    int have_weights;       /* static-dip: the key-front down- and up-weights */
    double down_kg, up_kg;
} vc_proftool_gen_result;

vc_status vc_proftool_gen(const vc_proftool_gen_opts *o, vc_proftool_gen_result *r, vc_error *err);
void vc_proftool_gen_free(vc_proftool_gen_result *r);

/* ---- regulate: the PZM's pawl-stop sweep (seed 001 4.2.1) under a falling mass ---- */

enum { VC_PROFTOOL_REGULATE_N = 34 };
typedef struct {
    const char *action;     /* a pzm action file; NULL: the built-in PZM */
    double mass_kg;         /* 0: 0.4 */
} vc_proftool_regulate_opts;
typedef struct {
    double mass_kg;
    vc_pzm_regulation_row rows[VC_PROFTOOL_REGULATE_N]; /* stops -1.40 to +0.25 mm, 0.05 mm apart */
    int n_works;
    double lo_m, hi_m;      /* the working range */
    double slope;           /* escapement height per stop shift over it (least squares) */
} vc_proftool_regulate_result;
vc_status vc_proftool_regulate(const vc_proftool_regulate_opts *o, vc_proftool_regulate_result *r,
                               vc_error *err);

/* ---- check ---- */

enum { VC_PROFTOOL_MAX_FILES = 8 };

/* The paper's actuator (Tables 1-2) against a profile, and its Table 1 column. */
typedef struct {
    const char *name;      /* Table 1 column, NULL when the file is neither */
    double E_j_J, P_j_W;   /* Table 1 */
    double sq_N2s;         /* integral F_act^2 dt with the paper's 70 g coil */
    double ej_J;           /* E_j of this profile with the paper's actuator */
} vc_proftool_paper_cmp;

typedef struct {
    const char *files[VC_PROFTOOL_MAX_FILES];
    int n;
    double m_coil_kg, g_m_per_s2; /* of eq. 8 */
    int have_ej;                  /* E_j = R/Kf^2 int F_act^2 dt with these: */
    double R_ohm, Kf_N_per_A;
    const char *ej_source;        /* where R and Kf come from, for the text */
    int window;                   /* derivative window in samples (0: default) */
    const char *plot;             /* NULL: none */
} vc_proftool_check_opts;

/* m_coil the paper's 70 g, g 9.80665, no E_j. */
void vc_proftool_check_opts_default(vc_proftool_check_opts *o);
/* The paper's actuator (Tables 1-2: R 10.78 ohm, Kf 32.7 N/A). */
void vc_proftool_paper_actuator(double *R_ohm, double *Kf_N_per_A);

typedef struct {
    int n;
    vc_profile *p[VC_PROFTOOL_MAX_FILES];
    vc_profile_summary s[VC_PROFTOOL_MAX_FILES];
    vc_proftool_paper_cmp pc[VC_PROFTOOL_MAX_FILES];
    double E_j_J[VC_PROFTOOL_MAX_FILES]; /* have_ej: at R and Kf */
} vc_proftool_check_result;

/* Loads and summarises every file (all of them before an overflow fails, exit 3, the
 * file named), then the plot. */
vc_status vc_proftool_check(const vc_proftool_check_opts *o, vc_proftool_check_result *r,
                            vc_error *err);
void vc_proftool_check_free(vc_proftool_check_result *r);

/* The first figure of a profile's summary (and E_j, with have_ej) that is not finite,
 * named, with why: 1 and *why filled, else 0. */
int vc_proftool_nonfinite(const vc_profile_summary *s, int have_ej, double R, double Kf, double ej,
                          char *why, size_t size);

#endif
