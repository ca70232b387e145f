/* app.h - the application layer: one function per vcoil command that takes an
 * in-memory design and an options struct and returns a result struct, and for each
 * result `render_text` (the human summary, on a caller's FILE) and `render_json` (the
 * document `--json` prints). The CLI parses, calls, renders; `vcoil run` is a table of
 * these calls. Nothing here parses argv or exits; files named in the options (plots,
 * tables) are written by the call that computes them. */
#ifndef VC_APP_H
#define VC_APP_H

#include <stddef.h>
#include <stdio.h>

#include <cjson/cJSON.h>

#include "actuator/actuator.h"
#include "control/control.h"
#include "core/design.h"
#include "core/error.h"
#include "device/device.h"
#include "fem/fem.h"
#include "mesh/mesh.h"
#include "profiles/profiles.h"

/* ---- shared ---- */

/* Add a number that must be finite (NaN/Inf become null). */
void vc_app_json_num(cJSON *obj, const char *key, double v);
/* A double (or, with is_int, int) member of a result struct under a JSON key, times
 * scale when scale != 0. */
typedef struct {
    const char *key;
    size_t offset;
    double scale;
    int is_int;
} vc_app_json_field;
/* A double member under its own name. */
#define VC_APP_JSON_MEMBER(type, member) {#member, offsetof(type, member), 0.0, 0}
/* Adds the n fields of the struct at base, in table order, as vc_app_json_num does. */
void vc_app_json_fields(cJSON *obj, const void *base, const vc_app_json_field *f, size_t n);

/* A profile from a CSV path or a built-in kind name (soft, double-blow, ...):
 * vc_device_get_profile (device.h). What a kind does not support is refused from the
 * device layer's one table (vc_device_supports). */
vc_status vc_app_get_profile(const char *spec, const char *action, vc_profile **out, vc_error *err);

/* A text renderer's figure: v in fmt (one double conversion, "%10.4f") when finite,
 * else the word `none` at fmt's width. No text output prints inf or nan as a number:
 * a result that is not finite is an error (exit 3) or, where a figure is undefined
 * (Kf at 0 A), says so. */
const char *vc_app_fmt(char *buf, size_t size, const char *fmt, double v, const char *none);

/* The design -> mesh/FEM mapping is the flat device's (device/device.h
 * vc_device_mesh_geom, vc_device_mesh_opts, vc_device_fem_inputs): the commands call it. */

/* The round kind's geometry guard, the device's (vc_device_round_geom_check), under the
 * name the round sizing and the round stroke call. */
vc_status vc_app_round_geom_check(const vc_design *d, vc_error *err);

/* Set numeric design key `index` (schema index) to v_si in memory, as `--set KEY=v`
 * would (set_index: its position among the overrides, for messages), then check the
 * design's cross-key rules. */
vc_status vc_app_design_set_value(vc_design_file *df, int index, double v_si, int set_index,
                                  vc_error *err);

/* A sweep of a numeric design key: `steps` values equally spaced from..to (SI;
 * integer keys rounded). */
typedef struct {
    char key[128];       /* "section.name" */
    const char *name;    /* the part after the dot, inside key */
    int index;           /* schema index */
    int is_int;
    double from, to;     /* SI */
    int steps;           /* 1..1000 */
    const char *unit;    /* display unit of the key ("" for pure numbers) */
    double unit_scale, unit_offset;
} vc_app_sweep;

/* The i-th value, SI. */
double vc_app_sweep_value(const vc_app_sweep *sw, int i);
/* An SI value in the key's display unit. */
double vc_app_sweep_display(const vc_app_sweep *sw, double v_si);

/* ---- design show / schema ---- */

/* The effective design: every key's value, unit and origin (path:line, --set #N,
 * default). */
void vc_app_design_render_text(FILE *fp, const char *path, const vc_design_file *df);
cJSON *vc_app_design_render_json(const char *path, const vc_design_file *df);
/* Every key with its unit, default, range and meaning; markdown: a table. */
void vc_app_schema_render_text(FILE *fp, int markdown);
cJSON *vc_app_schema_render_json(void);

/* ---- model (paper 2.5) ---- */

typedef struct {
    int have_current;
    double current_A; /* also the densities and force at this current */
} vc_app_model_opts;

typedef struct {
    vc_actuator_params p;
    vc_actuator a;
    double h_b_m, l_b_m;
    int have_current;
    double current_A, j_bundle_A_per_m2, j_wire_A_per_m2;
    /* a round design (docs/round.md, "Presizing"): the winding and, where it covers the
     * magnet, the disc circuit's Bl (no analytic L for round: `vcoil fem` gives Le) */
    int round, have_circuit;
    vc_actuator_round w;
    vc_actuator_round_circuit c;
    char circuit_note[200];   /* !have_circuit: why the disc circuit does not cover it */
    double i_design_A;
} vc_app_model_result;

vc_status vc_app_model(const vc_design *d, const vc_app_model_opts *o, vc_app_model_result *r,
                       vc_error *err);
void vc_app_model_render_text(FILE *fp, const char *design, const vc_app_model_result *r);
cJSON *vc_app_model_render_json(const vc_app_model_result *r);

/* ---- profile gen / check ---- */

#include "profiles/action.h"

typedef struct {
    vc_profile_kind kind;
    vc_gen_opts go;
    const char *action;     /* action model file; NULL: DATA/actions/grand.ini if present,
                               else the built-in copy of it */
    const char *data_dir;   /* the shipped data directory DATA (NULL: "data") */
    const char *out, *plot; /* the CSV to write; the plot (NULL: none) */
    const char *events;     /* the contact intervals' CSV (NULL: none); with plot, the
                               plot is the time-event diagram */
} vc_app_profile_gen_opts;

typedef struct {
    vc_profile_kind kind;
    vc_touch touch;         /* custom: the touch */
    const char *out;
    vc_action_params ap;
    vc_action_result *r;    /* r->profile: the profile written */
    vc_profile_summary s;   /* with the paper's 70 g coil */
    int have_weights;       /* static-dip: the key-front down- and up-weights */
    double down_kg, up_kg;
} vc_app_profile_gen_result;

vc_status vc_app_profile_gen(const vc_app_profile_gen_opts *o, vc_app_profile_gen_result *r,
                             vc_error *err);
