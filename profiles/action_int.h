/* action_int.h - what the action models share (cross-file internals of profiles/):
 * the contact laws, the key (imposed motion or falling mass) and the stiff
 * integrator that drives a model through its callbacks (action_engine.c). */
#ifndef VC_PROFILES_ACTION_INT_H
#define VC_PROFILES_ACTION_INT_H

#include <math.h>

#include "profiles/action.h"

#define ACT_G VC_GRAVITY_M_PER_S2
#define ACT_MAX_NY 8 /* model states plus the key's two */

/* Hunt-Crossley contact F = K d^p (1 + 1.5 alpha d') for d > 0, clipped at F >= 0
 * (K. H. Hunt, F. R. E. Crossley, J. Appl. Mech. 42 (1975) 440; the 1.5 alpha form:
 * D. W. Marhefka, D. E. Orin, IEEE Trans. SMC-A 29 (1999) 566). */
static inline double act_hc(double d, double dd, double K, double p, double alpha)
{
    if (d <= 0.0)
        return 0.0;
    double f = K * pow(d, p) * (1.0 + 1.5 * alpha * dd);
    return f > 0.0 ? f : 0.0;
}

/* Potential energy of the elastic part K d^p: K d^(p+1) / (p+1). */
static inline double act_pe(double d, double K, double p)
{
    return d > 0.0 ? K * pow(d, p + 1.0) / (p + 1.0) : 0.0;
}

/* C1 ramp 3u^2 - 2u^3 on [0, 1], clamped. */
static inline double act_smoothstep(double u)
{
    if (u <= 0.0)
        return 0.0;
    if (u >= 1.0)
        return 1.0;
    return u * u * (3.0 - 2.0 * u);
}

/* The key's own forces at the front besides the action's: key-bed felt
 * K (X - bottom)^1.5, regularised Coulomb friction of the pins, the key's front
 * weight (balance). Up (opposing the press) positive. */
double act_key_own_force(const vc_action_params *p, double X, double V);

/* A model driven by the engine. States y[0..ny-1]; the key (X, V, A) is passed in.
 * rhs: derivatives and the action's force at the key front (virtual work); it
 * must be affine in A (the engine solves the falling-mass key from two calls).
 * after_step: mode switches and events after each accepted step; returns 1 when a
 * discrete mode changed (the stepper is reset). record: output sample i. */
typedef struct {
    int ny;
    const double *y_scale;
    int uses_A; /* rhs depends on the key acceleration (hammer hinged on the key) */
    int (*rhs)(void *m, double t, const double y[], double X, double V, double A, double dydt[],
               double *F_front);
    int (*after_step)(void *m, double t, const double y[], double X, double V, double A,
                      vc_action_result *r);
    void (*record)(void *m, int i, double t, const double y[], double X, double V, double A,
                   vc_action_result *r);
    void *m;
} act_model;

/* Result with every series of n samples dt apart, events cleared. */
vc_status act_result_new(const vc_action_params *p, int n, double dt, vc_action_result **out,
                         vc_error *err);

/* Integrate the model from y (ny states) over n samples dt apart with key motion km,
 * or the falling mass of o (o->mass_kg > 0), BDF with step at most dt. Closes open
 * contacts at the end. */
vc_status act_run(const act_model *am, const vc_action_params *p, const vc_keymotion *km,
                  double y[], int n, double dt, const vc_action_sim_opts *o,
                  vc_action_result *r, vc_error *err);

/* The PZM's simulation (action_pzm.c), y0 its two states or NULL. */
vc_status act_pzm_simulate(const vc_action_params *p, const vc_keymotion *km, const double *y0,
                           const vc_action_sim_opts *o, vc_action_result **out, vc_error *err);

/* Sample count for [0, t_end] at dt, VC_ERR_INPUT when out of range. */
vc_status act_samples(double dt, double t_end, int *n, vc_error *err);

/* Contact tracking: declare names, then after each step pass on[k] (1 in contact). */
void act_contacts_init(vc_action_result *r, const char *const *names, int n);
void act_contacts_update(vc_action_result *r, double t, const int *on);
void act_contacts_close(vc_action_result *r, double t);

/* Record the peak of |a| while `active` (first contact only: stops once *done). */
typedef struct {
    int state; /* 0 before, 1 in the first contact, 2 after */
    double peak;
} act_peak;
void act_peak_update(act_peak *pk, int active, double t, double a, double *t_peak);

#endif
