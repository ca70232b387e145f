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

#include <gsl/gsl_interp.h>

#include "actuator/actuator.h"
#include "core/clock.h"
#include "core/consts.h"
#include "device/device.h"
#include "fem/fem.h"
#include "mesh/mesh.h"

enum { MAX_PROF = 8 };

/* The round model's re-meshing noise of E_j, relative: round_vca at 30 V, the winding's
 * height stepped by 1e-4 of itself nine times about 9.262 mm, Bl/N against the circuit
 * 1.048425 to 1.048516 and E_j 1.32120 to 1.32145 J (1.9e-4 peak to peak; the flat
 * quarter model's is 3e-5, opts.noise_rel). The axisymmetric mesh re-places its nodes
 * as the winding's height moves where the flat one slides them. */
#define ROUND_NOISE 1e-4
/* The kf_stroke row's noise, scaled: Kf(x) / max over the travel from the grid, each
 * position meshed and solved anew, 5e-5 of Kf(x) apart between nearby geometries
 * (fem_gradient), so the ratio of two of them carries about 1e-4 (grand_key, 13 mm
 * window, kf_stroke_min 0.9 / 0.905: the loop ended 1.1e-4 / 3.1e-5 past the bound, KKT
 * 0.18 / infeasible, with the row's tolerance at E_j's 3e-5 and 1e-6). */
#define KF_GRID_NOISE 1e-4

/* The FEM's figures the sizing reads: Kf and the gap field (the L, stress, iron and
 * linkage post-processing left out: the same bits for what is computed, fem.h). */
#define SIZE_SKIP (VC_FEM_SKIP_IRON | VC_FEM_SKIP_L | VC_FEM_SKIP_STRESS | VC_FEM_SKIP_INCREMENTAL | \
                   VC_FEM_SKIP_LINKAGE | VC_FEM_SKIP_CENTER)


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
    char names[MAX_PROF][64];
    vc_sizing_profile sp[MAX_PROF];
    double *sw;                /* Kf(centre) / Kf(x(t)) per sample of each profile (np x n_max) */
    int n_max;
    double x_min, x_max;       /* the profiles' travel (vc_profile_travel) */
    double rest_off;           /* the coil's rest position from the field's centre: the
                                  device's rule on the sized profiles' travel
                                  (vc_device_rest_offset_of) */
    /* Kf along the travel: the positions (profile convention) the FEM solves at */
    int ns;
    double xs[VC_SIZE_FEM_MAX_STROKE];
    /* the wire: table row in use (-1: the design's wire and coil.fill_factor) */
    vc_wire_table wt;
    int wire_k;
    int design_wire_k;         /* the design's wire in the table (-1: not there) */
    int wires_tried;           /* wire problems solved (the walks along the table) */
    double end_factor;         /* the last centre solve's Kf / Kf_planar */
    double V_max, I_max;       /* the drive's limits: constraints of every wire's problem */
    double loop_factor;        /* the closed loop's peak current over the open loop's (the
                                  current row holds loop_factor F_act / Kf(x) to I_max; 1:
                                  no loop given) */
    double L0_H, L0_turns;     /* round: the last solve's L and whole turns (its voltage row) */
    double noise;              /* E_j's re-meshing noise, relative (o.noise_rel; round: at
                                  least ROUND_NOISE) */
    long solves;
    double fem_s;
};

/* The coil's position relative to the field's centre at the profiles' position x (down
 * positive): the rest position (coil.rest_offset, docs/fem.md "Rest position") plus x,
 * the one place the sizing adds it. */
static double field_position(const vc_size_fem *sf, double x_m)
{
    return sf->rest_off + x_m;
}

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
    o->stroke_points = 5;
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

/* The profiles as the sizing takes them, their range of x and the stroke grid. */
static vc_status read_profiles(vc_size_fem *sf, const char *const *names, vc_error *err)
{
    const char *wt = sf->d.optim.weights;
    for (int k = 0; k < sf->np; k++) {
        char *end = NULL;
        double w = 1;
        if (sf->d.optim.objective == VC_OBJ_WEIGHTED && *wt) {
            w = strtod(wt, &end);
            wt = (end && *end == ',') ? end + 1 : end ? end : wt;
        }
        const vc_profile *p = sf->prof[k];
        snprintf(sf->names[k], sizeof sf->names[k], "%s", names ? names[k] : "profile");
        sf->sp[k] = (vc_sizing_profile){sf->names[k], p->n, p->t_s, p->F_N, p->a_m_per_s2,
                                        p->v_m_per_s, w};
        sf->n_max = p->n > sf->n_max ? p->n : sf->n_max;
    }
    vc_profile_travel(sf->prof, sf->np, &sf->x_min, &sf->x_max);
    sf->rest_off = vc_device_rest_offset_of(&sf->d, sf->x_min, sf->x_max);
    sf->sw = malloc((size_t)sf->np * (size_t)sf->n_max * sizeof *sf->sw);
    if (!sf->sw)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    int n = sf->o.stroke_points < VC_SIZE_FEM_MAX_STROKE ? sf->o.stroke_points : VC_SIZE_FEM_MAX_STROKE;
    if (n < 2 || !(sf->x_max > sf->x_min))
        n = 0; /* Kf constant over the travel */
    sf->ns = n;
    for (int i = 0; i < n; i++)
        sf->xs[i] = sf->x_min + (sf->x_max - sf->x_min) * i / (n - 1);
    return VC_OK;
}

/* Copper fill of table wire k wound at wire.space_factor: N d_overall^2 = S h_b l_b
 * turns of copper area pi d^2 / 4 each. */
static double wire_fill(const vc_size_fem *sf, int k)
{
    double q = sf->wt.w[k].d_m / sf->wt.w[k].d_overall_m;
    return sf->d.wire.space_factor * VC_PI / 4 * q * q;
}

/* The sizing problem for table wire k (-1: the design's wire and coil.fill_factor), the
 * drive's voltage and current its constraints (the turns follow the wire), with the
 * profiles' stroke. */
static vc_status make_sizing(vc_size_fem *sf, int k, vc_error *err)
{
    vc_sizing_free(&sf->s);
    vc_actuator_params par;
    vc_actuator_params_from_design(&sf->d, &par, NULL, NULL);
    vc_sizing_limits lim;
    vc_sizing_limits_from_design(&sf->d, &lim);
    /* the coil's largest distance from the field's centre (magnet.height = auto; round:
     * the height row's stroke, as the analytic round sizing takes it) */
    lim.stroke_m = fmax(fabs(field_position(sf, sf->x_min)), fabs(field_position(sf, sf->x_max)));
    if (sf->round) { /* the app's round sizing, L at rest */
        vc_status st = vc_size_round_inductance(&sf->d, field_position(sf, 0), &lim, err);
        return st == VC_OK ? vc_sizing_new_round(&sf->d, sf->sp, sf->np, &lim, &sf->s, err) : st;
    }
    sf->wire_k = k;
    if (k >= 0) {
        par.wire_d_m = sf->wt.w[k].d_m;
        par.fill_factor = wire_fill(sf, k);
        lim.V_peak_max_V = sf->V_max;
        lim.I_peak_max_A = sf->I_max / sf->loop_factor;
    }
    return vc_sizing_new(&par, sf->sp, sf->np, &lim, &sf->s, err);
}