void vc_app_profile_gen_render_text(FILE *fp, const vc_app_profile_gen_result *r);
cJSON *vc_app_profile_gen_render_json(const vc_app_profile_gen_result *r);
void vc_app_profile_gen_free(vc_app_profile_gen_result *r);

/* profile regulate: the PZM's pawl-stop sweep (seed 001 4.2.1) under a falling mass. */
enum { VC_APP_REGULATE_N = 34 };
typedef struct {
    const char *action;     /* a pzm action file; NULL: the built-in PZM */
    double mass_kg;         /* 0: 0.4 */
} vc_app_profile_regulate_opts;
typedef struct {
    double mass_kg;
    vc_pzm_regulation_row rows[VC_APP_REGULATE_N]; /* stops -1.40 to +0.25 mm, 0.05 mm apart */
    int n_works;
    double lo_m, hi_m;      /* the working range */
    double slope;           /* escapement height per stop shift over it (least squares) */
} vc_app_profile_regulate_result;
vc_status vc_app_profile_regulate(const vc_app_profile_regulate_opts *o,
                                  vc_app_profile_regulate_result *r, vc_error *err);
void vc_app_profile_regulate_render_text(FILE *fp, const vc_app_profile_regulate_result *r);
cJSON *vc_app_profile_regulate_render_json(const vc_app_profile_regulate_result *r);

enum { VC_APP_PROFILE_MAX_FILES = 8 };

/* The paper's actuator (Tables 1-2) against a profile, and its Table 1 column. */
typedef struct {
    const char *name;      /* Table 1 column, NULL when the file is neither */
    double E_j_J, P_j_W;   /* Table 1 */
    double sq_N2s;         /* integral F_act^2 dt with the paper's 70 g coil */
    double ej_J;           /* E_j of this profile with the paper's actuator */
} vc_app_paper_cmp;

typedef struct {
    const char *files[VC_APP_PROFILE_MAX_FILES];
    int n;
    double m_coil_kg, g_m_per_s2; /* of eq. 8 */
    int have_ej;                  /* E_j = R/Kf^2 int F_act^2 dt with these: */
    double R_ohm, Kf_N_per_A;
    const char *ej_source;        /* where R and Kf come from, for the text */
    int window;                   /* derivative window in samples (0: default) */
    const char *plot;             /* NULL: none */
} vc_app_profile_check_opts;

/* m_coil the paper's 70 g, g 9.80665, no E_j. */
void vc_app_profile_check_opts_default(vc_app_profile_check_opts *o);
/* The paper's actuator (Tables 1-2: R 10.78 ohm, Kf 32.7 N/A). */
void vc_app_paper_actuator(double *R_ohm, double *Kf_N_per_A);

typedef struct {
    int n;
    vc_profile *p[VC_APP_PROFILE_MAX_FILES];
    vc_profile_summary s[VC_APP_PROFILE_MAX_FILES];
    vc_app_paper_cmp pc[VC_APP_PROFILE_MAX_FILES];
    double E_j_J[VC_APP_PROFILE_MAX_FILES]; /* have_ej: at R and Kf */
} vc_app_profile_check_result;

vc_status vc_app_profile_check(const vc_app_profile_check_opts *o, vc_app_profile_check_result *r,
                               vc_error *err);
void vc_app_profile_check_render_text(FILE *fp, const vc_app_profile_check_opts *o,
                                      const vc_app_profile_check_result *r);
/* One object, or an array for several files. */
cJSON *vc_app_profile_check_render_json(const vc_app_profile_check_opts *o,
                                        const vc_app_profile_check_result *r);
void vc_app_profile_check_free(vc_app_profile_check_result *r);

/* ---- mesh: the cross-section mesh ---- */

typedef struct {
    const char *out, *vtk; /* Gmsh file to write; VTK too (NULL: none) */
    int symmetry;          /* vc_symmetry, -1: fem.symmetry */
    double position_m;     /* coil displacement from rest along +y (the mesh's position is
                              it + coil.rest_offset, from the field's centre) */
} vc_app_mesh_opts;

typedef struct {
    vc_mesh_geom g;
    vc_pslg *pslg;
    vc_mesh *m;
} vc_app_mesh_result;

/* design: the design's path, which the mesh may not overwrite. */
vc_status vc_app_mesh(const vc_design *d, const char *design, const vc_app_mesh_opts *o,
                      vc_app_mesh_result *r, vc_error *err);
void vc_app_mesh_render_text(FILE *fp, const char *design, const vc_app_mesh_opts *o,
                             const vc_app_mesh_result *r);
cJSON *vc_app_mesh_render_json(const vc_app_mesh_result *r);
void vc_app_mesh_free(vc_app_mesh_result *r);

/* ---- fem: one magnetostatic solve (paper 2.5.2) ---- */

typedef struct {
    int symmetry;       /* vc_symmetry, -1: fem.symmetry */
    double current_A;   /* through the coil's turns */
    int current_design; /* 1: the current at coil.j_design instead */
    double position_m;  /* the coil's displacement from rest, positive as the key goes down
                           (the profiles' x_m); it sits at position_m + coil.rest_offset from
                           the field's centre (device.h vc_device_rest_offset) */
    const char *vtk, *plot; /* files to write, NULL: none */
    vc_log_fn log;      /* progress (may be NULL) */
    void *log_user;
    int keep_act;       /* 1: the result keeps the solve's actuator (r->act, the caller's) */
} vc_app_fem_opts;

void vc_app_fem_opts_default(vc_app_fem_opts *o);
/* The solver's inputs `vcoil fem` solves for d with o (the analytic model p, a at the
 * design, the geometry through the device's mapping, the current; iron holds the B-H
 * path in points to): for the sweep's ideal-iron solve (app_fem_sweep.c). */
vc_status vc_app_fem_solver_inputs(const vc_design *d, const vc_app_fem_opts *o, vc_actuator_params *p,
                                   vc_actuator *a, vc_fem_actuator_in *in, char *iron, size_t iron_size,
                                   vc_error *err);

typedef struct {
    vc_actuator_params p;
    vc_actuator a;              /* the analytic model at the design */
    vc_fem_actuator_in in;      /* the solver's inputs (in.iron_path NULL afterwards) */
    vc_fem_actuator_out out;
    double B_row_T;             /* n_keys > 1: the endless-row circuit's gap field */
    double magnet_T_K;          /* magnet.temperature (Br and the knee taken there) */
    double hcj_A_per_m;         /* the knee HcJ at magnet_T_K; 0: magnet.hcj none */
    double position_m;          /* the solve's coil position from rest (opts.position_m) */
    double rest_offset_m;       /* the rest position from the field's centre: the coil is at
                                   position_m + rest_offset_m from it (in.geom.position) */
    vc_fem_actuator *act;       /* opts.keep_act: the solve's mesh and engines (the caller
                                   frees it, or a device takes it: vc_device_opts) */
} vc_app_fem_result;

