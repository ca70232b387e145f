/* size.c - the presizing of paper 2.5.1 (Table 1) with Ipopt and NLopt on the
 * profiles the caller loaded, the turns and wire choice of 2.6, and the FEM in the
 * loop after it (size_fem.c); the written design is size_write.c's. */
#include "size/size.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "actuator/actuator.h"
#include "device/device.h"
#include "fem/fem.h"
#include "optim/optim.h"

/* Everything loaded for one sizing session. */
typedef vc_size_session session;

void vc_size_session_free(session *ss)
{
    for (int k = 0; k < ss->np; k++)
        vc_profile_free(&ss->prof[k]);
    ss->np = 0;
}

/* One optimum with the figures the size JSON reports. */
typedef vc_size_optimum optimum;

static void solve_opts_from_design(const vc_design *d, vc_solve_opts *o)
{
    vc_solve_opts_default(o);
    o->xtol_rel = d->optim.xtol;
    o->max_eval = d->optim.max_eval;
    o->seed = (unsigned)d->optim.seed;
    o->global = (vc_global_kind)d->optim.global; /* one list: core/choices.h */
    o->local = (vc_local_kind)d->optim.local;
}

/* The round winding at (height, depth) with whole turns from the fill, its circuit's
 * Bl; zeros where the winding holds no whole turn. */
static void round_whole_turns(const vc_design *d, double H, double depth, vc_actuator *a)
{
    memset(a, 0, sizeof *a);
    vc_design dd = *d;
    dd.coil.turns = 0;
    vc_actuator_round w;
    vc_actuator_round_circuit c;
    if (vc_actuator_round_eval(&dd, depth, H, 0, &w, NULL, NULL, NULL) != VC_OK ||
        vc_actuator_round_circuit_eval(&dd, depth, H, &w, NULL, NULL, &c, NULL, NULL, NULL) != VC_OK)
        return;
    a->N = w.N;
    a->R_ohm = w.R_ohm;
    a->Kf_N_per_A = c.Bl_N_per_A;
    a->A_wire_m2 = w.A_wire_m2;
    a->mass_kg = w.mass_kg;
    a->B_T = c.B_gap_T;
}

static vc_status run_solver(vc_sizing *s, const vc_design *d, vc_solver_kind k, optimum *out,
                            vc_error *err)
{
    memset(out, 0, sizeof *out);
    vc_solve_opts o;
    solve_opts_from_design(d, &o);
    double z0[3];
    if (vc_sizing_is_round(s))
        vc_sizing_start(s, d->round.coil_height_m, d->round.coil_depth_m, z0);
    else
        vc_sizing_start(s, d->coil.height_m, d->coil.thickness_m, z0);
    vc_status st = vc_sizing_solve(s, k, &o, z0, &out->r, err);
    if (st != VC_OK)
        return st;
    if (vc_sizing_is_round(s) && k == VC_SOLVER_IPOPT) {
        /* the round E_j has a second local minimum: the linkage model's slope steps up
         * where the top-fringe paths start to be linked (docs/round.md, "Sizing"), so
         * Ipopt, a local solver, also starts from the box's two upper-height corners
         * and keeps the best feasible end (NLopt's global stage finds it alone) */
        double lo[3], hi[3];
        vc_sizing_bounds(s, lo, hi);
        double starts[2][2] = {{hi[0], hi[1]}, {hi[0], lo[1]}};
        for (int q = 0; q < 2; q++) {
            double z1[3] = {starts[q][0], starts[q][1], z0[2]};
            vc_solve_result r1;
            memset(&r1, 0, sizeof r1);
            st = vc_sizing_solve(s, k, &o, z1, &r1, err);
            if (st != VC_OK) {
                vc_solve_result_clear(&out->r);
                return st;
            }
            long ev = out->r.evaluations + r1.evaluations;
            int better = r1.max_violation <= 1e-6 && (out->r.max_violation > 1e-6 || r1.f < out->r.f);
            if (better) {
                vc_solve_result_clear(&out->r);
                out->r = r1;
            } else {
                vc_solve_result_clear(&r1);
            }
            out->r.evaluations = ev;
        }
    }
    st = vc_sizing_point_eval(s, out->r.z[0] * 1e-3, out->r.z[1] * 1e-3, &out->pt, err);
    if (st != VC_OK)
        return st;
    if (vc_sizing_is_round(s)) { /* whole turns of the design's wire (as the FEM winds) */
        round_whole_turns(d, out->pt.h_b_m, out->pt.l_b_m, &out->act_n);
        out->ok = 1;
        return VC_OK;
    }
    vc_actuator_params p;
    vc_actuator_params_from_design(d, &p, NULL, NULL);
    p.turns = 0;
    p.turns_floor = 1;
    if (vc_actuator_eval(&p, out->pt.h_b_m, out->pt.l_b_m, &out->act_n, NULL, NULL, err) != VC_OK)
        memset(&out->act_n, 0, sizeof out->act_n);
    out->ok = 1;
    return VC_OK;
}

