/* cmd_profile.c - `vcoil profile gen|check`: built-in force profiles and profile checks. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"
#include "core/units.h"

static const char USAGE[] =
    "usage: vcoil profile gen KIND -o FILE.csv [--touch pressed|struck --velocity V]\n"
    "                         [--touch mass --mass M] [--action FILE.ini] [--dt S]\n"
    "                         [--events E.csv] [--plot F.png] [--json]\n"
    "       vcoil profile regulate [--action FILE.ini] [--mass M] [--json]\n"
    "       vcoil profile check FILE.csv... [--json] [--plot F.png] [--design D [--set S.K=V]...]\n"
    "                         [--paper] [--R OHM --Kf N/A] [--m-coil MASS] [--gravity G]\n"
    "                         [--window N]\n"
    "gen: KIND is static-dip (full dip and release at 0.01 m/s), soft (a struck key held at\n"
    "  full dip, 0.2 s), double-blow (two strikes, 0.5 s), spring-escapement (paper 3.2: a\n"
    "  virtual spring disconnected at --escape-at, stiffness --spring-k) or custom (one\n"
    "  strike with --touch and --velocity, the key-front speed). The action model's\n"
    "  parameters come from --action (default data/actions/grand.ini if present, else the\n"
    "  built-in copy of it; data/actions/stein.ini is Stein's Prellzungenmechanik). Speeds\n"
    "  are for the grand's 10 mm dip and scale with the action's. --touch mass lets a mass\n"
    "  (--mass, default 400 g) fall on the key front (seed 001 4.2.2). --events writes\n"
    "  every contact's on and off times (CSV, also relative to the string impact, the peak\n"
    "  hammer deceleration). --plot draws F_mod and F_act against time, for static-dip the\n"
    "  force at the key front against the key-front dip (paper Fig. 23), and with --events\n"
    "  the time-event diagram under the hammer and key velocities (seed 001 Figs. 9, 11).\n"
    "regulate: the PZM's regulation study (seed 001 4.2.1): the pawl stop moved from -1.4\n"
    "  to +0.25 mm, the escapement height, the hammer speed at the string and whether the\n"
    "  action works, under the falling mass.\n"
    "check: validates (columns t_s,x_m,F_N, optional v_m_per_s,a_m_per_s2) and summarises:\n"
    "  duration, sample rate, stroke, peak/RMS force, peak force rate, peak v and a, and\n"
    "  integral F_act^2 dt with F_act = F - m_coil (a + g) (paper eq. 8). The Joule energy\n"
    "  E_j = R/Kf^2 times it is given for --design D (R, Kf and coil mass of the analytic\n"
    "  model), --paper (R 10.78 ohm, Kf 32.7 N/A, 70 g: Tables 1-2) or --R/--Kf; each of\n"
    "  them also prints E_j for the paper's actuator and, for a file named *soft* or\n"
    "  *double*, the comparison with the paper's Table 1 (0.036 J and 0.11 J).\n"
    "  --m-coil overrides the coil mass (default 70 g), --gravity the g of eq. 8 (9.80665).\n"
    "  Non-uniform samples are resampled (Steffen monotone cubic) onto the median step;\n"
    "  missing v and a come from the centred least-squares parabola over --window samples\n"
    "  (odd, default: 2 ms worth, at least 5).\n"
    "  --plot draws F (and F_act), x, v and a against time, one curve per file.\n";

typedef struct {
    const char *out, *action, *plot, *design, *touch, *events;
    double velocity, dt, spring_k, escape_at, m_coil, gravity, R, Kf, mass;
    int have_velocity, have_m_coil, have_R, have_Kf, have_mass, paper;
    int window;
    int bad;
} prof_opts;

static int on_opt(const char *name, const char *value, void *user)
{
    prof_opts *o = user;
    if (!strcmp(name, "-o"))
        o->out = value;
    else if (!strcmp(name, "--action"))
        o->action = value;
    else if (!strcmp(name, "--plot"))
        o->plot = value;
    else if (!strcmp(name, "--design"))
        o->design = value;
    else if (!strcmp(name, "--touch"))
        o->touch = value;
    else if (!strcmp(name, "--events"))
        o->events = value;
    else if (!strcmp(name, "--mass")) {
        o->have_mass = 1;
        return vc_cli_quantity(name, value, VC_DIM_MASS, &o->mass);
    }
    else if (!strcmp(name, "--paper"))
        o->paper = 1;
    else if (!strcmp(name, "--window")) {
        char *end = NULL;
        long w = strtol(value, &end, 10);
        if (!end || *end || w < 5 || w > VC_LRF_MAX_WINDOW) {
            fprintf(stderr, "vcoil: error: --window %s (expected 5 to %d samples)\n", value,
                    VC_LRF_MAX_WINDOW);
            return 1;
        }
        o->window = (int)w;
    }
    else if (!strcmp(name, "--velocity")) {
        o->have_velocity = 1;
        return vc_cli_quantity(name, value, VC_DIM_VELOCITY, &o->velocity);
    } else if (!strcmp(name, "--dt"))
        return vc_cli_quantity(name, value, VC_DIM_TIME, &o->dt);
    else if (!strcmp(name, "--spring-k"))
        return vc_cli_quantity(name, value, VC_DIM_STIFFNESS, &o->spring_k);
    else if (!strcmp(name, "--escape-at"))
        return vc_cli_quantity(name, value, VC_DIM_LENGTH, &o->escape_at);
    else if (!strcmp(name, "--m-coil")) {
        o->have_m_coil = 1;
        return vc_cli_quantity(name, value, VC_DIM_MASS, &o->m_coil);
    } else if (!strcmp(name, "--gravity"))
        return vc_cli_quantity(name, value, VC_DIM_ACCELERATION, &o->gravity);
    else if (!strcmp(name, "--R")) {
        o->have_R = 1;
        return vc_cli_quantity(name, value, VC_DIM_RESISTANCE, &o->R);
    } else if (!strcmp(name, "--Kf")) {
        o->have_Kf = 1;
        return vc_cli_quantity(name, value, VC_DIM_FORCE_PER_CURRENT, &o->Kf);
    }
    return 0;
}

/* ---- plots ---- */