vc_status vc_app_fem(const vc_design *d, const vc_app_fem_opts *o, vc_app_fem_result *r,
                     vc_error *err);
void vc_app_fem_render_text(FILE *fp, const char *design, const vc_app_fem_result *r);
cJSON *vc_app_fem_render_json(const vc_app_fem_result *r);

/* ---- Klippel's displacement limits (app_klippel.c): X_Bl (Bl down to 82 % of its
 * value at sample i0), X_L (Le changed by 10 % from it; le may be NULL: NAN), the
 * symmetry point of Bl(x) at the sweep's largest excursion; NAN: not reached ---- */
typedef struct {
    double X_Bl_lo_m, X_Bl_hi_m, X_L_lo_m, X_L_hi_m, x_sym_m;
} vc_app_klippel;
void vc_app_klippel_limits(const double *x, const double *bl, const double *le, int n, int i0,
                           vc_app_klippel *k);
/* (1/2) i^2 dL/dx at every sample (centred differences, one-sided at the ends). */
void vc_app_reluctance_force(const double *x, const double *L, const double *i_A, int n,
                             double *F);

/* ---- fem --stroke: Kf over the stroke (paper Fig. 16) ---- */

enum { VC_APP_STROKE_MAX = 200 };

typedef struct {
    vc_app_fem_opts fem; /* symmetry -1: half; current 0: the design current */
    double x_from_m, x_to_m;
    int steps;           /* 2..VC_APP_STROKE_MAX */
    const char *csv, *plot;
    int zero_current;    /* 1: current 0 means 0 A (the cogging force; Kf NaN) */
    int jobs;            /* threads for the positions (0: every online core); the
                            results are the same bits for any number */
    int remesh;          /* 1: the previous method, every position meshed and solved cold
                            with every figure (benchmarks; docs/fem.md "Stroke sweeps") */
} vc_app_stroke_opts;

typedef struct {
    int n;
    double x_m[VC_APP_STROKE_MAX], i_A[VC_APP_STROKE_MAX], F_N[VC_APP_STROKE_MAX];
    double F_stress_N[VC_APP_STROKE_MAX], Kf_N_per_A[VC_APP_STROKE_MAX];
    const char *symmetry;  /* of the solves */
    double turns;
    int imax;              /* index of the largest Kf */
    double loss_lo, loss_hi; /* 1 - Kf/Kf_max at the two ends */
    double x_limit_lo_m, x_limit_hi_m; /* where Kf falls to 82 % of it; NAN: not reached */
    /* the large-signal figures (vc_app_klippel, referred to the sample nearest x = 0):
     * Le(x) the incremental dpsi/di at the stroke's current (active length), the frozen
     * secant beside it, the reluctance force (1/2) i^2 dLe/dx, X_Bl, X_L, x_sym */
    double Le_H[VC_APP_STROKE_MAX], L_secant_H[VC_APP_STROKE_MAX], F_rel_N[VC_APP_STROKE_MAX];
    int i0;
    vc_app_klippel klippel;
    double Kf_end_N_per_A[VC_APP_STROKE_MAX]; /* Kf with the end effect along the key (the
                                                 plant's; Kf_N_per_A times Kf_end_factor) */
    /* x_m is the displacement from rest (the profiles' convention, the plant's Kf(x));
     * the coil is at x_centre_m = x_m + rest_offset_m from the field's centre */
    double x_centre_m[VC_APP_STROKE_MAX], rest_offset_m;
} vc_app_stroke_result;

vc_status vc_app_stroke(const vc_design *d, const vc_app_stroke_opts *o, vc_app_stroke_result *r,
                        vc_error *err);
void vc_app_stroke_render_text(FILE *fp, const char *design, const vc_app_stroke_result *r);
cJSON *vc_app_stroke_render_json(const vc_app_stroke_result *r);

/* ---- the magnets' demagnetisation check (app_demag.c, docs/fem.md "Magnets") ----
 * The worst reverse field in the magnet elements (vc_fem_magnet_reverse_H) farther than
 * fem.corner_distance from the magnets' corners, with the coil at rest carrying +i and
 * -i, for each profile's peak current, against the knee HcJ at magnet.temperature
 * (vc_design_magnet_hcj); margin = 1 - H_reverse / HcJ, the check fails below 0. The
 * element peak (a corner's, mesh-dependent) is reported beside it. Both kinds (the
 * flat one in the half model, coupled). */
enum { VC_APP_DEMAG_MAX = 16 };
typedef struct {
    char name[64];
    double i_A, H_reverse_A_per_m, xy_m[2], margin; /* away from the corners */
    double H_element_A_per_m;      /* the element peak (at a corner, mesh-dependent) */
    double x_m;                    /* the coil position of the worst field (0: at rest) */
    double kf_N_per_A;             /* the plant's Kf at the peak current, the position
                                      nearest rest (at this magnet temperature) */
} vc_app_demag_row;
typedef struct {
    int skipped;                 /* 1: magnet.hcj none (reason says so) */
    char reason[160];
    double magnet_T_K, hcj_A_per_m, br_T; /* at magnet.temperature */
    int n, worst, pass;
    int n_pos;                   /* coil positions checked (1: at rest) */
    double pos_lo_m, pos_hi_m;   /* their range */
    /* the magnets' temperature from the coil's (thermal.magnet_coupling, set by the
     * caller after the check; coupling 0: magnet.temperature as given) */
    double magnet_T_given_K, coupling, coil_rise_K;
    vc_app_demag_row row[VC_APP_DEMAG_MAX];
} vc_app_demag;
/* The coil at rest. */
vc_status vc_app_demag_check(const vc_design *d, int n, const double *i_peak_A,
                             const char *const *names, vc_app_demag *r, vc_error *err);
/* Along the stroke: each profile's peak, both signs, with the coil at each of the n_pos
 * positions pos_m (its displacement along +y / +z, as the FEM takes it; at most
 * VC_APP_DEMAG_POS_MAX), the worst position and its margin per profile. */
