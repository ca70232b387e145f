/* size_fem.c - presizing with the FEM in the loop: the trust-region model
 * management of size_fem.h, composed from optim (the corrected sizing problem)
 * and fem (Kf at each iterate); optim knows nothing of the FEM.
 *
 * Invariants: every FEM figure at (h_b, l_b) is taken on the geometry the
 * sizing's own actuator model gives there (D from the width budget, the magnet
 * height and window of the underhung layout), so c = Kf_fem / Kf_eq7 compares
 * the two models on one device; the trust region's box never enters the KKT
 * check (that is done on the problem's own bounds). */
#include "size/size.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "actuator/actuator.h"
#include "core/clock.h"
#include "core/consts.h"
#include "device/device.h"
#include "fem/fem.h"
#include "mesh/mesh.h"

enum { MAX_PROF = 8 };

struct vc_size_fem {
    vc_design d;
    vc_size_fem_opts o;
    vc_sizing *s;
    vc_fem_bh *iron, *ideal;
    int use_ideal;             /* this solve with ideal iron */
    double c_scale;            /* c of ideal iron times this (1 - iron loss; else 1) */
    double iron_t;             /* the iron thickness in use */
    int round;                 /* actuator.kind = round: Bl from vc_fem_round_solve */
    int np;
    const vc_profile *prof[MAX_PROF];
    double x_min, x_max;       /* the profiles' range of x */
    long solves;
    double fem_s;
};

void vc_size_fem_opts_default(vc_size_fem_opts *o)
{
    memset(o, 0, sizeof *o);
    o->solver = VC_SOLVER_IPOPT;
    o->size_scale = 1;
    o->max_iter = 30;
    o->kkt_tol = 2e-3;
    o->fd_step = 1e-2;
    o->noise_rel = 3e-5;
    o->delta0 = 0.1;
    o->stroke_points = 7;
}

static void say(const vc_size_fem *sf, const char *fmt, ...)
{
    if (!sf->o.log)
        return;
    char buf[256];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    sf->o.log(0, buf, sf->o.log_user); /* progress, not a warning */
}

/* Iron that stays linear (mu_r 1e5 up to 10 T): the circuit model's ideal iron. */
vc_status vc_size_fem_ideal_iron(vc_fem_bh **out, vc_error *err)
{
    double H[11], B[11];
    for (int i = 0; i < 11; i++) {
        B[i] = i;
        H[i] = B[i] / (VC_FEM_MU0 * 1e5);
    }
    return vc_fem_bh_new(H, B, 11, "ideal iron", out, err);
}

/* The design's iron curve: a name under data/materials/ or a path. */
static vc_status load_iron(vc_size_fem *sf, vc_error *err)
{
    char path[VC_PATH_MAX + 32];
    vc_status st = VC_OK;
    if (sf->o.iron_path)
        snprintf(path, sizeof path, "%s", sf->o.iron_path);
    else if (sf->d.files.iron[0]) /* resolved at load (docs/architecture.md, "Data files") */
        snprintf(path, sizeof path, "%s", sf->d.files.iron);
    else /* a design built in memory: as the load resolves it */
        st = vc_design_data_file(&sf->d, "materials", sf->d.iron.material, ".csv", path,
                                 sizeof path, err);
    if (st == VC_OK)
        st = vc_size_fem_ideal_iron(&sf->ideal, err);
    if (st == VC_OK && !sf->o.ideal_iron)
        st = vc_fem_bh_read(path, &sf->iron, err);
    return st;
}

/* The sizing problem from the design, with the profiles' stroke. */
static vc_status build_sizing(vc_size_fem *sf, const char *const *names, vc_error *err)
{
    vc_sizing_profile sp[MAX_PROF];
    double w[MAX_PROF];
    const char *wt = sf->d.optim.weights;
    for (int k = 0; k < sf->np; k++) {
        char *end = NULL;
        w[k] = 1;
        if (sf->d.optim.objective == VC_OBJ_WEIGHTED && *wt) {
            w[k] = strtod(wt, &end);
            wt = (end && *end == ',') ? end + 1 : end ? end : wt;
        }
        const vc_profile *p = sf->prof[k];
        sp[k] = (vc_sizing_profile){names ? names[k] : "profile", p->n, p->t_s, p->F_N,
                                    p->a_m_per_s2, p->v_m_per_s, w[k]};
        for (int i = 0; i < p->n; i++) {
            sf->x_min = fmin(sf->x_min, p->x_m[i]);
            sf->x_max = fmax(sf->x_max, p->x_m[i]);
        }
    }
    vc_actuator_params par;
    vc_actuator_params_from_design(&sf->d, &par, NULL, NULL);
    vc_sizing_limits lim;
    vc_sizing_limits_from_design(&sf->d, &lim);
    if (sf->round) { /* the app's round sizing as it is (its stroke from the design) */
        vc_status st = vc_size_round_inductance(&sf->d, &lim, err);
        return st == VC_OK ? vc_sizing_new_round(&sf->d, sp, sf->np, &lim, &sf->s, err) : st;
    }
    lim.stroke_m = fmax(fabs(sf->x_min), fabs(sf->x_max));
    return vc_sizing_new(&par, sp, sf->np, &lim, &sf->s, err);
}

