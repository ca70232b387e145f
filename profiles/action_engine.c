/* action_engine.c - what the action models share: the key (imposed or under a falling
 * mass), the stiff integrator, the result and the contact-interval bookkeeping. */
#include "profiles/action_int.h"

#include "core/fileio.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Key-bed felt and pin friction at the front (seed 000 Fig. 23 phase D; the felt law
 * K d^1.5 and the tanh-regularised Coulomb friction as the action's contacts). */
static void key_parts(const vc_action_params *p, double X, double V, double *kf, double *kb)
{
    *kb = X > p->key_bottom_m ? p->key_bottom_k * pow(X - p->key_bottom_m, 1.5) : 0.0;
    *kf = p->key_friction_N * tanh(V / (p->omega_eps * p->key_front_arm_m));
}

double act_key_own_force(const vc_action_params *p, double X, double V)
{
    double kf, kb;
    key_parts(p, X, V, &kf, &kb);
    return kf + kb - p->key_balance_kg * ACT_G;
}

void vc_action_result_free(vc_action_result **r)
{
    if (!r || !*r)
        return;
    vc_action_result *q = *r;
    vc_profile_free(&q->profile);
    free(q->x_front_m);
    free(q->F_front_N);
    free(q->F_front_action_N);
    free(q->hammer_dist_m);
    free(q->energy_J);
    free(q->v_front_m_per_s);
    free(q->v_hammer_m_per_s);
    free(q->contacts.iv);
    free(q);
    *r = NULL;
}

vc_status act_samples(double dt, double t_end, int *n, vc_error *err)
{
    if (!(dt > 0.0) || !(t_end > 0.0))
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "simulation step %g s and end %g s must be > 0", dt, t_end);
    double nn = floor(t_end / dt + 1e-9) + 1;
    if (nn < 2 || nn > VC_PROFILE_MAX_SAMPLES)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "%.0f output samples", nn);
    *n = (int)nn;
    return VC_OK;
}

vc_status act_result_new(const vc_action_params *p, int n, double dt, vc_action_result **out,
                         vc_error *err)
{
    vc_action_result *r = *out = calloc(1, sizeof *r);
    if (!r)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    r->ev.t_damper = -1.0;
    r->ev.t_impact = -1.0;
    r->ev.t_keybottom = -1.0;
    r->ev.t_escape = -1.0;
    r->ev.d_escape_m = 0.0;
    r->ev.d_min_m = p->h_blow_m;
    vc_status st = vc_profile_new(n, 0.0, dt, &r->profile, err);
    if (st != VC_OK)
        return st;
    size_t sz = (size_t)n * sizeof(double);
    r->x_front_m = calloc(1, sz);
    r->F_front_N = calloc(1, sz);
    r->F_front_action_N = calloc(1, sz);
    r->hammer_dist_m = calloc(1, sz);
    r->energy_J = calloc(1, sz);
    r->v_front_m_per_s = calloc(1, sz);
    r->v_hammer_m_per_s = calloc(1, sz);
    r->contacts.iv = malloc(VC_ACTION_MAX_INTERVALS * sizeof *r->contacts.iv);
    if (!r->x_front_m || !r->F_front_N || !r->F_front_action_N || !r->hammer_dist_m ||
        !r->energy_J || !r->v_front_m_per_s || !r->v_hammer_m_per_s || !r->contacts.iv)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory for %d samples", n);
    return VC_OK;
}

/* ---- contacts ---- */

void act_contacts_init(vc_action_result *r, const char *const *names, int n)
{
    vc_action_contacts *c = &r->contacts;
    /* the model's contacts, then the engine's key bottom */
    c->n_contacts = n < VC_ACTION_MAX_CONTACTS - 1 ? n + 1 : VC_ACTION_MAX_CONTACTS;
    for (int k = 0; k < c->n_contacts - 1; k++) {
        c->names[k] = names[k];
        c->open_t[k] = -1.0;
    }
    c->names[c->n_contacts - 1] = "key-bottom";
    c->open_t[c->n_contacts - 1] = -1.0;
}

static void contact_one(vc_action_contacts *c, int k, double t, int on);

static void push_interval(vc_action_contacts *c, int k, double t_off)
{
    if (c->n < VC_ACTION_MAX_INTERVALS && c->iv) {
        c->iv[c->n].contact = k;
        c->iv[c->n].t_on_s = c->open_t[k];
        c->iv[c->n].t_off_s = t_off;
        c->n++;
    } else {
        c->dropped++;
    }
    c->open_t[k] = -1.0;
}

static void contact_one(vc_action_contacts *c, int k, double t, int on)
{
    if (on && c->open_t[k] < 0.0)
        c->open_t[k] = t;
    else if (!on && c->open_t[k] >= 0.0)
        push_interval(c, k, t);
}