enum { VC_APP_DEMAG_POS_MAX = 33 };
vc_status vc_app_demag_check_stroke(const vc_design *d, int n, const double *i_peak_A,
                                    const char *const *names, int n_pos, const double *pos_m,
                                    vc_app_demag *r, vc_error *err);
void vc_app_demag_render_text(FILE *fp, const vc_app_demag *r);
cJSON *vc_app_demag_render_json(const vc_app_demag *r);
/* The `fem` lines: the worst reverse fields of one solve (every element, and away from
 * the magnets' corners: the one checked) against the knee (hcj 0: none). */
typedef struct {
    double H_A_per_m, xy_m[2];         /* every element */
    double H_far_A_per_m, far_xy_m[2]; /* farther than fem.corner_distance from corners */
    double hcj_A_per_m, T_K;
} vc_app_demag_fields;
void vc_app_demag_line(FILE *fp, const vc_app_demag_fields *m);
void vc_app_demag_json(cJSON *j, const vc_app_demag_fields *m);

/* ---- round actuators (app_round.c, docs/round.md): `vcoil fem` and
 * `vcoil fem --stroke` on a design with actuator.kind = round ---- */

typedef struct {
    vc_fem_round_out out;
    double position_m;
    double magnet_T_K, hcj_A_per_m; /* as in vc_app_fem_result */
} vc_app_round_result;

/* One axisymmetric solve (o->position_m along +z; o->current_A, or the design
 * current with o->current_design; symmetry, vtk and plot are not used). */
vc_status vc_app_round_fem(const vc_design *d, const vc_app_fem_opts *o, vc_app_round_result *r,
                           vc_error *err);
void vc_app_round_fem_render_text(FILE *fp, const char *design, const vc_app_round_result *r);
/* The planar keys where their meaning carries over (B_gap_mean_T, force_N,
 * force_stress_N, Kf_N_per_A, L_H), plus kind "round", L_flux_H, psi_magnet_Wb. */
cJSON *vc_app_round_fem_render_json(const vc_app_round_result *r);
/* The field map as a PNG: |B| in shades, flux lines (contours of 2 pi r A_phi), the
 * pieces' outlines (the run's fem_field.png, `fem --plot`). */
vc_status vc_app_round_plot_map(const vc_fem_round_map *map, const char *path, const char *title,
                                vc_error *err);

typedef struct {
    int n;
    double x_m[VC_APP_STROKE_MAX], i_A[VC_APP_STROKE_MAX], F_N[VC_APP_STROKE_MAX];
    double F_stress_N[VC_APP_STROKE_MAX];
    double Bl_N_per_A[VC_APP_STROKE_MAX]; /* the magnets' Bl(x) (Lorentz of 1 A) */
    double Le_H[VC_APP_STROKE_MAX];       /* small-signal Le(x): dpsi/di at 0 A */
    double F_rel_N[VC_APP_STROKE_MAX];    /* (1/2) i^2 dLe/dx (centred differences) */
    double turns;
    int i0;                               /* the sample nearest the rest position */
    double X_Bl_lo_m, X_Bl_hi_m;          /* Bl down to 82 % of Bl(rest); NAN: not reached */
    double X_L_lo_m, X_L_hi_m;            /* Le changed by 10 % from Le(rest); NAN: not reached */
    double Le_i_H[VC_APP_STROKE_MAX];     /* Le(x, i): dpsi/di at the stroke's current */
    double L_secant_H[VC_APP_STROKE_MAX]; /* the frozen secant L(x) (vc_fem_round_out.L_H) */
    double x_sym_m;                       /* Bl's symmetry point (vc_app_klippel) */
    double Bl_i_N_per_A[VC_APP_STROKE_MAX]; /* Bl(x, i) = F / i at the stroke's current */
} vc_app_round_stroke_result;

/* Bl(x), Le(x), the force at the current (design current when 0) and the
 * reluctance force over o->x_from_m .. o->x_to_m; Klippel's X_Bl (82 %) and
 * X_L (10 %) displacement limits. The CSV (x_m, i_A, F_N, F_stress_N,
 * Kf_N_per_A = Bl, Le_H, F_reluctance_N) is one `vcoil fit kfx` reads. */
vc_status vc_app_round_stroke(const vc_design *d, const vc_app_stroke_opts *o,
                              vc_app_round_stroke_result *r, vc_error *err);
void vc_app_round_stroke_render_text(FILE *fp, const char *design,
                                     const vc_app_round_stroke_result *r);
cJSON *vc_app_round_stroke_render_json(const vc_app_round_stroke_result *r);

typedef struct {
    int n;
    double position_m;
    double i_A[VC_APP_STROKE_MAX], F_N[VC_APP_STROKE_MAX], F_stress_N[VC_APP_STROKE_MAX];
    double Bl_eff_N_per_A[VC_APP_STROKE_MAX]; /* F(i) / i (NAN at i = 0) */
    double Bl0_N_per_A;                       /* the magnets' Bl at this position */
    double Le_H[VC_APP_STROKE_MAX];           /* Le(i): dpsi/di at each current */
    int flat;                                 /* 1: the planar FEM's (the rendering's words) */
} vc_app_round_current_result;

/* F(i) at one position (o->position_m) for steps currents from i_from to i_to, the
 * coil's current solved with the magnets (vc_device_solve_coupled: the flat half
 * model, the round axisymmetric solve): the force by Lorentz and stress and F / i
 * against the magnets' Bl (Bl0, a solve at 0 A where no step gives it), which shows the
 * armature reaction and the reluctance force; Le(i) the active part's incremental L
 * (no end turns). csv (may be NULL): vc_app_current_csv. */
vc_status vc_app_current_sweep(const vc_design *d, const vc_app_fem_opts *o, double i_from_A,
                               double i_to_A, int steps, const char *csv,
                               vc_app_round_current_result *r, vc_error *err);
/* The F(i) table of either kind (i_A, F_N, F_stress_N, Kf_eff_N_per_A (flat) or
 * Bl_eff_N_per_A (round), Le_H): the one writer. */
vc_status vc_app_current_csv(const char *path, const vc_app_round_current_result *r, vc_error *err);
void vc_app_round_current_render_text(FILE *fp, const char *design,
                                      const vc_app_round_current_result *r);
cJSON *vc_app_round_current_render_json(const vc_app_round_current_result *r);


/* ---- fem --sweep: one solve per value of a design key ---- */