vc_status vc_size_fem_new(const vc_design *d, const vc_profile *const *profiles,
                          const char *const *names, int n_profiles, const vc_size_fem_opts *o,
                          vc_size_fem **out, vc_error *err)
{
    *out = NULL;
    if (n_profiles < 1 || n_profiles > MAX_PROF)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "FEM sizing needs 1 to %d profiles (got %d)",
                            MAX_PROF, n_profiles);
    vc_size_fem *sf = calloc(1, sizeof *sf);
    if (!sf)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    sf->d = *d;
    if (o)
        sf->o = *o;
    else
        vc_size_fem_opts_default(&sf->o);
    sf->np = n_profiles;
    for (int k = 0; k < n_profiles; k++)
        sf->prof[k] = profiles[k];
    sf->iron_t = d->iron.thickness_m;
    sf->use_ideal = sf->o.ideal_iron;
    sf->c_scale = 1;
    vc_error ek; /* the round winding's sizing where the kind has it (device.h) */
    sf->round = vc_device_supports(d->actuator.kind, "round presizing", &ek) == VC_OK;
    if (sf->round && d->limits.iron_field_loss_max > 0) {
        vc_size_fem_free(&sf);
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "FEM sizing: limits.iron_field_loss_max is not done for round designs");
    }
    vc_status st = load_iron(sf, err);
    if (st == VC_OK)
        st = build_sizing(sf, names, err);
    if (st != VC_OK) {
        vc_size_fem_free(&sf);
        return st;
    }
    *out = sf;
    return VC_OK;
}

void vc_size_fem_free(vc_size_fem **sf)
{
    if (!sf || !*sf)
        return;
    vc_sizing_free(&(*sf)->s);
    vc_fem_bh_free(&(*sf)->iron);
    vc_fem_bh_free(&(*sf)->ideal);
    free(*sf);
    *sf = NULL;
}

vc_sizing *vc_size_fem_sizing(vc_size_fem *sf) { return sf->s; }
long vc_size_fem_solves(const vc_size_fem *sf) { return sf->solves; }

/* The FEM inputs for the device the sizing model describes at (h_b, l_b). The
 * one place that maps a design to FEM inputs here (today's CLI does the same in
 * vc_cli_mesh_geom and cmd_fem.c; swap for the library's mapping when it lands). */
static void fem_in(const vc_size_fem *sf, const vc_actuator *a, double hb, double lb,
                   vc_symmetry sym, double position_m, double current_A, vc_fem_actuator_in *in)
{
    const vc_design *d = &sf->d;
    vc_fem_actuator_in_default(in);
    vc_mesh_geom *g = &in->geom;
    g->coil_thickness = lb;
    g->coil_height = hb;
    g->coil_window = a->window_m;
    g->coil_clearance = d->coil.clearance_m;
    g->magnet_thickness = a->D_m;
    g->magnet_height = a->magnet_height_m;
    g->magnet_gap = d->magnet.gap_m;
    g->iron_thickness = sf->iron_t;
    /* magnets that grow with the coil take the iron with them (the design's
     * 43 mm = 2 x 20 mm + 3 mm covers both magnets the same way) */
    g->iron_height = d->magnet.height_m == 0
                         ? vc_actuator_layout_iron_height(d->magnet.gap_m, a->magnet_height_m)
                         : d->iron.height_m;
    g->position = position_m;
    g->symmetry = sym;
    g->outer_circle = d->fem.outer == 1;
    g->n_keys = d->fem.keys;
    double half_w = lb / 2 + d->coil.clearance_m + a->D_m + sf->iron_t;
    if (d->fem.keys > 1)
        half_w += 0.5 * (d->fem.keys - 1) * (lb + 2 * d->coil.clearance_m + a->D_m);
    double half_h = fmax(fmax(g->iron_height / 2, d->magnet.gap_m / 2 + a->magnet_height_m),
                         a->window_m / 2 + hb + fabs(position_m));
    g->outer_radius = d->fem.outer_radius_m > 0 ? d->fem.outer_radius_m : 5 * fmax(half_w, half_h);
    g->h_gap = d->fem.h_gap_m;
    g->h_magnet = d->fem.h_magnet_m;
    g->h_iron = d->fem.h_iron_m;
    g->h_air = d->fem.h_air_m;
    g->h_far = d->fem.h_far_m;
    g->grading = d->fem.grading;
    in->mesh.min_angle_bound_deg = d->fem.min_angle_rad * 180 / VC_PI;
    in->mesh.size_scale = d->fem.size_scale * sf->o.size_scale;
    in->iron = sf->use_ideal ? sf->ideal : sf->iron;
    in->iron_mu_r = sf->use_ideal ? 0.0 : d->iron.mu_r; /* iron.mu_r: linear iron */
    in->Br_T = vc_design_magnet_br(d); /* at magnet.temperature */
    in->mu_rec = d->magnet.mu_rec;
    in->turns = a->N;
    in->current_A = current_A;
    in->length_m = d->coil.length_m;
    in->open_boundary = d->fem.outer == 1;
    in->corner_exclude_m = d->fem.corner_distance_m;
    in->solve.rtol = d->fem.newton_tol;
    in->solve.max_newton = d->fem.newton_max_iter;
}