/* The violated limits of an infeasible result, named for the message. */
static void violated(const vc_sizing *s, const optimum *o, char *buf, size_t size)
{
    buf[0] = '\0';
    for (int i = 0; i < vc_sizing_n_cons(s); i++)
        if (o->r.c[i] > 1e-6) {
            size_t u = strlen(buf);
            /* the width row is in millimetres, the others relative to their limit */
            if (strcmp(vc_sizing_con_name(s, i), "width") == 0)
                snprintf(buf + u, size - u, "%swidth budget exceeded by %.3g mm (l_b at its minimum, "
                         "magnets at limits.magnet_min_thickness)", u ? ", " : "", o->r.c[i]);
            else
                snprintf(buf + u, size - u, "%s%s exceeded by %.3g %%", u ? ", " : "",
                         vc_sizing_con_name(s, i), 100 * o->r.c[i]);
        }
}

/* Solve one problem with the chosen solvers; fills opt[0] (ipopt) / opt[1] (nlopt). */
vc_status vc_size_solve(vc_sizing *s, const vc_design *d, int which, optimum opt[2], vc_error *err)
{
    memset(opt, 0, 2 * sizeof *opt);
    if (which == 1 || which == 2) {
        vc_status st = run_solver(s, d, VC_SOLVER_IPOPT, &opt[0], err);
        if (st != VC_OK)
            return st;
    }
    if (which == 0 || which == 2) {
        vc_status st = run_solver(s, d, VC_SOLVER_NLOPT, &opt[1], err);
        if (st != VC_OK) {
            vc_solve_result_clear(&opt[0].r); /* a failed problem owns nothing */
            return st;
        }
    }
    return VC_OK;
}

void vc_size_optimum_clear(optimum opt[2])
{
    vc_solve_result_clear(&opt[0].r);
    vc_solve_result_clear(&opt[1].r);
}

const optimum *vc_size_first_ok(const optimum opt[2])
{
    return opt[0].ok ? &opt[0] : &opt[1];
}


/* Each profile alone (Table 1), then all together; stops at an infeasible problem. */
static vc_status solve_runs(const vc_design *d, const vc_size_opts *o, vc_size_result *r,
                            vc_error *err)
{
    int np = r->ss.np, n_runs = np > 1 ? np + 1 : 1;
    for (int k = 0; k < n_runs; k++) {
        vc_size_run *run = &r->run[k];
        run->combined = k == np;
        run->name = run->combined ? "all" : r->ss.names[k];
        vc_status st = r->round ? vc_sizing_new_round(d, run->combined ? r->ss.sp : &r->ss.sp[k],
                                                      run->combined ? np : 1, &r->lim, &run->s, err)
                                : vc_sizing_new(&r->p, run->combined ? r->ss.sp : &r->ss.sp[k],
                                                run->combined ? np : 1, &r->lim, &run->s, err);
        if (st == VC_ERR_CHECK) {
            r->infeasible = 1;
            snprintf(r->why, sizeof r->why, "%s", err->msg);
            return VC_OK;
        }
        if (st == VC_OK)
            st = vc_size_solve(run->s, d, o->optimizer, run->opt, err);
        if (st != VC_OK) {
            vc_size_optimum_clear(run->opt);
            vc_sizing_free(&run->s);
            return st;
        }
        r->n_runs = k + 1;
        for (int q = 0; q < 2; q++)
            if (run->opt[q].ok && run->opt[q].r.outcome == VC_SOLVE_INFEASIBLE) {
                r->infeasible = 1;
                violated(run->s, &run->opt[q], r->why, sizeof r->why);
            }
    }
    return VC_OK;
}

