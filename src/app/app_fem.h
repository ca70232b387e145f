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


/* The device's options of o (device.h). */
vc_device_stroke_opts vc_app_stroke_lib_opts(const vc_app_stroke_opts *o);
/* vc_device_stroke (device.h: the engine, its table and figure) with o. */
vc_status vc_app_stroke(const vc_design *d, const vc_app_stroke_opts *o, vc_device_stroke_result *r,
                        vc_error *err);
void vc_app_stroke_render_text(FILE *fp, const char *design, const vc_device_stroke_result *r);
cJSON *vc_app_stroke_render_json(const vc_device_stroke_result *r);

/* ---- the magnets' demagnetisation check: its text and JSON (app_demag.c; the check is
 * the device's, vc_device_demag_check) ---- */
void vc_app_demag_render_text(FILE *fp, const vc_device_demag *r);
cJSON *vc_app_demag_render_json(const vc_device_demag *r);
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
    double position_m;              /* from rest; the coil is at position_m + rest_offset_m
                                       from the field's centre (vc_device_field_position) */
    double magnet_T_K, hcj_A_per_m; /* as in vc_app_fem_result */
    double rest_offset_m;
} vc_app_round_result;

/* One axisymmetric solve (o->position_m along +z; o->current_A, or the design
 * current with o->current_design; symmetry, vtk and plot are not used). */
vc_status vc_app_round_fem(const vc_design *d, const vc_app_fem_opts *o, vc_app_round_result *r,
                           vc_error *err);
void vc_app_round_fem_render_text(FILE *fp, const char *design, const vc_app_round_result *r);
/* The planar keys where their meaning carries over (B_gap_mean_T, force_N,
 * force_stress_N, Kf_N_per_A, L_H), plus kind "round", L_flux_H, psi_magnet_Wb. */
cJSON *vc_app_round_fem_render_json(const vc_app_round_result *r);


/* vc_device_round_stroke (device.h) with o. */
vc_status vc_app_round_stroke(const vc_design *d, const vc_app_stroke_opts *o,
                              vc_device_round_stroke_result *r, vc_error *err);
void vc_app_round_stroke_render_text(FILE *fp, const char *design,
                                     const vc_device_round_stroke_result *r);
cJSON *vc_app_round_stroke_render_json(const vc_device_round_stroke_result *r);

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