/* The wire table (flat: the wire is a decision) and the design's wire in it. */
static vc_status load_wires(vc_size_fem *sf, vc_error *err)
{
    const vc_design *d = &sf->d;
    sf->wire_k = -1;
    sf->V_max = d->limits.voltage_peak_max_V > 0 ? d->limits.voltage_peak_max_V : d->drive.supply_V;
    sf->I_max = d->limits.current_peak_max_A > 0 ? d->limits.current_peak_max_A : d->drive.current_max_A;
    /* the transient's peak is F_act / Kf(x) plus the loop's catch-up on the profiles'
     * steep edges, which the current row takes from the loop itself (loop_factor, opts.loop;
     * docs/sizing.md "The loop's current"); limits.current_headroom is a margin beyond it */
    sf->I_max *= 1.0 - d->limits.current_headroom;
    sf->loop_factor = 1;
    if (sf->round)
        return VC_OK;
    char path[VC_PATH_MAX + 32];
    if (sf->o.wire_path)
        snprintf(path, sizeof path, "%s", sf->o.wire_path);
    else if (d->files.wire[0])
        snprintf(path, sizeof path, "%s", d->files.wire);
    else if (vc_design_data_file(d, "wires", d->wire.table, ".csv", path, sizeof path, err) != VC_OK)
        return err->status; /* a design built in memory: as the load resolves it */
    vc_status st = vc_wire_table_load(path, &sf->wt, err);
    sf->design_wire_k = -1;
    for (int k = 0; st == VC_OK && k < sf->wt.n; k++)
        if (fabs(sf->wt.w[k].d_m - d->coil.wire_diameter_m) < 1e-9)
            sf->design_wire_k = k;
    return st;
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
    vc_device_engines eng; /* the round winding's sizing where the kind has it (device.h) */
    vc_error ek;
    sf->round = vc_device_engines_of(d->actuator.kind, &eng, &ek) == VC_OK &&
                eng.circuit == VC_DEVICE_CIRCUIT_DISC;
    sf->noise = sf->round ? fmax(sf->o.noise_rel, ROUND_NOISE) : sf->o.noise_rel;
    if (sf->round && d->limits.iron_field_loss_max > 0) {
        vc_size_fem_free(&sf);
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "FEM sizing: limits.iron_field_loss_max is not done for round designs");
    }
    vc_status st = load_iron(sf, err);
    if (st == VC_OK)
        st = read_profiles(sf, names, err);
    if (st == VC_OK)
        st = load_wires(sf, err);
    if (st == VC_OK) /* the design as it is (coil.fill_factor) until vc_size_fem_run */
        st = make_sizing(sf, -1, err);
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
    vc_wire_table_clear(&(*sf)->wt);
    free((*sf)->sw);
    vc_fem_bh_free(&(*sf)->iron);
    vc_fem_bh_free(&(*sf)->ideal);
    free(*sf);
    *sf = NULL;
}

vc_sizing *vc_size_fem_sizing(vc_size_fem *sf) { return sf->s; }

static vc_status make_sizing(vc_size_fem *sf, int k, vc_error *err);

vc_status vc_size_fem_use_wire(vc_size_fem *sf, double d_m, int *index, int *n_wires, vc_error *err)
{
    if (n_wires)
        *n_wires = sf->wt.n;
    for (int k = 0; k < sf->wt.n; k++)
        if (fabs(sf->wt.w[k].d_m - d_m) < 1e-9) {
            if (index)
                *index = k;
            return make_sizing(sf, k, err);
        }
    return vc_error_set(err, VC_ERR_INPUT, sf->wt.source, 0, "no %.4g mm wire in the table", d_m * 1e3);
}

void vc_size_fem_wire(const vc_size_fem *sf, int k, double *d_m, double *d_overall_m)
{
    *d_m = sf->wt.w[k].d_m;
    *d_overall_m = sf->wt.w[k].d_overall_m;
}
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
    in->magnet_length_m = d->magnet.length_m; /* Kf along the key (the plant's, device.h) */
    in->iron_length_m = d->iron.length_m;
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
    in.skip = SIZE_SKIP;
    vc_fem_actuator_out out;
    st = solve(sf, &in, &out, err);
    if (st != VC_OK)
        return st;
    /* with the end effect along the key: the plant's Kf (device.h), the one the transient
     * and the written design's FEM give (a row of keys has none modelled: NaN) */
    double end = isfinite(out.Kf_end_factor) ? out.Kf_end_factor : 1;
    *c = end * out.B_gap_mean_T / a.B_T * (sf->use_ideal ? sf->c_scale : 1);
    sf->end_factor = end;
    if (B_fem)
        *B_fem = out.B_gap_mean_T;
    return VC_OK;
}

/* Round: c = (Bl/N)_fem / (Bl/N)_circuit at (height H, depth): the FEM's Lorentz
 * Bl of the magnets alone (vc_fem_round_solve) against the disc circuit's, per turn
 * so that the FEM's whole turns and the sizing's continuous ones compare (Bl is
 * proportional to N in both, paper eq. 4 with Kf = Bl). */
/* The round design the FEM solves for the winding (height H, depth), its whole turns
 * from the fill; *depth_out: the depth it takes. */
static void round_winding(const vc_size_fem *sf, double H, double depth, vc_design *dd, double *depth_out)
{
    /* the sizing's radial row holds depth to the room within its solver's tolerance
     * (1e-8 mm); the mesh's fit check is 1e-12 m: meet it on the boundary */
    const vc_design *d = &sf->d;
    double ri = d->round.coil_inner_radius_m > 0.0
                    ? d->round.coil_inner_radius_m
                    : d->round.pole_radius_m + d->round.former_thickness_m + d->coil.clearance_m;
    double room = d->round.cup_radius_m - d->round.cup_wall_m - d->coil.clearance_m - ri;
    if (depth > room && depth < room + 1e-9)
        depth = room;
    *dd = sf->d;
    dd->round.coil_height_m = H;
    dd->round.coil_depth_m = depth;
    dd->coil.turns = 0;
    dd->fem.size_scale *= sf->o.size_scale;
    *depth_out = depth;
}

static vc_status kf_ratio_round(vc_size_fem *sf, double H, double depth, double *c,
                                double *B_fem, vc_error *err)
{
    vc_design dd;
    round_winding(sf, H, depth, &dd, &depth);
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
    sf->L0_H = out.L_incremental_H; /* the same solve's dpsi/di at rest, 0 A */
    sf->L0_turns = out.turns;
    if (B_fem)
        *B_fem = out.B_gap_mean_T;
    return VC_OK;
}

/* ---- Kf along the travel ---- */

/* One point solved by the FEM: the centre Kf's ratio to eq. 7 and Kf along the travel. */
typedef struct {
    double c, B;               /* centre Kf / Kf_eq7; mean Bx over the upper bundle */
    double ratio[VC_SIZE_FEM_MAX_STROKE]; /* Kf(x) / centre Kf at sf->xs (sf->ns of them) */
    double r;                  /* min / max of Kf(x) over the travel (1 with no grid) */
    double L0_H, L0_turns;     /* round: the FEM's L with its whole turns here (0: none) */
} fem_pt;

/* Round with a voltage limit: the voltage row's L is the FEM's at the point (scaled as
 * N^2 about its whole turns) rather than the design's L0 scaled: the cup's field path
 * changes with the winding's height, so L is not N^2 times one constant (round_vca at
 * 30 V: the design's L0 scaled left the written winding 0.17 % above the limit). */
static void set_round_L(vc_size_fem *sf, const fem_pt *fp)
{
    if (sf->round && sf->d.limits.voltage_peak_max_V > 0)
        vc_sizing_set_round_L(sf->s, fp->L0_H, fp->L0_turns);
}

/* Kf along the travel alone (fp->c, fp->B left as they are). */
static vc_status grid_point(vc_size_fem *sf, double hb, double lb, fem_pt *fp, vc_error *err)
{
    fp->r = 1;
    if (sf->ns < 2)
        return VC_OK;
    vc_status st = vc_size_fem_stroke(sf, hb, lb, sf->xs, sf->ns, fp->ratio, err);
    double lo = INFINITY, hi = 0;
    for (int i = 0; st == VC_OK && i < sf->ns; i++) {
        lo = fmin(lo, fp->ratio[i]);
        hi = fmax(hi, fp->ratio[i]);
    }
    if (st == VC_OK)
        fp->r = lo / hi;
    return st;
}

static vc_status fem_point(vc_size_fem *sf, double hb, double lb, fem_pt *fp, vc_error *err)
{
    memset(fp, 0, sizeof *fp);
    vc_status st = kf_ratio(sf, hb, lb, &fp->c, &fp->B, err);
    if (sf->round) {
        fp->L0_H = sf->L0_H;
        fp->L0_turns = sf->L0_turns;
    }
    return st == VC_OK ? grid_point(sf, hb, lb, fp, err) : st;
}

/* Kf(x) / centre Kf at profile position x from the grid: Steffen's monotone cubic
 * (Steffen, Astron. Astrophys. 239 (1990) 443), no overshoot between the FEM points;
 * held at the ends. */