/* Turns and wire at the final optimum against all profiles (paper 2.6), and the
 * design's own coil when it sets coil.turns (the paper's case: 0.33 mm, 218). */
static vc_status choose_wire(const vc_design *d, vc_size_result *r, vc_error *err)
{
    vc_sizing *s = r->run[r->n_runs - 1].s;
    r->V_max_V = d->limits.voltage_peak_max_V > 0 ? d->limits.voltage_peak_max_V : d->drive.supply_V;
    r->I_max_A = d->limits.current_peak_max_A > 0 ? d->limits.current_peak_max_A : d->drive.current_max_A;
    vc_wire_table wt;
    vc_status st = vc_wire_table_load(d->files.wire, &wt, err); /* resolved at load */
    if (st != VC_OK)
        return st;
    st = vc_wire_choose(s, r->best->pt.h_b_m, r->best->pt.l_b_m, &wt, r->V_max_V, r->I_max_A,
                        d->optim.wire_fill_min, &r->wire, err);
    vc_wire_table_clear(&wt);
    if (st != VC_OK && st != VC_ERR_CHECK)
        return st;
    r->have_wire = 1;
    if (st == VC_ERR_CHECK)
        snprintf(r->wire_warning, sizeof r->wire_warning, "%s", err->msg);
    if (d->coil.turns <= 0)
        return VC_OK;
    r->coil_h_m = d->coil.height_m;
    r->coil_l_m = d->coil.thickness_m;
    r->coil_wire_d_m = d->coil.wire_diameter_m;
    r->coil_turns = d->coil.turns;
    st = vc_wire_eval(s, d->coil.height_m, d->coil.thickness_m, d->coil.wire_diameter_m,
                      d->coil.wire_diameter_m, d->coil.turns, r->V_max_V, r->I_max_A, 0,
                      &r->design_coil, err);
    r->have_design_coil = st == VC_OK;
    return st;
}

/* The FEM in the loop (size_fem.h) on the session's profiles into out. */
vc_status vc_size_fem_session(const vc_design *d, const session *ss, const vc_size_opts *o,
                              const vc_sizing_point *start, vc_size_fem_result *out, vc_error *err)
{
    vc_size_fem_opts fo;
    vc_size_fem_opts_default(&fo);
    if (start) { /* round: from the analytic optimum solve_runs found (two starts) */
        fo.start_h_m = start->h_b_m;
        fo.start_l_m = start->l_b_m;
    }
    fo.log = o->log;
    fo.log_user = o->log_user;
    fo.loop = o->loop;
    fo.loop_user = o->loop_user;
    const vc_profile *prof[VC_SIZE_MAX_PROFILES];
    const char *names[VC_SIZE_MAX_PROFILES];
    for (int k = 0; k < ss->np; k++) {
        prof[k] = ss->prof[k];
        names[k] = ss->names[k];
    }
    vc_size_fem *sf = NULL;
    vc_status st = vc_size_fem_new(d, prof, names, ss->np, &fo, &sf, err);
    if (st == VC_OK)
        st = vc_size_fem_run(sf, out, err);
    vc_size_fem_free(&sf);
    return st;
}

/* The FEM in the loop from the same profiles, after the analytic sizing. */
static vc_status size_fem(const vc_design *d, const vc_size_opts *o, vc_size_result *r,
                          vc_error *err)
{
    r->fem = calloc(1, sizeof *r->fem);
    if (!r->fem)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    vc_status st = vc_size_fem_session(d, &r->ss, o, r->round ? &r->best->pt : NULL, r->fem, err);
    if (st != VC_OK) {
        free(r->fem);
        r->fem = NULL;
        return st;
    }
    r->fem_failed = !r->fem->converged;
    return VC_OK;
}


/* The round sizing's L for the voltage row: the FEM's Le at the design (coil alone,
 * iron frozen at the magnets' point) with its whole turns, scaled as N^2 by the sizing
 * (docs/round.md, "Sizing"); only when limits.voltage_peak_max is set. */
vc_status vc_size_round_inductance(const vc_design *d, double rest_m, vc_sizing_limits *lim,
                                   vc_error *err)
{
    if (!(d->limits.voltage_peak_max_V > 0))
        return VC_OK;
    vc_fem_round_out out;
    vc_status st = vc_fem_round_solve(d, rest_m, 0, 0, &out, err);
    if (st != VC_OK) {
        vc_error_prefix(err, "the coil's L for limits.voltage_peak_max: ");
        return st;
    }
    lim->round_L0_H = out.L_incremental_H; /* dpsi/di at rest, 0 A */
    lim->round_L0_turns = out.turns;
    return VC_OK;
}

