/* cmd_profile.c - `vcoil profile gen|check`: built-in force profiles and profile checks. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "actuator/actuator.h"
#include "cli/cli.h"
#include "app/plot.h"
#include "core/units.h"
#include "profiles/action.h"
#include "profiles/profiles.h"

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

#define PAPER_R_OHM 10.78
#define PAPER_KF_N_PER_A 32.7
#define PAPER_M_COIL_KG 0.070
#define PAPER_EJ_SOFT_J 0.036
#define PAPER_EJ_DOUBLE_J 0.11
#define PAPER_PJ_SOFT_W 0.18
#define PAPER_PJ_DOUBLE_W 0.22
#define DEFAULT_ACTION "actions/grand.ini" /* under the data directory */

typedef struct {
    const char *out, *action, *plot, *design, *touch, *events;
    double velocity, dt, spring_k, escape_at, m_coil, gravity, R, Kf, mass;
    int have_velocity, have_m_coil, have_R, have_Kf, have_mass, paper;
    int window;
    int bad;
} prof_opts;

static int parse_qty(const char *opt, const char *value, vc_dim dim, double *out)
{
    vc_error err;
    vc_error_clear(&err);
    if (vc_units_parse(value, dim, out, &err) != VC_OK) {
        fprintf(stderr, "vcoil: error: %s: %s\n", opt, err.msg);
        return 1;
    }
    return 0;
}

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
        return parse_qty(name, value, VC_DIM_MASS, &o->mass);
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
        return parse_qty(name, value, VC_DIM_VELOCITY, &o->velocity);
    } else if (!strcmp(name, "--dt"))
        return parse_qty(name, value, VC_DIM_TIME, &o->dt);
    else if (!strcmp(name, "--spring-k"))
        return parse_qty(name, value, VC_DIM_STIFFNESS, &o->spring_k);
    else if (!strcmp(name, "--escape-at"))
        return parse_qty(name, value, VC_DIM_LENGTH, &o->escape_at);
    else if (!strcmp(name, "--m-coil")) {
        o->have_m_coil = 1;
        return parse_qty(name, value, VC_DIM_MASS, &o->m_coil);
    } else if (!strcmp(name, "--gravity"))
        return parse_qty(name, value, VC_DIM_ACCELERATION, &o->gravity);
    else if (!strcmp(name, "--R")) {
        o->have_R = 1;
        return parse_qty(name, value, VC_DIM_RESISTANCE, &o->R);
    } else if (!strcmp(name, "--Kf")) {
        o->have_Kf = 1;
        return parse_qty(name, value, VC_DIM_FORCE_PER_CURRENT, &o->Kf);
    }
    return 0;
}

/* ---- plots ---- */

static int plot_profiles(const char *path, vc_profile *const *p, const char *const *names, int n,
                         double m_coil, double g)
{
    enum { MAXF = 8 };
    if (n > MAXF)
        n = MAXF;
    vc_series sF[2 * MAXF], sx[MAXF], sv[MAXF], sa[MAXF];
    double *fa[MAXF] = {0}, *xmm[MAXF] = {0};
    int ns = 0, rc = VC_EXIT_OK;
    for (int k = 0; k < n; k++) {
        fa[k] = malloc((size_t)p[k]->n * sizeof(double));
        xmm[k] = malloc((size_t)p[k]->n * sizeof(double));
        if (!fa[k] || !xmm[k]) {
            fprintf(stderr, "vcoil: error: out of memory for the plot\n");
            rc = VC_EXIT_NUMERIC;
            goto cleanup;
        }
        for (int i = 0; i < p[k]->n; i++) {
            fa[k][i] = p[k]->F_N[i] - m_coil * (p[k]->a_m_per_s2[i] + g);
            xmm[k][i] = 1e3 * p[k]->x_m[i];
        }
        int col = 2 + k % 7; /* one colour per file in every panel */
        sF[ns++] = (vc_series){names[k], p[k]->t_s, p[k]->F_N, p[k]->n, VC_LINE_SOLID, col};
        sF[ns++] = (vc_series){n == 1 ? "F_act (eq. 8)" : NULL, p[k]->t_s, fa[k], p[k]->n,
                               VC_LINE_DASHED, n == 1 ? 3 : col};
        sx[k] = (vc_series){NULL, p[k]->t_s, xmm[k], p[k]->n, VC_LINE_SOLID, col};
        sv[k] = (vc_series){NULL, p[k]->t_s, p[k]->v_m_per_s, p[k]->n, VC_LINE_SOLID, col};
        sa[k] = (vc_series){NULL, p[k]->t_s, p[k]->a_m_per_s2, p[k]->n, VC_LINE_SOLID, col};
    }
    vc_panel panels[4] = {{"F_mod, F_act (N)", sF, ns, 0},
                          {"coil x (mm)", sx, n, 0},
                          {"coil v (m/s)", sv, n, 0},
                          {"coil a (m/s2)", sa, n, 0}};
    char title[160];
    snprintf(title, sizeof title,
             "paper Fig. 10: F_mod solid, F_act (eq. 8, %.3g g coil) dashed",
             1e3 * m_coil);
    vc_figure fig = {title, "t (s)", 0, 0, 0};
    vc_error err;
    vc_error_clear(&err);
    if (vc_plot_panels(path, &fig, panels, 4, &err) != VC_OK)
        rc = vc_cli_fail(&err);
cleanup:
    for (int k = 0; k < n; k++) {
        free(fa[k]);
        free(xmm[k]);
    }
    return rc;
}

