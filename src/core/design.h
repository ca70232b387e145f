/* design.h - actuator design files: the schema of every key, INI loading with
 * units, --set overrides, and the effective design with each value's origin.
 *
 * One table (design_schema.c) lists every key: section, name, type, dimension,
 * default, allowed range, meaning, and where it lives in vc_design. Loading
 * starts from the defaults, applies the file, then the --set overrides, and
 * checks required keys and ranges. Unknown sections or keys, duplicates, a unit
 * of the wrong dimension and out-of-range values are errors with file:line. */
#ifndef VC_CORE_DESIGN_H
#define VC_CORE_DESIGN_H

#include <stddef.h>

#include "core/choices.h"
#include "core/error.h"
#include "core/paths.h"
#include "core/units.h"

enum { VC_DESIGN_STR = 1024 }; /* a value as written (a deep path fits) */
/* fem.keys upper bound: mesh/mesh.h's VC_MESH_MAX_KEYS (core does not include
 * mesh/; cli_geom.c checks the two agree at compile time). */
#define VC_MESH_MAX_KEYS_DESIGN 16

/* The effective design, SI throughout. Keys that accept `auto` (or `none` for
 * limits) hold 0 when so set; their meaning in the schema says what auto does. */
typedef struct {
    struct { double width_m; } key;
    struct {
        double thickness_m, height_m, window_m, length_m, clearance_m;
        double fill_factor, wire_diameter_m;
        int turns;                     /* 0: from fill factor, bundle area and wire */
        double former_mass_kg, temperature_K, j_design_A_per_m2;
        double support_density_kg_per_m3; /* support mass per winding volume (h_b l_b l_turn) */
        double rest_offset_m;          /* the coil's rest position from the field's centre, +
                                          as the key goes down; NAN (auto): the middle of the
                                          profiles' travel at the centre (vc_device_rest_offset) */
    } coil;
    struct {
        double resistivity_ohm_m, temp_coeff_per_K, density_kg_per_m3;
        char table[VC_DESIGN_STR];
        double space_factor;           /* N d_overall^2 / (h_b l_b) the winding achieves */
    } wire;
    struct {
        double br_T, mu_rec, thickness_m, height_m, gap_m, flux_factor;
        vc_b_formula b_formula;
        char grade[VC_DESIGN_STR];
        double overhang_m;             /* 0 (none): the sizing ignores the magnet height */
        double density_kg_per_m3;
        double temperature_K;          /* the magnets' (hottest) temperature: Br and HcJ there */
        double temp_coeff_br_per_K;    /* dBr/dT / Br at 20 degC (negative for NdFeB) */
        double hcj_A_per_m;            /* intrinsic coercivity at 20 degC; 0 (none): unknown */
        double temp_coeff_hcj_per_K;   /* dHcJ/dT / HcJ at 20 degC */
        double length_m;               /* along the key; 0 (auto): coil.length */
    } magnet;
    struct {
        double thickness_m, height_m;
        char material[VC_DESIGN_STR];
        double density_kg_per_m3;
        double mu_r;                   /* 0 (none): iron.material's B-H curve; else linear */
        double length_m;               /* along the key; 0 (auto): magnet.length */
    } iron;
    struct { double supply_V, current_max_A, pwm_frequency_Hz, dead_time_s; } drive;
    struct {
        double mass_max_kg, magnet_min_thickness_m, coil_height_max_m;
        double j_peak_max_A_per_m2, j_rms_max_A_per_m2, voltage_peak_max_V, current_peak_max_A;
        double temperature_rise_max_K, force_rms_error_max_N, force_peak_error_max_N;
        double magnet_mass_max_kg;     /* 0 (none): no limit on the four magnets' mass */
        double iron_field_loss_max;    /* 0 (none): iron.thickness as given */
        double kf_stroke_min;          /* 0 (none): Kf(x) over the travel not limited */
        double current_headroom;       /* FEM sizing: a margin beyond the loop's response: the row at (1 - this) of the limit */
    } limits;
    struct {
        int symmetry;                  /* vc_symmetry (mesh/mesh.h; VC_SYMMETRY_LIST) */
        vc_fem_outer outer;
        double outer_radius_m;         /* 0: auto */
        double h_gap_m, h_magnet_m, h_iron_m, h_air_m, h_far_m, grading, size_scale;
        double min_angle_rad, corner_distance_m, newton_tol;
        int newton_max_iter;
        int keys;                      /* actuators in a row (1..VC_MESH_MAX_KEYS_DESIGN) */
    } fem;
    struct {
        double h_b_min_m, h_b_max_m, l_b_min_m, l_b_max_m, xtol, wire_fill_min;
        int objective;                 /* vc_objective_kind (optim/optim.h; VC_OBJECTIVE_LIST) */
        vc_optimizer optimizer;
        vc_field field;                /* the sizing's Kf: eq. 6-7 or the FEM in the loop */
        int global, local;             /* vc_global_kind, vc_local_kind (VC_GLOBAL_LIST, VC_LOCAL_LIST) */
        int seed, max_eval;
        char profiles[VC_DESIGN_STR], weights[VC_DESIGN_STR];
    } optim;
    struct {
        double r_th_K_per_W, c_th_J_per_K, ambient_K;
        double magnet_coupling;        /* 0 (none): the coil's heat does not reach the magnets */
    } thermal;
    struct {
        double sample_rate_Hz, noise_m, range_m;
        int adc_bits;
        double hall_k_m_per_V2, hall_x0_m; /* a fitted Hall map (fit hall); k 0: none */
    } sensors;
    struct {
        double update_rate_Hz, delay_s, kf_N_per_A, r_ohm, l_H;
        int filter_window;
    } control;
    struct {
        double kf_N_per_A, r_ohm, l_H, mass_kg;
        char kfx[VC_DESIGN_STR];       /* a Kf(x) table file ("": constant Kf) */
    } plant;
    /* Added for round actuators (docs/round.md). kind: VC_ACTUATOR_KIND_LIST. */
    struct { int kind; } actuator;
    struct {
        int magnet;                    /* VC_ROUND_MAGNET_LIST */
        double cup_radius_m, cup_wall_m, cup_bottom_m;
        double magnet_radius_m, magnet_thickness_m, magnet_height_m;
        double pole_radius_m, pole_thickness_m, plate_thickness_m;
        double coil_inner_radius_m, coil_depth_m, coil_height_m, former_thickness_m;
        double stroke_m;               /* the Bl(x), Le(x) sweep's half range */
    } round;
    /* run's tolerance study (docs/study.md): the tolerance file and its points */
    struct {
        char tolerances[VC_DESIGN_STR];
        int samples;
    } study;
    /* The files the design names, resolved at load (not keys; docs/architecture.md,
     * "Data files"): vc_design_resolve_files fills them. A relative path written in
     * the file is taken from the file's folder, one given by --set from the working
     * directory. */
    struct {
        char dir[VC_PATH_MAX];     /* the design file's folder ("": none, the working dir) */
        char data[VC_PATH_MAX];    /* the shipped data directory */
        char iron[VC_PATH_MAX];    /* iron.material's B-H table */
        char wire[VC_PATH_MAX];    /* wire.table */
        char action[VC_PATH_MAX];  /* the grand action's parameters (actions/grand.ini) */
        char kfx[VC_PATH_MAX];     /* plant.kfx's Kf(x) table ("": none) */
    } files;
} vc_design;

