/* action_testutil.h - set-ups the action-model tests share (test_profiles_action for
 * the grand, test_profiles_pzm for Stein's Prellzungenmechanik). */
#ifndef VC_ACTION_TESTUTIL_H
#define VC_ACTION_TESTUTIL_H

#include "profiles/action.h"

/* A press to `dip` at speed v (ramps 5 and 4 ms) after 5 ms at rest, a 40 ms hold, the
 * return at v (ramps 5 ms) and 40 ms at rest; fails the test on an error. */
void vc_test_press_hold_return(vc_keymotion *km, double dip, double v);
/* The action driven by km from rest (y0 NULL) or from the state y0, output every dt;
 * fails the test unless the simulation succeeds. */
vc_action_result *vc_test_action_run(const vc_action_params *p, const vc_keymotion *km,
                                     const double *y0, double dt);
/* The largest |E(t) - E(0)| of a run: the energy drift. */
double vc_test_action_drift(const vc_action_result *r);
/* The key's work on the action, W(t) = int F_front_action v_front dt by the trapezoidal
 * rule with v_front = v[i] num / den, against the action's energy: the swing of W
 * (max - min) and the largest |E(t) - E(0) - W(t)|. */
void vc_test_action_work(const vc_action_result *r, const double *v, double num, double den,
                         double *swing, double *dmax);
/* A shipped profile f against the one regenerated, gen: the same samples, x within
 * x_tol, and with a 70 g coil the integral of F_act^2 and the RMS force within 2 %, the
 * peak force within 3 %. name labels the printed figures. */
void vc_test_profile_matches(const char *name, const vc_profile *f, const vc_profile *gen,
                             double x_tol);

#endif