/* Fig. 23: force at the key front against the key-front dip, press and release,
 * with the phase boundaries of seed 000 3.4 as vertical lines: A setting in motion,
 * B from the damper contact, C from the jack toe meeting the let-off button to the
 * jack's escape (the harsh point), D from the key bed. The lower panel repeats
 * phases A-C (dip below the key bed) at a scale where their 0.5-2 N are legible. */
static int plot_static_dip(const char *path, const vc_action_params *ap, const vc_action_result *r)
{
    enum { NMARK = 4 };
    const vc_profile *p = r->profile;
    int n = p->n;
    size_t sz = (size_t)n * sizeof(double);
    double *xd = malloc(sz), *xu = malloc(sz), *fd = malloc(sz), *fu = malloc(sz);
    double *fa = malloc(sz);
    int nd = 0, nu = 0, nd2 = 0, nu2 = 0, rc = VC_EXIT_OK;
    if (!xd || !xu || !fd || !fu || !fa) {
        fprintf(stderr, "vcoil: error: out of memory for the plot\n");
        rc = VC_EXIT_NUMERIC;
        goto cleanup;
    }
    /* press samples first, in dip order (the press is monotone), then release */
    for (int i = 0; i < n; i++)
        if (p->v_m_per_s[i] > 1e-6) {
            xd[nd] = 1e3 * r->x_front_m[i];
            fa[nd] = r->F_front_action_N[i];
            fd[nd++] = r->F_front_N[i];
        } else if (p->v_m_per_s[i] < -1e-6) {
            xu[nu] = 1e3 * r->x_front_m[i];
            fu[nu++] = r->F_front_N[i];
        }
    const double bed_mm = 1e3 * ap->key_bottom_m;
    while (nd2 < nd && xd[nd2] <= bed_mm)
        nd2++;
    for (int i = 0; i < nu; i++) /* release runs from the bottom up: skip the bed part */
        if (xu[i] > bed_mm)
            nu2 = i + 1;
    /* y extent of each panel, for the marker lines */
    double lo[2] = {0.0, 0.0}, hi[2] = {0.0, 0.0};
    for (int i = 0; i < nd; i++) {
        int zoom = i < nd2;
        for (int k = 0; k < 1 + zoom; k++) {
            double v[2] = {fd[i], fa[i]};
            for (int q = 0; q < 2; q++) {
                lo[k] = v[q] < lo[k] ? v[q] : lo[k];
                hi[k] = v[q] > hi[k] ? v[q] : hi[k];
            }
        }
    }
    for (int i = 0; i < nu; i++)
        for (int k = 0; k < 1 + (i >= nu2); k++) {
            lo[k] = fu[i] < lo[k] ? fu[i] : lo[k];
            hi[k] = fu[i] > hi[k] ? fu[i] : hi[k];
        }
    /* phase boundaries on the press: dips at the event times */
    double mark_mm[NMARK] = {-1.0, -1.0, -1.0, bed_mm};
    double t_ev[3] = {r->ev.t_damper, r->ev.n_trip > 0 ? r->ev.t_trip[0] : -1.0,
                      r->ev.n_letoff > 0 ? r->ev.t_letoff[0] : -1.0};
    for (int k = 0; k < 3; k++)
        if (t_ev[k] >= 0.0) {
            int i = (int)(t_ev[k] / p->dt_s + 0.5);
            if (i >= 0 && i < n)
                mark_mm[k] = 1e3 * r->x_front_m[i];
        }
    static const char *const what[NMARK] = {"B: damper,", "C: button,", "let-off,",
                                            "D: key bed,"};
    char lab[NMARK][48];
    double mx[NMARK][2], my[2][2];
    for (int k = 0; k < 2; k++) {
        my[k][0] = lo[k];
        my[k][1] = hi[k];
    }
    vc_series s1[3 + NMARK], s2[3 + NMARK];
    s1[0] = (vc_series){"press", xd, fd, nd, VC_LINE_SOLID, 2};
    s1[1] = (vc_series){"release", xu, fu, nu, VC_LINE_SOLID, 3};
    s1[2] = (vc_series){"action alone (press)", xd, fa, nd, VC_LINE_DASHED, 4};
    s2[0] = (vc_series){NULL, xd, fd, nd2, VC_LINE_SOLID, 2};
    s2[1] = (vc_series){NULL, xu + nu2, fu + nu2, nu - nu2, VC_LINE_SOLID, 3};
    s2[2] = (vc_series){NULL, xd, fa, nd2, VC_LINE_DASHED, 4};
    int ns = 3;
    for (int k = 0; k < NMARK; k++) {
        if (mark_mm[k] < 0.0)
            continue;
        snprintf(lab[k], sizeof lab[k], "%s %.1f mm", what[k], mark_mm[k]);
        mx[k][0] = mx[k][1] = mark_mm[k];
        s1[ns] = (vc_series){lab[k], mx[k], my[0], 2, VC_LINE_DASHED, k == 2 ? 8 : 1};
        s2[ns] = (vc_series){NULL, mx[k], my[1], 2, VC_LINE_DASHED, k == 2 ? 8 : 1};
        ns++;
    }
    vc_panel panels[2] = {{"F at key front (N)", s1, ns, 0},
                          {"F, phases A-C (N)", s2, ns, 0}};
    vc_figure fig = {"static dip at 0.01 m/s (paper Fig. 23): phase A from 0 mm, B, C, D from the dashed lines",
                     "key-front dip (mm)", 1300, 900, 0};
    vc_error err;
    vc_error_clear(&err);
    if (vc_plot_panels(path, &fig, panels, 2, &err) != VC_OK)
        rc = vc_cli_fail(&err);
cleanup:
    free(xd);
    free(xu);
    free(fd);
    free(fu);
    free(fa);
    return rc;
}

