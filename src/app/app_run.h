/* app_run.h - `vcoil run`: the pipeline's options, its result (every stage's), the
 * report, and each engine's part of the presizing and FEM stages.
 * Part of the application layer's API: app/app.h includes it at this point (after the
 * shared, model, profile and mesh parts it uses); include app/app.h. */
#ifndef VC_APP_RUN_H
#define VC_APP_RUN_H

/* ---- run: the whole pipeline into a folder ---- */

enum { VC_APP_RUN_STAGES = 7 };

enum { VC_APP_RUN_KFX_MAX = 64 }; /* points of the FEM stage's Kf(x) table */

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
    vc_proftool_check_opts check_opts;
    vc_proftool_check_result check;
    char tran_name[300]; /* the file's base name: transient_NAME_*.png */
    char tran_prefix[1200];
    vc_app_transient_opts tran_opts;
    vc_app_transient_result tran;
    int have_tran;
} vc_app_run_profile;

typedef struct vc_app_run_part vc_app_run_part;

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
    vc_device_stroke_result *stroke;
    struct vc_study_result_s *study; /* the tolerance study (study.tolerances), or NULL */
    vc_design dt;        /* the design the transient and firmware use: the FEM's Kf where
                            plant.kf / control.kf are auto */
    int have_kf_fem;
    char kf_source[256];
    int plant_kfx, ctl_kfx; /* the FEM's Kf(x) table goes to the plant / the controller
                               (never when the design names its measured plant.kfx) */
    int kfx_n;           /* that table (the FEM stage's stroke: Kf(x), round Bl(x)) */
    const double *kfx_x_m, *kfx_N_per_A;
    /* the same table as the plant and the controller take it: along y = -x, increasing
     * (transient.h; vc_app_run_set_kfx) */
    double kfx_y_m[VC_APP_RUN_KFX_MAX], kfx_y_N_per_A[VC_APP_RUN_KFX_MAX];
    vc_device_lxi lxi;   /* the plant's L_inc(x, i) the transients run (ny 0: none, note why) */
    double travel_m[2];  /* the profiles' travel, y = -x (vc_ctl_profiles_travel) */
    int have_fem;        /* the planar FEM's stage ran (fem, stroke) */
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
    struct vc_app_run_round *round; /* the disc circuit's and the axisymmetric FEM's
                                       results (app_run_round.c), or NULL */
    /* the engines' parts the presizing and FEM stages run and render by (set from the
       kind's vc_device_engines before the stages; below) */
    const vc_app_run_part *presizing, *fem_part;
    vc_device *dev;      /* the device the transient, firmware and haptic stages share
                            (device.h): the FEM's Kf and L where the design says auto */
    /* the input's measured values (vc_device_measured): verified as built (as_built: no
       re-sizing), or with --resize dropped (dropped) */
    int n_measured, as_built, dropped;
    char measured[VC_DEVICE_MAX_MEASURED][16];
    int have_demag;
    vc_device_demag demag;  /* the magnets at each profile's peak current (app_demag.c) */
} vc_app_run_result;

/* The design a stage ran on, for its heading and messages: after the sizing the later
 * stages verify DIR/design.sized.ini, not the input (issue 26). */
const char *vc_app_run_ran_on(const vc_design_file *df, const vc_app_run_opts *o);
/* Where the transient's and the firmware's Kf come from (r->kf_source), for the report
 * and results.json. */
void vc_app_run_kf_source(const vc_design *d, vc_app_run_result *r);
/* The FEM stage's stroke table (x from rest, + as the key goes down, increasing) set as
 * r's Kf(x) table, and its mirror along y = -x for the plant and the controller (the
 * table is not even in x once the coil rests off the field's centre, coil.rest_offset). */
vc_status vc_app_run_set_kfx(vc_app_run_result *r, int n, const double *x_m, const double *kf_N_per_A,
                             vc_error *err);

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
/* The run's demagnetisation stage (app_demag.c): the magnets' check at each profile's
 * transient peak current, along the profiles' travel, the magnets at the coil's heat
 * (thermal.magnet_coupling); a failure is a result (r->checks_failed, the advice; exit
 * 4), as a transient check's. o->text: the check's text. */
vc_status vc_app_run_demag(const vc_design *d, const vc_app_run_opts *o, vc_app_run_result *r,
                           vc_error *err);

/* ---- the stages whose physics differs by engine ----
 * The presizing stage runs on the kind's circuit engine (vc_device_engines.circuit), the
 * FEM stage on its FEM engine (vc_device_engines.fem): the one stage table (app_run.c)
 * takes each engine's part, and the one report and results.json render each stage by
 * that part, never by the kind (docs/architecture.md, "How a kind is added"). */
struct vc_app_run_part {
    const char *title;   /* the stage's line: "[k/7] TITLE" */
    const char *details; /* its words in the report's "The details follow: ..." */
    const char *not_sized; /* presizing: why nothing was sized (NULL: the run's options say) */
    vc_status (*run)(const vc_design_file *df, const vc_app_run_opts *o, vc_app_run_result *r,
                     vc_error *err);
    /* its sections of report.html, its lines of the first screen (NULL: none), its keys
     * of results.json; each renders what its stage put in r (nothing if it did not run) */
    void (*report)(FILE *fp, const vc_app_run_result *r);
    void (*verdict)(FILE *fp, const vc_app_run_result *r);
    void (*json)(cJSON *root, const vc_app_run_opts *o, const vc_app_run_result *r);
};
/* The flat circuit's presizing (paper 2.5.1: Ipopt and NLopt, the FEM in the loop) and
 * the planar FEM's stage (app_run_flat.c); the disc circuit's presizing models and the
 * axisymmetric FEM's stage (app_run_round.c). */
extern const vc_app_run_part vc_app_run_flat_presizing, vc_app_run_planar_fem;
extern const vc_app_run_part vc_app_run_disc_presizing, vc_app_run_axisymmetric_fem;
/* The flat parts' report.html sections and first-screen lines (app_report.c). */
void vc_app_run_report_size(FILE *fp, const vc_app_run_result *r);
void vc_app_run_report_fem(FILE *fp, const vc_app_run_result *r);
void vc_app_run_verdict_stroke(FILE *fp, const vc_app_run_result *r);

#endif
