/* test_size_loop.c - the FEM sizing's current row with the 1 kHz loop's response
 * (docs/sizing.md, "The loop's current"): the peak current the sizing predicts for the
 * design it writes (loop_factor x the open loop's F_act / Kf(x)) against the transient
 * check run on that written design as `vcoil run` runs it, with a Kf(x) table of its own
 * (`fem --stroke` over -8..8 mm, 17 points, Kf along the key: not the sizing's 5-point
 * grid) and the device's FEM Kf and L. The 17 mm key of grand_key.ini, whose double-blow
 * edge the loop overshoots most (x 1.10 on the default mesh); the sizing on a reduced mesh
 * (size_scale 2), the written design checked on the design's own. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>
#include <gsl/gsl_errno.h>

#include "app/app.h"
#include "control/control.h"
#include "size/size.h"

static const char *const NAMES[2] = {"soft", "double-blow"};

/* The largest transient peak current of design d over the profiles, the plant's and the
 * controller's Kf(x) from d's own stroke sweep (as vcoil run's stroke stage gives it). */
static double transient_peak(const vc_design *d, vc_profile *const *prof, int np)
{
    vc_error err;
    vc_app_stroke_opts so;
    memset(&so, 0, sizeof so);
    vc_app_fem_opts_default(&so.fem);
    so.x_from_m = -8e-3;
    so.x_to_m = 8e-3;
    so.steps = 17;
    vc_device_stroke_result *sr = calloc(1, sizeof *sr);
    assert_non_null(sr);
    if (vc_app_stroke(d, &so, sr, &err) != VC_OK)
        fail_msg("stroke: %s", err.msg);
    double y[17], k[17], peak = 0;
    for (int j = 0; j < 17; j++) { /* y = -x, increasing (transient.h) */
        y[j] = -sr->x_m[16 - j] + 0.0;
        k[j] = sr->Kf_end_N_per_A[16 - j];
    }
    for (int q = 0; q < np; q++) {
        vc_app_transient_opts to;
        memset(&to, 0, sizeof to);
        vc_ctl_opts_default(&to.co);
        to.profile = prof[q];
        to.profile_name = NAMES[q];
        to.kfx_n = 17;
        to.kfx_y = y;
        to.kfx_k = k;
        to.kfx_comp = 1;
        vc_app_transient_result tr;
        if (vc_app_transient(d, "written", &to, &tr, &err) != VC_OK)
            fail_msg("transient: %s", err.msg);
        printf("#   transient %s: i peak %.4f A\n", NAMES[q], tr.r->i_peak_A);
        peak = fmax(peak, tr.r->i_peak_A);
        vc_app_transient_free(&tr);
    }
    free(sr);
    return peak;
}

/* The sizing's peak current is the transient's within 2 %, where the open loop's alone
 * is more than 4 % below it (the loop's catch-up on double-blow's edges); the sizing ran
 * the loop at its start and at the written design at least. */
static void test_loop_peak_predicts_transient(void **state)
{
    (void)state;
    vc_error err;
    vc_design_file *df = NULL;
    const char *sets[] = {"key.width=17mm"};
    assert_int_equal(vc_design_load("data/designs/grand_key.ini", sets, 1, &df, &err), VC_OK);
    vc_profile *prof[2] = {NULL, NULL};
    assert_int_equal(vc_profile_load("data/profiles/soft.csv", NULL, &prof[0], &err), VC_OK);
    assert_int_equal(vc_profile_load("data/profiles/double-blow.csv", NULL, &prof[1], &err), VC_OK);
    vc_size_fem_opts o;
    vc_size_fem_opts_default(&o);
    o.size_scale = 2;
    o.loop = vc_ctl_size_loop;
    vc_size_fem *sf = NULL;
    vc_size_fem_result *r = calloc(1, sizeof *r);
    assert_non_null(r);
    assert_int_equal(vc_size_fem_new(&df->d, (const vc_profile *const *)prof, NAMES, 2, &o, &sf, &err), VC_OK);
    if (vc_size_fem_run(sf, r, &err) != VC_OK)
        fail_msg("FEM sizing: %s", err.msg);
    printf("# written %.4f x %.4f mm, %.3g mm x %d: I_peak open %.4f A x %.4f = %.4f A (the loop on it %.4f A, "
           "%d runs); %s\n",
           r->written.h_b_m * 1e3, r->written.l_b_m * 1e3, r->wire.d_m * 1e3, r->wire.N, r->i_peak_open_A,
           r->loop_factor, r->i_peak_loop_A, r->i_peak_closed_A, r->loop_rounds, r->status);
    assert_true(r->converged);
    assert_true(r->loop_rounds >= 2);
    assert_true(r->i_peak_loop_A <= df->d.drive.current_max_A * (1 + 1e-3));
    vc_design d2 = df->d;
    vc_size_fem_apply(r, &d2);
    double peak = transient_peak(&d2, prof, 2);
    printf("#   sized %.4f A, transient %.4f A: %+.2f %% (open loop alone %+.2f %%)\n", r->i_peak_loop_A, peak,
           100 * (r->i_peak_loop_A / peak - 1), 100 * (r->i_peak_open_A / peak - 1));
    assert_true(fabs(r->i_peak_loop_A / peak - 1) < 0.02);
    assert_true(r->i_peak_open_A / peak - 1 < -0.04);
    vc_size_fem_free(&sf);
    free(r);
    vc_profile_free(&prof[0]);
    vc_profile_free(&prof[1]);
    vc_design_free(&df);
}

int main(void)
{
    gsl_set_error_handler_off(); /* the library's precondition (docs/architecture.md) */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_loop_peak_predicts_transient),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
