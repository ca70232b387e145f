/* cli.h - what every sub-command shares: common options, design loading, error
 * printing, exit codes and JSON output. Only src/cli writes to the terminal. */
#ifndef VC_CLI_H
#define VC_CLI_H

#include <stdio.h>

#include <cjson/cJSON.h>

#include "app/app.h"
#include "core/design.h"
#include "core/error.h"
#include "core/units.h"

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

/* A command's usage and option table: what vc_cli_begin parses. */
typedef struct {
    const char *usage;                     /* --help on stdout; a bad command line on stderr */
    const char *const *own, *const *flags; /* as vc_cli_parse */
    int (*on_opt)(const char *name, const char *value, void *user);
    int min_pos, max_pos;                  /* the positional arguments it takes */
    const char *const *required;           /* an option value that must be set (NULL: none) */
} vc_cli_cmd;

enum { VC_CLI_GO_ON = -1 };

/* The start every command makes: vc_cli_parse into c (options to user); --help prints
 * the usage on stdout (exit 0); a positional count outside [min_pos, max_pos] or the
 * required option missing prints it on stderr (exit 1). With df, then loads the design
 * c->pos[0] with the --set overrides. Returns VC_CLI_GO_ON, or the exit code to return. */
int vc_cli_begin(int argc, char **argv, const vc_cli_cmd *cmd, void *user, vc_cli_common *c,
                 vc_design_file **df);

/* The usage on stderr: returns the usage exit (1). */
int vc_cli_usage_text(const char *usage);
/* An option's quantity in units of dim: 0, or prints "vcoil: error: NAME: why" and
 * returns 1 (the usage exit for vc_cli_parse's on_opt). */
int vc_cli_quantity(const char *name, const char *value, vc_dim dim, double *out);
/* --symmetry quarter|half|full into *sym: 0, or prints the error and returns 1. */
int vc_cli_symmetry(const char *value, int *sym);
/* The loop options firmware and transient share (--filter, --kalman-q, --law,
 * --no-dead-comp) into co: 0 taken, 1 a bad value (printed), -1 not one of them. */
int vc_cli_ctl_opt(const char *name, const char *value, vc_ctl_opts *co);
/* A command's failure on the design file `design`: the error, named after the design
 * when it names no file itself; returns the exit code. */
int vc_cli_fail_design(vc_error *err, const char *design);
/* Where the text summary goes: stderr under --json (stdout holds the document). */
FILE *vc_cli_text(const vc_cli_common *c);
/* A command's end: st's error (exit code), else the JSON document json when not NULL
 * (printed and freed), else 0. The caller renders json only when st is VC_OK. */
int vc_cli_done(vc_status st, const vc_error *err, cJSON *json);

/* Print `vcoil: error: FILE:LINE: message` and return the exit code for it. */
int vc_cli_fail(const vc_error *err);
int vc_cli_exit_code(vc_status s);
/* printf-style usage error (exit 1). */
int vc_cli_usage(const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 1, 2)))
#endif
    ;
/* Exit 1 naming both options when two of a command's outputs name one path (the
 * same string or the same existing file: the second would silently replace the
 * first); 0 otherwise. names[k] is the option of paths[k]; NULL paths are unset. */
int vc_cli_distinct_outputs(const char *const *names, const char *const *paths, int n);
/* An option's word parsed by a library _parse (st, e): 0, or prints
 * "vcoil: error: <e.msg>" and returns 1 (the usage exit for vc_cli_parse's on_opt). */
int vc_cli_choice(vc_status st, const vc_error *e);
/* Warnings and progress on stderr. */
void vc_cli_log(int level, const char *msg, void *user);

/* Load a design with the common --set overrides; prints and returns an exit code. */
/* The shipped data directory: $VCOIL_DATA, else beside the running binary
 * (PREFIX/share/vcoil, or data/ of the source tree), else ./data (core/paths.h). */
vc_status vc_cli_data_dir(char *out, size_t size, vc_error *err);
/* DATA/actions/grand.ini (the built-in kinds' parameters) into buf; NULL if the data
 * directory cannot be found (the built-in copy of the parameters is used). */
const char *vc_cli_default_action(char *buf, size_t size);
int vc_cli_load_design(const char *path, const vc_cli_common *c, vc_design_file **out);

/* Print a JSON document on stdout (takes ownership and frees it). */
int vc_cli_print_json(cJSON *root);

/* --sweep SECTION.KEY=FROM:TO:STEPS over a numeric design key (values in the key's
 * units; integer keys are rounded). Shared by size, transient and fem: 0, or prints
 * the usage error and returns its exit code. */
int vc_cli_sweep_parse(const char *spec, vc_sweep *sw);
/* The sub-commands: argv[0] is the command name. Each returns an exit code. */
int vc_cli_design(int argc, char **argv);
int vc_cli_model(int argc, char **argv);
int vc_cli_run(int argc, char **argv);
int vc_cli_size(int argc, char **argv);
int vc_cli_transient(int argc, char **argv);
int vc_cli_firmware(int argc, char **argv);
int vc_cli_haptic(int argc, char **argv);
int vc_cli_fit(int argc, char **argv);
int vc_cli_profile(int argc, char **argv);
int vc_cli_mesh(int argc, char **argv);
int vc_cli_fem(int argc, char **argv);
int vc_cli_study(int argc, char **argv);

#endif
