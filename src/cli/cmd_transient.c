/* cmd_transient.c - `vcoil transient DESIGN --profile F`: the coil, drive and firmware
 * loop against a profile (paper 2.6 and 3.2), the checks of [limits], Figs. 12-14,
 * the loop's computation time, and turns (or any key) sweeps. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"

static const char USAGE[] =
    "usage: vcoil transient DESIGN --profile F [--sweep SECTION.KEY=FROM:TO:STEPS]\n"
    "                       [--plot PREFIX] [--csv F.csv] [--trace F.txt] [--filter lr|lr1|kalman]\n"
    "                       [--kalman-q Q] [--law zoh|eq9] [--pwm averaged|switched]\n"
    "                       [--no-dead-comp] [--l-analytic] [--seed N] [--set S.K=V]... [--json]\n"
    "Runs the firmware loop (Hall pair, regression or Kalman velocity filter, F_act = F_mod -\n"
    "m (a + g), feed-forward V = R i + L di/dt - Kf v; paper eqs. 2, 8, 9) on the coil circuit\n"
    "L di/dt = V - R(T) i + Kf v behind an H-bridge (supply, PWM, dead time), with sensors at\n"
    "their rate, noise and ADC, the update rate and delay, [plant] values that may differ\n"
    "from the controller's [control] ones, and a thermal lump. Checks against [limits]\n"
    "(voltage and current default to the drive's); exit 4 when one fails.\n"
    "--profile F     CSV profile or built-in kind (soft, double-blow)\n"
    "--sweep K=A:B:N run N values of a design key (e.g. coil.turns=150:300:16): table of passes\n"
    "--plot PREFIX   PREFIX_voltage.png (Fig. 12), PREFIX_force.png (Fig. 13), PREFIX_j.png (Fig. 14)\n"
    "--csv F         the time series (t, i, voltage terms, forces, j, T)\n"
    "--trace F       the loop's inputs and outputs, for the host firmware build (tests/firmware)\n"
    "--filter        lr: parabola regression (v and a), lr1: line (a = 0), kalman: constant-acceleration\n"
    "--kalman-q Q    Kalman white-jerk density in m2/s5 (default 1e6)\n"
    "--law           zoh: eq. 9 discretised exactly for a held voltage (default); eq9: backward difference\n"
    "--pwm           averaged (default) or switched: each PWM edge and dead time resolved\n"
    "--no-dead-comp  do not compensate the bridge dead time in the command\n"
    "--l-analytic    where plant.l / control.l are auto, the plant's and the controller's L is\n"
    "                the analytic estimate (default: the FEM's incremental dpsi/di at the design\n"
    "                current with the end turns, the device's; Kf is the FEM's either way)\n"
    "--seed N        sensor noise seed (default 1)\n"
    "--kfx F.csv     the plant's Kf over the stroke: columns x_m and Kf_N_per_A, or x_m, i_A\n"
    "                and F_N (a `vcoil fem --stroke --csv` table or a bench record; x is the\n"
    "                coil displacement along +y, a press moves it to -x); the controller\n"
    "                keeps its constant Kf, so the force error shows what that costs\n"
    "--kfx-comp      the controller compensates with the same Kf(x) (as `vcoil firmware\n"
    "                --kfx` writes it into the header)\n";

typedef struct {
    const char *profile, *sweep, *plot, *csv, *trace, *kfx;
    vc_ctl_opts co;
    /* the plant's Kf(x) table of --kfx (owned); kfx_comp: the controller's too */
    int kfx_n, kfx_comp;
    double *kfx_y, *kfx_k;
    int l_analytic; /* --l-analytic */
} tran_opts;

/* The app layer's options for this command line and profile. */
static vc_app_transient_opts app_opts(const tran_opts *o, const vc_profile *prof)
{
    vc_app_transient_opts a = {o->co, prof, o->profile, o->kfx_n, o->kfx_comp, o->kfx_y, o->kfx_k,
                               1, o->plot, o->csv, o->trace, o->l_analytic, NULL, NULL, NULL, 0};
    return a;
}

static int on_opt(const char *name, const char *value, void *user)
{
    tran_opts *o = user;
    int ctl = vc_cli_ctl_opt(name, value, &o->co);
    if (ctl >= 0)
        return ctl;
    if (strcmp(name, "--profile") == 0)
        o->profile = value;
    else if (strcmp(name, "--sweep") == 0)
        o->sweep = value;
    else if (strcmp(name, "--plot") == 0)
        o->plot = value;
    else if (strcmp(name, "--csv") == 0)
        o->csv = value;
    else if (strcmp(name, "--trace") == 0)
        o->trace = value;
    else if (strcmp(name, "--kfx") == 0)
        o->kfx = value;
    else if (strcmp(name, "--pwm") == 0) {
        if (strcmp(value, "averaged") == 0)
            o->co.pwm = VC_TRAN_AVERAGED;
        else if (strcmp(value, "switched") == 0)
            o->co.pwm = VC_TRAN_SWITCHED;
        else {
            fprintf(stderr, "vcoil: error: --pwm: '%s' is not averaged or switched\n", value);
            return 1;
        }
    } else if (strcmp(name, "--kfx-comp") == 0) {
        o->kfx_comp = 1;
    } else if (strcmp(name, "--l-analytic") == 0) {
        o->l_analytic = 1;
    } else if (strcmp(name, "--seed") == 0) {
        char *end;
        unsigned long long s = strtoull(value, &end, 10);
        if (*end || end == value) {
            fprintf(stderr, "vcoil: error: --seed: '%s' is not a whole number\n", value);
            return 1;
        }
        o->co.seed = s;
    }
    return 0;
}

