/* cmd_haptic.c - `vcoil haptic DESIGN --drive dip|press|finger`: the prototype in closed
 * loop against the acoustic action (src/haptic/haptic.c; docs/haptic.md). Parses,
 * calls, renders. */
#include <stddef.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "haptic/haptic.h"
#include "cli/cli.h"
#include "core/design.h"
#include "core/units.h"

static const char USAGE[] =
    "usage: vcoil haptic DESIGN [--drive dip|press|finger] [--speed V] [--velocity V]\n"
    "                    [--force F] [--finger-k K] [--finger-c C] [--finger-mass M]\n"
    "                    [--key-inertia I] [--model-key-mass M] [--update-rate F]\n"
    "                    [--window N] [--delay T]\n"
    "                    [--filter lr|lr1|kalman]\n"
    "                    [--felt-scale S] [--lead T] [--po-damping B] [--ideal] [--passivity]\n"
    "                    [--csv F.csv] [--plot23 F.png] [--plot21 F.png] [--plot-passivity F.png]\n"
    "                    [--action F.ini] [--set S.K=V]... [--json]\n"
    "The key, Hall pair (noise, ADC), filter, real-time action model (F_mod), eq. 8, drive\n"
    "and coil (RL, back-EMF) in closed loop, against the acoustic action driven alike\n"
    "(seed 000 3.3-3.4, Figs. 21 and 23).\n"
    "--drive dip     position-driven full dip and release at --speed (0.01 m/s, the LM1247)\n"
    "--drive press   a pressed touch reaching --velocity (0.3 m/s) at the key bed\n"
    "--drive finger  a finger (mass --finger-mass 20 g behind --finger-k 5 kN/m and\n"
    "                --finger-c 5 N s/m) pushed by --force (5 N) for 0.3 s\n"
    "--key-inertia   the key about its pivot without the coil (default: the action\n"
    "                file's key.inertia, 2.5e-3 kg m2 for the grand)\n"
    "--model-key-mass M  the action model's key at the front on a coupling to the\n"
    "                measured key (e.g. 0.02 kg; default 0: the measured key prescribed;\n"
    "                the grand only; docs/haptic.md)\n"
    "--update-rate, --window, --delay, --filter  override the design's loop settings\n"
    "--felt-scale S  the rendered action's felt stiffness times S (contact softening)\n"
    "--action F.ini  the action (grand or Stein's pzm) instead of the design's files.action\n"
    "--lead T        run the action model T ahead of the newest sample along the filter's\n"
    "                quadratic (default: the loop's mean delay, delay + half an update; 0:\n"
    "                causal, as before)\n"
    "--po-damping B  the passivity controller's largest damping at the coil (default: the\n"
    "                key's and the coil's mass over two updates; 0: off)\n"
    "--ideal         perfect plant and sensors (plant = the controller's model, no noise/ADC)\n"
    "--passivity     also the net energy over dip and release at 0.01-0.6 m/s and the\n"
    "                Z-width (stiffest passive virtual wall)\n"
    "Exit 4 when the loop puts energy into the key (active).\n";

typedef struct {
    vc_haptic_opts o;
    int passivity;
    const char *plot_pass;
    int bad;
} hap_cli;