enum { VC_APP_FEM_SWEEP_COLS = 11 };
/* The iron-thickness root search (docs/fem.md, "Iron thickness"): converged when the
 * bracket is below 0.01 mm (above the mesh's noise in the ratio, ~1e-4 of the field
 * over a slope of ~0.02 per mm near 95 %), at most 40 iterations. */
#define VC_APP_IRON_XTOL_M 1e-5
enum { VC_APP_IRON_MAX_ITER = 40 };

typedef struct {
    vc_app_fem_opts fem;
    const vc_app_sweep *sw;
    int set_index;          /* the override's position after the user's --set ones */
    const char *csv, *plot; /* files to write, NULL: none */
    int jobs;               /* threads for the values (0: every online core; the same
                               bytes for any number) */
} vc_app_fem_sweep_opts;

typedef struct {
    int n;        /* points solved (all of them on success) */
    double *rows; /* n x VC_APP_FEM_SWEEP_COLS: value_si, B_gap_mean_T, B_gap_center_T,
                     B_wall_mid_T, B_iron_far_max_T, B_iron_max_T, Kf_N_per_A, L_H,
                     newton_iterations, triangles, iron_mass_kg (the two walls per key) */
    /* a sweep of iron.thickness: the gap field against ideal iron's (one solve with
     * ideal iron at the design's own wall t_ideal_m: ideal iron's field hardly depends
     * on it, and not on the grid) */
    int have_ideal;
    double B_ideal_T, t_ideal_m;
    double t_ratio_m[3];  /* the wall reaching 90 / 95 / 98 % of it: a root search on the
                             FEM bracketed by the sweep's thinnest crossing (NAN: the sweep
                             does not bracket it, ratio_ending says which way) */
    double mass_ratio_kg[3]; /* the iron per key at that wall */
    int ratio_solves[3];     /* FEM solves of each search */
    char ratio_ending[3][120]; /* how each search ended */
} vc_app_fem_sweep_result;

/* df is varied in memory (the swept key is left changed). */
vc_status vc_app_fem_sweep(vc_design_file *df, const vc_app_fem_sweep_opts *o,
                           vc_app_fem_sweep_result *r, vc_error *err);
/* The table's header and the r->n rows solved (also after a failure). */
void vc_app_fem_sweep_render_text(FILE *fp, const char *design, const vc_app_fem_sweep_opts *o,
                                  const vc_app_fem_sweep_result *r);
cJSON *vc_app_fem_sweep_render_json(const vc_app_fem_sweep_opts *o, const vc_app_fem_sweep_result *r);
void vc_app_fem_sweep_free(vc_app_fem_sweep_result *r);

/* ---- size: the presizing of paper 2.5.1 (Table 1), turns and wire of 2.6 ---- */

/* The sizing itself (the problems, the FEM in the loop, the wire, the written design) is
 * the library's src/size (size/size.h); this is the command around it: the profiles, the
 * plots and the text. */
#include "size/size.h"

enum { VC_APP_SIZE_MAX_PROFILES = VC_SIZE_MAX_PROFILES };

typedef struct {
    const char *profiles[VC_SIZE_MAX_PROFILES]; /* paths or kinds; none: optim.profiles */
    int n_profiles;
    int optimizer;              /* 0 nlopt, 1 ipopt, 2 both */
    const char *plot, *history; /* the E_j map and the convergence plot (NULL: none) */
    int field_set;              /* 1: field below; 0: the design's optim.field */
    vc_field field;             /* fem: the FEM in the loop after the analytic sizing */
    const char *write;          /* the sized design to write (NULL: none; vc_size_write) */
    vc_log_fn log;              /* the FEM loop's progress (may be NULL) */
    void *log_user;
} vc_app_size_opts;

/* The profiles of o (else the design's optim.profiles) and their weights into ss. */
vc_status vc_app_size_profiles(vc_size_session *ss, const vc_design_file *df,
                               const vc_app_size_opts *o, vc_error *err);
/* The library's options of o. */
vc_size_opts vc_app_size_lib_opts(const vc_app_size_opts *o);

/* The profiles, vc_size, then the plots and --write. VC_OK also when infeasible
 * (r->infeasible); a failure leaves the problems solved so far in r for the text. */
vc_status vc_app_size(const vc_design_file *df, const vc_app_size_opts *o, vc_size_result *r,
                      vc_error *err);
/* warn: where the wire warning goes (the CLI's stderr). */
void vc_app_size_render_text(FILE *fp, FILE *warn, const vc_size_result *r);
cJSON *vc_app_size_render_json(const char *design, const vc_size_result *r);

/* The epsilon-constraint front of E_j against coil mass (Ipopt) after a sizing r. */
typedef struct {
    double mass_max_kg, mass_kg, h_b_m, l_b_m, E_j_J;
    int ok;              /* 0: infeasible, status says why */
    char status[128];
} vc_app_pareto_point;

typedef struct {
    int n;               /* points tried */
    vc_app_pareto_point *pt;
} vc_app_pareto_result;

vc_status vc_app_size_pareto(const vc_design *d, const vc_size_result *r, int n, const char *csv,
                             const char *plot, vc_app_pareto_result *pr, vc_error *err);
void vc_app_pareto_render_text(FILE *fp, const vc_app_pareto_result *pr);
cJSON *vc_app_pareto_render_json(const vc_app_pareto_result *pr);
void vc_app_pareto_free(vc_app_pareto_result *pr);

/* Re-size for each value of a design key (df varied in memory). */
typedef struct {
    int n;        /* points sized */
    double *rows; /* n x 8: value_si, h_b_m, l_b_m, D_m, E_j_J, mass_kg,
                     solver_relative_difference, converged */
    double *fem;  /* field fem (else NULL): n x 8: h_b_m, l_b_m, E_j_J (centre Kf),
                     E_j_stroke_J (Kf(x)), kf_ratio, kkt_residual, fem_solves, converged */
} vc_app_size_sweep_result;

vc_status vc_app_size_sweep(vc_design_file *df, const vc_app_size_opts *o, const vc_app_sweep *sw,
                            int set_index, const char *csv, vc_app_size_sweep_result *r, vc_error *err);
void vc_app_size_sweep_render_text(FILE *fp, const vc_app_size_opts *o, const vc_app_sweep *sw,
                                   const vc_app_size_sweep_result *r);