static int do_sweep(const vc_cli_common *c, const tran_opts *o, const vc_profile *prof)
{
    vc_sweep sw;
    int rc = vc_cli_sweep_parse(o->sweep, &sw);
    if (rc)
        return rc;
    vc_design_file *df = NULL;
    if ((rc = vc_cli_load_design(c->pos[0], c, &df)) != 0)
        return rc;
    vc_app_transient_opts ao = app_opts(o, prof);
    vc_app_transient_sweep_result r;
    vc_error err;
    vc_error_clear(&err);
    vc_status st = vc_app_transient_sweep(df, &ao, &sw, c->n_sets + 1, &r, &err);
    vc_design_free(&df);
    vc_app_transient_sweep_render_text(vc_cli_text(c), c->pos[0], o->profile, &sw, &r,
                                       st == VC_OK);
    rc = vc_cli_done(st, &err, st == VC_OK && c->json ? vc_app_transient_sweep_render_json(&sw, &r) : NULL);
    vc_app_transient_sweep_free(&r);
    return rc;
}

/* One run with the files and the loop timing. */
static int do_one(const vc_cli_common *c, const tran_opts *o, const vc_profile *prof)
{
    vc_design_file *df = NULL;
    int rc = vc_cli_load_design(c->pos[0], c, &df);
    if (rc)
        return rc;
    vc_app_transient_opts ao = app_opts(o, prof);
    vc_app_transient_result r;
    vc_error err;
    vc_error_clear(&err);
    ao.design_file = df->path[0] ? df->path : NULL; /* measured values' records */
    ao.lxi_auto = 1; /* the plant's L_inc(x, i) (docs/transient.md; not for sweeps: a table a point) */
    vc_status st = vc_app_transient(&df->d, c->pos[0], &ao, &r, &err);
    vc_design_free(&df);
    if (st != VC_OK) {
        rc = vc_cli_fail_design(&err, c->pos[0]);
    } else {
        vc_app_transient_render_text(vc_cli_text(c), c->pos[0], &ao, &r);
        rc = r.r->pass ? VC_EXIT_OK : VC_EXIT_CHECK;
        int jr = c->json ? vc_cli_print_json(vc_app_transient_render_json(&r)) : 0;
        if (jr)
            rc = jr;
    }
    vc_app_transient_free(&r);
    return rc;
}

int vc_cli_transient(int argc, char **argv);
int vc_cli_transient(int argc, char **argv)
{
    static const char *const own[] = {"--profile", "--sweep", "--plot", "--csv", "--trace",
                                      "--filter", "--kalman-q", "--law", "--pwm", "--seed",
                                      "--kfx", NULL};
    static const char *const flags[] = {"--no-dead-comp", "--kfx-comp", "--l-analytic", NULL};
    static const vc_cli_cmd cmd = {USAGE, own, flags, on_opt, 1, 1, NULL};
    vc_cli_common c;
    tran_opts o;
    memset(&o, 0, sizeof o);
    vc_ctl_opts_default(&o.co);
    int rc = vc_cli_begin(argc, argv, &cmd, &o, &c, NULL);
    if (rc != VC_CLI_GO_ON)
        return rc;
    const char *const out_names[] = {"--csv", "--trace"};
    const char *const outs[] = {o.csv, o.trace};
    if ((rc = vc_cli_distinct_outputs(out_names, outs, 2)) != 0)
        return rc;
    if (!o.profile)
        return vc_cli_usage("transient needs --profile F (a CSV profile or a built-in kind: soft, "
                            "double-blow)");
    vc_error err;
    vc_error_clear(&err);
    vc_profile *prof = NULL;
    char action[VC_PATH_MAX];
    if (vc_device_get_profile(o.profile, vc_cli_default_action(action, sizeof action), &prof, &err) != VC_OK)
        return vc_cli_fail(&err);
    if (o.kfx_comp && !o.kfx)
        return vc_cli_usage("--kfx-comp needs --kfx F.csv");
    if (o.kfx && vc_ctl_load_kfx(o.kfx, &o.kfx_n, &o.kfx_y, &o.kfx_k, &err) != VC_OK)
        rc = vc_cli_fail(&err);
    else
        rc = o.sweep ? do_sweep(&c, &o, prof) : do_one(&c, &o, prof);
    vc_profile_free(&prof);
    free(o.kfx_y);
    free(o.kfx_k);
    return rc;
}