static vc_status solve(vc_size_fem *sf, const vc_fem_actuator_in *in, vc_fem_actuator_out *out,
                       vc_error *err)
{
    double t0 = vc_clock_s();
    vc_status st = vc_fem_actuator_solve(in, out, NULL, NULL, NULL, err);
    sf->fem_s += vc_clock_s() - t0;
    sf->solves++;
    return st;
}

/* c = Kf_fem / Kf_eq7 at (h_b, l_b): the magnets-only quarter model's mean Bx
 * over the upper bundle against the analytic gap field (Kf = 2 N l B for both). */
static vc_status kf_ratio_round(vc_size_fem *sf, double H, double depth, double *c,
                                double *B_fem, vc_error *err);
static vc_status kf_ratio(vc_size_fem *sf, double hb, double lb, double *c, double *B_fem,
                          vc_error *err)
{
    if (sf->round)
        return kf_ratio_round(sf, hb, lb, c, B_fem, err);
    vc_actuator a;
    vc_status st = vc_actuator_eval(vc_sizing_params(sf->s), hb, lb, &a, NULL, NULL, err);
    if (st != VC_OK)
        return st;
    vc_fem_actuator_in in;
    fem_in(sf, &a, hb, lb, VC_SYM_QUARTER, 0, 0, &in);
    vc_fem_actuator_out out;
    st = solve(sf, &in, &out, err);
    if (st != VC_OK)
        return st;
    *c = out.B_gap_mean_T / a.B_T * (sf->use_ideal ? sf->c_scale : 1);
    if (B_fem)
        *B_fem = out.B_gap_mean_T;
    return VC_OK;
}

/* Round: c = (Bl/N)_fem / (Bl/N)_circuit at (height H, depth): the FEM's Lorentz
 * Bl of the magnets alone (vc_fem_round_solve) against the disc circuit's, per turn
 * so that the FEM's whole turns and the sizing's continuous ones compare (Bl is
 * proportional to N in both, paper eq. 4 with Kf = Bl). */
static vc_status kf_ratio_round(vc_size_fem *sf, double H, double depth, double *c,
                                double *B_fem, vc_error *err)
{
    vc_design dd = sf->d;
    /* the sizing's radial row holds depth to the room within its solver's tolerance
     * (1e-8 mm); the mesh's fit check is 1e-12 m: meet it on the boundary */
    const vc_design *d = &sf->d;
    double ri = d->round.coil_inner_radius_m > 0.0
                    ? d->round.coil_inner_radius_m
                    : d->round.pole_radius_m + d->round.former_thickness_m + d->coil.clearance_m;
    double room = d->round.cup_radius_m - d->round.cup_wall_m - d->coil.clearance_m - ri;
    if (depth > room && depth < room + 1e-9)
        depth = room;
    dd.round.coil_height_m = H;
    dd.round.coil_depth_m = depth;
    dd.coil.turns = 0;
    dd.fem.size_scale *= sf->o.size_scale;
    vc_design da = sf->d; /* the analytic model as the sizing evaluates it */
    da.coil.turns = 0;
    vc_actuator_round w;
    vc_actuator_round_circuit cc;
    vc_status st = vc_actuator_round_eval(&da, depth, H, 1, &w, NULL, NULL, err);
    if (st == VC_OK)
        st = vc_actuator_round_circuit_eval(&da, depth, H, &w, NULL, NULL, &cc, NULL, NULL, err);
    if (st != VC_OK)
        return st;
    double t0 = vc_clock_s();
    vc_fem_round_out out;
    st = vc_fem_round_solve(&dd, 0, 0, 0, &out, err);
    sf->fem_s += vc_clock_s() - t0;
    sf->solves++;
    if (st != VC_OK)
        return st;
    *c = (out.Kf_N_per_A / out.turns) / (cc.Bl_N_per_A / w.N);
    if (B_fem)
        *B_fem = out.B_gap_mean_T;
    return VC_OK;
}

/* The FEM model's objective (J) and largest scaled constraint at z with the
 * FEM's c there (a constant correction: the value, not the surrogate). */
static vc_status fem_objective(vc_size_fem *sf, const double *z, double c, vc_sizing_point *pt,
                               double *viol, vc_error *err)
{
    vc_kf_correction k = {c, 0, 0, z[0] * 1e-3, z[1] * 1e-3};
    vc_sizing_set_kf_correction(sf->s, &k);
    vc_status st = vc_sizing_point_eval(sf->s, z[0] * 1e-3, z[1] * 1e-3, pt, err);
    double cons[VC_SIZING_MAX_CONS], zz[3];
    vc_sizing_start(sf->s, z[0] * 1e-3, z[1] * 1e-3, zz);
    if (st == VC_OK)
        st = vc_sizing_eval(sf->s, zz, NULL, NULL, cons, NULL, err);
    *viol = 0;
    for (int i = 0; st == VC_OK && i < vc_sizing_n_cons(sf->s); i++)
        *viol = fmax(*viol, cons[i]); /* epigraph rows: t starts 1 % above, so < 0 */
    return st;
}

