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
    if (strcmp(name, "-o") == 0) {
        o->out = value;
    } else if (strcmp(name, "--kfx") == 0) {
        o->kfx = value;
    } else if (strcmp(name, "--filter") == 0) {
        if (strcmp(value, "lr") == 0) {
            o->co.filter = VC_FW_FILTER_LR;
            o->co.lr_degree = 2;
        } else if (strcmp(value, "lr1") == 0) {
            o->co.filter = VC_FW_FILTER_LR;
            o->co.lr_degree = 1;
        } else if (strcmp(value, "kalman") == 0) {
            o->co.filter = VC_FW_FILTER_KALMAN;
        } else {
            fprintf(stderr, "vcoil: error: --filter: '%s' is not lr, lr1 or kalman\n", value);
            return 1;
        }
    } else if (strcmp(name, "--kalman-q") == 0) {
        char *end;
        o->co.kalman_q = strtod(value, &end);
        if (*end || !(o->co.kalman_q > 0)) {
            fprintf(stderr, "vcoil: error: --kalman-q: '%s' is not a positive number\n", value);
            return 1;
        }
    } else if (strcmp(name, "--law") == 0) {
        if (strcmp(value, "zoh") == 0)
            o->co.law = VC_FW_LAW_ZOH;
        else if (strcmp(value, "eq9") == 0)
            o->co.law = VC_FW_LAW_EQ9;
        else {
            fprintf(stderr, "vcoil: error: --law: '%s' is not zoh or eq9\n", value);
            return 1;
        }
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
    vc_fw_params *fw = malloc(sizeof *fw);
    vc_tran_params pl;
    vc_afile f;
    int opened = 0;
    double *ky = NULL, *kk = NULL;
    vc_status st = fw ? VC_OK : vc_error_set(&err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    if (st == VC_OK && o.kfx) {
        st = vc_cli_load_kfx(o.kfx, &o.co.kfx_n, &ky, &kk, &err);
        o.co.kfx_y_m = ky;
        o.co.kfx_N_per_A = kk;
    }
    if (st == VC_OK)
        st = vc_ctl_from_design(&df->d, &o.co, fw, &pl, &err);
    free(ky);
    free(kk);
    if (st == VC_OK) {
        const char *inputs[1] = {c.pos[0]};
        st = vc_afile_open(&f, o.out, inputs, 1, &err);
        opened = st == VC_OK;
    }
    if (st == VC_OK && vc_ctl_header_write(f.fp, fw, &pl, c.pos[0]) != VC_OK)
        st = vc_error_set(&err, VC_ERR_IO, o.out, 0, "cannot write the header");
    if (st == VC_OK) {
        st = vc_afile_commit(&f, &err);
        opened = 0;
    }
    if (opened)
        vc_afile_abort(&f);
    if (st != VC_OK) {
        if (err.file[0] == '\0')
            snprintf(err.file, sizeof err.file, "%s", c.pos[0]);
        rc = vc_cli_fail(&err);
        goto done;
    }
    FILE *hp = c.json ? stderr : stdout;
    fprintf(hp, "firmware parameters of %s -> %s\n", c.pos[0], o.out);
    fprintf(hp, "  Kf %.6g N/A, R %.6g ohm, L %.6g mH, m %.4g g; supply %.4g V, i max %.4g A\n",
            fw->kf_N_per_A, fw->r_ohm, fw->l_H * 1e3, fw->mass_kg * 1e3, fw->supply_V,
            fw->current_max_A);
    fprintf(hp, "  sensors every %.4g us, update every %.4g us; %s filter over %d samples\n",
            fw->sample_period_s * 1e6, fw->update_period_s * 1e6,
            fw->filter == VC_FW_FILTER_KALMAN ? "Kalman" : "regression", fw->window);
    if (fw->kfx_n > 0)
        fprintf(hp, "  Kf(x) compensation: %d points from y = %.4g mm every %.4g mm (from %s)\n",
                fw->kfx_n, fw->kfx_y0_m * 1e3, fw->kfx_dy_m * 1e3, o.kfx);
    if (c.json) {
        cJSON *j = cJSON_CreateObject();
        cJSON_AddStringToObject(j, "header", o.out);
        vc_cli_json_num(j, "Kf_N_per_A", fw->kf_N_per_A);
        vc_cli_json_num(j, "R_ohm", fw->r_ohm);
        vc_cli_json_num(j, "L_H", fw->l_H);
        vc_cli_json_num(j, "mass_kg", fw->mass_kg);
        vc_cli_json_num(j, "sample_period_s", fw->sample_period_s);
        vc_cli_json_num(j, "update_period_s", fw->update_period_s);
        cJSON_AddNumberToObject(j, "filter_window", fw->window);
        rc = vc_cli_print_json(j);
    }
done:
    free(fw);
    vc_design_free(&df);
    return rc;
}
