/* cmd_model.c - `vcoil model DESIGN`: the analytic actuator of paper 2.5. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "app/app.h"
#include "cli/cli.h"
#include "core/units.h"

static const char USAGE[] =
    "usage: vcoil model DESIGN [--current A] [--set S.K=V]... [--json]\n"
    "The analytic actuator (paper 2.5, eqs. 6-7): gap e, magnet thickness D, width margin,\n"
    "gap field B, turns N, mean turn, R at the coil temperature, copper and total mass,\n"
    "Kf = 2 N l B, current for 1 N, the current at coil.j_design, and an inductance estimate.\n"
    "--current A   also report the current densities and force at this current\n";

typedef struct {
    double current_A;
    int have_current;
    int bad;
} model_opts;

static int on_opt(const char *name, const char *value, void *user)
{
    model_opts *o = user;
    if (strcmp(name, "--current") == 0) {
        if (vc_cli_quantity(name, value, VC_DIM_CURRENT, &o->current_A))
            return 1;
        o->have_current = 1;
    }
    return 0;
}

int vc_cli_model(int argc, char **argv)
{
    static const char *const own[] = {"--current", NULL};
    static const vc_cli_cmd cmd = {USAGE, own, NULL, on_opt, 1, 1, NULL};
    vc_cli_common c;
    model_opts o = {0};
    vc_design_file *df = NULL;
    int rc = vc_cli_begin(argc, argv, &cmd, &o, &c, &df);
    if (rc != VC_CLI_GO_ON)
        return rc;
    vc_app_model_opts mo = {o.have_current, o.current_A};
    vc_app_model_result r;
    vc_error err;
    vc_error_clear(&err);
    vc_status st = vc_app_model(&df->d, &mo, &r, &err);
    vc_design_free(&df);
    if (st != VC_OK)
        return vc_cli_fail_design(&err, c.pos[0]);
    vc_app_model_render_text(vc_cli_text(&c), c.pos[0], &r);
    return c.json ? vc_cli_print_json(vc_app_model_render_json(&r)) : VC_EXIT_OK;
}