vc_status vc_size_fem_eval(vc_size_fem *sf, double h_b_m, double l_b_m, vc_size_fem_point *pt,
                           vc_error *err)
{
    memset(pt, 0, sizeof *pt);
    pt->h_b_m = h_b_m;
    pt->l_b_m = l_b_m;
    vc_status st = kf_ratio(sf, h_b_m, l_b_m, &pt->kf_ratio, &pt->B_gap_mean_T, err);
    double z[2] = {h_b_m * 1e3, l_b_m * 1e3};
    if (st == VC_OK)
        st = fem_objective(sf, z, pt->kf_ratio, &pt->pt, &pt->max_violation, err);
    return st;
}

/* c and its gradient (per metre) at z by central differences, each point
 * re-meshed: the re-meshing noise measured on the default design is about 1e-5
 * of B between nearby geometries, so a 1 % step keeps the gradient error near
 * 1e-3 (the O(h^2) truncation is smaller). c_known >= 0: c at z already solved. */
static vc_status fem_gradient(vc_size_fem *sf, const double *z, double c_known, double *c,
                              double g[2], vc_error *err)
{
    double hb = z[0] * 1e-3, lb = z[1] * 1e-3;
    vc_status st = VC_OK;
    if (c_known >= 0)
        *c = c_known;
    else
        st = kf_ratio(sf, hb, lb, c, NULL, err);
    double x[2] = {hb, lb};
    for (int j = 0; j < 2 && st == VC_OK; j++) {
        double h = sf->o.fd_step * x[j], cp = 0, cm = 0;
        double xp[2] = {x[0], x[1]}, xm[2] = {x[0], x[1]};
        xp[j] += h;
        xm[j] -= h;
        st = kf_ratio(sf, xp[0], xp[1], &cp, NULL, err);
        if (st == VC_ERR_INPUT && sf->round) { /* past the gap's wall: one-sided, */
            vc_error_clear(err);                /* second order (3 points backwards) */
            double xmm[2] = {x[0], x[1]};
            xmm[j] -= 2 * h;
            st = kf_ratio(sf, xm[0], xm[1], &cm, NULL, err);
            if (st == VC_OK)
                st = kf_ratio(sf, xmm[0], xmm[1], &cp, NULL, err);
            g[j] = (3 * *c - 4 * cm + cp) / (2 * h);
            continue;
        }
        if (st == VC_OK)
            st = kf_ratio(sf, xm[0], xm[1], &cm, NULL, err);
        g[j] = (cp - cm) / (2 * h);
    }
    return st;
}

/* The iterate's state: the point, the FEM's c and gradient, the FEM objective. */
typedef struct {
    double z[3], c, g[2], E;
    vc_sizing_point pt;
    double viol;
} tr_iterate;

static void set_surrogate(vc_size_fem *sf, const tr_iterate *it)
{
    vc_kf_correction k = {it->c, it->g[0], it->g[1], it->z[0] * 1e-3, it->z[1] * 1e-3};
    vc_sizing_set_kf_correction(sf->s, &k);
}

/* The step's merit: E_j over its scale plus an exact penalty on the largest
 * violation (Conn, Gould, Toint 2000, ch. 14-15), so a start that the FEM's
 * lower Kf makes infeasible (a current or voltage limit) is walked back into
 * the feasible set by the same ratio test. MU exceeds the scaled multipliers
 * met here (0.03 to 2). */
#define MU 10.0
static double merit(const vc_size_fem *sf, double E, double viol)
{
    return E / vc_sizing_E_scale(sf->s) + MU * fmax(viol, 0);
}

/* Minimise the surrogate at `it` inside the box z +- delta z (relative radius);
 * *m_pred: the surrogate's merit there. */
static vc_status surrogate_step(vc_size_fem *sf, const tr_iterate *it, double delta, double *z_new,
                                double *m_pred, vc_error *err)
{
    vc_sizing *s = sf->s;
    set_surrogate(sf, it);
    double lo[3] = {0}, hi[3] = {0}, z0[3];
    for (int j = 0; j < 2; j++) {
        lo[j] = it->z[j] * (1 - delta);
        hi[j] = it->z[j] * (1 + delta);
    }
    vc_sizing_set_box(s, lo, hi);
    vc_sizing_start(s, it->z[0] * 1e-3, it->z[1] * 1e-3, z0);
    vc_solve_opts so;
    vc_solve_opts_default(&so);
    so.xtol_rel = sf->d.optim.xtol;
    so.skip_global = 1; /* NLopt: its local stage from the iterate */
    vc_solve_result r;
    vc_status st = vc_sizing_solve(s, sf->o.solver, &so, z0, &r, err);
    vc_sizing_set_box(s, NULL, NULL);
    if (st == VC_OK) {
        memcpy(z_new, r.z, sizeof r.z);
        vc_sizing_point pt;
        st = vc_sizing_point_eval(s, r.z[0] * 1e-3, r.z[1] * 1e-3, &pt, err);
        double viol = 0;
        for (int i = 0; i < vc_sizing_n_cons(s); i++)
            if (strncmp(vc_sizing_con_name(s, i), "epigraph", 8) != 0)
                viol = fmax(viol, r.c[i]);
        *m_pred = merit(sf, pt.E_total_J, viol);
    }
    vc_solve_result_clear(&r);
    return st;
}