void act_contacts_update(vc_action_result *r, double t, const int *on)
{
    vc_action_contacts *c = &r->contacts;
    for (int k = 0; k < c->n_contacts - 1; k++)
        contact_one(c, k, t, on[k]);
}

void act_contacts_close(vc_action_result *r, double t)
{
    vc_action_contacts *c = &r->contacts;
    for (int k = 0; k < c->n_contacts; k++)
        if (c->open_t[k] >= 0.0)
            push_interval(c, k, t);
}

void act_peak_update(act_peak *pk, int active, double t, double a, double *t_peak)
{
    if (pk->state == 2)
        return;
    if (active) {
        if (pk->state == 0 || fabs(a) > pk->peak) {
            pk->peak = fabs(a);
            *t_peak = t;
        }
        pk->state = 1;
    } else if (pk->state == 1) {
        pk->state = 2;
    }
}

/* ---- integration ---- */

/* The engine's view: the model, the key input and its falling-mass dynamics. */
typedef struct {
    const act_model *am;
    const vc_action_params *p;
    const vc_keymotion *km;
    int dyn;           /* falling mass: the key is states ny, ny + 1 */
    double mass, t_mass;
    double M_key;      /* key inertia at the front, kg */
    double F_static;   /* up force on the front at rest: the key-rest felt's preload */
    double c_rest;     /* its compression at rest */
    int ny;            /* model states + key states */
    double y_scale[ACT_MAX_NY];
} engine;

/* Key-rest felt (the key's back on its rail, the front held up): precompressed by
 * c_rest at X = 0 so that the rest is an equilibrium; same law as the key bed. */
static double key_rest_force(const engine *e, double X)
{
    double d = e->c_rest - X;
    return d > 0.0 ? e->p->key_bottom_k * pow(d, 1.5) : 0.0;
}

/* The key's (X, V, A) at (t, y) and the model's derivatives. With the falling mass
 * the key obeys M A = m g - F_action(A) - F_own + F_rest with F_action affine in A
 * (the hammer hinged on the key): two calls give its slope. */
static int engine_eval(const engine *e, double t, const double y[], double *X, double *V,
                       double *A, double dydt[], double *F_front)
{
    const act_model *am = e->am;
    if (!e->dyn) {
        vc_keymotion_eval(e->km, t, X, V, A);
        return am->rhs(am->m, t, y, *X, *V, *A, dydt, F_front);
    }
    *X = y[am->ny];
    *V = y[am->ny + 1];
    double d0[ACT_MAX_NY], F0 = 0.0, slope = 0.0;
    int rc = am->rhs(am->m, t, y, *X, *V, 0.0, d0, &F0);
    if (rc != GSL_SUCCESS)
        return rc;
    double d1[ACT_MAX_NY], F1 = F0;
    if (am->uses_A) {
        rc = am->rhs(am->m, t, y, *X, *V, 1.0, d1, &F1);
        if (rc != GSL_SUCCESS)
            return rc;
        slope = F1 - F0;
    }
    double on = t >= e->t_mass ? 1.0 : 0.0;
    double M = e->M_key + on * e->mass;
    double a = (on * e->mass * ACT_G - F0 - act_key_own_force(e->p, *X, *V) +
                key_rest_force(e, *X)) /
               (M + slope);
    *A = a;
    *F_front = F0 + slope * a;
    for (int i = 0; i < am->ny; i++)
        dydt[i] = am->uses_A ? d0[i] + a * (d1[i] - d0[i]) : d0[i];
    dydt[am->ny] = *V;
    dydt[am->ny + 1] = a;
    return GSL_SUCCESS;
}

static int sys_rhs(double t, const double y[], double dydt[], void *params)
{
    const engine *e = params;
    double X, V, A, F;
    int rc = engine_eval(e, t, y, &X, &V, &A, dydt, &F);
    if (rc != GSL_SUCCESS)
        return rc;
    for (int i = 0; i < e->ny; i++)
        if (!isfinite(dydt[i]))
            return GSL_EBADFUNC;
    return GSL_SUCCESS;
}

/* Forward-difference Jacobian (the force laws are only piecewise smooth, so an
 * analytic one would not be more exact where it matters). */