/* Time-event diagram (seed 001 Figs. 9, 11): hammer and key-front speeds above, each
 * contact's intervals as a row of dots below (row k, named in the legend), times in ms
 * from the string impact, from 40 ms before it to 20 ms after. */
static int plot_events(const char *path, const char *title, const vc_action_result *r)
{
    const vc_profile *pr = r->profile;
    double t0 = r->ev.t_impact >= 0.0 ? r->ev.t_impact : 0.0;
    double lo = t0 - 0.040, hi = t0 + 0.020;
    int i0 = (int)ceil(lo / pr->dt_s), i1 = (int)floor(hi / pr->dt_s);
    i0 = i0 < 0 ? 0 : i0;
    i1 = i1 > pr->n - 1 ? pr->n - 1 : i1;
    int n = i1 - i0 + 1;
    if (n < 2) {
        fprintf(stderr, "vcoil: error: no samples to plot around the impact\n");
        return VC_EXIT_INPUT;
    }
    const vc_action_contacts *c = &r->contacts;
    int nc = c->n_contacts;
    /* dots every 20 us over the window */
    int nd = (int)((hi - lo) / 2e-5) + 1;
    double *t = malloc((size_t)n * sizeof *t), *vk = malloc((size_t)n * sizeof *vk);
    double *td = malloc((size_t)nc * nd * sizeof *td), *yd = malloc((size_t)nc * nd * sizeof *yd);
    vc_series *sv = calloc((size_t)nc + 2, sizeof *sv);
    char(*labels)[48] = calloc((size_t)nc, sizeof *labels);
    int rc = VC_EXIT_OK;
    if (!t || !vk || !td || !yd || !sv || !labels) {
        fprintf(stderr, "vcoil: error: out of memory for the plot\n");
        rc = VC_EXIT_NUMERIC;
        goto done;
    }
    for (int i = 0; i < n; i++) {
        t[i] = 1e3 * ((i0 + i) * pr->dt_s - t0);
        vk[i] = 10.0 * r->v_front_m_per_s[i0 + i];
    }
    sv[0] = (vc_series){"hammer head", t, r->v_hammer_m_per_s + i0, n, VC_LINE_SOLID, 1};
    sv[1] = (vc_series){"key front x 10", t, vk, n, VC_LINE_DASHED, 2};
    for (int k = 0; k < nc; k++) {
        int m = 0;
        double *tk = td + (size_t)k * nd, *yk = yd + (size_t)k * nd;
        for (int j = 0; j < nd; j++) {
            double tt = lo + j * 2e-5;
            for (int q = 0; q < c->n; q++)
                if (c->iv[q].contact == k && c->iv[q].t_on_s <= tt && tt <= c->iv[q].t_off_s) {
                    tk[m] = 1e3 * (tt - t0);
                    yk[m] = nc - k;
                    m++;
                    break;
                }
        }
        snprintf(labels[k], sizeof labels[k], "%d %s", nc - k, c->names[k]);
        sv[2 + k] = (vc_series){labels[k], tk, yk, m, VC_LINE_POINTS, 1 + (k % 14) + (k >= 14)};
    }
    vc_panel panels[2] = {{"speed (m/s)", sv, 2, 0}, {"contacts (row)", sv + 2, nc, 0}};
    vc_figure fig = {title, "time from the string impact (ms)", 1100, 800, 0};
    vc_error err;
    vc_error_clear(&err);
    if (vc_plot_panels(path, &fig, panels, 2, &err) != VC_OK)
        rc = vc_cli_fail(&err);
done:
    free(t);
    free(vk);
    free(td);
    free(yd);
    free(sv);
    free(labels);
    return rc;
}

/* ---- gen ---- */