/* KKT residual of the surrogate at the iterate on the problem's own bounds: with
 * c and g from the FEM the surrogate's gradients there are the FEM model's. */
static vc_status fem_kkt(vc_size_fem *sf, const tr_iterate *it, vc_solve_result *r, vc_error *err)
{
    set_surrogate(sf, it);
    double z[3];
    vc_sizing_start(sf->s, it->z[0] * 1e-3, it->z[1] * 1e-3, z);
    memset(r, 0, sizeof *r);
    return vc_sizing_kkt(sf->s, z, r, err);
}

/* The iterate at z (c_known >= 0: its c, already solved). */
static vc_status new_iterate(vc_size_fem *sf, const double *z, double c_known, tr_iterate *it,
                             vc_error *err)
{
    double z0 = z[0], z1 = z[1]; /* z may point into *it */
    memset(it, 0, sizeof *it);
    it->z[0] = z0;
    it->z[1] = z1;
    vc_status st = fem_gradient(sf, it->z, c_known, &it->c, it->g, err);
    if (st == VC_OK)
        st = fem_objective(sf, it->z, it->c, &it->pt, &it->viol, err);
    it->E = it->pt.E_total_J;
    return st;
}

/* One trust-region step from *it: *accepted 1 (it updated) or 0; *pred_out the
 * surrogate's predicted decrease of the merit. */
static vc_status tr_step(vc_size_fem *sf, tr_iterate *it, double *delta, int *accepted,
                         double *pred_out, vc_error *err)
{
    double zn[3], m_pred;
    *accepted = 0;
    vc_status st = surrogate_step(sf, it, *delta, zn, &m_pred, err);
    if (st != VC_OK)
        return st;
    double m0 = merit(sf, it->E, it->viol);
    double pred = m0 - m_pred;
    *pred_out = pred;
    double c_new, viol;
    vc_sizing_point pt;
    st = kf_ratio(sf, zn[0] * 1e-3, zn[1] * 1e-3, &c_new, NULL, err);
    if (st == VC_OK)
        st = fem_objective(sf, zn, c_new, &pt, &viol, err);
    if (st != VC_OK)
        return st;
    double actual = m0 - merit(sf, pt.E_total_J, viol);
    double rho = pred > 0 ? actual / pred : -1;
    int at_edge = fabs(zn[0] - it->z[0]) > 0.99 * *delta * it->z[0] ||
                  fabs(zn[1] - it->z[1]) > 0.99 * *delta * it->z[1];
    say(sf, "  trust region: h_b %.4f l_b %.4f mm, E_j %.6g J, violation %.3g, predicted %.3g, "
            "actual %.3g, rho %.3f",
        zn[0], zn[1], pt.E_total_J, viol, pred, actual, rho);
    if (rho >= 0.1) {
        *accepted = 1;
        st = new_iterate(sf, zn, c_new, it, err);
        if (rho > 0.75 && at_edge)
            *delta = fmin(2 * *delta, 0.5);
        else if (rho < 0.25)
            *delta *= 0.5;
    } else {
        *delta *= 0.25;
    }
    return st;
}

/* The loop: from z0 until the FEM-gradient KKT residual is small. */
static vc_status trust_region(vc_size_fem *sf, tr_iterate *it, double delta,
                              vc_size_fem_result *r, vc_error *err)
{
    vc_status st = VC_OK;
    int resolved = 0;
    vc_solve_result kr;
    memset(&kr, 0, sizeof kr);
    snprintf(r->status, sizeof r->status, "iteration cap %d reached", sf->o.max_iter);
    for (int k = 0; st == VC_OK && k < sf->o.max_iter; k++) {
        st = fem_kkt(sf, it, &kr, err);
        if (st != VC_OK)
            break;
        say(sf, "FEM sizing %d: h_b %.4f mm l_b %.4f mm, c %.5f, E_j %.6g J, KKT %.2g, radius %.3g",
            k, it->z[0], it->z[1], it->c, it->E, kr.kkt_residual, delta);
        r->kkt_residual = kr.kkt_residual;
        if (kr.kkt_residual < sf->o.kkt_tol && kr.max_violation <= 1e-6) {
            r->converged = 1;
            snprintf(r->status, sizeof r->status, "KKT residual %.2g < %.2g after %d iterations",
                     kr.kkt_residual, sf->o.kkt_tol, k);
            break;
        }
        if (delta < 1e-7 || resolved) {
            snprintf(r->status, sizeof r->status,
                     "%s (KKT residual %.2g after %d iterations)",
                     resolved ? "predicted decrease below the FEM's resolution" : "trust radius below 1e-7",
                     kr.kkt_residual, k);
            r->converged = kr.max_violation <= 1e-6 && kr.kkt_residual < 10 * sf->o.kkt_tol;
            break;
        }
        int acc = 0;
        double pred = 0;
        st = tr_step(sf, it, &delta, &acc, &pred, err);
        /* a rejected step whose predicted gain is within the mesh noise of E_j
         * cannot be told from the noise: the iterate is optimal to that resolution */
        resolved = !acc && pred < sf->o.noise_rel * it->E / vc_sizing_E_scale(sf->s);
        r->iterations = k + 1;
        r->accepted += acc;
    }
    memcpy(r->lambda, kr.lambda, sizeof r->lambda);
    r->dc_dh_per_m = it->g[0];
    r->dc_dl_per_m = it->g[1];
    if (st == VC_OK && kr.max_violation > 1e-6) { /* say which limit the FEM's Kf breaks */
        int worst = 0;
        for (int i = 1; i < vc_sizing_n_cons(sf->s); i++)
            if (kr.c[i] > kr.c[worst])
                worst = i;
        r->converged = 0;
        snprintf(r->status, sizeof r->status,
                 "no feasible point found with the FEM's Kf: %s exceeded by %.3g %% (scaled %.3g)",
                 vc_sizing_con_name(sf->s, worst), 100 * kr.c[worst], kr.c[worst]);
    }
    return st;
}

