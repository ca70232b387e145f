/* cli.h - what every sub-command shares: common options, design loading, error
 * printing, exit codes and JSON output. Only src/cli writes to the terminal. */
#ifndef VC_CLI_H
#define VC_CLI_H

#include <cjson/cJSON.h>

#include "core/design.h"
#include "core/error.h"

/* Exit codes (docs/architecture.md, "Command line"). */
enum {
    VC_EXIT_OK = 0,
    VC_EXIT_USAGE = 1,
    VC_EXIT_INPUT = 2,
    VC_EXIT_NUMERIC = 3,
    VC_EXIT_CHECK = 4
};

enum { VC_CLI_MAX_SETS = 128, VC_CLI_MAX_POS = 16 };

/* Options every design-reading command accepts, and the positional arguments. */
typedef struct {
    const char *sets[VC_CLI_MAX_SETS];
    int n_sets;
    int json;
    int help;
    const char *pos[VC_CLI_MAX_POS];
    int n_pos;
} vc_cli_common;

/* Split argv (after the command name) into common options, positional arguments
 * and the command's own options. `own` lists the command's options that take a
 * value ("-o", "--profile", ...), `flags` those that take none; found values are
 * handed to `on_opt(name, value, user)` (value NULL for flags), which returns 0
 * to accept. Returns an exit code (0: go on), printing usage errors itself. */
int vc_cli_parse(int argc, char **argv, const char *const *own, const char *const *flags,
                 vc_cli_common *c, int (*on_opt)(const char *name, const char *value, void *user),
                 void *user);

/* Print `vcoil: error: FILE:LINE: message` and return the exit code for it. */
int vc_cli_fail(const vc_error *err);
int vc_cli_exit_code(vc_status s);
/* printf-style usage error (exit 1). */
int vc_cli_usage(const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 1, 2)))
#endif
    ;
/* Warnings and progress on stderr. */
void vc_cli_log(int level, const char *msg, void *user);

/* Load a design with the common --set overrides; prints and returns an exit code. */
/* The shipped data directory: $VCOIL_DATA, else beside the running binary
 * (PREFIX/share/vcoil, or data/ of the source tree), else ./data (core/paths.h). */
vc_status vc_cli_data_dir(char *out, size_t size, vc_error *err);
int vc_cli_load_design(const char *path, const vc_cli_common *c, vc_design_file **out);

/* Print a JSON document on stdout (takes ownership and frees it). */
int vc_cli_print_json(cJSON *root);
/* Add a number that must be finite (NaN/Inf become null with a warning). */
void vc_cli_json_num(cJSON *obj, const char *key, double v);

/* The model's JSON object (cmd_model.c), shared with `run`. */
#include "actuator/actuator.h"
cJSON *vc_cli_model_json(const vc_design_file *df, const vc_actuator *a,
                         const vc_actuator_params *p);

#include "profiles/profiles.h"
/* A profile from a CSV path or a built-in kind name (soft, double-blow, ...). */
vc_status vc_cli_get_profile(const char *spec, vc_profile **out, vc_error *err);

#include "mesh/mesh.h"
/* The cross-section geometry of a design; symmetry -1: the design's fem.symmetry. */
vc_status vc_cli_mesh_geom(const vc_design *d, double position_m, int symmetry,
                           vc_mesh_geom *g, vc_error *err);

/* --sweep SECTION.KEY=FROM:TO:STEPS over a numeric design key (values in the key's
 * units; integer keys are rounded). Shared by size, transient and fem. */
typedef struct {
    char key[128];       /* "section.name" */
    const char *name;    /* the part after the dot, inside key */
    int index;           /* schema index */
    int is_int;
    double from, to;     /* SI */
    int steps;           /* 1..1000 */
    const char *unit;    /* display unit of the key ("" for pure numbers) */
    double unit_scale, unit_offset;
} vc_cli_sweep;
/* 0, or prints the usage error and returns its exit code. */
int vc_cli_sweep_parse(const char *spec, vc_cli_sweep *sw);
/* The i-th value, SI (equally spaced from..to, rounded for integer keys). */
double vc_cli_sweep_value(const vc_cli_sweep *sw, int i);
/* An SI value in the key's display unit. */
double vc_cli_sweep_display(const vc_cli_sweep *sw, double v_si);
/* Append the i-th value as a --set to c (VC_EXIT_USAGE when c is full); buf holds
 * the text and must outlive c. */
int vc_cli_sweep_add_set(const vc_cli_sweep *sw, int i, vc_cli_common *c, char *buf, size_t size);

/* A Kf over the stroke table (`vcoil fem --stroke --csv`, or a bench record): columns
 * x_m and Kf_N_per_A, or x_m, i_A and F_N (Kf = F / i); x strictly increasing. *y and
 * *k are malloc'd (caller frees). */
vc_status vc_cli_load_kfx(const char *path, int *n, double **y, double **k, vc_error *err);

/* The sub-commands: argv[0] is the command name. Each returns an exit code. */
int vc_cli_design(int argc, char **argv);
int vc_cli_model(int argc, char **argv);
int vc_cli_run(int argc, char **argv);
int vc_cli_size(int argc, char **argv);
int vc_cli_transient(int argc, char **argv);
int vc_cli_firmware(int argc, char **argv);
int vc_cli_fit(int argc, char **argv);
int vc_cli_profile(int argc, char **argv);
int vc_cli_mesh(int argc, char **argv);
int vc_cli_fem(int argc, char **argv);

#endif