typedef enum { VC_KEY_QTY, VC_KEY_INT, VC_KEY_STR, VC_KEY_ENUM } vc_key_type;
/* DERIVED: set from another key (magnet.br and mu_rec from magnet.grade's row of
 * materials/magnets.csv); its `line` is then that key's schema index. */
typedef enum { VC_ORIGIN_DEFAULT, VC_ORIGIN_FILE, VC_ORIGIN_SET, VC_ORIGIN_DERIVED } vc_origin;
const char *vc_origin_str(vc_origin o);

/* One schema row. Ranges are SI and inclusive unless min_open / max_open. */
typedef struct {
    const char *section, *name;
    vc_key_type type;
    vc_dim dim;                 /* VC_KEY_QTY */
    const char *def;            /* default as written in a file; NULL: required */
    double min, max;
    int min_open, max_open;
    const char *choices;        /* VC_KEY_ENUM: "a|b|c" (value = index; VC_CHOICE_NAMES) */
    const char *auto_word;      /* "auto" / "none" when 0-as-unset is allowed, else NULL */
    size_t offset;              /* into vc_design */
    const char *meaning;
    int auto_nan;               /* 1: auto_word is held as NAN (0 is a value of the key) */
} vc_key;

int vc_design_n_keys(void);
const vc_key *vc_design_key(int i);
/* Index of "section.key" (or section and name), -1 if unknown. */
int vc_design_find(const char *section, const char *name);

/* A loaded design with provenance. */
typedef struct {
    vc_design d;
    char path[512];             /* the file it came from ("" if none) */
    vc_origin *origin;          /* per key */
    int *line;                  /* per key: file line or --set index (1-based) */
    char (*text)[VC_DESIGN_STR];/* per key: the value as written */
} vc_design_file;