vc_status vc_size_fem_stroke(vc_size_fem *sf, double h_b_m, double l_b_m, const double *x_m, int n,
                             double *ratio, vc_error *err)
{
    vc_actuator a;
    vc_status st = vc_actuator_eval(vc_sizing_params(sf->s), h_b_m, l_b_m, &a, NULL, NULL, err);
    double kf0 = 0;
    for (int i = -1; i < n && st == VC_OK; i++) {
        if (i >= 0 && x_m[i] == 0) {
            ratio[i] = 1;
            continue;
        }
        vc_fem_actuator_in in;
        /* a press moves the coil down: y = -x (transient.h) */
        fem_in(sf, &a, h_b_m, l_b_m, VC_SYM_HALF, i < 0 ? 0 : -x_m[i], a.i_design_A, &in);
        vc_fem_actuator_out out;
        st = solve(sf, &in, &out, err);
        if (st != VC_OK)
            break;
        if (i < 0)
            kf0 = out.Kf_N_per_A;
        else
            ratio[i] = out.Kf_N_per_A / kf0;
    }
    return st;
}

/* Linear interpolation in an increasing table, held at the ends. */
static double interp(const double *x, const double *y, int n, double v)
{
    if (v <= x[0])
        return y[0];
    for (int i = 1; i < n; i++)
        if (v <= x[i])
            return y[i - 1] + (y[i] - y[i - 1]) * (v - x[i - 1]) / (x[i] - x[i - 1]);
    return y[n - 1];
}

/* E_j = int R (F_act / Kf(x(t)))^2 dt per profile (trapezoidal, as the sizing's
 * integrals), Kf(x) = the centre Kf times the stroke table's ratio. */
static vc_status stroke_energy(vc_size_fem *sf, vc_size_fem_result *r, vc_error *err)
{
    int n = sf->o.stroke_points;
    if (n < 2 || sf->x_max - sf->x_min <= 0)
        return VC_OK;
    if (n > VC_SIZE_FEM_MAX_STROKE)
        n = VC_SIZE_FEM_MAX_STROKE;
    for (int i = 0; i < n; i++)
        r->stroke_x_m[i] = sf->x_min + (sf->x_max - sf->x_min) * i / (n - 1);
    vc_status st = vc_size_fem_stroke(sf, r->fem.h_b_m, r->fem.l_b_m, r->stroke_x_m, n,
                                      r->stroke_kf_ratio, err);
    if (st != VC_OK)
        return st;
    r->n_stroke = n;
    r->kf_stroke_min_ratio = 1;
    for (int i = 0; i < n; i++)
        r->kf_stroke_min_ratio = fmin(r->kf_stroke_min_ratio, r->stroke_kf_ratio[i]);
    const vc_actuator *a = &r->fem.pt.act;
    double g0 = VC_G0;
    r->E_stroke_total_J = 0;
    for (int k = 0; k < sf->np; k++) {
        const vc_profile *p = sf->prof[k];
        double E = 0, prev = 0;
        for (int i = 0; i < p->n; i++) {
            double fa = p->F_N[i] - a->mass_kg * (p->a_m_per_s2[i] + g0);
            double kf = a->Kf_N_per_A * interp(r->stroke_x_m, r->stroke_kf_ratio, n, p->x_m[i]);
            double q = a->R_ohm * (fa / kf) * (fa / kf);
            if (i > 0)
                E += 0.5 * (p->t_s[i] - p->t_s[i - 1]) * (q + prev);
            prev = q;
        }
        r->E_j_stroke_J[k] = E;
        r->E_stroke_total_J += E;
    }
    return VC_OK;
}

/* The thinnest iron whose gap field is within limits.iron_field_loss_max of
 * ideal iron's at the same geometry, by bracketing and bisection (to 0.02 mm). */