static int sys_jac(double t, const double y[], double *dfdy, double dfdt[], void *params)
{
    const engine *e = params;
    int ny = e->ny;
    double f0[ACT_MAX_NY], f1[ACT_MAX_NY], yy[ACT_MAX_NY];
    int rc = sys_rhs(t, y, f0, params);
    if (rc != GSL_SUCCESS)
        return rc;
    for (int j = 0; j < ny; j++) {
        memcpy(yy, y, (size_t)ny * sizeof(double));
        double h = 1e-7 * (fabs(y[j]) > e->y_scale[j] ? fabs(y[j]) : e->y_scale[j]);
        yy[j] += h;
        rc = sys_rhs(t, yy, f1, params);
        if (rc != GSL_SUCCESS)
            return rc;
        for (int i = 0; i < ny; i++)
            dfdy[i * ny + j] = (f1[i] - f0[i]) / h;
    }
    double ht = 1e-8;
    rc = sys_rhs(t + ht, y, f1, params);
    if (rc != GSL_SUCCESS)
        return rc;
    for (int i = 0; i < ny; i++)
        dfdt[i] = (f1[i] - f0[i]) / ht;
    return GSL_SUCCESS;
}

/* Output sample i: the profile at the actuator (the key-front motion and action
 * force moved by the lever ratio), the key-front force with friction, key bed and
 * balance weight, then the model's own series. */
static void engine_record(const engine *e, int i, double t, const double y[], vc_action_result *r)
{
    const vc_action_params *p = e->p;
    const double Lf = p->key_front_arm_m, ra = p->key_actuator_arm_m;
    double X, V, A, F, dydt[ACT_MAX_NY];
    engine_eval(e, t, y, &X, &V, &A, dydt, &F);
    vc_profile *pr = r->profile;
    pr->x_m[i] = ra * X / Lf;
    pr->v_m_per_s[i] = ra * V / Lf;
    pr->a_m_per_s2[i] = ra * A / Lf;
    pr->F_N[i] = F * Lf / ra;
    r->x_front_m[i] = X;
    r->v_front_m_per_s[i] = V;
    r->F_front_action_N[i] = F;
    double kf, kb;
    key_parts(p, X, V, &kf, &kb);
    r->F_front_N[i] = F + kf + kb - p->key_balance_kg * ACT_G;
    e->am->record(e->am->m, i, t, y, X, V, A, r);
}

/* Steps up to t_out (at most o->max_steps in all), the model's mode switches and
 * events after each, the key-bottom event. */
static vc_status step_to(const engine *e, gsl_odeiv2_system *sys, gsl_odeiv2_driver *d,
                         double *t, double *h, double t_out, double y[],
                         const vc_action_sim_opts *o, act_peak *kb_peak, vc_action_result *r,
                         vc_error *err)
{
    while (*t < t_out) {
        if (r->steps >= o->max_steps)
            return vc_error_set(err, VC_ERR_NUMERIC, NULL, 0,
                                "action integration hit the cap of %ld steps at t = %.6g s",
                                o->max_steps, *t);
        int rc = gsl_odeiv2_evolve_apply(d->e, d->c, d->s, sys, t, t_out, h, y);
        r->steps++;
        if (rc != GSL_SUCCESS)
            return vc_error_set(err, VC_ERR_NUMERIC, NULL, 0,
                                "action integration failed at t = %.6g s (step %.3g s): %s", *t,
                                *h, gsl_strerror(rc));
        double X, V, A;
        if (e->dyn) {
            double dydt[ACT_MAX_NY], F;
            engine_eval(e, *t, y, &X, &V, &A, dydt, &F);
        } else {
            vc_keymotion_eval(e->km, *t, &X, &V, &A);
        }
        act_peak_update(kb_peak, X > e->p->key_bottom_m, *t, A, &r->ev.t_keybottom);
        if (r->contacts.n_contacts > 0)
            contact_one(&r->contacts, r->contacts.n_contacts - 1, *t, X > e->p->key_bottom_m);
        if (e->am->after_step(e->am->m, *t, y, X, V, A, r)) {
            gsl_odeiv2_evolve_reset(d->e);
            gsl_odeiv2_step_reset(d->s);
        }
    }
    return VC_OK;
}