cJSON *vc_app_size_sweep_render_json(const vc_app_sweep *sw, const vc_app_size_sweep_result *r);
void vc_app_size_sweep_free(vc_app_size_sweep_result *r);

/* ---- transient (paper 2.6, 3.2) ---- */

typedef struct {
    vc_ctl_opts co;
    const vc_profile *profile;
    const char *profile_name; /* as given, for the text */
    /* the plant's Kf(x) table (not owned; kfx_n 0: none); kfx_comp: the controller's too */
    int kfx_n, kfx_comp;
    const double *kfx_y, *kfx_k;
    int timing;               /* replay the loop to time it (20 replays) */
    const char *plot, *csv, *trace; /* files to write, NULL: none */
    /* plant.l and control.l auto: 0 = the FEM's L (the device's, device.h: the
     * incremental L with the end turns), 1 = the analytic model's estimate */
    int l_analytic;
    /* the device to simulate (device.h; not owned); NULL: built from the design with
     * the FEM (a study point passes one built without it, its design giving plant.kf,
     * plant.l, control.kf and control.l from its own solve) */
    const vc_device *device;
    /* the design file (NULL: none): a [plant]/[control] value fit --update wrote is
     * reported as measured, with its record and date */
    const char *design_file;
    /* the plant's L_inc(x, i) table (device.h, vc_device_l_table; not owned; NULL: the
     * constant L): used where the plant's L is the FEM's (a given or measured plant.l
     * outranks it), in V = R i + L_inc(x, i) di/dt + Kf(x) w (transient.h) */
    const vc_device_lxi *lxi;
    /* 1: with lxi NULL, build the table for this run (vc_app_transient_lxi, on a device of
     * its own; with `device` given, the caller builds it) */
    int lxi_auto;
} vc_app_transient_opts;

typedef struct {
    double worst_s, worst_raw_s, mean_s, sample_mean_s;
} vc_app_fw_timing;

typedef struct {
    vc_fw_params *fw;
    vc_tran_params pl;
    vc_tran_limits lim;
    vc_tran_result *r;
    vc_ctl_opts co;
    int have_timing;
    vc_app_fw_timing tm;
    /* the design's plant.kfx, used when the options give no table: the plant's Kf(x)
     * and the controller's compensation, as `vcoil firmware` puts it in the header */
    char kfx_from[VC_PATH_MAX];
    double *kfx_y, *kfx_k;   /* owned */
    /* where the plant's L came from: "plant.l" (given or measured), "fem" (incremental
     * with the end turns) or "analytic" (the model's estimate) */
    const char *l_source;
    /* the device's plant and controller values with their provenance (device.h) */
    vc_device_plant plant_src, ctl_src;
    /* the plant's L_inc(x, i) table's provenance when the run used one, else "" */
    char l_table[256];
    /* why a table was looked for and not used (flat, plant.l given...), else "" */
    char l_table_skip[256];
    vc_device_lxi lxi; /* the table lxi_auto built (owned) */
    const vc_device_lxi *lxi_ran; /* the table the plant ran (not owned), else NULL */
} vc_app_transient_result;

/* The plant's L_inc(x, i) table for runs of the device dev against the n profiles
 * (vc_device_l_table_plant): over the profiles' travel (the plant's positions y = -x) and
 * the drive's currents, -+drive.current_max (limits.current_peak_max where the drive gives
 * none). None (out->ny 0, out->note saying why) where the plant's L is not the FEM's (a
 * given or measured plant.l, --l-analytic) or where the table would be flat. */
vc_status vc_app_transient_lxi(vc_device *dev, const vc_profile *const *prof, int n,
                               vc_device_lxi *out, vc_error *err);
/* The n profiles' travel as the plant and the FEM take it: y = -x, lowest to highest
 * sample (0, 0 for no samples). */
void vc_app_profiles_travel(const vc_profile *const *prof, int n, double *y_lo_m, double *y_hi_m);

/* Status VC_OK also when a check fails (r->pass 0). */
vc_status vc_app_transient(const vc_design *d, const char *design, const vc_app_transient_opts *o,
                           vc_app_transient_result *res, vc_error *err);
void vc_app_transient_render_text(FILE *fp, const char *design, const vc_app_transient_opts *o,
                                  const vc_app_transient_result *res);
cJSON *vc_app_transient_render_json(const vc_app_transient_result *res);
void vc_app_transient_free(vc_app_transient_result *res);

/* A sweep of a design key against the profile: one row per value, a point that
 * cannot run keeps its message. */
typedef struct {
    double value_si;
    int failed;
    char msg[1200];
    vc_app_transient_result res;
} vc_app_transient_point;

typedef struct {
    int n; /* points run */
    vc_app_transient_point *pt;
} vc_app_transient_sweep_result;

/* df is varied in memory; fails only when the design rejects a value. */
vc_status vc_app_transient_sweep(vc_design_file *df, const vc_app_transient_opts *o,
                                 const vc_app_sweep *sw, int set_index,
                                 vc_app_transient_sweep_result *r, vc_error *err);
/* complete 0: the sweep stopped, the summary line is left out. */
void vc_app_transient_sweep_render_text(FILE *fp, const char *design, const char *profile,
                                        const vc_app_sweep *sw, const vc_app_transient_sweep_result *r,
                                        int complete);
cJSON *vc_app_transient_sweep_render_json(const vc_app_sweep *sw, const vc_app_transient_sweep_result *r);
void vc_app_transient_sweep_free(vc_app_transient_sweep_result *r);

/* ---- firmware header ---- */

typedef struct {
    vc_ctl_opts co;          /* co.kfx_*: the table to compensate (not owned) */
    const char *out;         /* the header to write */
    const char *kfx_source;  /* where the table came from, for the text */
    /* the device whose controller values the header writes (device.h; not owned);
     * NULL: built from the design with the FEM */
    const vc_device *device;
    const char *design_file; /* the design file, for measured values' records (NULL: none) */
} vc_app_firmware_opts;

typedef struct {
    vc_fw_params fw;
    const char *out;
    char kfx_from[VC_PATH_MAX]; /* the design's plant.kfx table, when it was used */
    int hall_fitted;            /* the Hall map came from sensors.hall_k / hall_x0 */
    vc_device_plant ctl;        /* the values the header writes, with their provenance */
} vc_app_firmware_result;

vc_status vc_app_firmware(const vc_design *d, const char *design, const vc_app_firmware_opts *o,
                          vc_app_firmware_result *r, vc_error *err);