static vc_status choose_iron(vc_size_fem *sf, const tr_iterate *it, vc_size_fem_result *r,
                             double *c_out, vc_error *err)
{
    double hb = it->z[0] * 1e-3, lb = it->z[1] * 1e-3, c_ideal = 0, c = 0;
    sf->use_ideal = 1;
    vc_status st = kf_ratio(sf, hb, lb, &c_ideal, NULL, err);
    sf->use_ideal = 0;
    double target = (1 - sf->d.limits.iron_field_loss_max) * c_ideal;
    double hi = sf->iron_t, lo = 0;
    for (int k = 0; st == VC_OK && k < 10; k++) { /* grow until it meets the limit */
        sf->iron_t = hi;
        st = kf_ratio(sf, hb, lb, &c, NULL, err);
        if (st != VC_OK || c >= target)
            break;
        lo = hi;
        hi *= 2;
    }
    if (st == VC_OK && c < target)
        st = vc_error_set(err, VC_ERR_CHECK, NULL, 0,
                          "no iron up to %g mm keeps the gap field within %g %% of ideal iron's",
                          hi * 1e3, 100 * sf->d.limits.iron_field_loss_max);
    if (lo == 0)
        lo = 0.1e-3;
    for (int k = 0; st == VC_OK && k < 40 && hi - lo > 0.02e-3; k++) {
        double mid = 0.5 * (lo + hi);
        sf->iron_t = mid;
        st = kf_ratio(sf, hb, lb, &c, NULL, err);
        if (c >= target)
            hi = mid;
        else
            lo = mid;
    }
    sf->iron_t = hi;
    if (st == VC_OK)
        st = kf_ratio(sf, hb, lb, &c, NULL, err);
    r->iron_chosen = 1;
    r->iron_field_ratio = c / c_ideal;
    *c_out = c;
    say(sf, "iron: %.3f mm keeps %.2f %% of ideal iron's field", hi * 1e3, 100 * c / c_ideal);
    return st;
}

/* The iron at the optimum of the (1 - loss) x ideal-iron model, and the
 * optimum's figures with that iron (its c is at or just above the model's). */
static vc_status settle_iron(vc_size_fem *sf, tr_iterate *it, vc_size_fem_result *r, vc_error *err)
{
    sf->c_scale = 1;
    double c = 0;
    vc_status st = choose_iron(sf, it, r, &c, err);
    if (st != VC_OK)
        return st;
    it->c = c;
    st = fem_objective(sf, it->z, it->c, &it->pt, &it->viol, err);
    it->E = it->pt.E_total_J;
    return st;
}

/* The analytic optimum (eq. 7 Kf) from the design's coil. */
static vc_status analytic_optimum(vc_size_fem *sf, double *z, vc_size_fem_result *r, vc_error *err)
{
    vc_sizing *s = sf->s;
    vc_sizing_set_kf_correction(s, NULL);
    double z0[3];
    if (sf->o.start_h_m > 0) { /* the caller's analytic optimum (round: its two starts) */
        vc_sizing_start(s, sf->o.start_h_m, sf->o.start_l_m, z);
        return vc_sizing_point_eval(s, z[0] * 1e-3, z[1] * 1e-3, &r->analytic, err);
    }
    vc_sizing_start(s, sf->d.coil.height_m, sf->d.coil.thickness_m, z0);
    vc_solve_opts so;
    vc_solve_opts_default(&so);
    so.xtol_rel = sf->d.optim.xtol;
    so.seed = (unsigned)sf->d.optim.seed;
    vc_solve_result sr;
    vc_status st = vc_sizing_solve(s, sf->o.solver, &so, z0, &sr, err);
    if (st == VC_OK && !sr.converged)
        st = vc_error_set(err, VC_ERR_NUMERIC, NULL, 0, "the analytic sizing did not converge: %s",
                          sr.status_msg);
    if (st == VC_OK) {
        memcpy(z, sr.z, sizeof sr.z);
        st = vc_sizing_point_eval(s, z[0] * 1e-3, z[1] * 1e-3, &r->analytic, err);
    }
    vc_solve_result_clear(&sr);
    return st;
}

/* Turns and wire at the optimum for the drive, with the FEM's centre Kf. */
static vc_status choose_wire(vc_size_fem *sf, const tr_iterate *it, vc_size_fem_result *r,
                             vc_error *err)
{
    const vc_design *d = &sf->d;
    char path[VC_PATH_MAX + 32];
    if (sf->o.wire_path)
        snprintf(path, sizeof path, "%s", sf->o.wire_path);
    else if (d->files.wire[0])
        snprintf(path, sizeof path, "%s", d->files.wire);
    else if (vc_design_data_file(d, "wires", d->wire.table, ".csv", path, sizeof path, err) != VC_OK)
        return err->status; /* a design built in memory: as the load resolves it */
    double V = d->limits.voltage_peak_max_V > 0 ? d->limits.voltage_peak_max_V : d->drive.supply_V;
    double I = d->limits.current_peak_max_A > 0 ? d->limits.current_peak_max_A : d->drive.current_max_A;
    vc_wire_table t;
    vc_status st = vc_wire_table_load(path, &t, err);
    if (st != VC_OK)
        return st;
    vc_kf_correction k = {it->c, 0, 0, it->z[0] * 1e-3, it->z[1] * 1e-3};
    vc_sizing_set_kf_correction(sf->s, &k);
    st = vc_wire_choose(sf->s, it->z[0] * 1e-3, it->z[1] * 1e-3, &t, V, I, d->optim.wire_fill_min,
                        &r->wire, err);
    vc_wire_table_clear(&t);
    r->wire_ok = st == VC_OK;
    if (st == VC_ERR_CHECK)
        st = VC_OK; /* none within the drive: reported, not an error */
    /* E_j = R/Kf^2 int F_act^2 dt with that wire's R, Kf (FEM-corrected) and mass */
    const vc_wire_choice *w = &r->wire;
    for (int j = 0; st == VC_OK && j < sf->np; j++) {
        const vc_profile *p = sf->prof[j];
        double Q = 0, prev = 0;
        for (int i = 0; i < p->n; i++) {
            double fa = p->F_N[i] - w->mass_kg * (p->a_m_per_s2[i] + VC_G0), q = fa * fa;
            if (i > 0)
                Q += 0.5 * (p->t_s[i] - p->t_s[i - 1]) * (q + prev);
            prev = q;
        }
        r->E_j_wire_J[j] = w->R_ohm / (w->Kf_N_per_A * w->Kf_N_per_A) * Q;
    }
    return st;
}