static int cmd_gen(const vc_cli_common *c, const prof_opts *o)
{
    if (c->n_pos != 1)
        return vc_cli_usage("profile gen needs one KIND");
    if (!o->out)
        return vc_cli_usage("profile gen needs -o FILE.csv");
    vc_error err;
    vc_error_clear(&err);
    char data[VC_PATH_MAX];
    vc_proftool_gen_opts go = {
        .action = o->action, .out = o->out, .plot = o->plot, .events = o->events};
    if (vc_cli_data_dir(data, sizeof data, &err) == VC_OK)
        go.data_dir = data;
    if (vc_profile_kind_parse(c->pos[0], &go.kind, &err) != VC_OK)
        return vc_cli_usage("%s", err.msg);
    vc_gen_opts_default(&go.go);
    if (o->touch && vc_touch_parse(o->touch, &go.go.touch, &err) != VC_OK)
        return vc_cli_usage("--touch %s (expected pressed, struck or mass)", o->touch);
    if ((o->touch || o->have_velocity || o->have_mass) && go.kind != VC_PROFILE_CUSTOM)
        return vc_cli_usage("--touch, --velocity and --mass go with the custom kind");
    if (o->have_mass && go.go.touch != VC_TOUCH_MASS)
        return vc_cli_usage("--mass goes with --touch mass");
    if (o->have_velocity && go.go.touch == VC_TOUCH_MASS)
        return vc_cli_usage("--velocity does not go with --touch mass (the mass sets the speed)");
    if (o->have_velocity)
        go.go.velocity_m_per_s = o->velocity;
    if (o->have_mass)
        go.go.mass_kg = o->mass;
    if (o->dt > 0.0)
        go.go.dt_s = o->dt;
    if (o->spring_k > 0.0)
        go.go.spring_k_N_per_m = o->spring_k;
    if (o->escape_at > 0.0)
        go.go.spring_escape_m = o->escape_at;
    vc_proftool_gen_result r;
    vc_status st = vc_proftool_gen(&go, &r, &err);
    if (st == VC_OK)
        vc_app_profile_gen_render_text(vc_cli_text(c), &r);
    int rc = vc_cli_done(st, &err, st == VC_OK && c->json ? vc_app_profile_gen_render_json(&r) : NULL);
    vc_proftool_gen_free(&r);
    return rc;
}

static int cmd_regulate(const vc_cli_common *c, const prof_opts *o)
{
    if (c->n_pos != 0)
        return vc_cli_usage("profile regulate takes no positional argument");
    /* it prints the study and writes nothing: an output or a generator option would
     * be silently ignored */
    const char *unused = o->out ? "-o" : o->plot ? "--plot" : o->events ? "--events"
                       : o->design ? "--design" : o->touch ? "--touch"
                       : o->have_velocity ? "--velocity" : o->dt > 0.0 ? "--dt"
                       : o->spring_k > 0.0 ? "--spring-k" : o->escape_at > 0.0 ? "--escape-at"
                       : o->have_m_coil ? "--m-coil" : o->have_R ? "--R" : o->have_Kf ? "--Kf"
                       : o->gravity > 0.0 ? "--gravity" : o->window ? "--window"
                       : o->paper ? "--paper" : NULL;
    if (unused)
        return vc_cli_usage("profile regulate takes no %s: it prints the regulation study "
                            "(--json for the numbers); it takes --action and --mass",
                            unused);
    vc_proftool_regulate_opts ro = {.action = o->action, .mass_kg = o->have_mass ? o->mass : 0.0};
    vc_proftool_regulate_result r;
    vc_error err;
    vc_error_clear(&err);
    vc_status st = vc_proftool_regulate(&ro, &r, &err);
    if (st == VC_OK)
        vc_app_profile_regulate_render_text(vc_cli_text(c), &r);
    return vc_cli_done(st, &err, st == VC_OK && c->json ? vc_app_profile_regulate_render_json(&r) : NULL);
}

