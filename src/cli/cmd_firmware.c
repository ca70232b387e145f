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
    "              64 points\n";

typedef struct {
    const char *out, *kfx;
    vc_ctl_opts co;
} fw_opts;

static int on_opt(const char *name, const char *value, void *user)
{
    fw_opts *o = user;
    vc_error e;
    vc_error_clear(&e);
    if (strcmp(name, "-o") == 0) {
        o->out = value;
    } else if (strcmp(name, "--kfx") == 0) {
        o->kfx = value;
    } else if (strcmp(name, "--filter") == 0) {
        return vc_cli_choice(vc_ctl_filter_parse(value, &o->co, &e), &e);
    } else if (strcmp(name, "--kalman-q") == 0) {
        char *end;
        o->co.kalman_q = strtod(value, &end);
        if (*end || !(o->co.kalman_q > 0)) {
            fprintf(stderr, "vcoil: error: --kalman-q: '%s' is not a positive number\n", value);
            return 1;
        }
    } else if (strcmp(name, "--law") == 0) {
        return vc_cli_choice(vc_ctl_law_parse(value, &o->co.law, &e), &e);
    } else if (strcmp(name, "--no-dead-comp") == 0) {
        o->co.dead_comp = 0;
    }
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
    int rc = vc_cli_parse(argc, argv, own, flags, &c, on_opt, &o);
    if (rc)
        return rc;
    if (c.help) {
        fputs(USAGE, stdout);
        return VC_EXIT_OK;
    }
    if (c.n_pos != 1 || !o.out) {
        fputs(USAGE, stderr);
        return VC_EXIT_USAGE;
    }
    vc_design_file *df = NULL;
    if ((rc = vc_cli_load_design(c.pos[0], &c, &df)) != 0)
        return rc;
    vc_error err;
    vc_error_clear(&err);
    double *ky = NULL, *kk = NULL;
    vc_app_firmware_opts ao = {o.co, o.out, o.kfx};
    vc_app_firmware_result r;
    vc_status st = VC_OK;
    if (o.kfx) {
        st = vc_app_load_kfx(o.kfx, &ao.co.kfx_n, &ky, &kk, &err);
        ao.co.kfx_y_m = ky;
        ao.co.kfx_N_per_A = kk;
    }
    if (st == VC_OK)
        st = vc_app_firmware(&df->d, c.pos[0], &ao, &r, &err);
    free(ky);
    free(kk);
    if (st != VC_OK) {
        if (err.file[0] == '\0')
            snprintf(err.file, sizeof err.file, "%s", c.pos[0]);
        vc_design_free(&df);
        return vc_cli_fail(&err);
    }
    vc_app_firmware_render_text(c.json ? stderr : stdout, c.pos[0], &ao, &r);
    vc_design_free(&df);
    return c.json ? vc_cli_print_json(vc_app_firmware_render_json(&r)) : VC_EXIT_OK;
}