static void comment_text(char *buf, size_t size, vc_profile_kind kind, const char *action,
                         const vc_gen_opts *go, const vc_action_result *r)
{
    size_t len = (size_t)snprintf(
        buf, size,
        "vcoil profile gen %s (action model: %s)\n"
        "x: coil displacement from rest, positive as the key goes down; F: force of the action on\n"
        "the key at the coil, positive against the press (profiles/profiles.h)",
        vc_profile_kind_str(kind), action ? action : "built-in defaults = data/actions/grand.ini");
    if (kind == VC_PROFILE_CUSTOM && go->touch == VC_TOUCH_MASS && len < size)
        len += (size_t)snprintf(buf + len, size - len, "\ntouch mass, %.6g kg let go on the key front",
                                go->mass_kg);
    else if (kind == VC_PROFILE_CUSTOM && len < size)
        len += (size_t)snprintf(buf + len, size - len, "\ntouch %s, key-front speed %.6g m/s",
                                vc_touch_str(go->touch), go->velocity_m_per_s);
    for (int i = 0; i < r->ev.n_letoff && i < VC_ACTION_MAX_EVENTS && len < size; i++)
        len += (size_t)snprintf(buf + len, size - len, "\nlet-off at t = %.6g s, hammer-string %.4g mm",
                                r->ev.t_letoff[i], 1e3 * r->ev.d_letoff[i]);
    for (int i = 0; i < r->ev.n_strike && i < VC_ACTION_MAX_EVENTS && len < size; i++)
        len += (size_t)snprintf(buf + len, size - len, "\nstring contact at t = %.6g s, hammer %.4g m/s",
                                r->ev.t_strike[i], r->ev.v_strike[i]);
}