/* The round coil's sizing (docs/round.md, "Sizing"): the analytic winding and circuit,
 * then with --field fem the FEM in the loop from that optimum (size_fem.h, Bl per turn
 * from the round FEM); the plots are refused rather than given flat numbers; no wire
 * choice (the design's wire is kept). */
static vc_status size_round(const vc_design_file *df, const vc_size_opts *o, vc_size_result *r,
                            vc_error *err)
{
    const vc_design *d = &df->d;
    r->round = 1;
    r->field = o->field_set ? o->field : d->optim.field;
    vc_sizing_limits_from_design(d, &r->lim);
    /* the rest position of the profiles sized for (device.h, auto: their travel centred in
     * the field) and the coil's largest distance from the centre, the height row's stroke */
    double lo, hi;
    vc_profile_travel((const vc_profile *const *)r->ss.prof, r->ss.np, &lo, &hi);
    double rest = vc_device_rest_offset_of(d, lo, hi);
    r->lim.stroke_m = fmax(fabs(lo + rest), fabs(hi + rest));
    vc_status st = vc_device_round_geom_check(d, err); /* what the FEM would refuse, first */
    if (st == VC_OK)
        st = vc_size_round_inductance(d, rest, &r->lim, err);
    if (st != VC_OK)
        return st;
    r->width_m = 2 * d->round.cup_radius_m; /* the outer diameter the cup keeps */
    if ((st = solve_runs(d, o, r, err)) != VC_OK || r->infeasible)
        return st;
    r->best = vc_size_first_ok(r->run[r->n_runs - 1].opt);
    r->coil_h_m = d->round.coil_height_m;
    r->coil_l_m = d->round.coil_depth_m;
    if (r->field == VC_FIELD_FEM && (st = size_fem(d, o, r, err)) != VC_OK)
        return st;
    if (r->fem_failed && r->fem->fem.max_violation > 1e-6) {
        r->infeasible = 1;
        snprintf(r->why, sizeof r->why, "with the FEM's Bl: %s", r->fem->status);
        return VC_OK;
    }
    r->complete = 1;
    return VC_OK;
}

vc_status vc_size(const vc_design_file *df, const vc_size_opts *o, vc_size_result *r, vc_error *err)
{
    const vc_design *d = &df->d;
    vc_device_engines eng; /* the kind's problem: the flat circuit's or the disc's (device.h) */
    vc_status st = vc_device_engines_of(d->actuator.kind, &eng, err);
    if (st != VC_OK)
        return st;
    if (eng.circuit == VC_DEVICE_CIRCUIT_DISC)
        return size_round(df, o, r, err);
    vc_actuator_params_from_design(d, &r->p, NULL, NULL);
    vc_sizing_limits_from_design(d, &r->lim);
    r->width_m = d->key.width_m;
    if ((st = solve_runs(d, o, r, err)) != VC_OK || r->infeasible)
        return st;
    vc_size_run *last = &r->run[r->n_runs - 1];
    r->best = vc_size_first_ok(last->opt);
    if ((st = choose_wire(d, r, err)) != VC_OK)
        return st;
    r->field = o->field_set ? o->field : d->optim.field;
    if (r->field == VC_FIELD_FEM && (st = size_fem(d, o, r, err)) != VC_OK)
        return st;
    if (r->fem_failed && r->fem->fem.max_violation > 1e-6) {
        r->infeasible = 1;
        snprintf(r->why, sizeof r->why, "with the FEM's Kf: %s", r->fem->status);
        return VC_OK;
    }
    r->complete = 1;
    if ((st = vc_size_sized(d, r, &r->sized, err)) != VC_OK)
        return st;
    r->have_sized = 1;
    return VC_OK;
}

void vc_size_free(vc_size_result *r)
{
    free(r->fem);
    r->fem = NULL;
    for (int k = 0; k < VC_SIZE_MAX_RUNS; k++) {
        vc_size_optimum_clear(r->run[k].opt);
        vc_sizing_free(&r->run[k].s);
    }
    vc_size_session_free(&r->ss);
}