void vc_size_fem_apply(const vc_size_fem_result *r, vc_design *d)
{
    d->coil.height_m = r->fem.h_b_m;
    d->coil.thickness_m = r->fem.l_b_m;
    d->coil.window_m = r->window_m;
    d->coil.wire_diameter_m = r->wire.d_m;
    d->coil.turns = r->wire.N;
    d->magnet.thickness_m = r->D_m;
    d->magnet.height_m = r->magnet_height_m;
    d->iron.thickness_m = r->iron_thickness_m;
    d->iron.height_m = r->iron_height_m;
}

/* The figures of the final iterate. */
static vc_status finish(vc_size_fem *sf, const tr_iterate *it, vc_size_fem_result *r, vc_error *err)
{
    vc_size_fem_point *p = &r->fem;
    p->h_b_m = it->z[0] * 1e-3;
    p->l_b_m = it->z[1] * 1e-3;
    p->kf_ratio = it->c;
    p->pt = it->pt;
    p->max_violation = it->viol;
    r->stroke_m = vc_sizing_stroke(sf->s);
    r->moved_h_b_rel = p->h_b_m / r->analytic.h_b_m - 1;
    r->moved_l_b_rel = p->l_b_m / r->analytic.l_b_m - 1;
    if (sf->round) /* the cup is fixed: only the winding moved (no stroke figures); */
        return VC_OK; /* B_gap_mean_T stays 0 (c is a ratio of Bl per turn, not of B) */
    vc_actuator a;
    vc_status st = vc_actuator_eval(vc_sizing_params(sf->s), p->h_b_m, p->l_b_m, &a, NULL, NULL, err);
    if (st != VC_OK)
        return st;
    p->B_gap_mean_T = it->c * a.B_T;
    r->D_m = a.D_m;
    r->magnet_height_m = a.magnet_height_m;
    r->window_m = a.window_m;
    r->magnet_mass_kg = a.magnet_mass_kg;
    r->iron_thickness_m = sf->iron_t;
    r->iron_height_m = sf->d.magnet.height_m == 0
                           ? vc_actuator_layout_iron_height(sf->d.magnet.gap_m, a.magnet_height_m)
                           : sf->d.iron.height_m;
    r->iron_mass_kg = 2 * sf->iron_t * r->iron_height_m * sf->d.coil.length_m *
                      sf->d.iron.density_kg_per_m3;
    return stroke_energy(sf, r, err);
}

vc_status vc_size_fem_run(vc_size_fem *sf, vc_size_fem_result *r, vc_error *err)
{
    memset(r, 0, sizeof *r);
    double t0 = vc_clock_s();
    clock_t c0 = clock();
    sf->solves = 0;
    sf->fem_s = 0;
    double z[3];
    tr_iterate it;
    vc_status st = analytic_optimum(sf, z, r, err);
    /* With an iron limit the iron is the thinnest within (1 - loss) of ideal
     * iron's field at each geometry, so the FEM model's Kf is (1 - loss) times
     * ideal iron's (to the bisection's 0.02 mm): optimise that, then choose the
     * iron once at the optimum (no alternation between iron and coil). */
    int iron_limit = sf->d.limits.iron_field_loss_max > 0 && !sf->o.ideal_iron;
    if (iron_limit) {
        sf->use_ideal = 1;
        sf->c_scale = 1 - sf->d.limits.iron_field_loss_max;
    }
    if (st == VC_OK)
        st = new_iterate(sf, z, -1, &it, err);
    r->E_fem_at_analytic_J = it.E;
    r->kf_ratio_analytic = it.c;
    if (st == VC_OK)
        st = trust_region(sf, &it, sf->o.delta0, r, err);
    if (st == VC_OK && iron_limit)
        st = settle_iron(sf, &it, r, err);
    if (st == VC_OK)
        st = finish(sf, &it, r, err);
    if (st == VC_OK && !sf->round) /* round keeps the design's wire */
        st = choose_wire(sf, &it, r, err);
    vc_sizing_set_kf_correction(sf->s, NULL);
    r->fem_solves = sf->solves;
    r->fem_s = sf->fem_s;
    r->time_s = vc_clock_s() - t0;
    r->cpu_s = (double)(clock() - c0) / CLOCKS_PER_SEC;
    return st;
}