static int cmd_gen(const vc_cli_common *c, const prof_opts *o)
{
    if (c->n_pos != 1)
        return vc_cli_usage("profile gen needs one KIND");
    if (!o->out)
        return vc_cli_usage("profile gen needs -o FILE.csv");
    vc_error err;
    vc_error_clear(&err);
    vc_profile_kind kind;
    if (vc_profile_kind_parse(c->pos[0], &kind, &err) != VC_OK)
        return vc_cli_usage("%s", err.msg);
    vc_gen_opts go;
    vc_gen_opts_default(&go);
    if (o->touch && vc_touch_parse(o->touch, &go.touch, &err) != VC_OK)
        return vc_cli_usage("--touch %s (expected pressed, struck or mass)", o->touch);
    if ((o->touch || o->have_velocity || o->have_mass) && kind != VC_PROFILE_CUSTOM)
        return vc_cli_usage("--touch, --velocity and --mass go with the custom kind");
    if (o->have_mass && go.touch != VC_TOUCH_MASS)
        return vc_cli_usage("--mass goes with --touch mass");
    if (o->have_velocity && go.touch == VC_TOUCH_MASS)
        return vc_cli_usage("--velocity does not go with --touch mass (the mass sets the speed)");
    if (o->have_velocity)
        go.velocity_m_per_s = o->velocity;
    if (o->have_mass)
        go.mass_kg = o->mass;
    if (o->dt > 0.0)
        go.dt_s = o->dt;
    if (o->spring_k > 0.0)
        go.spring_k_N_per_m = o->spring_k;
    if (o->escape_at > 0.0)
        go.spring_escape_m = o->escape_at;

    vc_action_params p;
    vc_action_params_default(&p);
    const char *action = o->action;
    char data[VC_PATH_MAX], def_action[VC_PATH_MAX]; /* the data directory's actions/grand.ini */
    if (!action && vc_cli_data_dir(data, sizeof data, &err) == VC_OK &&
        vc_path_join(data, DEFAULT_ACTION, def_action, sizeof def_action, &err) == VC_OK) {
        FILE *fp = fopen(def_action, "r");
        if (fp) {
            fclose(fp);
            action = def_action;
        }
    }
    if (action && vc_action_load(action, &p, &err) != VC_OK)
        return vc_cli_fail(&err);

    vc_action_result *r = NULL;
    if (vc_profile_generate(kind, &p, &go, &r, &err) != VC_OK)
        return vc_cli_fail(&err);
    int rc = VC_EXIT_OK;
    char comment[4096];
    comment_text(comment, sizeof comment, kind, action, &go, r);
    if (vc_profile_write(r->profile, o->out, comment, &err) != VC_OK) {
        rc = vc_cli_fail(&err);
        goto done;
    }
    if (o->events && vc_action_events_write(r, o->events, &err) != VC_OK) {
        rc = vc_cli_fail(&err);
        goto done;
    }
    if (o->plot) {
        if (o->events) {
            char title[160];
            snprintf(title, sizeof title, "%s action, %s, %s touch", vc_action_kind_str(p.kind),
                     vc_profile_kind_str(kind), vc_touch_str(go.touch));
            rc = plot_events(o->plot, title, r);
        } else if (kind == VC_PROFILE_STATIC_DIP) {
            rc = plot_static_dip(o->plot, &p, r);
        } else {
            const char *name = vc_profile_kind_str(kind);
            rc = plot_profiles(o->plot, &r->profile, &name, 1, PAPER_M_COIL_KG, VC_GRAVITY_M_PER_S2);
        }
        if (rc != VC_EXIT_OK)
            goto done;
    }
    vc_profile_summary s;
    vc_profile_summarize(r->profile, PAPER_M_COIL_KG, VC_GRAVITY_M_PER_S2, &s);
    FILE *hf = c->json ? stderr : stdout;
    fprintf(hf, "%s: %s, %d samples at %.6g Hz, %.4g s; F peak %.4g N, rms %.4g N\n", o->out,
            vc_profile_kind_str(kind), r->profile->n, s.sample_rate_Hz, s.duration_s, s.F_peak_N,
            s.F_rms_N);
    for (int i = 0; i < r->ev.n_letoff && i < VC_ACTION_MAX_EVENTS; i++)
        fprintf(hf, "  let-off at %.4f s, hammer-string %.3g mm\n", r->ev.t_letoff[i],
                1e3 * r->ev.d_letoff[i]);
    for (int i = 0; i < r->ev.n_strike && i < VC_ACTION_MAX_EVENTS; i++)
        fprintf(hf, "  string contact at %.4f s, hammer %.3g m/s\n", r->ev.t_strike[i],
                r->ev.v_strike[i]);
    if (r->ev.t_impact >= 0.0) {
        fprintf(hf, "  string impact (peak hammer deceleration) at %.4f s", r->ev.t_impact);
        if (r->ev.t_escape >= 0.0)
            fprintf(hf, "; escape %.2f ms before, %.3g mm from the string",
                    1e3 * (r->ev.t_impact - r->ev.t_escape), 1e3 * r->ev.d_escape_m);
        if (r->ev.t_keybottom >= 0.0)
            fprintf(hf, "; key bottom %+.2f ms", 1e3 * (r->ev.t_keybottom - r->ev.t_impact));
        fputc('\n', hf);
    }
    if (kind == VC_PROFILE_STATIC_DIP) {
        double dw, uw;
        if (vc_action_static_weights(&p, 0.0015, 0.0035, &dw, &uw, &err) == VC_OK)
            fprintf(hf, "  static down-weight %.1f g, up-weight %.1f g at the key front\n", 1e3 * dw,
                    1e3 * uw);
    }
    if (c->json) {
        cJSON *j = cJSON_CreateObject();
        cJSON_AddStringToObject(j, "kind", vc_profile_kind_str(kind));
        cJSON_AddStringToObject(j, "file", o->out);
        cJSON_AddNumberToObject(j, "n_samples", r->profile->n);
        vc_cli_json_num(j, "duration_s", s.duration_s);
        vc_cli_json_num(j, "F_peak_N", s.F_peak_N);
        vc_cli_json_num(j, "F_rms_N", s.F_rms_N);
        cJSON *lo = cJSON_AddArrayToObject(j, "letoff_hammer_string_m");
        for (int i = 0; i < r->ev.n_letoff && i < VC_ACTION_MAX_EVENTS; i++)
            cJSON_AddItemToArray(lo, cJSON_CreateNumber(r->ev.d_letoff[i]));
        cJSON *hv = cJSON_AddArrayToObject(j, "hammer_strike_m_per_s");
        for (int i = 0; i < r->ev.n_strike && i < VC_ACTION_MAX_EVENTS; i++)
            cJSON_AddItemToArray(hv, cJSON_CreateNumber(r->ev.v_strike[i]));
        cJSON_AddStringToObject(j, "action", vc_action_kind_str(p.kind));
        cJSON_AddStringToObject(j, "touch", vc_touch_str(go.touch));
        if (r->ev.t_impact >= 0.0)
            vc_cli_json_num(j, "t_impact_s", r->ev.t_impact);
        if (r->ev.t_escape >= 0.0) {
            vc_cli_json_num(j, "t_escape_s", r->ev.t_escape);
            vc_cli_json_num(j, "escape_hammer_string_m", r->ev.d_escape_m);
        }
        if (r->ev.t_keybottom >= 0.0)
            vc_cli_json_num(j, "t_keybottom_s", r->ev.t_keybottom);
        rc = vc_cli_print_json(j);
    }
done:
    vc_action_result_free(&r);
    return rc;
}

/* ---- regulate ---- */

