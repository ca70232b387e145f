/* action_testutil.c - set-ups the action-model tests share (action_testutil.h). */
#include "action_testutil.h"

#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

void vc_test_press_hold_return(vc_keymotion *km, double dip, double v)
{
    vc_keymotion_init(km);
    assert_int_equal(vc_keymotion_add(km, 0.005, 0.0, NULL), VC_OK);
    assert_int_equal(vc_keymotion_move_to(km, dip, v, 0.005, 0.004, NULL), VC_OK);
    assert_int_equal(vc_keymotion_add(km, 0.04, 0.0, NULL), VC_OK);
    assert_int_equal(vc_keymotion_move_to(km, 0.0, v, 0.005, 0.005, NULL), VC_OK);
    assert_int_equal(vc_keymotion_add(km, 0.04, 0.0, NULL), VC_OK);
}

vc_action_result *vc_test_action_run(const vc_action_params *p, const vc_keymotion *km,
                                     const double *y0, double dt)
{
    vc_action_sim_opts o;
    vc_action_sim_opts_default(&o);
    o.dt_s = dt;
    vc_action_result *r = NULL;
    if (y0)
        assert_int_equal(vc_action_simulate_from(p, km, y0, &o, &r, NULL), VC_OK);
    else
        assert_int_equal(vc_action_simulate(p, km, &o, &r, NULL), VC_OK);
    return r;
}

double vc_test_action_drift(const vc_action_result *r)
{
    double dmax = 0.0;
    for (int i = 0; i < r->profile->n; i++) {
        double d = fabs(r->energy_J[i] - r->energy_J[0]);
        dmax = d > dmax ? d : dmax;
    }
    return dmax;
}

void vc_test_action_work(const vc_action_result *r, const double *v, double num, double den,
                         double *swing, double *dmax)
{
    const vc_profile *pr = r->profile;
    double W = 0.0, wmin = 0.0, wmax = 0.0, dm = 0.0;
    for (int i = 1; i < pr->n; i++) {
        double v0 = v[i - 1] * num / den, v1 = v[i] * num / den;
        W += 0.5 * pr->dt_s * (r->F_front_action_N[i - 1] * v0 + r->F_front_action_N[i] * v1);
        wmin = W < wmin ? W : wmin;
        wmax = W > wmax ? W : wmax;
        double d = fabs(r->energy_J[i] - r->energy_J[0] - W);
        dm = d > dm ? d : dm;
    }
    *swing = wmax - wmin;
    *dmax = dm;
}

void vc_test_profile_matches(const char *name, const vc_profile *f, const vc_profile *gen,
                             double x_tol)
{
    assert_int_equal(f->n, gen->n);
    for (int i = 0; i < f->n; i++)
        assert_true(fabs(f->x_m[i] - gen->x_m[i]) <= x_tol);
    vc_profile_summary a, b;
    vc_profile_summarize(f, 0.070, VC_GRAVITY_M_PER_S2, &a);
    vc_profile_summarize(gen, 0.070, VC_GRAVITY_M_PER_S2, &b);
    print_message("# %s: integral %.6g / %.6g N2s, peak %.4g / %.4g N\n", name,
                  a.F_act_sq_integral_N2s, b.F_act_sq_integral_N2s, a.F_peak_N, b.F_peak_N);
    assert_true(fabs(a.F_act_sq_integral_N2s / b.F_act_sq_integral_N2s - 1.0) < 0.02);
    assert_true(fabs(a.F_rms_N / b.F_rms_N - 1.0) < 0.02);
    assert_true(fabs(a.F_peak_N / b.F_peak_N - 1.0) < 0.03);
}