static double kf_along_on(const vc_size_fem *sf, const gsl_interp *ip, gsl_interp_accel *acc,
                          const double *ratio, double x)
{
    if (x <= sf->xs[0])
        return ratio[0];
    if (x >= sf->xs[sf->ns - 1])
        return ratio[sf->ns - 1];
    return ip ? gsl_interp_eval(ip, sf->xs, ratio, x, acc) : (double)NAN;
}

/* The interpolant over ratio (NULL: out of memory or a grid GSL refuses). */
static gsl_interp *kf_interp(const vc_size_fem *sf, const double *ratio)
{
    const gsl_interp_type *type = sf->ns >= 3 ? gsl_interp_steffen : gsl_interp_linear;
    gsl_interp *ip = gsl_interp_alloc(type, (size_t)sf->ns);
    if (ip && gsl_interp_init(ip, sf->xs, ratio, (size_t)sf->ns) != 0)
        gsl_interp_free(ip), ip = NULL;
    return ip;
}

static double kf_along(const vc_size_fem *sf, const double *ratio, double x)
{
    gsl_interp *ip = kf_interp(sf, ratio);
    double v = kf_along_on(sf, ip, NULL, ratio, x);
    gsl_interp_free(ip);
    return v;
}

/* The sizing problem's Kf along each profile from fp's grid (NULL: the centre Kf). */
static vc_status set_along(vc_size_fem *sf, const fem_pt *fp, vc_error *err)
{
    vc_status st = VC_OK;
    int on = fp && sf->ns >= 2;
    gsl_interp *ip = on ? kf_interp(sf, fp->ratio) : NULL;
    gsl_interp_accel *acc = on ? gsl_interp_accel_alloc() : NULL;
    if (on && (!ip || !acc))
        st = vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory (Kf along the travel)");
    for (int k = 0; k < sf->np && st == VC_OK; k++) {
        double *sw = sf->sw + (size_t)k * (size_t)sf->n_max;
        const vc_profile *p = sf->prof[k];
        for (int i = 0; on && i < p->n; i++)
            sw[i] = 1 / kf_along_on(sf, ip, acc, fp->ratio, p->x_m[i]);
        st = vc_sizing_set_kf_along(sf->s, k, on ? sw : NULL, err);
    }
    gsl_interp_accel_free(acc);
    gsl_interp_free(ip);
    return st;
}

/* The FEM model's objective (J) and largest scaled constraint at z with the FEM's
 * point fp there (a constant correction: the value, not the surrogate). */
static vc_status fem_objective(vc_size_fem *sf, const double *z, const fem_pt *fp, vc_sizing_point *pt,
                               double *viol, vc_error *err)
{
    vc_kf_correction k = {fp->c, 0, 0, z[0] * 1e-3, z[1] * 1e-3, fp->r, 0, 0};
    vc_sizing_set_kf_correction(sf->s, &k);
    set_round_L(sf, fp);
    vc_status st = set_along(sf, fp, err);
    if (st == VC_OK)
        st = vc_sizing_point_eval(sf->s, z[0] * 1e-3, z[1] * 1e-3, pt, err);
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
    fem_pt fp;
    vc_status st = fem_point(sf, h_b_m, l_b_m, &fp, err);
    pt->kf_ratio = fp.c;
    pt->end_factor = sf->round ? 1 : sf->end_factor;
    pt->B_gap_mean_T = fp.B;
    double z[2] = {h_b_m * 1e3, l_b_m * 1e3};
    if (st == VC_OK)
        st = fem_objective(sf, z, &fp, &pt->pt, &pt->max_violation, err);
    return st;
}

/* The correction that makes E_j with the reference grid ref equal E_j with fp's own
 * Kf(x) at z: c sqrt(E(ref) / E(own)) at c = 1 (E_j is R/Kf^2 times the weighted
 * integral, so one factor on Kf carries the grid's change). With it the surrogate,
 * which keeps the iterate's grid, has the FEM model's E_j and gradient at the iterate
 * (first-order consistency, Alexandrov et al. 1998) for the sum and weighted objectives. */
static vc_status c_effective(vc_size_fem *sf, const double *z, const fem_pt *fp, const fem_pt *ref,
                             double *ce, vc_error *err)
{
    *ce = fp->c;
    if (sf->ns < 2)
        return VC_OK;
    vc_sizing_set_kf_correction(sf->s, NULL);
    vc_sizing_point p1, p2;
    vc_status st = set_along(sf, fp, err);
    if (st == VC_OK)
        st = vc_sizing_point_eval(sf->s, z[0] * 1e-3, z[1] * 1e-3, &p1, err);
    if (st == VC_OK)
        st = set_along(sf, ref, err);
    if (st == VC_OK)
        st = vc_sizing_point_eval(sf->s, z[0] * 1e-3, z[1] * 1e-3, &p2, err);
    if (st == VC_OK)
        *ce = fp->c * sqrt(p2.E_total_J / p1.E_total_J);
    return st;
}

/* The iterate's state: the point, the FEM's c and gradient, the FEM objective. */
typedef struct {
    double z[3], c, g[2], E;
    fem_pt fp;                 /* the FEM's point at z: the grid the surrogate keeps */
    double gr[2];              /* gradient of fp.r, the stroke row's model */
    vc_sizing_point pt;
    double viol;
} tr_iterate;

/* The gradient (per metre) of the effective c and of the stroke ratio at the iterate
 * by central differences, each point re-meshed. c_eff = c q with q = sqrt(E(ref grid) /
 * E(own grid)) at c = 1 (c_effective), q = 1 at the iterate: g = grad c + c grad q. c's
 * part at fd_step (the centre field's re-meshing noise is about 1e-5 of B between
 * nearby geometries, so a 1 % step keeps its error near 1e-3), the grid's at 3 fd_step:
 * each of its positions is meshed and solved anew, 5e-5 of Kf(x) apart between nearby
 * geometries, and q varies slowly (the O(h^2) term of a 3 % step is below 1e-4). */
/* The grid's part of variable j's gradient at the iterate (x in metres, h its step):
 * c grad q and grad r by central differences; round, where the winding's depth would
 * pass the gap's wall, one-sided backwards (q = 1 and r = fp.r at the iterate). */
static vc_status grid_gradient(vc_size_fem *sf, tr_iterate *it, const double *x, int j, double hs, vc_error *err)
{
    double qp = 1, qm = 1;
    double yp[2] = {x[0], x[1]}, ym[2] = {x[0], x[1]};
    yp[j] += hs;
    ym[j] -= hs;
    fem_pt fpp = {.c = 1}, fpm = {.c = 1};
    double zp[2] = {yp[0] * 1e3, yp[1] * 1e3}, zm[2] = {ym[0] * 1e3, ym[1] * 1e3};
    vc_status st = grid_point(sf, yp[0], yp[1], &fpp, err);
    int back = st == VC_ERR_INPUT && sf->round;
    if (back) {
        vc_error_clear(err);
        st = VC_OK;
    }
    if (st == VC_OK)
        st = grid_point(sf, ym[0], ym[1], &fpm, err);
    if (st == VC_OK && !back)
        st = c_effective(sf, zp, &fpp, &it->fp, &qp, err);
    if (st == VC_OK)
        st = c_effective(sf, zm, &fpm, &it->fp, &qm, err);
    it->g[j] += it->c * (qp - qm) / (back ? hs : 2 * hs);
    it->gr[j] = back ? (it->fp.r - fpm.r) / hs : (fpp.r - fpm.r) / (2 * hs);
    return st;
}

static vc_status fem_gradient(vc_size_fem *sf, tr_iterate *it, vc_error *err)
{
    double x[2] = {it->z[0] * 1e-3, it->z[1] * 1e-3};
    vc_status st = VC_OK;
    for (int j = 0; j < 2 && st == VC_OK; j++) {
        double h = sf->o.fd_step * x[j], cp = 0, cm = 0;
        double xp[2] = {x[0], x[1]}, xm[2] = {x[0], x[1]};
        xp[j] += h;
        xm[j] -= h;
        st = kf_ratio(sf, xp[0], xp[1], &cp, NULL, err);
        it->gr[j] = 0;
        if (st == VC_ERR_INPUT && sf->round) { /* past the gap's wall: one-sided, */
            vc_error_clear(err);                /* second order (3 points backwards) */
            double xmm[2] = {x[0], x[1]};
            xmm[j] -= 2 * h;
            st = kf_ratio(sf, xm[0], xm[1], &cm, NULL, err);
            if (st == VC_OK)
                st = kf_ratio(sf, xmm[0], xmm[1], &cp, NULL, err);
            it->g[j] = (3 * it->c - 4 * cm + cp) / (2 * h);
        } else {
            if (st == VC_OK)
                st = kf_ratio(sf, xm[0], xm[1], &cm, NULL, err);
            it->g[j] = (cp - cm) / (2 * h);
        }
        if (st == VC_OK && sf->ns >= 2)
            st = grid_gradient(sf, it, x, j, 3 * h, err);
    }
    return st;
}