static int cmd_regulate(const vc_cli_common *c, const prof_opts *o)
{
    if (c->n_pos != 0)
        return vc_cli_usage("profile regulate takes no positional argument");
    vc_error err;
    vc_error_clear(&err);
    vc_action_params p;
    vc_action_params_default_pzm(&p);
    if (o->action && vc_action_load(o->action, &p, &err) != VC_OK)
        return vc_cli_fail(&err);
    enum { N = 34 };
    double sh[N];
    for (int i = 0; i < N; i++)
        sh[i] = -1.4e-3 + 5e-5 * i;
    vc_pzm_regulation_row rows[N];
    double mass = o->have_mass ? o->mass : 0.4;
    if (vc_action_pzm_regulation(&p, mass, sh, N, rows, &err) != VC_OK)
        return vc_cli_fail(&err);
    /* least squares over the working range */
    double sx = 0, sy = 0, sxx = 0, sxy = 0, lo = 1, hi = -1;
    int m = 0;
    FILE *hf = c->json ? stderr : stdout;
    fprintf(hf, "pawl stop (mm)  escapement (mm)  hammer at string (m/s)  works\n");
    for (int i = 0; i < N; i++) {
        fprintf(hf, "%+14.2f  %15.2f  %22.2f  %s\n", 1e3 * rows[i].shift_m, 1e3 * rows[i].d_escape_m,
                rows[i].v_strike_m_per_s, rows[i].works ? "yes" : "no");
        if (!rows[i].works)
            continue;
        lo = m == 0 ? rows[i].shift_m : lo;
        hi = rows[i].shift_m;
        sx += rows[i].shift_m;
        sy += rows[i].d_escape_m;
        sxx += rows[i].shift_m * rows[i].shift_m;
        sxy += rows[i].shift_m * rows[i].d_escape_m;
        m++;
    }
    double slope = m > 1 ? (m * sxy - sx * sy) / (m * sxx - sx * sx) : 0.0;
    if (m > 1)
        fprintf(hf, "works from %+.2f to %+.2f mm; escapement height %.2f mm per mm of stop "
                    "(seed 001 4.2.1: about 20)\n",
                1e3 * lo, 1e3 * hi, -slope);
    if (c->json) {
        cJSON *j = cJSON_CreateObject();
        vc_cli_json_num(j, "mass_kg", mass);
        vc_cli_json_num(j, "slope", -slope);
        cJSON *a = cJSON_AddArrayToObject(j, "rows");
        for (int i = 0; i < N; i++) {
            cJSON *e = cJSON_CreateObject();
            vc_cli_json_num(e, "stop_shift_m", rows[i].shift_m);
            vc_cli_json_num(e, "escape_hammer_string_m", rows[i].d_escape_m);
            vc_cli_json_num(e, "hammer_strike_m_per_s", rows[i].v_strike_m_per_s);
            cJSON_AddBoolToObject(e, "works", rows[i].works);
            cJSON_AddItemToArray(a, e);
        }
        return vc_cli_print_json(j);
    }
    return VC_EXIT_OK;
}

/* ---- check ---- */

static const char *basename_of(const char *path)
{
    const char *s = strrchr(path, '/');
    return s ? s + 1 : path;
}

/* The paper's actuator (seed 000 Tables 1-2: R 10.78 ohm, Kf 32.7 N/A, 70 g coil) and
 * its Table 1 energies. A profile is matched to a Table 1 column by its file name
 * (soft / double), as the built-in ones are named. */
typedef struct {
    const char *name;      /* Table 1 column, NULL when the file is neither */
    double E_j_J, P_j_W;   /* Table 1 */
    double sq_N2s;         /* integral F_act^2 dt with the paper's 70 g coil */
    double ej_J;           /* E_j of this profile with the paper's actuator */
} paper_cmp;

static void paper_compare(const char *path, const vc_profile *p, double g, paper_cmp *pc)
{
    const char *b = basename_of(path);
    pc->name = NULL;
    pc->E_j_J = pc->P_j_W = 0.0;
    if (strstr(b, "soft")) {
        pc->name = "soft";
        pc->E_j_J = PAPER_EJ_SOFT_J;
        pc->P_j_W = PAPER_PJ_SOFT_W;
    } else if (strstr(b, "double")) {
        pc->name = "double blow";
        pc->E_j_J = PAPER_EJ_DOUBLE_J;
        pc->P_j_W = PAPER_PJ_DOUBLE_W;
    }
    vc_profile_summary s;
    vc_profile_summarize(p, PAPER_M_COIL_KG, g, &s);
    pc->sq_N2s = s.F_act_sq_integral_N2s;
    /* E_j = R/Kf^2 integral F_act^2 dt (seed 000 eq. 8 with i = F_act / Kf) */
    pc->ej_J = PAPER_R_OHM / (PAPER_KF_N_PER_A * PAPER_KF_N_PER_A) * pc->sq_N2s;
}