/* Defaults only (required keys unset: vc_design_check reports them). */
vc_status vc_design_new(vc_design_file **out, vc_error *err);
/* Load a file over the defaults and apply the overrides "section.key=value";
 * then check required keys. *out owned by the caller. */
vc_status vc_design_load(const char *path, const char *const *sets, int n_sets,
                         vc_design_file **out, vc_error *err);
/* vc_design_load with the shipped data directory `data_dir` (NULL: "data", the
 * source tree as working directory; the CLI passes VCOIL_DATA or the install's). */
vc_status vc_design_load_data(const char *path, const char *const *sets, int n_sets,
                              const char *data_dir, vc_design_file **out, vc_error *err);
/* Fill d.files from df->path, d.files.data and the keys naming files (after an edit
 * in memory; load and vc_design_set call it). */
vc_status vc_design_resolve_files(vc_design_file *df, vc_error *err);
/* A design's reference to a shipped file, resolved as at load (vc_path_data_ref): a
 * name without '/' under the design's data directory (d->files.data, else
 * VC_PATH_DATA_DEFAULT) as DATA/kind/name.ext, a path against the design's folder
 * (d->files.dir). For the callers whose design's d->files entry is empty (a design
 * built in memory): never the working directory unless the design has no folder. */
vc_status vc_design_data_file(const vc_design *d, const char *kind, const char *name,
                              const char *ext, char *out, size_t size, vc_error *err);
/* The magnets' remanence and intrinsic coercivity at magnet.temperature, linear in the
 * temperature coefficients about 20 degC (docs/fem.md, "Magnets"): Br (1 + a (T - 20 degC)),
 * HcJ (1 + b (T - 20 degC)); HcJ 0 when magnet.hcj is none. */
double vc_design_magnet_br(const vc_design *d);
double vc_design_magnet_hcj(const vc_design *d);
/* The magnets' temperature with the coil's rise coil_rise_K above thermal.ambient (the
 * thermal model's, e.g. the profiles' steady rise): magnet.temperature plus
 * thermal.magnet_coupling times that rise (magnet.temperature alone when the coupling is
 * none or the rise is not positive). */
double vc_design_magnet_temperature(const vc_design *d, double coil_rise_K);
/* A path a design names (a profile CSV): against the design's folder. */
vc_status vc_design_path(const vc_design *d, const char *rel, char *out, size_t size,
                         vc_error *err);
/* optim.profiles split at commas: built-in kinds as written, CSV files (a '/' or
 * ".csv" in the entry) against the design's folder (the working directory when the
 * value came from --set). Returns the count (<= max), or -1 with err set when an
 * entry does not fit. */
int vc_design_profiles(const vc_design_file *df, char (*out)[VC_PATH_MAX], int max,
                       vc_error *err);
/* Parse INI text (name for messages) over an existing design. */
vc_status vc_design_parse_string(vc_design_file *df, const char *text, const char *name,
                                 vc_error *err);
/* Apply one "section.key=value" override (index: its position on the command line). */
vc_status vc_design_set(vc_design_file *df, const char *assignment, int index, vc_error *err);
/* Required keys present and cross-key rules (e.g. the coil fits the width). */
vc_status vc_design_check(const vc_design_file *df, vc_error *err);
void vc_design_free(vc_design_file **df);
/* A whole copy of src into a new *out (keys, origins, lines, texts; vc_design_free). */
vc_status vc_design_copy(const vc_design_file *src, vc_design_file **out, vc_error *err);
/* Key index set to v_si (SI, through vc_design_set as override set_index), then the
 * design's cross-key checks. */
vc_status vc_design_set_value(vc_design_file *df, int index, double v_si, int set_index,
                              vc_error *err);

/* Format key i's effective value in its display unit ("14 mm", "auto", "quarter"). */
const char *vc_design_format(const vc_design_file *df, int i, char *buf, int size);
/* Write the effective design as INI text (re-loadable) to `fp`-like buffer
 * via callback-free string: returns a malloc'd string, NULL on no memory. */
char *vc_design_to_ini(const vc_design_file *df);
/* The one INI editor: a malloc'd copy of INI text with each "section.key" set to the
 * value text values[k] (at most VC_INI_EDIT_MAX keys): replaced in place (indentation
 * and spelling kept), else added after the last key of its section, else in a section
 * appended at the end; every other line and comment kept. note (NULL: none) becomes
 * the changed lines' inline comment. NULL when out of memory or too many keys. */
enum { VC_INI_EDIT_MAX = 16 };
char *vc_design_edit_ini(const char *text, int n, const char *const *keys,
                         const char *const *values, const char *note);
/* Name of choice k of an enum key ("quarter"), or "?". */
const char *vc_design_choice(const vc_key *k, int value, char *buf, int size);

#endif