vc_status act_run(const act_model *am, const vc_action_params *p, const vc_keymotion *km,
                  double y[], int n, double dt, const vc_action_sim_opts *o,
                  vc_action_result *r, vc_error *err)
{
    engine e;
    memset(&e, 0, sizeof e);
    e.am = am;
    e.p = p;
    e.km = km;
    e.ny = am->ny;
    for (int i = 0; i < am->ny; i++)
        e.y_scale[i] = am->y_scale[i];
    if (o->mass_kg > 0.0) {
        if (am->ny + 2 > ACT_MAX_NY)
            return vc_error_set(err, VC_ERR_INTERNAL, NULL, 0, "too many states");
        e.dyn = 1;
        e.mass = o->mass_kg;
        e.t_mass = o->mass_t_s;
        e.M_key = p->key_inertia / (p->key_front_arm_m * p->key_front_arm_m);
        /* the up force at rest (key still), which the key-rest felt balances */
        double dydt[ACT_MAX_NY], F = 0.0;
        am->rhs(am->m, 0.0, y, 0.0, 0.0, 0.0, dydt, &F);
        e.F_static = F + act_key_own_force(p, 0.0, 0.0);
        e.c_rest = e.F_static > 0.0 ? pow(e.F_static / p->key_bottom_k, 1.0 / 1.5) : 0.0;
        y[am->ny] = 0.0;
        y[am->ny + 1] = 0.0;
        e.y_scale[am->ny] = 1e-4;
        e.y_scale[am->ny + 1] = 0.1;
        e.ny = am->ny + 2;
    }
    gsl_odeiv2_system sys = {sys_rhs, sys_jac, (size_t)e.ny, &e};
    gsl_odeiv2_driver *d = gsl_odeiv2_driver_alloc_scaled_new(
        &sys, gsl_odeiv2_step_msbdf, 1e-6, p->atol, p->rtol, 1.0, 0.0, e.y_scale);
    if (!d)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "cannot allocate the ODE driver");
    gsl_odeiv2_driver_set_hmax(d, dt);
    vc_status st = VC_OK;
    double t = 0.0, h = 1e-6;
    act_peak kb_peak = {0, 0.0};
    for (int i = 0; i < n; i++) {
        double t_out = i * dt;
        if (e.dyn && t < e.t_mass && t_out > e.t_mass) {
            /* stop at the release, then restart the stepper on the new force */
            if ((st = step_to(&e, &sys, d, &t, &h, e.t_mass, y, o, &kb_peak, r, err)) != VC_OK)
                break;
            gsl_odeiv2_evolve_reset(d->e);
            gsl_odeiv2_step_reset(d->s);
        }
        if ((st = step_to(&e, &sys, d, &t, &h, t_out, y, o, &kb_peak, r, err)) != VC_OK)
            break;
        engine_record(&e, i, t_out, y, r);
    }
    gsl_odeiv2_driver_free(d);
    if (st == VC_OK)
        act_contacts_close(r, (n - 1) * dt);
    return st;
}

/* ---- the time-event table ---- */

static int by_onset(const void *a, const void *b)
{
    const vc_action_interval *x = a, *y = b;
    if (x->t_on_s != y->t_on_s)
        return x->t_on_s < y->t_on_s ? -1 : 1;
    return x->contact - y->contact;
}

vc_status vc_action_events_write(const vc_action_result *r, const char *path, vc_error *err)
{
    vc_afile f;
    vc_status st = vc_afile_open(&f, path, NULL, 0, err);
    if (st != VC_OK)
        return st;
    double t0 = r->ev.t_impact >= 0.0 ? r->ev.t_impact : 0.0;
    fprintf(f.fp, "# contact intervals and events; *_ms relative to the string impact at %.6f s "
                  "(peak hammer deceleration)%s\n",
            t0, r->ev.t_impact >= 0.0 ? "" : " - no impact, times absolute");
    if (r->contacts.dropped > 0)
        fprintf(f.fp, "# %ld intervals beyond the first %d not listed\n", r->contacts.dropped,
                VC_ACTION_MAX_INTERVALS);
    fprintf(f.fp, "contact,t_on_s,t_off_s,t_on_ms,t_off_ms\n");
    const vc_action_contacts *c = &r->contacts;
    /* in order of onset (they are stored as they close) */
    vc_action_interval *sorted = malloc((size_t)(c->n > 0 ? c->n : 1) * sizeof *sorted);
    if (!sorted) {
        vc_afile_abort(&f);
        return vc_error_set(err, VC_ERR_NOMEM, path, 0, "out of memory");
    }
    if (c->n > 0)
        memcpy(sorted, c->iv, (size_t)c->n * sizeof *sorted);
    qsort(sorted, (size_t)c->n, sizeof *sorted, by_onset);
    for (int i = 0; i < c->n; i++) {
        const vc_action_interval *iv = &sorted[i];
        fprintf(f.fp, "%s,%.7f,%.7f,%.4f,%.4f\n", c->names[iv->contact], iv->t_on_s, iv->t_off_s,
                1e3 * (iv->t_on_s - t0), 1e3 * (iv->t_off_s - t0));
    }
    free(sorted);
    const char *en[4] = {"event:letoff", "event:escape", "event:impact", "event:keybottom"};
    double et[4] = {r->ev.n_letoff > 0 ? r->ev.t_letoff[0] : -1.0, r->ev.t_escape,
                    r->ev.t_impact, r->ev.t_keybottom};
    for (int k = 0; k < 4; k++)
        if (et[k] >= 0.0)
            fprintf(f.fp, "%s,%.7f,,%.4f,\n", en[k], et[k], 1e3 * (et[k] - t0));
    return vc_afile_commit(&f, err);
}