static cJSON *summary_json(const char *path, const vc_profile *p, const vc_profile_summary *s,
                           double m_coil, double g, int have_ej, double R, double Kf,
                           const paper_cmp *pc)
{
    cJSON *j = cJSON_CreateObject();
    cJSON_AddStringToObject(j, "file", path);
    cJSON_AddNumberToObject(j, "n_samples", p->n);
    cJSON_AddNumberToObject(j, "source_rows", p->src_n);
    cJSON_AddBoolToObject(j, "resampled", p->resampled);
    cJSON_AddBoolToObject(j, "derived_v", p->derived_v);
    cJSON_AddBoolToObject(j, "derived_a", p->derived_a);
    vc_cli_json_num(j, "duration_s", s->duration_s);
    vc_cli_json_num(j, "sample_rate_Hz", s->sample_rate_Hz);
    vc_cli_json_num(j, "stroke_m", s->stroke_m);
    vc_cli_json_num(j, "F_peak_N", s->F_peak_N);
    vc_cli_json_num(j, "F_rms_N", s->F_rms_N);
    vc_cli_json_num(j, "F_mean_N", s->F_mean_N);
    vc_cli_json_num(j, "dFdt_peak_N_per_s", s->dFdt_peak_N_per_s);
    vc_cli_json_num(j, "v_peak_m_per_s", s->v_peak_m_per_s);
    vc_cli_json_num(j, "a_peak_m_per_s2", s->a_peak_m_per_s2);
    vc_cli_json_num(j, "m_coil_kg", m_coil);
    vc_cli_json_num(j, "g_m_per_s2", g);
    vc_cli_json_num(j, "F_act_peak_N", s->F_act_peak_N);
    vc_cli_json_num(j, "F_act_rms_N", s->F_act_rms_N);
    vc_cli_json_num(j, "F_act_sq_integral_N2s", s->F_act_sq_integral_N2s);
    if (have_ej) {
        double ej = R / (Kf * Kf) * s->F_act_sq_integral_N2s;
        vc_cli_json_num(j, "R_ohm", R);
        vc_cli_json_num(j, "Kf_N_per_A", Kf);
        vc_cli_json_num(j, "E_j_J", ej);
        vc_cli_json_num(j, "P_j_mean_W", s->duration_s > 0 ? ej / s->duration_s : 0.0);
        cJSON *pa = cJSON_AddObjectToObject(j, "paper_actuator");
        vc_cli_json_num(pa, "R_ohm", PAPER_R_OHM);
        vc_cli_json_num(pa, "Kf_N_per_A", PAPER_KF_N_PER_A);
        vc_cli_json_num(pa, "m_coil_kg", PAPER_M_COIL_KG);
        vc_cli_json_num(pa, "F_act_sq_integral_N2s", pc->sq_N2s);
        vc_cli_json_num(pa, "E_j_J", pc->ej_J);
        vc_cli_json_num(pa, "P_j_mean_W", s->duration_s > 0 ? pc->ej_J / s->duration_s : 0.0);
        if (pc->name) {
            cJSON *t1 = cJSON_AddObjectToObject(j, "table1");
            cJSON_AddStringToObject(t1, "profile", pc->name);
            vc_cli_json_num(t1, "E_j_J", pc->E_j_J);
            vc_cli_json_num(t1, "P_j_mean_W", pc->P_j_W);
            vc_cli_json_num(t1, "paper_actuator_ratio", pc->ej_J / pc->E_j_J);
            vc_cli_json_num(t1, "ratio", ej / pc->E_j_J);
        }
    }
    return j;
}

static void summary_human(FILE *fp, const char *path, const vc_profile *p,
                          const vc_profile_summary *s, double m_coil, double g, int have_ej,
                          double R, double Kf, const char *ej_source, const paper_cmp *pc)
{
    fprintf(fp, "%s: %d samples (%d rows%s%s)\n", path, p->n, p->src_n,
            p->resampled ? ", resampled" : "",
            p->derived_v || p->derived_a ? ", v/a derived by the regression filter" : "");
    fprintf(fp, "  duration              %.6g s at %.6g Hz\n", s->duration_s, s->sample_rate_Hz);
    fprintf(fp, "  stroke                %.4g mm (max x %.4g mm)\n", 1e3 * s->stroke_m,
            1e3 * s->x_max_m);
    fprintf(fp, "  force peak / rms      %.4g N / %.4g N (mean %.4g N)\n", s->F_peak_N, s->F_rms_N,
            s->F_mean_N);
    fprintf(fp, "  peak force rate       %.4g N/ms\n", 1e-3 * s->dFdt_peak_N_per_s);
    fprintf(fp, "  peak v / a            %.4g m/s / %.4g m/s2\n", s->v_peak_m_per_s,
            s->a_peak_m_per_s2);
    fprintf(fp, "  F_act = F - m(a + g)  m_coil %.4g g, g %.6g: peak %.4g N, rms %.4g N\n",
            1e3 * m_coil, g, s->F_act_peak_N, s->F_act_rms_N);
    fprintf(fp, "  integral F_act^2 dt   %.6g N^2 s  (E_j = R/Kf^2 times this)\n",
            s->F_act_sq_integral_N2s);
    if (!have_ej)
        return;
    double T = s->duration_s > 0 ? s->duration_s : 1.0;
    double ej = R / (Kf * Kf) * s->F_act_sq_integral_N2s;
    fprintf(fp, "  E_j                   %.4g J, mean Joule power %.4g W (%s: R %.4g ohm, Kf %.4g N/A, coil %.4g g)\n",
            ej, ej / T, ej_source, R, Kf, 1e3 * m_coil);
    /* the same actuator as the line above: no second line, one comparison */
    int same = R == PAPER_R_OHM && Kf == PAPER_KF_N_PER_A && m_coil == PAPER_M_COIL_KG;
    if (!same)
        fprintf(fp, "  E_j paper actuator    %.4g J, mean Joule power %.4g W (R %.4g ohm, Kf %.4g N/A, coil %.4g g; integral %.6g N^2 s)\n",
                pc->ej_J, pc->ej_J / T, PAPER_R_OHM, PAPER_KF_N_PER_A, 1e3 * PAPER_M_COIL_KG,
                pc->sq_N2s);
    if (pc->name && same)
        fprintf(fp, "  paper Table 1 (%s): E_j %.3g J, P_j %.3g W; this profile %+.0f %%\n",
                pc->name, pc->E_j_J, pc->P_j_W, 100.0 * (pc->ej_J / pc->E_j_J - 1.0));
    else if (pc->name)
        fprintf(fp, "  paper Table 1 (%s): E_j %.3g J, P_j %.3g W; paper actuator %+.0f %%, %s %+.0f %%\n",
                pc->name, pc->E_j_J, pc->P_j_W, 100.0 * (pc->ej_J / pc->E_j_J - 1.0), ej_source,
                100.0 * (ej / pc->E_j_J - 1.0));
}

