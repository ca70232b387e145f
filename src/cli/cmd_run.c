/* cmd_run.c - `vcoil run DESIGN -o DIR`: the whole pipeline into DIR (vc_app_run: the
 * stages are the app calls the sub-commands make, with the same output files);
 * DIR/results.json gathers their documents and DIR/report.html shows them. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"

static const char USAGE[] =
    "usage: vcoil run DESIGN -o DIR [--as-is | --resize] [--set S.K=V]... [--json]\n"
    "Runs the pipeline on DESIGN into DIR: the effective design (design.ini), the analytic\n"
    "model, the force profiles of optim.profiles (CSV and plots), the presizing with both\n"
    "solvers (size_map.png, size_history.png), the FEM verification at the design\n"
    "(fem_field.png, fem.vtu) and Kf over the stroke (fem_stroke.csv/png), the transient\n"
    "check of every profile with the FEM's Kf(x) where plant.kf / control.kf are auto (the\n"
    "controller compensating it; transient_NAME_*.png), the firmware header with that table\n"
    "(actuator_params.h), then results.json and report.html. Exit 4 when a transient\n"
    "check fails (everything is still written), naming the limit, the value and what to change.\n"
    "By default the presizing runs with the FEM in the loop (size --field fem), writes\n"
    "DIR/design.sized.ini and the FEM, stroke, transient and firmware stages verify that\n"
    "file; --as-is verifies DESIGN as it is (the sizing only reports). A design carrying\n"
    "measured values (vcoil fit kf|r|l|dynamic|kfx --update) is verified as built, as with\n"
    "--as-is; --resize sizes it anyway and drops the measured values (the measured coil's),\n"
    "saying so in the output and the report.\n";

typedef struct {
    const char *out;
    int as_is, resize;
} run_opts;

static int on_opt(const char *name, const char *value, void *user)
{
    run_opts *o = user;
    if (strcmp(name, "-o") == 0)
        o->out = value;
    else if (strcmp(name, "--as-is") == 0)
        o->as_is = 1;
    else if (strcmp(name, "--resize") == 0)
        o->resize = 1;
    return 0;
}

int vc_cli_run(int argc, char **argv)
{
    static const char *const own[] = {"-o", NULL}, *const flags[] = {"--as-is", "--resize", NULL};
    vc_cli_common c;
    run_opts o = {0};
    const vc_cli_cmd cmd = {USAGE, own, flags, on_opt, 1, 1, &o.out};
    vc_design_file *df = NULL;
    int rc = vc_cli_begin(argc, argv, &cmd, &o, &c, &df);
    if (rc != VC_CLI_GO_ON)
        return rc;
    if (o.as_is && o.resize) {
        vc_design_free(&df);
        return vc_cli_usage("--as-is and --resize exclude each other");
    }
    vc_app_run_opts ro = {c.pos[0], o.out, stderr, vc_cli_log, NULL, o.as_is, o.resize};
    vc_app_run_result *r = malloc(sizeof *r);
    vc_error err;
    vc_error_clear(&err);
    vc_status st = r ? vc_app_run(df, &ro, r, &err) : vc_error_set(&err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    vc_design_free(&df);
    if (st != VC_OK) {
        rc = vc_cli_fail(&err);
        if (r && r->failed_stage)
            fprintf(stderr, "vcoil: error: run stopped: a stage failed (exit %d); see the message above\n", rc);
    } else {
        rc = c.json ? vc_cli_print_json(vc_app_run_render_json(&ro, r)) : VC_EXIT_OK;
        fprintf(stderr, "wrote %s/results.json and %s/report.html with its figures\n", o.out, o.out);
        if (r->checks_failed) {
            fprintf(stderr, "vcoil: error: a transient check failed: %s\n", r->advice);
            rc = VC_EXIT_CHECK;
        }
    }
    if (r)
        vc_app_run_free(r);
    free(r);
    return rc;
}
