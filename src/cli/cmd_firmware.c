/* cmd_firmware.c - `vcoil firmware DESIGN -o actuator_params.h`: the firmware loop's
 * parameter header (src/firmware/vc_fw.h), written atomically. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"
#include "control/control.h"
#include "core/fileio.h"

static const char USAGE[] =
    "usage: vcoil firmware DESIGN -o FILE.h [--filter lr|lr1|kalman] [--kalman-q Q]\n"
    "                      [--law zoh|eq9] [--no-dead-comp] [--kfx F.csv] [--set S.K=V]... [--json]\n"
    "Writes the parameters of the firmware loop (src/firmware/vc_fw.h) as a C header: the\n"
    "controller's Kf, R, L and coil mass ([control], auto = the model's), the Hall pair\n"
    "calibration of eq. 2, the regression weights (or Kalman matrices), loop rates and\n"
    "drive limits, each with its unit. `static const vc_fw_params P = VC_FW_PARAMS_INIT;`\n"
    "in the firmware; tests/firmware replays a transient trace with only this header.\n"
    "--kfx F.csv   Kf over the stroke for the loop to compensate (a `vcoil fem --stroke\n"
    "              --csv` table or a bench kfx record), put on a uniform grid of at most\n"
    "              64 points\n"
    "After `make target`, also prints the loop's Cortex-M4F figures (size, stack, instructions\n"
    "per update and per sample against the budgets, for the loop alone and with the real-time\n"
    "action model) from build/target/figures.txt\n"
    "(VC_TARGET_FIGURES=FILE: another file; empty: none).\n";

typedef struct {
    const char *out, *kfx;
    vc_ctl_opts co;
} fw_opts;

static int on_opt(const char *name, const char *value, void *user)
{
    fw_opts *o = user;
    if (strcmp(name, "-o") == 0)
        o->out = value;
    else if (strcmp(name, "--kfx") == 0)
        o->kfx = value;
    else
        return vc_cli_ctl_opt(name, value, &o->co) == 1;
    return 0;
}

int vc_cli_firmware(int argc, char **argv);
int vc_cli_firmware(int argc, char **argv)
{
    static const char *const own[] = {"-o", "--filter", "--kalman-q", "--law", "--kfx", NULL};
    static const char *const flags[] = {"--no-dead-comp", NULL};
    vc_cli_common c;
    fw_opts o;
    memset(&o, 0, sizeof o);
    vc_ctl_opts_default(&o.co);
    const vc_cli_cmd cmd = {USAGE, own, flags, on_opt, 1, 1, &o.out};
    vc_design_file *df = NULL;
    int rc = vc_cli_begin(argc, argv, &cmd, &o, &c, &df);
    if (rc != VC_CLI_GO_ON)
        return rc;
    vc_error err;
    vc_error_clear(&err);
    double *ky = NULL, *kk = NULL;
    vc_app_firmware_opts ao = {o.co, o.out, o.kfx, NULL, df->path[0] ? df->path : NULL};
    vc_app_firmware_result r;
    vc_status st = VC_OK;
    if (o.kfx) {
        st = vc_ctl_load_kfx(o.kfx, &ao.co.kfx_n, &ky, &kk, &err);
        ao.co.kfx_y_m = ky;
        ao.co.kfx_N_per_A = kk;
    }
    if (st == VC_OK)
        st = vc_app_firmware(&df->d, c.pos[0], &ao, &r, &err);
    free(ky);
    free(kk);
    vc_design_free(&df);
    if (st != VC_OK)
        return vc_cli_fail_design(&err, c.pos[0]);
    vc_app_firmware_render_text(vc_cli_text(&c), c.pos[0], &ao, &r);
    /* the target build's figures (make target), beside the header they were made from */
    const char *fig = getenv("VC_TARGET_FIGURES");
    if (vc_app_firmware_render_target(vc_cli_text(&c), fig ? fig : "build/target/figures.txt",
                                      &err) != VC_OK)
        return vc_cli_fail_design(&err, c.pos[0]);
    return c.json ? vc_cli_print_json(vc_app_firmware_render_json(&r)) : VC_EXIT_OK;
}
