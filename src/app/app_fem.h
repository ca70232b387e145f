/* app_fem.h - `vcoil fem` and its variants: one solve, the stroke, Klippel's limits,
 * the magnets' demagnetisation check, the round actuator, the sweep over a design key.
 * Part of the application layer's API: app/app.h includes it at this point (after the
 * shared, model, profile and mesh parts it uses); include app/app.h. */
#ifndef VC_APP_FEM_H
#define VC_APP_FEM_H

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

/* ---- fem --stroke: Kf over the stroke (paper Fig. 16) ---- */

typedef struct {
    vc_app_fem_opts fem; /* symmetry -1: half; current 0: the design current */
    double x_from_m, x_to_m;
    int steps;           /* 2..VC_DEVICE_STROKE_MAX */
    const char *csv, *plot;
    int zero_current;    /* 1: current 0 means 0 A (the cogging force; Kf NaN) */
    int jobs;            /* threads for the positions (0: every online core); the
                            results are the same bits for any number */
    int remesh;          /* 1: the previous method, every position meshed and solved cold
                            with every figure (benchmarks; docs/fem.md "Stroke sweeps") */
} vc_app_stroke_opts;


/* vc_device_stroke (device.h: the engine, its table and figure) with o. */
vc_status vc_app_stroke(const vc_design *d, const vc_app_stroke_opts *o, vc_device_stroke_result *r,
                        vc_error *err);
void vc_app_stroke_render_text(FILE *fp, const char *design, const vc_device_stroke_result *r);
cJSON *vc_app_stroke_render_json(const vc_device_stroke_result *r);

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
 * positions pos_m (from rest, + as the key goes down, as the device takes them; at most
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

typedef struct {
    int n;
    double x_m[VC_DEVICE_STROKE_MAX], i_A[VC_DEVICE_STROKE_MAX], F_N[VC_DEVICE_STROKE_MAX];
    double F_stress_N[VC_DEVICE_STROKE_MAX];
    double Bl_N_per_A[VC_DEVICE_STROKE_MAX]; /* the magnets' Bl(x) (Lorentz of 1 A) */
    double Le_H[VC_DEVICE_STROKE_MAX];       /* small-signal Le(x): dpsi/di at 0 A */
    double F_rel_N[VC_DEVICE_STROKE_MAX];    /* (1/2) i^2 dLe/dx (centred differences) */
    double turns;
    int i0;                               /* the sample nearest the rest position */
    double X_Bl_lo_m, X_Bl_hi_m;          /* Bl down to 82 % of Bl(rest); NAN: not reached */
    double X_L_lo_m, X_L_hi_m;            /* Le changed by 10 % from Le(rest); NAN: not reached */
    double Le_i_H[VC_DEVICE_STROKE_MAX];     /* Le(x, i): dpsi/di at the stroke's current */
    double L_secant_H[VC_DEVICE_STROKE_MAX]; /* the frozen secant L(x) (vc_fem_round_out.L_H) */
    double x_sym_m;                       /* Bl's symmetry point (vc_fem_klippel) */
    double Bl_i_N_per_A[VC_DEVICE_STROKE_MAX]; /* Bl(x, i) = F / i at the stroke's current */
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

void vc_app_round_current_render_text(FILE *fp, const char *design,
                                      const vc_device_current_result *r);
cJSON *vc_app_round_current_render_json(const vc_device_current_result *r);


/* ---- fem --sweep: one solve per value of a design key (the engine: size/size.h,
 * vc_size_fem_sweep) ---- */

typedef struct {
    vc_app_fem_opts fem;
    const vc_sweep *sw;
    int set_index;          /* the override's position after the user's --set ones */
    const char *csv, *plot; /* files to write, NULL: none */
    int jobs;               /* threads for the values (0: every online core) */
} vc_app_fem_sweep_opts;

/* vc_size_fem_sweep with o. */
vc_status vc_app_fem_sweep(vc_design_file *df, const vc_app_fem_sweep_opts *o,
                           vc_size_fem_sweep_result *r, vc_error *err);
/* The table's header and the r->n rows solved (also after a failure). */
void vc_app_fem_sweep_render_text(FILE *fp, const char *design, const vc_app_fem_sweep_opts *o,
                                  const vc_size_fem_sweep_result *r);
cJSON *vc_app_fem_sweep_render_json(const vc_app_fem_sweep_opts *o, const vc_size_fem_sweep_result *r);

#endif
