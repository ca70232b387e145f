/* proftool.c - the profile tools' engines: the built-in force profiles (the reduced
 * actions, profiles/action.h) written with their events and figures (the time-event
 * diagrams), the PZM's regulation study, and the profile checks: the summary,
 * integral F_act^2 dt of paper eq. 8 and E_j, with the paper's actuator beside them. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "proftool/proftool.h"
#include "core/consts.h"
#include "core/paths.h"
#include "plot/plot.h"

#define PAPER_EJ_SOFT_J 0.036
#define PAPER_EJ_DOUBLE_J 0.11
#define PAPER_PJ_SOFT_W 0.18
#define PAPER_PJ_DOUBLE_W 0.22
#define DEFAULT_ACTION "actions/grand.ini" /* under the data directory */

static vc_status plot_profiles(const char *path, vc_profile *const *p, const char *const *names, int n,
                               double m_coil, double g, vc_error *err)
{
    enum { MAXF = 8 };
    if (n > MAXF)
        n = MAXF;
    vc_series sF[2 * MAXF], sx[MAXF], sv[MAXF], sa[MAXF];
    double *fa[MAXF] = {0}, *xmm[MAXF] = {0};
    int ns = 0;
    vc_status rc = VC_OK;
    for (int k = 0; k < n; k++) {
        fa[k] = malloc((size_t)p[k]->n * sizeof(double));
        xmm[k] = malloc((size_t)p[k]->n * sizeof(double));
        if (!fa[k] || !xmm[k]) {
            rc = vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory for the plot");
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
    rc = vc_plot_panels(path, &fig, panels, 4, err);
cleanup:
    for (int k = 0; k < n; k++) {
        free(fa[k]);
        free(xmm[k]);
    }
    return rc;
}

/* Fig. 23: force at the key front against the key-front dip, press and release,
 * with the phase boundaries of the paper's 3.4 as vertical lines: A setting in motion,
 * B from the damper contact, C from the jack toe meeting the let-off button to the
 * jack's escape (the harsh point), D from the key bed. The lower panel repeats
 * phases A-C (dip below the key bed) at a scale where their 0.5-2 N are legible. */
static vc_status plot_static_dip(const char *path, const vc_action_params *ap, const vc_action_result *r,
                                 vc_error *err)
{
    enum { NMARK = 4 };
    const vc_profile *p = r->profile;
    int n = p->n;
    size_t sz = (size_t)n * sizeof(double);
    double *xd = malloc(sz), *xu = malloc(sz), *fd = malloc(sz), *fu = malloc(sz);
    double *fa = malloc(sz);
    int nd = 0, nu = 0, nd2 = 0, nu2 = 0;
    vc_status rc = VC_OK;
    if (!xd || !xu || !fd || !fu || !fa) {
        rc = vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory for the plot");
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
    rc = vc_plot_panels(path, &fig, panels, 2, err);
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
static vc_status plot_events(const char *path, const char *title, const vc_action_result *r,
                             vc_error *err)
{
    const vc_profile *pr = r->profile;
    double t0 = r->ev.t_impact >= 0.0 ? r->ev.t_impact : 0.0;
    double lo = t0 - 0.040, hi = t0 + 0.020;
    int i0 = (int)ceil(lo / pr->dt_s), i1 = (int)floor(hi / pr->dt_s);
    i0 = i0 < 0 ? 0 : i0;
    i1 = i1 > pr->n - 1 ? pr->n - 1 : i1;
    int n = i1 - i0 + 1;
    if (n < 2)
        return vc_error_set(err, VC_ERR_INPUT, path, 0, "no samples to plot around the impact");
    const vc_action_contacts *c = &r->contacts;
    int nc = c->n_contacts;
    int nd = (int)((hi - lo) / 2e-5) + 1; /* dots every 20 us over the window */
    double *t = malloc((size_t)n * sizeof *t), *vk = malloc((size_t)n * sizeof *vk);
    double *td = malloc((size_t)(nc > 0 ? nc : 1) * nd * sizeof *td);
    double *yd = malloc((size_t)(nc > 0 ? nc : 1) * nd * sizeof *yd);
    vc_series *sv = calloc((size_t)nc + 2, sizeof *sv);
    char(*labels)[48] = calloc((size_t)(nc > 0 ? nc : 1), sizeof *labels);
    vc_status st = VC_OK;
    if (!t || !vk || !td || !yd || !sv || !labels) {
        st = vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory for the plot");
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
        sv[2 + k] = (vc_series){labels[k], tk, yk, m, VC_LINE_POINTS, 1 + k % 15};
    }
    vc_panel panels[2] = {{"speed (m/s)", sv, 2, 0}, {"contacts (row)", sv + 2, nc, 0}};
    vc_figure fig = {title, "time from the string impact (ms)", 1100, 800, 0};
    st = vc_plot_panels(path, &fig, panels, 2, err);
done:
    free(t);
    free(vk);
    free(td);
    free(yd);
    free(sv);
    free(labels);
    return st;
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

vc_status vc_proftool_gen(const vc_proftool_gen_opts *o, vc_proftool_gen_result *r,
                             vc_error *err)
{
    memset(r, 0, sizeof *r);
    r->kind = o->kind;
    r->touch = o->go.touch;
    r->out = o->out;
    vc_action_params_default(&r->ap);
    const char *action = o->action;
    char def_action[VC_PATH_MAX];
    if (!action && vc_path_join(o->data_dir ? o->data_dir : VC_PATH_DATA_DEFAULT, DEFAULT_ACTION, def_action,
                                sizeof def_action, err) == VC_OK) {
        struct stat st; /* stat, not fopen: a FIFO would block the open */
        if (stat(def_action, &st) == 0)
            action = def_action;
    }
    vc_status st = action ? vc_action_load(action, &r->ap, err) : VC_OK;
    if (st == VC_OK)
        st = vc_profile_generate(o->kind, &r->ap, &o->go, &r->r, err);
    if (st != VC_OK)
        return st;
    char comment[4096];
    comment_text(comment, sizeof comment, o->kind, action, &o->go, r->r);
    if ((st = vc_profile_write(r->r->profile, o->out, comment, err)) != VC_OK)
        return st;
    if (o->events && (st = vc_action_events_write(r->r, o->events, err)) != VC_OK)
        return st;
    if (o->plot && o->events) {
        char title[160];
        snprintf(title, sizeof title, "%s action, %s, %s touch", vc_action_kind_str(r->ap.kind),
                 vc_profile_kind_str(o->kind), vc_touch_str(o->go.touch));
        st = plot_events(o->plot, title, r->r, err);
    } else if (o->plot && o->kind == VC_PROFILE_STATIC_DIP) {
        st = plot_static_dip(o->plot, &r->ap, r->r, err);
    } else if (o->plot) {
        const char *name = vc_profile_kind_str(o->kind);
        st = plot_profiles(o->plot, &r->r->profile, &name, 1, VC_PROFTOOL_PAPER_M_COIL_KG, VC_GRAVITY_M_PER_S2, err);
    }
    if (st != VC_OK)
        return st;
    vc_profile_summarize(r->r->profile, VC_PROFTOOL_PAPER_M_COIL_KG, VC_GRAVITY_M_PER_S2, &r->s);
    vc_error e2;
    if (o->kind == VC_PROFILE_STATIC_DIP &&
        vc_action_static_weights(&r->ap, 0.0015, 0.0035, &r->down_kg, &r->up_kg, &e2) == VC_OK)
        r->have_weights = 1;
    return VC_OK;
}

/* A let-off of Stein's action recorded after the first string contact: the struck hammer
 * outran the pawl (it left the lip by its own speed, t_escape) and flew to the string
 * without being caught again, so the beak passes the lip's corner, the geometric
 * escapement the model records as let-off, only after the strike (seed 001 4.2.3 and its
 * footnote 3; docs/profiles.md, the struck touch). */
void vc_proftool_gen_free(vc_proftool_gen_result *r)
{
    vc_action_result_free(&r->r);
}

/* ---- regulate ---- */

vc_status vc_proftool_regulate(const vc_proftool_regulate_opts *o,
                                  vc_proftool_regulate_result *r, vc_error *err)
{
    memset(r, 0, sizeof *r);
    vc_action_params p;
    vc_action_params_default_pzm(&p);
    vc_status st = o->action ? vc_action_load(o->action, &p, err) : VC_OK;
    if (st != VC_OK)
        return st;
    r->mass_kg = o->mass_kg > 0.0 ? o->mass_kg : 0.4;
    double sh[VC_PROFTOOL_REGULATE_N];
    for (int i = 0; i < VC_PROFTOOL_REGULATE_N; i++)
        sh[i] = -1.4e-3 + 5e-5 * i;
    if ((st = vc_action_pzm_regulation(&p, r->mass_kg, sh, VC_PROFTOOL_REGULATE_N, r->rows, err)) !=
        VC_OK)
        return st;
    /* least squares over the working range */
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (int i = 0; i < VC_PROFTOOL_REGULATE_N; i++) {
        const vc_pzm_regulation_row *w = &r->rows[i];
        if (!w->works)
            continue;
        if (r->n_works == 0)
            r->lo_m = w->shift_m;
        r->hi_m = w->shift_m;
        sx += w->shift_m;
        sy += w->d_escape_m;
        sxx += w->shift_m * w->shift_m;
        sxy += w->shift_m * w->d_escape_m;
        r->n_works++;
    }
    int m = r->n_works;
    if (m > 1)
        r->slope = -(m * sxy - sx * sy) / (m * sxx - sx * sx);
    return VC_OK;
}

/* ---- check ---- */

static const char *basename_of(const char *path)
{
    const char *s = strrchr(path, '/');
    return s ? s + 1 : path;
}

/* The paper's actuator (paper Tables 1-2: R 10.78 ohm, Kf 32.7 N/A, 70 g coil) and
 * its Table 1 energies. A profile is matched to a Table 1 column by its file name
 * (soft / double), as the built-in ones are named. */
static void paper_compare(const char *path, const vc_profile *p, double g, vc_proftool_paper_cmp *pc)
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
    vc_profile_summarize(p, VC_PROFTOOL_PAPER_M_COIL_KG, g, &s);
    pc->sq_N2s = s.F_act_sq_integral_N2s;
    /* E_j = R/Kf^2 integral F_act^2 dt (paper eq. 8 with i = F_act / Kf) */
    pc->ej_J = VC_PROFTOOL_PAPER_R_OHM / (VC_PROFTOOL_PAPER_KF_N_PER_A * VC_PROFTOOL_PAPER_KF_N_PER_A) * pc->sq_N2s;
}

/* The first figure of a profile's summary (and E_j) that is not finite, named, with
 * why: 1 and *why filled, else 0. A double overflows above 1.8e308, so squares of
 * values above 1.3e154 (forces, or the accelerations derived from huge positions) do. */
int vc_proftool_nonfinite(const vc_profile_summary *s, int have_ej, double R, double Kf, double ej,
                          char *why, size_t size)
{
    const struct { const char *name; double v; } f[] = {
        {"duration", s->duration_s}, {"stroke", s->stroke_m}, {"max x", s->x_max_m},
        {"force peak", s->F_peak_N}, {"force rms", s->F_rms_N}, {"force mean", s->F_mean_N},
        {"peak force rate", s->dFdt_peak_N_per_s}, {"peak v", s->v_peak_m_per_s},
        {"peak a", s->a_peak_m_per_s2}, {"F_act peak", s->F_act_peak_N},
        {"F_act rms", s->F_act_rms_N}, {"integral F_act^2 dt", s->F_act_sq_integral_N2s}};
    for (size_t k = 0; k < sizeof f / sizeof f[0]; k++)
        if (!isfinite(f[k].v)) {
            snprintf(why, size, "%s is not finite: the profile's values overflow a double when "
                                "squared or differentiated (|F| up to %.3g N, stroke %.3g m, "
                                "|a| up to %.3g m/s2; squares overflow above 1.3e154)",
                     f[k].name, s->F_peak_N, s->stroke_m, s->a_peak_m_per_s2);
            return 1;
        }
    if (have_ej && !isfinite(ej)) {
        double rk = R / (Kf * Kf);
        if (!isfinite(rk))
            snprintf(why, size, "E_j = R/Kf^2 int F_act^2 dt is not finite: R/Kf^2 overflows a "
                                "double (R %g ohm, Kf %g N/A, Kf^2 = %g; integral %g N^2 s)",
                     R, Kf, Kf * Kf, s->F_act_sq_integral_N2s);
        else
            snprintf(why, size, "E_j = R/Kf^2 int F_act^2 dt is not finite: R/Kf^2 = %g "
                                "ohm/(N/A)^2 times the integral %g N^2 s overflows a double (R %g "
                                "ohm, Kf %g N/A)", rk, s->F_act_sq_integral_N2s, R, Kf);
        return 1;
    }
    return 0;
}

void vc_proftool_check_opts_default(vc_proftool_check_opts *o)
{
    memset(o, 0, sizeof *o);
    o->m_coil_kg = VC_PROFTOOL_PAPER_M_COIL_KG;
    o->g_m_per_s2 = VC_GRAVITY_M_PER_S2;
    o->ej_source = "";
}

void vc_proftool_paper_actuator(double *R_ohm, double *Kf_N_per_A)
{
    *R_ohm = VC_PROFTOOL_PAPER_R_OHM;
    *Kf_N_per_A = VC_PROFTOOL_PAPER_KF_N_PER_A;
}

vc_status vc_proftool_check(const vc_proftool_check_opts *o, vc_proftool_check_result *r,
                               vc_error *err)
{
    memset(r, 0, sizeof *r);
    vc_profile_opts po;
    vc_profile_opts_default(&po);
    if (o->window > 0)
        po.deriv_window = o->window;
    for (int k = 0; k < o->n && k < VC_PROFTOOL_MAX_FILES; k++) {
        vc_status st = vc_profile_load(o->files[k], &po, &r->p[k], err);
        if (st != VC_OK)
            return st;
        r->n = k + 1;
    }
    for (int k = 0; k < r->n; k++) {
        vc_profile_summarize(r->p[k], o->m_coil_kg, o->g_m_per_s2, &r->s[k]);
        paper_compare(o->files[k], r->p[k], o->g_m_per_s2, &r->pc[k]);
        if (o->have_ej)
            r->E_j_J[k] = o->R_ohm / (o->Kf_N_per_A * o->Kf_N_per_A) * r->s[k].F_act_sq_integral_N2s;
    }
    for (int k = 0; k < r->n; k++) { /* every file summarised first: the text shows them all */
        /* an overflow (a Kf near zero, forces near DBL_MAX) is a failure, not "inf J" */
        char why[512];
        if (vc_proftool_nonfinite(&r->s[k], o->have_ej, o->R_ohm, o->Kf_N_per_A, r->E_j_J[k], why, sizeof why))
            return vc_error_set(err, VC_ERR_NUMERIC, o->files[k], 0, "%s", why);
    }
    if (o->plot) {
        const char *names[VC_PROFTOOL_MAX_FILES] = {0};
        for (int k = 0; k < r->n; k++)
            names[k] = basename_of(o->files[k]);
        return plot_profiles(o->plot, r->p, names, r->n, o->m_coil_kg, o->g_m_per_s2, err);
    }
    return VC_OK;
}

void vc_proftool_check_free(vc_proftool_check_result *r)
{
    for (int k = 0; k < r->n; k++)
        vc_profile_free(&r->p[k]);
    r->n = 0;
}