static int on_opt(const char *name, const char *value, void *user)
{
    hap_cli *h = user;
    vc_haptic_opts *o = &h->o;
    vc_error err;
    vc_error_clear(&err);
    if (strcmp(name, "--drive") == 0)
        return vc_cli_choice(vc_haptic_drive_parse(value, &o->drive, &err), &err);
    if (strcmp(name, "--filter") == 0)
        return vc_cli_choice(vc_ctl_filter_parse(value, &o->co, &err), &err);
    /* the options that take a quantity: name, dimension, field */
#define Q(opt, dim, field) {opt, dim, offsetof(vc_haptic_opts, field)}
    static const struct {
        const char *name;
        vc_dim dim;
        size_t off;
    } qty[] = {Q("--speed", VC_DIM_VELOCITY, speed_m_per_s),
               Q("--velocity", VC_DIM_VELOCITY, velocity_m_per_s),
               Q("--force", VC_DIM_FORCE, force_N),
               Q("--finger-k", VC_DIM_STIFFNESS, finger_k_N_per_m),
               Q("--finger-c", VC_DIM_DAMPING, finger_c_N_s_per_m),
               Q("--finger-mass", VC_DIM_MASS, finger_mass_kg),
               Q("--key-inertia", VC_DIM_INERTIA, key_inertia_kg_m2),
               Q("--model-key-mass", VC_DIM_MASS, model_key_mass_kg),
               Q("--update-rate", VC_DIM_FREQUENCY, update_rate_Hz),
               Q("--delay", VC_DIM_TIME, delay_s),
               Q("--felt-scale", VC_DIM_NONE, felt_scale),
               Q("--lead", VC_DIM_TIME, lead_s),
               Q("--po-damping", VC_DIM_DAMPING, po_damping_N_s_per_m)};
#undef Q
    for (size_t k = 0; k < sizeof qty / sizeof qty[0]; k++)
        if (strcmp(name, qty[k].name) == 0) {
            double *v = (double *)(void *)((char *)o + qty[k].off);
            if (vc_cli_quantity(name, value, qty[k].dim, v))
                return 1;
            /* magnitudes, never negative (a negative one would silently mean "auto");
             * a lead is a loop delay, not a time jump (issue 27) */
            double lo = 0, hi = HUGE_VAL;
            if (strcmp(name, "--lead") == 0 || strcmp(name, "--delay") == 0)
                hi = 0.1;
            /* a key tip moves at a few m/s at most (docs/haptic.md: 0.01-0.6 m/s sweeps, the
             * hammer at 2.4 m/s); the loop rate as control.update_rate (issue 27: 1e-3 Hz
             * and 1e9 m/s ran with exit 0) */
            if (strcmp(name, "--velocity") == 0 || strcmp(name, "--speed") == 0)
                hi = 10.0;
            if (strcmp(name, "--update-rate") == 0) {
                const vc_key *key = vc_design_key(vc_design_find("control", "update_rate"));
                lo = key->min;
                hi = key->max;
            }
            if (!(*v >= lo) || *v > hi)
                return vc_cli_usage("%s: '%s' is out of range (%g..%g)", name, value, lo, hi);
            return 0;
        }
    if (strcmp(name, "--window") == 0) {
        char *end;
        long w = strtol(value, &end, 10);
        if (*end || w < 3 || w > VC_FW_MAX_WINDOW) {
            fprintf(stderr, "vcoil: error: --window: '%s' is not 3..%d\n", value, VC_FW_MAX_WINDOW);
            return 1;
        }
        o->filter_window = (int)w;
        return 0;
    }
    if (strcmp(name, "--ideal") == 0)
        o->ideal = 1;
    else if (strcmp(name, "--passivity") == 0)
        h->passivity = 1;
    else if (strcmp(name, "--csv") == 0)
        o->csv = value;
    else if (strcmp(name, "--plot23") == 0)
        o->plot23 = value;
    else if (strcmp(name, "--plot21") == 0)
        o->plot21 = value;
    else if (strcmp(name, "--plot-passivity") == 0)
        h->plot_pass = value;
    else if (strcmp(name, "--action") == 0)
        o->action = value;
    return 0;
}

int vc_cli_haptic(int argc, char **argv)
{
    static const char *const own[] = {"--drive", "--speed", "--velocity", "--force",
                                      "--finger-k", "--finger-c", "--finger-mass",
                                      "--key-inertia", "--model-key-mass", "--update-rate", "--delay", "--filter",
                                      "--felt-scale", "--lead", "--po-damping", "--window", "--csv", "--plot23",
                                      "--plot21", "--plot-passivity", "--action", NULL};
    static const char *const flags[] = {"--ideal", "--passivity", NULL};
    static const vc_cli_cmd cmd = {USAGE, own, flags, on_opt, 1, 1, NULL};
    vc_cli_common c;
    hap_cli h;
    memset(&h, 0, sizeof h);
    vc_haptic_opts_default(&h.o);
    vc_design_file *df = NULL;
    int rc = vc_cli_begin(argc, argv, &cmd, &h, &c, &df);
    if (rc != VC_CLI_GO_ON)
        return rc;
    const char *const out_names[] = {"--csv", "--plot23", "--plot21", "--plot-passivity"};
    const char *const outs[] = {h.o.csv, h.o.plot23, h.o.plot21, h.plot_pass};
    if ((rc = vc_cli_distinct_outputs(out_names, outs, 4)) != 0) {
        vc_design_free(&df);
        return rc;
    }
    vc_error err;
    vc_error_clear(&err);
    vc_haptic_result r;
    vc_haptic_passivity pr;
    memset(&pr, 0, sizeof pr);
    vc_status st = vc_haptic_run(&df->d, &h.o, &r, &err);
    if (st == VC_OK && (h.passivity || h.plot_pass)) {
        st = vc_haptic_passivity_run(&df->d, &h.o, NULL, 0, h.plot_pass, &pr, &err);
        if (st != VC_OK)
            vc_haptic_free(&r);
    }
    if (st != VC_OK) {
        vc_design_free(&df);
        return vc_cli_fail_design(&err, c.pos[0]);
    }
    FILE *fp = vc_cli_text(&c);
    vc_app_haptic_render_text(fp, c.pos[0], &h.o, &r);
    int active = r.W_dev_J > 0;
    if (h.passivity || h.plot_pass) {
        vc_app_haptic_passivity_render_text(fp, &pr);
        if (h.plot_pass)
            fprintf(fp, "  wrote %s\n", h.plot_pass);
        active = active || !pr.passive;
    }
    int code = active ? VC_EXIT_CHECK : VC_EXIT_OK;
    if (c.json) {
        cJSON *j = vc_app_haptic_render_json(&r);
        if (h.passivity || h.plot_pass)
            cJSON_AddItemToObject(j, "passivity", vc_app_haptic_passivity_render_json(&pr));
        int jc = vc_cli_print_json(j);
        if (jc)
            code = jc;
    }
    vc_haptic_free(&r);
    vc_design_free(&df);
    return code;
}