static int cmd_check(const vc_cli_common *c, const prof_opts *o)
{
    enum { MAXF = 8 };
    if (c->n_pos < 1)
        return vc_cli_usage("profile check needs FILE.csv");
    if (c->n_pos > MAXF)
        return vc_cli_usage("profile check takes at most %d files", MAXF);
    if (o->have_R != o->have_Kf)
        return vc_cli_usage("--R and --Kf go together");
    double m_coil = o->have_m_coil ? o->m_coil : PAPER_M_COIL_KG;
    double g = o->gravity != 0.0 ? o->gravity : VC_GRAVITY_M_PER_S2;
    double R = 0.0, Kf = 0.0;
    int have_ej = 0;
    const char *ej_source = "";
    vc_error err;
    vc_error_clear(&err);
    if (o->design) {
        vc_design_file *df = NULL;
        int rc = vc_cli_load_design(o->design, c, &df);
        if (rc != VC_EXIT_OK)
            return rc;
        vc_actuator_params ap;
        double hb, lb;
        vc_actuator_params_from_design(&df->d, &ap, &hb, &lb);
        vc_actuator a;
        vc_status st = vc_actuator_eval(&ap, hb, lb, &a, NULL, NULL, &err);
        vc_design_free(&df);
        if (st != VC_OK)
            return vc_cli_fail(&err);
        R = a.R_ohm;
        Kf = a.Kf_N_per_A;
        if (!o->have_m_coil)
            m_coil = a.mass_kg;
        have_ej = 1;
        ej_source = o->design;
    } else if (o->paper) {
        R = PAPER_R_OHM;
        Kf = PAPER_KF_N_PER_A;
        have_ej = 1;
        ej_source = "paper Tables 1-2";
    }
    if (o->have_R) {
        if (!(o->R > 0.0) || !(o->Kf > 0.0))
            return vc_cli_usage("--R and --Kf must be > 0");
        R = o->R;
        Kf = o->Kf;
        have_ej = 1;
        ej_source = "--R/--Kf";
    }
    vc_profile *p[MAXF] = {0};
    int rc = VC_EXIT_OK;
    int n = c->n_pos;
    vc_profile_opts po;
    vc_profile_opts_default(&po);
    if (o->window > 0)
        po.deriv_window = o->window;
    for (int k = 0; k < n; k++) {
        if (vc_profile_load(c->pos[k], &po, &p[k], &err) != VC_OK) {
            rc = vc_cli_fail(&err);
            goto done;
        }
    }
    FILE *hf = c->json ? stderr : stdout;
    cJSON *arr = c->json && n > 1 ? cJSON_CreateArray() : NULL;
    cJSON *one = NULL;
    for (int k = 0; k < n; k++) {
        vc_profile_summary s;
        vc_profile_summarize(p[k], m_coil, g, &s);
        paper_cmp pc;
        paper_compare(c->pos[k], p[k], g, &pc);
        summary_human(hf, c->pos[k], p[k], &s, m_coil, g, have_ej, R, Kf, ej_source, &pc);
        if (c->json) {
            cJSON *j = summary_json(c->pos[k], p[k], &s, m_coil, g, have_ej, R, Kf, &pc);
            if (arr)
                cJSON_AddItemToArray(arr, j);
            else
                one = j;
        }
    }
    if (o->plot) {
        const char *names[MAXF] = {0};
        for (int k = 0; k < n; k++)
            names[k] = basename_of(c->pos[k]);
        rc = plot_profiles(o->plot, p, names, n, m_coil, g);
    }
    if (c->json) {
        cJSON *root = arr ? arr : one;
        if (rc == VC_EXIT_OK)
            rc = vc_cli_print_json(root);
        else
            cJSON_Delete(root);
    }
done:
    for (int k = 0; k < n; k++)
        vc_profile_free(&p[k]);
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
    prof_opts o;
    memset(&o, 0, sizeof o);
    vc_cli_common c;
    int rc = vc_cli_parse(argc - 1, argv + 1, own, flags, &c, on_opt, &o);
    if (rc != VC_EXIT_OK)
        return rc;
    if (c.help) {
        fputs(USAGE, stdout);
        return VC_EXIT_OK;
    }
    if (!strcmp(argv[1], "gen"))
        return cmd_gen(&c, &o);
    if (!strcmp(argv[1], "check"))
        return cmd_check(&c, &o);
    if (!strcmp(argv[1], "regulate"))
        return cmd_regulate(&c, &o);
    return vc_cli_usage("unknown profile sub-command '%s' (expected gen, check or regulate)",
                        argv[1]);
}