void vc_app_firmware_render_text(FILE *fp, const char *design, const vc_app_firmware_opts *o,
                                 const vc_app_firmware_result *r);
cJSON *vc_app_firmware_render_json(const vc_app_firmware_result *r);
/* The Cortex-M4F figures `make target` wrote to `figures` (docs/firmware.md), if it
 * exists: its text lines as they are (nothing when the target build has not run, or the
 * file is not text). VC_ERR_NOMEM when it could not be read for want of memory: never a
 * section silently dropped. */
vc_status vc_app_firmware_render_target(FILE *fp, const char *figures, vc_error *err);

/* ---- fit: bench fits of a built actuator (paper 3.1) ---- */

#include "fit/fit.h"

typedef struct {
    vc_fit_kind kind;
    const char *path;      /* the record (CSV) */
    vc_fit_options fo;
    const char *plot;      /* NULL: none */
    const char *update;    /* a design to write DESIGN.fitted.ini for (NULL: none) */
    vc_fit_record_opts rec; /* how the record is read (--sep, --columns) */
    const char *date;      /* the update's date stamp (NULL: now, UTC) */
} vc_app_fit_opts;

typedef struct {
    vc_fit_result *r;
    int plotted, updated;
    vc_fit_writeback wb;   /* --update: what it wrote (fit/fit.h) */
    int header_line, n_meta; /* where the record's header was, metadata lines before it */
    int latin1;             /* the record was not UTF-8: read as Latin-1 (core/csv.h) */
    /* the design's device (device.h) beside each measured plant.kf / plant.r / plant.l:
       the model's Kf and L (the FEM's) and R (the winding's, at 20 degC) */
    int n_model;
    char model_key[VC_FIT_MAX_DESIGN_KEYS][16], model_source[VC_FIT_MAX_DESIGN_KEYS][16];
    double model_value[VC_FIT_MAX_DESIGN_KEYS], measured_value[VC_FIT_MAX_DESIGN_KEYS];
    char model_note[300];  /* why there is no model to compare with ("" when there is) */
} vc_app_fit_result;

/* A failure after the fit (plot, update) leaves r->r for the text. */
vc_status vc_app_fit(const vc_app_fit_opts *o, vc_app_fit_result *r, vc_error *err);
void vc_app_fit_render_text(FILE *fp, const vc_app_fit_opts *o, const vc_app_fit_result *r);
cJSON *vc_app_fit_render_json(const vc_app_fit_opts *o, const vc_app_fit_result *r);
void vc_app_fit_free(vc_app_fit_result *r);

/* Kf from force (a kf record) against Kf from back-EMF (a dynamic record). */
typedef struct {
    const char *force_path, *emf_path;
    vc_fit_options fo;
    vc_fit_record_opts rec;      /* how the kf record is read */
    vc_fit_record_opts rec_emf;  /* how the dynamic record is read (its own column map) */
} vc_app_fit_compare_opts;

typedef struct {
    vc_fit_result *a, *b; /* the kf and dynamic fits */
    vc_fit_comparison cmp;
} vc_app_fit_compare_result;

vc_status vc_app_fit_compare(const vc_app_fit_compare_opts *o, vc_app_fit_compare_result *r,
                             vc_error *err);
void vc_app_fit_compare_render_text(FILE *fp, const vc_app_fit_compare_opts *o,
                                    const vc_app_fit_compare_result *r);
cJSON *vc_app_fit_compare_render_json(const vc_app_fit_compare_opts *o,
                                      const vc_app_fit_compare_result *r);
void vc_app_fit_compare_free(vc_app_fit_compare_result *r);

/* The round FEM stage of `vcoil run` (app_run_round.c, docs/round.md): the FEM at
 * rest (design current), Bl(x), Le(x) and the force over +-round.stroke at
 * drive.current_max, F(i) at rest over +-drive.current_max, the field map with
 * flux lines; and the round presizing models at the design's coil. */
typedef struct vc_app_run_round {
    vc_app_round_result fem;
    vc_app_round_stroke_result stroke;
    vc_app_round_current_result cur;
    double map_current_A;
    /* the presizing models at the design's coil: the winding and the disc circuit */
    int have_circuit;
    vc_actuator_round winding;
    vc_actuator_round_circuit circuit;
} vc_app_run_round;

/* ---- run: the whole pipeline into a folder ---- */

enum { VC_APP_RUN_STAGES = 7 };

typedef struct {
    const char *design;  /* the design's path, for messages, the report and results.json */
    const char *out;     /* the folder to write */
    FILE *text;          /* progress and each stage's summary (NULL: none) */
    vc_log_fn log;       /* the solvers' progress (may be NULL) */
    void *log_user;
    int as_is;           /* 1: verify the input design as it is (the sizing only reports);
                            0: size with the FEM in the loop, write DIR/design.sized.ini and
                            run the FEM, stroke, transient and firmware stages on that file
                            (a design carrying measured values is verified as built unless
                            resize) */
    int resize;          /* 1: size even a design carrying measured values, dropping them
                            (they are the measured coil's) */
} vc_app_run_opts;

/* One profile of optim.profiles through the pipeline. */
typedef struct {
    char name[300];      /* as optim.profiles names it */
    char src[1200];      /* the CSV the later stages read (generated into the folder
                            for a built-in kind) */
    char plot[1200];
    vc_app_profile_check_opts check_opts;
    vc_app_profile_check_result check;
    char tran_name[300]; /* the file's base name: transient_NAME_*.png */
    char tran_prefix[1200];
    vc_app_transient_opts tran_opts;
    vc_app_transient_result tran;
    int have_tran;
} vc_app_run_profile;