static vc_status set_surrogate(vc_size_fem *sf, const tr_iterate *it, vc_error *err)
{
    vc_kf_correction k = {it->c,       it->g[0],     it->g[1],     it->z[0] * 1e-3, it->z[1] * 1e-3,
                          it->fp.r, it->gr[0], it->gr[1]};
    vc_sizing_set_kf_correction(sf->s, &k);
    set_round_L(sf, &it->fp);
    return set_along(sf, &it->fp, err);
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

/* Minimise the surrogate at `it` inside the box z +- delta z (relative radius; 0: the
 * problem's own bounds); *m_pred: the surrogate's merit there. */
static vc_status surrogate_step(vc_size_fem *sf, const tr_iterate *it, double delta, double *z_new,
                                double *m_pred, vc_error *err)
{
    vc_sizing *s = sf->s;
    vc_status st = set_surrogate(sf, it, err);
    if (st != VC_OK)
        return st;
    double lo[3] = {0}, hi[3] = {0}, z0[3];
    for (int j = 0; j < 2; j++) {
        lo[j] = it->z[j] * (1 - delta);
        hi[j] = it->z[j] * (1 + delta);
    }
    if (delta > 0)
        vc_sizing_set_box(s, lo, hi);
    vc_sizing_start(s, it->z[0] * 1e-3, it->z[1] * 1e-3, z0);
    vc_solve_opts so;
    vc_solve_opts_default(&so);
    so.xtol_rel = sf->d.optim.xtol;
    so.skip_global = 1; /* NLopt: its local stage from the iterate */
    vc_solve_result r;
    st = vc_sizing_solve(s, sf->o.solver, &so, z0, &r, err);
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

/* The FEM's resolution of the rows, scaled: the KKT check's activity tolerance and the
 * loop's feasibility (1e-6 as the surrogate's; the kf_stroke row's grid noise when the
 * limit is set). */
static double row_noise(const vc_size_fem *sf)
{
    return sf->d.limits.kf_stroke_min > 0 && sf->ns >= 2 ? fmax(sf->noise, KF_GRID_NOISE) : sf->noise;
}
static double feasible_tol(const vc_size_fem *sf)
{
    return sf->d.limits.kf_stroke_min > 0 && sf->ns >= 2 ? KF_GRID_NOISE : 1e-6;
}

/* KKT residual of the surrogate at the iterate on the problem's own bounds: with
 * c and g from the FEM the surrogate's gradients there are the FEM model's. A row
 * within the FEM's noise of its bound counts active: Kf's noise is half E_j's, and a
 * scaled row (V, I, J over its limit) moves at most as Kf or 1/Kf, so the FEM cannot
 * place the iterate closer to the bound than that (round_vca at 30 V: the V row at
 * -5.7e-5, where a step onto it is rejected by the noise, left the KKT at 0.083). */
static vc_status fem_kkt(vc_size_fem *sf, const tr_iterate *it, vc_solve_result *r, vc_error *err)
{
    memset(r, 0, sizeof *r);
    vc_status st = set_surrogate(sf, it, err);
    double z[3];
    vc_sizing_start(sf->s, it->z[0] * 1e-3, it->z[1] * 1e-3, z);
    return st == VC_OK ? vc_sizing_kkt_tol(sf->s, z, row_noise(sf), r, err) : st;
}

/* The iterate at z (known: its FEM point, already solved; NULL: solved here). */
static vc_status new_iterate(vc_size_fem *sf, const double *z, const fem_pt *known, tr_iterate *it,
                             vc_error *err)
{
    double z0 = z[0], z1 = z[1]; /* z may point into *it */
    fem_pt fp;
    vc_status st = VC_OK;
    if (known)
        fp = *known;
    else
        st = fem_point(sf, z0 * 1e-3, z1 * 1e-3, &fp, err);
    memset(it, 0, sizeof *it);
    it->z[0] = z0;
    it->z[1] = z1;
    it->fp = fp;
    it->c = fp.c;
    if (st == VC_OK)
        st = fem_gradient(sf, it, err);
    if (st == VC_OK)
        st = fem_objective(sf, it->z, &it->fp, &it->pt, &it->viol, err);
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
    double viol;
    vc_sizing_point pt;
    fem_pt fp;
    st = fem_point(sf, zn[0] * 1e-3, zn[1] * 1e-3, &fp, err);
    if (st == VC_OK)
        st = fem_objective(sf, zn, &fp, &pt, &viol, err);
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
        st = new_iterate(sf, zn, &fp, it, err);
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
    r->converged = 0;
    snprintf(r->status, sizeof r->status, "iteration cap %d reached", sf->o.max_iter);
    for (int k = 0; st == VC_OK && k < sf->o.max_iter; k++) {
        st = fem_kkt(sf, it, &kr, err);
        if (st != VC_OK)
            break;
        say(sf, "FEM sizing %d: h_b %.4f mm l_b %.4f mm, c %.5f, E_j %.6g J, KKT %.2g, radius %.3g",
            k, it->z[0], it->z[1], it->c, it->E, kr.kkt_residual, delta);
        r->kkt_residual = kr.kkt_residual;
        if (kr.kkt_residual < sf->o.kkt_tol && kr.max_violation <= feasible_tol(sf)) {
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
            r->converged = kr.max_violation <= feasible_tol(sf) && kr.kkt_residual < 10 * sf->o.kkt_tol;
            break;
        }
        int acc = 0;
        double pred = 0;
        st = tr_step(sf, it, &delta, &acc, &pred, err);
        /* a rejected step whose predicted gain is within the mesh noise of E_j
         * cannot be told from the noise: the iterate is optimal to that resolution */
        resolved = !acc && pred < sf->noise * it->E / vc_sizing_E_scale(sf->s);
        r->iterations = k + 1;
        r->accepted += acc;
    }
    memcpy(r->lambda, kr.lambda, sizeof r->lambda);
    r->dc_dh_per_m = it->g[0];
    r->dc_dl_per_m = it->g[1];
    if (st == VC_OK && kr.max_violation > feasible_tol(sf)) { /* say which limit the FEM's Kf breaks */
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

/* Round: Bl(x) / Bl at the field's centre of the winding (height H, depth) at the
 * profiles' positions x from rest, each solved at field_position(x) (the rest offset
 * added, as the device does: docs/round.md "Rest position"), the magnets alone; the
 * centre's Bl is the one kf_ratio_round corrects, so the ratio scales it. */
static vc_status round_stroke(vc_size_fem *sf, double H, double depth, const double *x_m, int n, double *ratio,
                              vc_error *err)
{
    vc_design dd;
    round_winding(sf, H, depth, &dd, &depth);
    vc_fem_round_out out;
    double t0 = vc_clock_s();
    vc_status st = vc_fem_round_solve(&dd, 0.0, 0, 0.0, &out, err);
    double bl0 = out.Kf_N_per_A;
    sf->solves++;
    for (int i = 0; i < n && st == VC_OK; i++) {
        st = vc_fem_round_solve(&dd, field_position(sf, x_m[i]), 0, 0.0, &out, err);
        sf->solves++;
        if (st == VC_OK)
            ratio[i] = out.Kf_N_per_A / bl0;
    }
    sf->fem_s += vc_clock_s() - t0;
    return st;
}

vc_status vc_size_fem_stroke(vc_size_fem *sf, double h_b_m, double l_b_m, const double *x_m, int n,
                             double *ratio, vc_error *err)
{
    if (n < 1 || n >= VC_SIZE_FEM_MAX_STROKE)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "stroke: 1 to %d positions (got %d)",
                            VC_SIZE_FEM_MAX_STROKE - 1, n);
    if (sf->round)
        return round_stroke(sf, h_b_m, l_b_m, x_m, n, ratio, err);
    vc_actuator a;
    vc_status st = vc_actuator_eval(vc_sizing_params(sf->s), h_b_m, l_b_m, &a, NULL, NULL, err);
    if (st != VC_OK)
        return st;
    /* the mesh's positions, increasing: the field's centre and each x's (a press moves
     * the coil down: y = -x, transient.h), one sliding mesh for all (fem.h) */
    double y[VC_SIZE_FEM_MAX_STROKE];
    int idx[VC_SIZE_FEM_MAX_STROKE], m = 0;
    y[m++] = 0;
    for (int i = 0; i < n; i++) {
        double yi = -field_position(sf, x_m[i]);
        int j = 0;
        while (j < m && y[j] < yi)
            j++;
        if (j == m || y[j] != yi) { /* insert, keeping the order */
            memmove(&y[j + 1], &y[j], (size_t)(m - j) * sizeof *y);
            y[j] = yi;
            m++;
        }
    }
    for (int i = 0; i < n; i++)
        for (idx[i] = 0; y[idx[i]] != -field_position(sf, x_m[i]); idx[i]++)
            ;
    int i0 = 0;
    while (y[i0] != 0)
        i0++;
    vc_fem_actuator_in in;
    fem_in(sf, &a, h_b_m, l_b_m, VC_SYM_HALF, 0, a.i_design_A, &in);
    in.skip = SIZE_SKIP;
    vc_fem_stroke_opts so;
    vc_fem_stroke_opts_default(&so);
    /* each position meshed: the sliding mesh's Kf(x) jumps between nearby geometries
     * (grand_key, auto magnets, 1 mm overhang, l_b 2.2531 mm, size_scale 2: at x = 3.75 mm
     * Kf / Kf(0) 0.98691 at h_b 16.7735 mm, 0.96776 at 16.8070 mm, where re-meshing gives
     * 0.98699 and 0.98702), which the loop's finite differences cannot take */
    so.remesh = 1;
    so.jobs = 1; /* the same bits for any jobs: the caller's threads are the parallelism */
    vc_fem_stroke_info info;
    vc_fem_actuator_out *out = malloc((size_t)m * sizeof *out);
    if (!out)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    double t0 = vc_clock_s();
    st = vc_fem_stroke_solve(&in, y, m, &so, out, &info, err);
    sf->fem_s += vc_clock_s() - t0;
    sf->solves += m;
    /* Kf along the key at each position, the plant's (vc_fem_kf_along_key, as run's stroke
     * table): the end factor moves with the position (grand_key's 12 mm key, 0.45 mm x 133:
     * 0.9541 at the field's centre, 0.9580 at rest 2.5 mm off it), so a planar ratio left
     * E_j 1.0 % above the written file's own */
    for (int i = 0; st == VC_OK && i < n; i++)
        ratio[i] = vc_fem_kf_along_key(&out[idx[i]]) / vc_fem_kf_along_key(&out[i0]);
    free(out);
    return st;
}

/* The written design's Kf along the travel: the grid, its smallest value against the
 * centre's and against its largest, and X_Bl, the displacement from rest where Kf falls
 * to 82 % of its largest value over the travel (the loudspeaker convention, Klippel,
 * J. Audio Eng. Soc. 54 (2006) 907; NAN: not within the travel). */
static void stroke_figures(const vc_size_fem *sf, const fem_pt *fp, vc_size_fem_result *r)
{
    r->n_stroke = sf->ns;
    r->kf_stroke_min_ratio = 1;
    r->kf_stroke_rel_min = 1;
    r->x_bl_m = NAN;
    if (sf->ns < 2)
        return;
    double hi = 0;
    for (int i = 0; i < sf->ns; i++) {
        r->stroke_x_m[i] = sf->xs[i];
        r->stroke_kf_ratio[i] = fp->ratio[i];
        r->kf_stroke_min_ratio = fmin(r->kf_stroke_min_ratio, fp->ratio[i]);
        hi = fmax(hi, fp->ratio[i]);
    }
    r->kf_stroke_rel_min = fp->r;
    /* from rest (x = 0, or the travel's end nearest it) along the travel, 1/200 of it a step */
    double x0 = fmin(fmax(0.0, sf->x_min), sf->x_max);
    double far = fabs(sf->x_max - x0) >= fabs(sf->x_min - x0) ? sf->x_max : sf->x_min;
    double prev = kf_along(sf, fp->ratio, x0) / hi;
    for (int i = 1; i <= 200; i++) {
        double x = x0 + (far - x0) * i / 200, v = kf_along(sf, fp->ratio, x) / hi;
        if (v < 0.82) { /* linear between the two steps */
            double xp = x0 + (far - x0) * (i - 1) / 200;
            r->x_bl_m = fabs(xp + (x - xp) * (prev - 0.82) / (prev - v) - x0);
            break;
        }
        prev = v;
    }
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
    /* Kf along the travel with that iron (the loop's was ideal iron's) */
    if ((st = fem_point(sf, it->z[0] * 1e-3, it->z[1] * 1e-3, &it->fp, err)) != VC_OK)
        return st;
    it->c = it->fp.c;
    st = fem_objective(sf, it->z, &it->fp, &it->pt, &it->viol, err);
    it->E = it->pt.E_total_J;
    return st;
}

/* The analytic optimum (eq. 7 Kf) from the design's coil. */
static vc_status analytic_optimum(vc_size_fem *sf, double *z, vc_size_fem_result *r, vc_error *err)
{
    vc_sizing *s = sf->s;
    vc_sizing_set_kf_correction(s, NULL);
    vc_status st = set_along(sf, NULL, err);
    if (st != VC_OK)
        return st;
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
    st = vc_sizing_solve(s, sf->o.solver, &so, z0, &sr, err);
    if (st == VC_OK && (!sr.converged || sr.max_violation > 1e-6))
        st = vc_error_set(err, VC_ERR_NUMERIC, NULL, 0, "the analytic sizing did not converge: %s",
                          sr.status_msg);
    if (st == VC_OK) {
        memcpy(z, sr.z, sizeof sr.z);
        st = vc_sizing_point_eval(s, z[0] * 1e-3, z[1] * 1e-3, &r->analytic, err);
    }
    vc_solve_result_clear(&sr);
    return st;
}

/* A wire the model cannot wind in the box (less than a turn: VC_ERR_INPUT) or whose
 * problem has no feasible optimum: not a candidate, not an error. */
static int wire_unfit(vc_status st)
{
    return st == VC_ERR_INPUT || st == VC_ERR_CHECK || st == VC_ERR_NUMERIC;
}

/* One wire's candidate: its problem's optimum E (J; INFINITY: none feasible) and point. */
typedef vc_status (*wire_fn)(vc_size_fem *sf, int k, const void *ctx, double *E, double *z,
                             vc_error *err);

/* The wire of least E by a walk along the table from k0: each step to the better
 * neighbour while E falls. The copper fill pi/4 (d / d_overall)^2 grows along the
 * table and the turns fall, so E over the wires falls until the current limit (or the
 * voltage's, from the thin end) binds and rises after: one minimum, which the walk
 * finds with a few solves instead of the table's 22 (every wire when k0 has none). */
static vc_status wire_walk(vc_size_fem *sf, int k0, wire_fn f, const void *ctx, int *k_best,
                           double *z_best, vc_error *err)
{
    double E[64], z[64][3];
    int n = sf->wt.n < 64 ? sf->wt.n : 64, done[64] = {0};
    vc_status st = VC_OK;
#define EVAL(k)                                                                          \
    do {                                                                                 \
        if ((k) >= 0 && (k) < n && !done[k] && st == VC_OK) {                            \
            st = f(sf, (k), ctx, &E[k], z[k], err);                                      \
            done[k] = 1;                                                                 \
        }                                                                                \
    } while (0)
    k0 = k0 >= 0 && k0 < n ? k0 : n / 2;
    EVAL(k0);
    int k = k0;
    if (st == VC_OK && !isfinite(E[k0])) { /* no optimum there: every wire */
        for (int j = 0; j < n; j++)
            EVAL(j);
        for (int j = 0; j < n && st == VC_OK; j++)
            if (isfinite(E[j]) && (!isfinite(E[k]) || E[j] < E[k]))
                k = j;
    }
    for (int step = 0; step < n && st == VC_OK && isfinite(E[k]); step++) {
        EVAL(k - 1);
        EVAL(k + 1);
        int next = k;
        if (k > 0 && st == VC_OK && E[k - 1] < E[next])
            next = k - 1;
        if (k + 1 < n && st == VC_OK && E[k + 1] < E[next])
            next = k + 1;
        if (next == k)
            break;
        k = next;
    }
#undef EVAL
    *k_best = k;
    if (st == VC_OK && isfinite(E[k]))
        memcpy(z_best, z[k], 3 * sizeof *z_best);
    for (int j = 0; j < n; j++)
        sf->wires_tried += done[j];
    return st;
}

/* Wire k's analytic optimum (eq. 7 Kf). */
static vc_status analytic_wire(vc_size_fem *sf, int k, const void *ctx, double *E, double *z,
                               vc_error *err)
{
    (void)ctx;
    vc_size_fem_result r;
    *E = INFINITY;
    vc_status st = make_sizing(sf, k, err);
    if (st == VC_OK)
        st = analytic_optimum(sf, z, &r, err);
    if (wire_unfit(st)) {
        vc_error_clear(err);
        return VC_OK;
    }
    if (st == VC_OK)
        *E = r.analytic.E_total_J;
    return st;
}

/* The analytic optimum of the best wire of the table (each its own fill and turns, the
 * drive's limits as constraints) and its problem set up; the design's wire when none is
 * feasible (the loop then says which limit breaks). */
static vc_status analytic_wires(vc_size_fem *sf, double *z, vc_size_fem_result *r, vc_error *err)
{
    if (sf->round || sf->wt.n == 0)
        return analytic_optimum(sf, z, r, err);
    int k0 = sf->design_wire_k, k = k0;
    double zk[3] = {0};
    vc_status st = wire_walk(sf, k0, analytic_wire, NULL, &k, zk, err);
    if (st == VC_OK)
        st = make_sizing(sf, k, err);
    return st == VC_OK ? analytic_optimum(sf, z, r, err) : st;
}

/* Wire k's optimum of the surrogate of the iterate ctx on the problem's own bounds (its
 * c, gradient and grid: the FEM's field does not depend on the wire, the grid's current
 * density is coil.j_design). */
static vc_status surrogate_wire(vc_size_fem *sf, int k, const void *ctx, double *E, double *z,
                                vc_error *err)
{
    const tr_iterate *it = ctx;
    double m;
    *E = INFINITY;
    vc_status st = make_sizing(sf, k, err);
    if (st == VC_OK)
        st = surrogate_step(sf, it, 0, z, &m, err);
    if (wire_unfit(st)) {
        vc_error_clear(err);
        return VC_OK;
    }
    vc_sizing_point pt;
    double c[VC_SIZING_MAX_CONS], viol = 0;
    if (st == VC_OK)
        st = vc_sizing_point_eval(sf->s, z[0] * 1e-3, z[1] * 1e-3, &pt, err);
    if (st == VC_OK)
        st = vc_sizing_eval(sf->s, z, NULL, NULL, c, NULL, err);
    for (int i = 0; st == VC_OK && i < vc_sizing_n_cons(sf->s); i++)
        if (strncmp(vc_sizing_con_name(sf->s, i), "epigraph", 8) != 0)
            viol = fmax(viol, c[i]);
    if (st == VC_OK && viol <= 1e-6)
        *E = pt.E_total_J;
    return st;
}

/* The wire of the lowest feasible surrogate E_j at the iterate in *k_best, its point in
 * z_best (mm); the wire in use wins unless another is better by more than the FEM's
 * resolution. The problem is left on the wire in use. */
static vc_status best_wire(vc_size_fem *sf, const tr_iterate *it, int *k_best, double *z_best,
                           vc_error *err)
{
    int k0 = sf->wire_k;
    double E0 = INFINITY, z0[3];
    vc_status st = wire_walk(sf, k0, surrogate_wire, it, k_best, z_best, err);
    if (st == VC_OK && *k_best != k0)
        st = surrogate_wire(sf, k0, it, &E0, z0, err);
    if (st == VC_OK && *k_best != k0 && isfinite(E0)) {
        double Eb, zb[3];
        st = surrogate_wire(sf, *k_best, it, &Eb, zb, err);
        if (st == VC_OK && !(Eb < E0 * (1 - sf->noise)))
            *k_best = k0;
    }
    vc_status s2 = make_sizing(sf, k0, err);
    return st == VC_OK ? s2 : st;
}

/* The loop's first wire: the FEM's point at the analytic optimum z taken as a constant
 * correction (no gradient yet), every wire's optimum of that model, the best one's
 * problem set up and its point in z. Eq. 7's Kf is above the FEM's, so the analytic
 * choice is a wire too thick for the current limit; one FEM point corrects it. */
static vc_status first_wire(vc_size_fem *sf, double *z, tr_iterate *it, vc_size_fem_result *r,
                            vc_error *err)
{
    if (sf->round || sf->wt.n == 0)
        return VC_OK;
    memset(it, 0, sizeof *it);
    it->z[0] = z[0];
    it->z[1] = z[1];
    vc_status st = fem_point(sf, z[0] * 1e-3, z[1] * 1e-3, &it->fp, err);
    it->c = it->fp.c;
    if (st == VC_OK) /* the FEM's E_j at the analytic optimum */
        st = fem_objective(sf, it->z, &it->fp, &it->pt, &it->viol, err);
    r->E_fem_at_analytic_J = it->pt.E_total_J;
    r->kf_ratio_analytic = it->c;
    int k = sf->wire_k;
    double zb[3] = {z[0], z[1], z[2]};
    if (st == VC_OK)
        st = best_wire(sf, it, &k, zb, err);
    if (st != VC_OK || k == sf->wire_k)
        return st;
    say(sf, "first wire %.3g mm (the analytic optimum's %.3g mm, with the FEM's Kf there)",
        sf->wt.w[k].d_m * 1e3, sf->wt.w[sf->wire_k].d_m * 1e3);
    z[0] = zb[0];
    z[1] = zb[1];
    return make_sizing(sf, k, err);
}

/* The surrogate's merit at (h_b, l_b) (m). */
static vc_status surrogate_merit(vc_size_fem *sf, double hb, double lb, double *m, vc_error *err)
{
    vc_sizing_point pt;
    double z[3], c[VC_SIZING_MAX_CONS], viol = 0;
    vc_sizing_start(sf->s, hb, lb, z);
    vc_status st = vc_sizing_point_eval(sf->s, hb, lb, &pt, err);
    if (st == VC_OK)
        st = vc_sizing_eval(sf->s, z, NULL, NULL, c, NULL, err);
    for (int i = 0; st == VC_OK && i < vc_sizing_n_cons(sf->s); i++)
        if (strncmp(vc_sizing_con_name(sf->s, i), "epigraph", 8) != 0)
            viol = fmax(viol, c[i]);
    *m = merit(sf, pt.E_total_J, viol);
    return st;
}

/* The bundle holding N whole turns of the wire in use (h_b l_b = N d_overall^2 / S)
 * with the least surrogate merit: golden-section search over log h_b within
 * [0.8, 1.25] of the continuous optimum's (the merit along the hyperbola is unimodal
 * near the optimum: convex E_j plus the exact penalty), 40 steps (1e-9 relative). */
static vc_status turns_bundle(vc_size_fem *sf, const tr_iterate *it, int N, double *hb, double *lb,
                              vc_error *err)
{
    const vc_wire *w = &sf->wt.w[sf->wire_k];
    double A = N * w->d_overall_m * w->d_overall_m / sf->d.wire.space_factor;
    double a = log(0.8 * it->z[0] * 1e-3), b = log(1.25 * it->z[0] * 1e-3), g = (sqrt(5.0) - 1) / 2;
    double u1 = b - g * (b - a), u2 = a + g * (b - a), m1, m2;
    vc_status st = set_surrogate(sf, it, err);
    if (st == VC_OK)
        st = surrogate_merit(sf, exp(u1), A / exp(u1), &m1, err);
    if (st == VC_OK)
        st = surrogate_merit(sf, exp(u2), A / exp(u2), &m2, err);
    for (int k = 0; k < 40 && st == VC_OK; k++) {
        if (m1 <= m2) {
            b = u2;
            u2 = u1;
            m2 = m1;
            u1 = b - g * (b - a);
            st = surrogate_merit(sf, exp(u1), A / exp(u1), &m1, err);
        } else {
            a = u1;
            u1 = u2;
            m1 = m2;
            u2 = a + g * (b - a);
            st = surrogate_merit(sf, exp(u2), A / exp(u2), &m2, err);
        }
    }
    *hb = exp(0.5 * (a + b));
    *lb = A / *hb;
    return st;
}

/* The written design: whole turns of the wire in use next to the continuous optimum
 * (N below and above S h_b l_b / d_overall^2), each in its best bundle, each solved
 * by the FEM with Kf along the travel; the feasible one of lower E_j (else the less
 * violated). Its E_j is the one reported: the design written is the design sized. */
static vc_status written_design(vc_size_fem *sf, const tr_iterate *it, vc_size_fem_result *r,
                                fem_pt *fp_out, vc_error *err)
{
    const vc_wire *w = &sf->wt.w[sf->wire_k];
    double Nc = sf->d.wire.space_factor * it->z[0] * it->z[1] * 1e-6 / (w->d_overall_m * w->d_overall_m);
    int N0 = (int)floor(Nc), have = 0;
    vc_status st = VC_OK;
    for (int N = N0 > 1 ? N0 : 1; N <= N0 + 1 && st == VC_OK; N++) {
        double hb, lb;
        fem_pt fp;
        vc_size_fem_point p = {0};
        st = turns_bundle(sf, it, N, &hb, &lb, err);
        if (st == VC_OK)
            st = fem_point(sf, hb, lb, &fp, err);
        double z[2] = {hb * 1e3, lb * 1e3};
        if (st == VC_OK)
            st = fem_objective(sf, z, &fp, &p.pt, &p.max_violation, err);
        if (st != VC_OK)
            break;
        p.h_b_m = hb;
        p.l_b_m = lb;
        p.kf_ratio = fp.c;
        p.B_gap_mean_T = fp.B;
        const vc_size_fem_point *q = &r->written;
        int better = !have || (p.max_violation <= 1e-6 && (q->max_violation > 1e-6 ||
                                                           p.pt.E_total_J < q->pt.E_total_J)) ||
                     (q->max_violation > 1e-6 && p.max_violation < q->max_violation);
        say(sf, "turns %d: h_b %.4f l_b %.4f mm, E_j %.6g J, violation %.3g", N, hb * 1e3, lb * 1e3,
            p.pt.E_total_J, p.max_violation);
        if (better) {
            r->written = p;
            r->wire.N = N;
            *fp_out = fp;
            have = 1;
        }
    }
    return st;
}

/* The written design's wire figures (R, Kf, mass, drive peaks with Kf along the travel),
 * E_j per profile with Kf(x) and, beside it, with the centre Kf alone. */
static vc_status written_figures(vc_size_fem *sf, const fem_pt *fp, vc_size_fem_result *r,
                                 vc_error *err)
{
    const vc_size_fem_point *p = &r->written;
    const vc_wire *w = &sf->wt.w[sf->wire_k];
    double z[2] = {p->h_b_m * 1e3, p->l_b_m * 1e3}, viol;
    vc_sizing_point pt;
    int N = r->wire.N;
    vc_status st = fem_objective(sf, z, fp, &pt, &viol, err);
    if (st == VC_OK)
        st = vc_wire_eval(sf->s, p->h_b_m, p->l_b_m, w->d_m, w->d_overall_m, N, sf->V_max,
                          sf->I_max / sf->loop_factor, 0, &r->wire, err);
    r->wire_ok = st == VC_OK && r->wire.margin >= 0 && p->max_violation <= 1e-6;
    r->E_stroke_total_J = pt.E_total_J;
    for (int k = 0; k < sf->np; k++)
        r->E_j_wire_J[k] = r->E_j_stroke_J[k] = pt.E_j_J[k];
    if (st == VC_OK)
        st = set_along(sf, NULL, err); /* the centre Kf alone, the paper's E_j */
    if (st == VC_OK)
        st = vc_sizing_point_eval(sf->s, p->h_b_m, p->l_b_m, &pt, err);
    r->E_centre_total_J = pt.E_total_J;
    for (int k = 0; k < sf->np; k++)
        r->E_centre_J[k] = pt.E_j_J[k];
    stroke_figures(sf, fp, r);
    return st;
}

/* Round: E_j at the optimum with Bl(x) along each profile (the objective) and, beside
 * it, with Bl at rest alone, and Bl over the travel (X_Bl). The design's wire, the FEM's
 * whole turns written (size_write.c). */
static vc_status round_figures(vc_size_fem *sf, const tr_iterate *it, vc_size_fem_result *r, vc_error *err)
{
    vc_sizing_point pt;
    double viol;
    vc_status st = fem_objective(sf, it->z, &it->fp, &pt, &viol, err);
    r->E_stroke_total_J = pt.E_total_J;
    for (int k = 0; k < sf->np; k++)
        r->E_j_wire_J[k] = r->E_j_stroke_J[k] = pt.E_j_J[k];
    if (st == VC_OK)
        st = set_along(sf, NULL, err);
    if (st == VC_OK)
        st = vc_sizing_point_eval(sf->s, it->z[0] * 1e-3, it->z[1] * 1e-3, &pt, err);
    r->E_centre_total_J = pt.E_total_J;
    for (int k = 0; k < sf->np; k++)
        r->E_centre_J[k] = pt.E_j_J[k];
    stroke_figures(sf, &it->fp, r);
    return st;
}

void vc_size_fem_apply(const vc_size_fem_result *r, vc_design *d)
{
    d->coil.height_m = r->written.h_b_m;
    d->coil.thickness_m = r->written.l_b_m;
    d->coil.window_m = r->window_m;
    d->coil.wire_diameter_m = r->wire.d_m;
    d->coil.turns = r->wire.N;
    d->magnet.thickness_m = r->D_m;
    d->magnet.height_m = r->magnet_height_m;
    d->iron.thickness_m = r->iron_thickness_m;
    d->iron.height_m = r->iron_height_m;
}

/* The figures of the final iterate (the continuous optimum) and the layout of the
 * written design. */
static vc_status finish(vc_size_fem *sf, const tr_iterate *it, vc_size_fem_result *r, fem_pt *fp_out,
                        vc_error *err)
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
    vc_status st = VC_OK;
    fem_pt fp = it->fp;
    if (sf->round) { /* the cup is fixed: only the winding moved; */
        r->written = *p; /* B_gap_mean_T stays 0 (c is a ratio of Bl per turn, not of B) */
        st = round_figures(sf, it, r, err);
        *fp_out = fp;
        return st;
    }
    if (sf->wt.n > 0 && sf->wire_k >= 0) {
        st = written_design(sf, it, r, &fp, err);
        if (st == VC_OK)
            st = written_figures(sf, &fp, r, err);
    } else {
        r->written = *p;
        stroke_figures(sf, &fp, r);
    }
    if (st != VC_OK)
        return st;
    *fp_out = fp;
    const vc_size_fem_point *w = &r->written;
    vc_actuator a;
    st = vc_actuator_eval(vc_sizing_params(sf->s), w->h_b_m, w->l_b_m, &a, NULL, NULL, err);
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
    return VC_OK;
}

/* The loop for each wire the surrogate prefers, from its surrogate optimum, until the
 * wire in use is the best (at most 3 changes). */
static vc_status wire_rounds(vc_size_fem *sf, tr_iterate *it, vc_size_fem_result *r, vc_error *err)
{
    vc_status st = VC_OK;
    for (int q = 0; q < 3 && st == VC_OK && !sf->round && sf->wt.n > 0; q++) {
        int k;
        double z[3] = {0};
        st = best_wire(sf, it, &k, z, err);
        if (st != VC_OK || k == sf->wire_k)
            break;
        say(sf, "wire %.3g mm better than %.3g mm by the surrogate: the loop again",
            sf->wt.w[k].d_m * 1e3, sf->wt.w[sf->wire_k].d_m * 1e3);
        r->wire_rounds = q + 1;
        if ((st = make_sizing(sf, k, err)) == VC_OK && (st = new_iterate(sf, z, NULL, it, err)) == VC_OK)
            st = trust_region(sf, it, sf->o.delta0, r, err);
    }
    return st;
}

/* ---- the loop's current (docs/sizing.md, "The loop's current") ---- */

/* The design the sizing writes at (h_b, l_b) with N turns of the wire in use: every
 * sized value explicit, as vc_size_fem_apply writes the result's. */
static vc_status design_at(const vc_size_fem *sf, double hb, double lb, int N, vc_design *out, vc_error *err)
{
    vc_actuator a;
    vc_status st = vc_actuator_eval(vc_sizing_params(sf->s), hb, lb, &a, NULL, NULL, err);
    if (st != VC_OK)
        return st;
    vc_size_fem_result r;
    memset(&r, 0, sizeof r);
    r.written.h_b_m = hb;
    r.written.l_b_m = lb;
    r.window_m = a.window_m;
    r.wire.d_m = sf->wt.w[sf->wire_k].d_m;
    r.wire.N = N;
    r.D_m = a.D_m;
    r.magnet_height_m = a.magnet_height_m;
    r.iron_thickness_m = sf->iron_t;
    r.iron_height_m = sf->d.magnet.height_m == 0
                          ? vc_actuator_layout_iron_height(sf->d.magnet.gap_m, a.magnet_height_m)
                          : sf->d.iron.height_m;
    *out = sf->d;
    vc_size_fem_apply(&r, out);
    return VC_OK;
}

/* The open loop's largest F_act / Kf(x) (*open, the current row's figure) and the closed
 * loop's largest peak (*closed, opts.loop) of N turns at (h_b, l_b), fp the FEM's point
 * there: the loop's plant takes the sizing's Kf(x) relative to rest. */
static vc_status loop_peaks(vc_size_fem *sf, double hb, double lb, int N, const fem_pt *fp, double *open,
                            double *closed, vc_error *err)
{
    const vc_wire *w = &sf->wt.w[sf->wire_k];
    double z[2] = {hb * 1e3, lb * 1e3}, viol, rel[VC_SIZE_FEM_MAX_STROKE], peaks[MAX_PROF];
    vc_sizing_point pt;
    vc_wire_choice wc;
    vc_design d;
    vc_status st = fem_objective(sf, z, fp, &pt, &viol, err);
    if (st == VC_OK)
        st = vc_wire_eval(sf->s, hb, lb, w->d_m, w->d_overall_m, N, sf->V_max, sf->I_max, 0, &wc, err);
    if (st == VC_OK)
        st = design_at(sf, hb, lb, N, &d, err);
    double k0 = sf->ns >= 2 ? kf_along(sf, fp->ratio, 0.0) : 1;
    for (int i = 0; i < sf->ns; i++)
        rel[i] = fp->ratio[i] / k0;
    if (st == VC_OK)
        st = sf->o.loop(&d, sf->xs, rel, sf->ns >= 2 ? sf->ns : 0, sf->prof, sf->np, peaks, sf->o.loop_user, err);
    if (st != VC_OK)
        return st;
    *open = wc.I_peak_A;
    *closed = 0;
    for (int k = 0; k < sf->np; k++)
        *closed = fmax(*closed, peaks[k]);
    return VC_OK;
}

/* The loop's factor at the loop's first point z (mm; its continuous turns rounded), so
 * that the trust region starts on the current row it ends on. */
static vc_status loop_start(vc_size_fem *sf, const double *z, vc_size_fem_result *r, vc_error *err)
{
    if (!sf->o.loop || sf->round || sf->wt.n == 0 || sf->wire_k < 0)
        return VC_OK;
    const vc_wire *w = &sf->wt.w[sf->wire_k];
    double hb = z[0] * 1e-3, lb = z[1] * 1e-3, open = 0, closed = 0;
    int N = (int)lround(sf->d.wire.space_factor * hb * lb / (w->d_overall_m * w->d_overall_m));
    fem_pt fp;
    vc_status st = fem_point(sf, hb, lb, &fp, err);
    if (st == VC_OK)
        st = loop_peaks(sf, hb, lb, N > 1 ? N : 1, &fp, &open, &closed, err);
    if (st != VC_OK)
        return st;
    r->loop_rounds = 1;
    sf->loop_factor = closed / open;
    say(sf, "the loop's current at the start: %.4g A closed, %.4g A open (x %.4f)", closed, open,
        sf->loop_factor);
    return make_sizing(sf, sf->wire_k, err);
}

/* The loop at the written design (fp its FEM point): the factor the sizing used against
 * the one there; while they differ where the current row binds (or the row breaks with
 * the new one), the loop again from the optimum with the new factor (at most 3 times).
 * The factor is a zero-order correction of the row, as c is of Kf before its gradient:
 * it moves with L / R and the profiles' edges, slowly with the geometry. */
static vc_status loop_settle(vc_size_fem *sf, tr_iterate *it, fem_pt *fp, vc_size_fem_result *r,
                             vc_error *err)
{
    r->loop_factor = sf->loop_factor;
    r->i_peak_open_A = r->wire.I_peak_A;
    r->i_peak_loop_A = sf->loop_factor * r->i_peak_open_A;
    if (!sf->o.loop || sf->round || sf->wt.n == 0 || sf->wire_k < 0)
        return VC_OK;
    vc_status st = VC_OK;
    int rounds = r->loop_rounds;
    for (int q = 0; q < 4 && st == VC_OK; q++) {
        double open = 0, closed = 0;
        st = loop_peaks(sf, r->written.h_b_m, r->written.l_b_m, r->wire.N, fp, &open, &closed, err);
        if (st != VC_OK)
            break;
        rounds++;
        double f = closed / open, used = sf->loop_factor;
        r->loop_factor = used;
        r->i_peak_open_A = open;
        r->i_peak_loop_A = used * open;
        r->i_peak_closed_A = closed;
        say(sf, "the loop's current at the written design: %.4g A closed, %.4g A predicted (x %.4f, now x %.4f)",
            closed, used * open, used, f);
        int breaks = closed > sf->I_max * (1 + 1e-3);
        int binds = used * open > (1 - 2e-2) * sf->I_max && fabs(f / used - 1) > 3e-3;
        if (!(breaks || binds) || q == 3)
            break;
        sf->loop_factor = f;
        if ((st = make_sizing(sf, sf->wire_k, err)) == VC_OK && (st = new_iterate(sf, it->z, NULL, it, err)) == VC_OK &&
            (st = trust_region(sf, it, sf->o.delta0, r, err)) == VC_OK && (st = wire_rounds(sf, it, r, err)) == VC_OK)
            st = finish(sf, it, r, fp, err);
    }
    r->loop_rounds = rounds;
    return st;
}

vc_status vc_size_fem_run(vc_size_fem *sf, vc_size_fem_result *r, vc_error *err)
{
    memset(r, 0, sizeof *r);
    double t0 = vc_clock_s();
    clock_t c0 = clock();
    sf->solves = 0;
    sf->fem_s = 0;
    sf->wires_tried = 0;
    double z[3];
    tr_iterate it;
    memset(&it, 0, sizeof it);
    vc_status st = analytic_wires(sf, z, r, err);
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
        st = first_wire(sf, z, &it, r, err);
    if (st == VC_OK)
        st = loop_start(sf, z, r, err);
    if (st == VC_OK)
        st = new_iterate(sf, z, NULL, &it, err);
    if (sf->round || sf->wt.n == 0) { /* no wire choice: the loop starts at the analytic optimum */
        r->E_fem_at_analytic_J = it.E;
        r->kf_ratio_analytic = it.c;
    }
    if (st == VC_OK)
        st = trust_region(sf, &it, sf->o.delta0, r, err);
    if (st == VC_OK)
        st = wire_rounds(sf, &it, r, err);
    if (st == VC_OK && iron_limit)
        st = settle_iron(sf, &it, r, err);
    fem_pt fw;
    if (st == VC_OK)
        st = finish(sf, &it, r, &fw, err);
    if (st == VC_OK)
        st = loop_settle(sf, &it, &fw, r, err);
    vc_sizing_set_kf_correction(sf->s, NULL);
    r->fem_solves = sf->solves;
    r->wires_tried = sf->wires_tried;
    r->fem_s = sf->fem_s;
    r->time_s = vc_clock_s() - t0;
    r->cpu_s = (double)(clock() - c0) / CLOCKS_PER_SEC;
    return st;
}
