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
#include "core/sweep.h"
#include "device/device.h"
#include "fem/fem.h"
#include "mesh/mesh.h"
#include "profiles/profiles.h"
#include "size/size.h"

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

/* A text renderer's figure: v in fmt (one double conversion, "%10.4f") when finite,
 * else the word `none` at fmt's width. No text output prints inf or nan as a number:
 * a result that is not finite is an error (exit 3) or, where a figure is undefined
 * (Kf at 0 A), says so. */
const char *vc_app_fmt(char *buf, size_t size, const char *fmt, double v, const char *none);
/* A displacement limit of a stroke (Klippel's X_Bl, X_L, the 82 % limits): "+1.234 mm", or
 * "beyond the sweep" where the sampled range does not reach it (NAN). */
const char *vc_app_limit_mm(char *buf, size_t size, double x_m);

/* Profiles from a path or a built-in kind, the design -> mesh/FEM mapping and the round
 * geometry's guard are the device's (device/device.h): the commands call them. */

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

/* ---- profile gen / check / regulate: the rendering (the engines: proftool/proftool.h) ---- */

#include "proftool/proftool.h"

void vc_app_profile_gen_render_text(FILE *fp, const vc_proftool_gen_result *r);
cJSON *vc_app_profile_gen_render_json(const vc_proftool_gen_result *r);
void vc_app_profile_regulate_render_text(FILE *fp, const vc_proftool_regulate_result *r);
cJSON *vc_app_profile_regulate_render_json(const vc_proftool_regulate_result *r);
void vc_app_profile_check_render_text(FILE *fp, const vc_proftool_check_opts *o,
                                      const vc_proftool_check_result *r);
/* One object, or an array for several files. */
cJSON *vc_app_profile_check_render_json(const vc_proftool_check_opts *o,
                                        const vc_proftool_check_result *r);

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

#include "app/app_fem.h"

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

/* The library's options of o. */
vc_size_opts vc_app_size_lib_opts(const vc_app_size_opts *o);

/* The profiles, vc_size, then the plots and --write. VC_OK also when infeasible
 * (r->infeasible); a failure leaves the problems solved so far in r for the text. */
vc_status vc_app_size(const vc_design_file *df, const vc_app_size_opts *o, vc_size_result *r,
                      vc_error *err);
/* warn: where the wire warning goes (the CLI's stderr). */
void vc_app_size_render_text(FILE *fp, FILE *warn, const vc_size_result *r);
cJSON *vc_app_size_render_json(const char *design, const vc_size_result *r);

/* The text and JSON of vc_size_pareto and vc_size_sweep (size/size.h). */
void vc_app_pareto_render_text(FILE *fp, const vc_size_pareto_result *pr);
cJSON *vc_app_pareto_render_json(const vc_size_pareto_result *pr);
void vc_app_size_sweep_render_text(FILE *fp, const vc_app_size_opts *o, const vc_sweep *sw,
                                   const vc_size_sweep_result *r);
cJSON *vc_app_size_sweep_render_json(const vc_sweep *sw, const vc_size_sweep_result *r);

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
    /* the plant's L_inc(x, i) and Kf(x, i) tables (device.h, vc_device_l_table; not owned;
     * NULL: the constant L and Kf(x)): L used where the plant's L is the FEM's (a given or
     * measured plant.l outranks it), Kf where the plant's Kf is the FEM's (a given plant.kf,
     * a measured plant.kfx or a --kfx table outranks it), in V = R i + L_inc(x, i) di/dt +
     * Kf(x, i) w, F = Kf(x, i) i (transient.h) */
    const vc_device_lxi *lxi;
    /* 1: with lxi NULL, build the table for this run (vc_ctl_lxi_for_profiles, on a device of
     * its own; with `device` given, the caller builds it) */
    int lxi_auto;
} vc_app_transient_opts;

typedef struct {
    vc_fw_params *fw;
    vc_tran_params pl;
    vc_tran_limits lim;
    vc_tran_result *r;
    vc_ctl_opts co;
    int have_timing;
    vc_tran_timing tm;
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
    /* the same for the plant's Kf(x, i) table (docs/transient.md) */
    char kf_table[256], kf_table_skip[256];
    /* thermal.magnet_coupling: the plant's every Kf times kf_magnet_factor (1: none), the
     * magnets at magnet_T_K from the first run's steady coil rise magnet_rise_K */
    double kf_magnet_factor, magnet_coupling, magnet_T_K, magnet_rise_K;
    vc_device_lxi lxi; /* the table lxi_auto built (owned) */
    const vc_device_lxi *lxi_ran; /* the table the plant ran (not owned), else NULL */
} vc_app_transient_result;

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
                                 const vc_sweep *sw, int set_index,
                                 vc_app_transient_sweep_result *r, vc_error *err);
/* complete 0: the sweep stopped, the summary line is left out. */
void vc_app_transient_sweep_render_text(FILE *fp, const char *design, const char *profile,
                                        const vc_sweep *sw, const vc_app_transient_sweep_result *r,
                                        int complete);
cJSON *vc_app_transient_sweep_render_json(const vc_sweep *sw, const vc_app_transient_sweep_result *r);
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

/* The results of `vcoil run`'s axisymmetric FEM and disc circuit parts (app_run_round.c,
 * app_run.h vc_app_run_part; docs/round.md): the FEM at rest (design current), Bl(x),
 * Le(x) and the force over +-round.stroke at drive.current_max, F(i) at rest over
 * +-drive.current_max, the field map with flux lines; and the round presizing models
 * at the design's coil. */
typedef struct vc_app_run_round {
    vc_app_round_result fem;
    vc_device_round_stroke_result stroke;
    vc_device_current_result cur;
    double map_current_A;
    /* the presizing models at the design's coil: the winding and the disc circuit */
    int have_circuit;
    vc_actuator_round winding;
    vc_actuator_round_circuit circuit;
} vc_app_run_round;

#include "app/app_run.h"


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