/* R, Kf and the coil mass for E_j: --design (the analytic model), --paper or --R/--Kf. */
static int check_ej(const vc_cli_common *c, const prof_opts *o, vc_proftool_check_opts *co)
{
    if (o->design) {
        vc_design_file *df = NULL;
        int rc = vc_cli_load_design(o->design, c, &df);
        if (rc != VC_EXIT_OK)
            return rc;
        vc_app_model_result m;
        vc_error err;
        vc_error_clear(&err);
        vc_status st = vc_app_model(&df->d, NULL, &m, &err);
        vc_design_free(&df);
        if (st != VC_OK)
            return vc_cli_fail(&err);
        co->R_ohm = m.a.R_ohm;
        co->Kf_N_per_A = m.a.Kf_N_per_A;
        if (!o->have_m_coil)
            co->m_coil_kg = m.a.mass_kg;
        co->have_ej = 1;
        co->ej_source = o->design;
    } else if (o->paper) {
        vc_proftool_paper_actuator(&co->R_ohm, &co->Kf_N_per_A);
        co->have_ej = 1;
        co->ej_source = "paper Tables 1-2";
    }
    if (o->have_R) {
        if (!(o->R > 0.0) || !(o->Kf > 0.0))
            return vc_cli_usage("--R and --Kf must be > 0");
        co->R_ohm = o->R;
        co->Kf_N_per_A = o->Kf;
        co->have_ej = 1;
        co->ej_source = "--R/--Kf";
    }
    return VC_EXIT_OK;
}

static int cmd_check(const vc_cli_common *c, const prof_opts *o)
{
    if (c->n_pos < 1)
        return vc_cli_usage("profile check needs FILE.csv");
    if (c->n_pos > VC_PROFTOOL_MAX_FILES)
        return vc_cli_usage("profile check takes at most %d files", VC_PROFTOOL_MAX_FILES);
    if (o->have_R != o->have_Kf)
        return vc_cli_usage("--R and --Kf go together");
    vc_proftool_check_opts co;
    vc_proftool_check_opts_default(&co);
    if (o->have_m_coil)
        co.m_coil_kg = o->m_coil;
    if (o->gravity != 0.0)
        co.g_m_per_s2 = o->gravity;
    int rc = check_ej(c, o, &co);
    if (rc != VC_EXIT_OK)
        return rc;
    co.n = c->n_pos;
    for (int k = 0; k < co.n; k++)
        co.files[k] = c->pos[k];
    co.window = o->window;
    co.plot = o->plot;
    vc_proftool_check_result r;
    vc_error err;
    vc_error_clear(&err);
    vc_status st = vc_proftool_check(&co, &r, &err);
    if (r.n == co.n) /* all loaded: the summary also when the plot failed */
        vc_app_profile_check_render_text(vc_cli_text(c), &co, &r);
    rc = vc_cli_done(st, &err, st == VC_OK && c->json ? vc_app_profile_check_render_json(&co, &r) : NULL);
    vc_proftool_check_free(&r);
    return rc;
}

int vc_cli_profile(int argc, char **argv)
{
    if (argc < 2 || !strcmp(argv[1], "--help") || !strcmp(argv[1], "-h")) {
        fputs(USAGE, argc < 2 ? stderr : stdout);
        return argc < 2 ? VC_EXIT_USAGE : VC_EXIT_OK;
    }
    static const char *const own[] = {"-o",         "--action", "--plot",    "--design",
                                      "--touch",    "--velocity", "--dt",    "--spring-k",
                                      "--escape-at", "--m-coil", "--gravity", "--R",
                                      "--Kf",       "--window", "--mass",  "--events", NULL};
    static const char *const flags[] = {"--paper", NULL};
    static const vc_cli_cmd cmd = {USAGE, own, flags, on_opt, 0, VC_CLI_MAX_POS, NULL};
    prof_opts o;
    memset(&o, 0, sizeof o);
    vc_cli_common c;
    int rc = vc_cli_begin(argc - 1, argv + 1, &cmd, &o, &c, NULL);
    if (rc != VC_CLI_GO_ON)
        return rc;
    const char *const out_names[] = {"-o", "--plot"};
    const char *const outs[] = {o.out, o.plot};
    if ((rc = vc_cli_distinct_outputs(out_names, outs, 2)) != 0)
        return rc;
    if (!strcmp(argv[1], "gen"))
        return cmd_gen(&c, &o);
    if (!strcmp(argv[1], "check"))
        return cmd_check(&c, &o);
    if (!strcmp(argv[1], "regulate"))
        return cmd_regulate(&c, &o);
    return vc_cli_usage("unknown profile sub-command '%s' (expected gen, check or regulate)",
                        argv[1]);
}