typedef struct {
    int stages_done;     /* of VC_APP_RUN_STAGES */
    int failed_stage;    /* 1-based: the stage whose failure stopped the run; 0: none, or
                            the failure was outside a stage (folder, report) */
    /* the stages the device's kind does not run (vc_device_supports), each "stage: why" */
    int n_skipped;
    char skipped[VC_APP_RUN_STAGES][300];
    int have_model;      /* the analytic model stage ran (model; the profiles' E_j check) */
    vc_app_model_result model;
    int n_profiles;
    vc_app_run_profile prof[VC_SIZE_MAX_PROFILES];
    vc_size_result *size;
    vc_app_fem_result fem;
    vc_app_stroke_result *stroke;
    struct vc_study_result_s *study; /* the tolerance study (study.tolerances), or NULL */
    vc_design dt;        /* the design the transient and firmware use: the FEM's Kf where
                            plant.kf / control.kf are auto */
    int have_kf_fem;
    char kf_source[256];
    int plant_kfx, ctl_kfx; /* the FEM's Kf(x) table goes to the plant / the controller
                               (never when the design names its measured plant.kfx) */
    int kfx_n;           /* that table (the FEM stage's stroke: Kf(x), round Bl(x)) */
    const double *kfx_x_m, *kfx_N_per_A;
    vc_device_lxi lxi;   /* the plant's L_inc(x, i) the transients run (ny 0: none, note why) */
    double travel_m[2];  /* the profiles' travel, y = -x (vc_app_profiles_travel) */
    int have_fem;        /* the planar FEM stage ran (fem, stroke) */
    char kfx_csv[1200];
    vc_app_firmware_opts fw_opts;
    vc_app_firmware_result fw;
    char fw_path[1200];
    int checks_failed;   /* a transient check failed: a result, not a stop */
    struct vc_app_run_haptic *haptic; /* the haptic loop (app/haptic.h) */
    vc_design_file *sized; /* !as_is: DIR/design.sized.ini as read back (the later stages' design) */
    char sized_path[1200];
    char advice[2048];   /* each failed check: the limit, the value and what to change */
    vc_design input;     /* the design as given (the report's first column) */
    struct vc_app_run_round *round; /* the round FEM stage's results (app_run_round.c), or NULL */
    vc_device *dev;      /* the device the transient, firmware and haptic stages share
                            (device.h): the FEM's Kf and L where the design says auto */
    /* the input's measured values (vc_device_measured): verified as built (as_built: no
       re-sizing), or with --resize dropped (dropped) */
    int n_measured, as_built, dropped;
    char measured[VC_DEVICE_MAX_MEASURED][16];
    int have_demag;
    vc_app_demag demag;  /* the magnets at each profile's peak current (app_demag.c) */
} vc_app_run_result;

/* Runs every stage into o->out, then writes results.json and report.html. */
vc_status vc_app_run(const vc_design_file *df, const vc_app_run_opts *o, vc_app_run_result *r,
                     vc_error *err);
/* report.html's table of the plant and controller a transient check ran (the same
 * device for every profile), each value with its provenance (app_report.c). */
void vc_app_report_plant(FILE *fp, const vc_app_transient_result *t);
/* Text from outside (paths, names) written into HTML text or an attribute value,
 * escaped (the five characters of the HTML5 spec, 13.1.2.6; app_report.c). */
void vc_app_html_text(FILE *fp, const char *s);
/* report.html's head up to "Design: <code>" and the escaped design (app_report.c). */
void vc_app_html_head(FILE *fp, const char *h1, const char *design);
/* report.html's verdict (its first screen, after the head): PASS or FAIL, the advice,
 * and each transient check of each of the n profiles (names[k], t[k]) with its value,
 * the limit dt sets and the margin 1 - value/limit. */
void vc_app_html_verdict(FILE *fp, const vc_design *dt, int n, const char *const *names,
                         const vc_tran_result *const *t, int checks_failed, const char *advice);
/* report.html: the stages' figures and tables (the numbers read from r). */
vc_status vc_app_run_report(const char *path, const vc_app_run_opts *o, const vc_app_run_result *r,
                            vc_error *err);
/* results.json: each stage's document as its command's --json prints it. */
cJSON *vc_app_run_render_json(const vc_app_run_opts *o, const vc_app_run_result *r);
void vc_app_run_free(vc_app_run_result *r);
/* The round kind's variants of the presizing and FEM stages of vc_app_run
 * (app_run_round.c): r->round's models and solves into o->out; the FEM stage sets the
 * device, the transient's design and the Kf(x) table the later stages share. */
vc_status vc_app_run_round_presizing(const vc_design_file *df, const vc_app_run_opts *o,
                                     vc_app_run_result *r, vc_error *err);
vc_status vc_app_run_round_fem(const vc_design_file *df, const vc_app_run_opts *o,
                               vc_app_run_result *r, vc_error *err);
/* Their rendering: report.html's sections, results.json's keys. */
void vc_app_run_round_report(FILE *fp, const vc_app_run_round *rr);
/* The round part of the report's first screen (X_Bl, Bl at the stroke's ends). */
void vc_app_run_round_verdict(FILE *fp, const vc_app_run_round *rr);
void vc_app_run_round_render_json(cJSON *root, const vc_app_run_round *rr);


/* ---- study: the rendering of a study's result (study/study.h) ---- */
#include "study/study.h"

void vc_app_study_render_text(FILE *fp, const char *design, const vc_study_result *r);
cJSON *vc_app_study_render_json(const vc_study_result *r);

/* ---- haptic: the rendering of the simulator's results (haptic/haptic.h) ---- */
#include "haptic/haptic.h"

void vc_app_haptic_render_text(FILE *fp, const char *design, const vc_haptic_opts *o,
                               const vc_haptic_result *r);
cJSON *vc_app_haptic_render_json(const vc_haptic_result *r);
void vc_app_haptic_passivity_render_text(FILE *fp, const vc_haptic_passivity *r);
cJSON *vc_app_haptic_passivity_render_json(const vc_haptic_passivity *r);

/* `vcoil run`'s haptic stage (after the firmware header): the dip at 0.01 m/s, one
 * finger press, the passivity sweep; figures haptic_fig23.png, haptic_fig21.png,
 * haptic_passivity.png and haptic_dip.csv in the run's folder. */
struct vc_app_run_haptic {
    vc_haptic_opts dip_o, finger_o;
    vc_haptic_result dip, finger;
    vc_haptic_passivity pass;
    char fig23[1200], fig21[1200], figpass[1200], csv[1200], fig23f[1200];
};
typedef struct vc_app_run_haptic vc_app_run_haptic;

/* Runs the three into dir (plots and CSV there); text: the summaries (may be NULL). */
vc_status vc_app_run_haptic_stage(const vc_design *d, const char *design, const char *dir,
                                  FILE *text, vc_app_run_haptic *h, vc_error *err);
cJSON *vc_app_run_haptic_render_json(const vc_app_run_haptic *h);
/* The report's section (the figures by their names in the folder). */
void vc_app_run_haptic_report(FILE *fp, const vc_app_run_haptic *h);
void vc_app_run_haptic_free(vc_app_run_haptic *h);

#endif
