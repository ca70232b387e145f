/* test_size_wire.c - the FEM sizing's decisions beyond h_b and l_b (issue 22), on the
 * shipped design's geometry and profiles with a reduced mesh (size_scale 2):
 *  - limits.kf_stroke_min = 0.9: the written design keeps Kf(x) >= 0.9 of its largest
 *    over the profiles' travel, re-solved afresh on a finer grid; without it the design
 *    loses more (X_Bl inside the travel, named in the text); on the shipped geometry as
 *    it is (the travel centred) the text names X_Bl too;
 *  - the wire is a decision: a table of one wire gives the continuous optimum for that
 *    wire (its FEM loop's, first-order optimal), and a second, better-filling wire
 *    (thinner enamel) lowers E_j and is the one chosen. */
#define _GNU_SOURCE /* open_memstream */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>
#include <gsl/gsl_errno.h>

#include "app/app.h"
#include "size/size.h"
#include "size_testutil.h"
#include "testutil.h"

typedef vc_test_size_fixture fixture;

/* Size grand_key.ini with the overrides, reduced mesh, the wire table wire_path
 * (size_testutil.h). */
static void run(fixture *fx, const char *const *sets, int n_sets, const char *wire_path)
{
    vc_size_fem_opts o;
    vc_size_fem_opts_default(&o);
    o.size_scale = 2;
    o.wire_path = wire_path;
    vc_test_size_run(fx, sets, n_sets, &o);
    const vc_size_fem_result *r = &fx->r;
    printf("# FEM optimum h_b %.4f l_b %.4f mm, E_j %.6g J; written %.4f x %.4f mm, %.3g mm x %d: E_j "
           "%.6g J (centre Kf %.6g J); Kf min/max %.4f, X_Bl %.3g mm; KKT %.2g, %ld solves: %s\n",
           r->fem.h_b_m * 1e3, r->fem.l_b_m * 1e3, r->fem.pt.E_total_J, r->written.h_b_m * 1e3,
           r->written.l_b_m * 1e3, r->wire.d_m * 1e3, r->wire.N, r->E_stroke_total_J, r->E_centre_total_J,
           r->kf_stroke_rel_min, r->x_bl_m * 1e3, r->kkt_residual, r->fem_solves, r->status);
}

static void done(fixture *fx)
{
    vc_test_size_done(fx);
}

/* Kf(x) / max over the travel 0..5 mm on a 21-point grid, solved by a fresh sizing
 * engine on the written design (the sizing's own grid is 5 points). */
static double written_kf_min(const fixture *fx)
{
    vc_design d2 = fx->df->d;
    vc_size_fem_apply(&fx->r, &d2);
    vc_size_fem *sf = vc_test_size_engine(fx, &d2);
    vc_error err;
    double x[21], k[21], lo = INFINITY, hi = 0;
    for (int i = 0; i < 21; i++)
        x[i] = 5e-3 * i / 20;
    assert_int_equal(vc_size_fem_stroke(sf, d2.coil.height_m, d2.coil.thickness_m, x, 21, k, &err), VC_OK);
    for (int i = 0; i < 21; i++) {
        lo = fmin(lo, k[i]);
        hi = fmax(hi, k[i]);
    }
    vc_size_fem_free(&sf);
    return lo / hi;
}

/* The size command's text of the fixture's result (malloc'd). */
static char *render(fixture *fx)
{
    vc_size_result sr;
    memset(&sr, 0, sizeof sr);
    sr.fem = &fx->r;
    sr.ss.np = 2;
    snprintf(sr.ss.names[0], sizeof sr.ss.names[0], "soft");
    snprintf(sr.ss.names[1], sizeof sr.ss.names[1], "double-blow");
    sr.field = VC_FIELD_FEM;
    char *text = NULL;
    size_t len = 0;
    FILE *fp = open_memstream(&text, &len);
    assert_non_null(fp);
    vc_app_size_render_text(fp, fp, &sr);
    fclose(fp);
    return text;
}

/* The shipped geometry as it is (coil.rest_offset auto: the travel centred in the
 * field), no kf_stroke_min: the output names X_Bl all the same. Kf(x) keeps more than
 * 82 % of its largest over the travel here, so X_Bl is beyond it, and the text says
 * so; the two figures must agree (X_Bl beyond the travel exactly when min/max >= 0.82),
 * and a fresh 21-point grid on the written design finds the same (within the 5-point
 * grid's interpolation and the re-meshing noise, 3e-3). */
static void test_x_bl_shipped(void **state)
{
    (void)state;
    fixture f;
    run(&f, NULL, 0, NULL);
    assert_true(f.r.converged);
    char *text = render(&f);
    assert_non_null(strstr(text, "X_Bl"));
    double m = written_kf_min(&f);
    printf("#   shipped geometry: Kf min / max %.4f (sizing's grid), %.4f (21 points on the written design)\n",
           f.r.kf_stroke_rel_min, m);
    assert_true(fabs(m - f.r.kf_stroke_rel_min) < 3e-3);
    if (f.r.kf_stroke_rel_min >= 0.82) {
        assert_true(isnan(f.r.x_bl_m));
        assert_non_null(strstr(text, "beyond the travel"));
    } else {
        assert_true(f.r.x_bl_m > 0 && f.r.x_bl_m <= 5e-3);
        assert_non_null(strstr(text, "inside the travel"));
    }
    free(text);
    done(&f);
}

/* The shipped design with the coil's rest at the field's centre (coil.rest_offset = 0:
 * the whole travel one way; auto centres it and the loss is 5 %), 20 mm magnets, a 3 mm
 * window, the 0..5 mm travel: Kf falls to
 * about 77 % at the travel's end, the upper bundle's inner end passing into the lower
 * magnets' field, whatever h_b and l_b are (X_Bl inside the travel, and said). With a
 * 13 mm window the inner end stays over its magnet and the loss is the outer end's,
 * which h_b sets: unconstrained Kf(x) falls to 0.897 of its largest (22 mm magnets), and
 * with limits.kf_stroke_min = 0.9 the written design keeps 0.9 (to the 5-point grid's
 * interpolation and the re-meshing noise: 3e-3 on a fresh 21-point grid), at a higher
 * E_j. */
static void test_kf_stroke_min(void **state)
{
    (void)state;
    fixture f0, f1;
    const char *rest[] = {"coil.rest_offset=0mm"};
    run(&f0, rest, 1, NULL);
    assert_true(f0.r.converged);
    assert_true(f0.r.kf_stroke_rel_min < 0.85);
    assert_true(isfinite(f0.r.x_bl_m) && f0.r.x_bl_m > 0 && f0.r.x_bl_m < 5e-3);
    /* the text names X_Bl */
    char *text = render(&f0);
    assert_non_null(strstr(text, "X_Bl"));
    assert_non_null(strstr(text, "inside the travel"));
    free(text);

    done(&f0);
    const char *sets[] = {"coil.rest_offset=0mm", "coil.window=13mm", "limits.kf_stroke_min=0.9"};
    fixture f2;
    run(&f2, sets, 2, NULL);
    assert_true(f2.r.converged);
    assert_true(f2.r.kf_stroke_rel_min < 0.9); /* the limit binds */
    run(&f1, sets, 3, NULL);
    assert_true(f1.r.converged);
    double m = written_kf_min(&f1);
    printf("#   written design: Kf min / max %.4f over 0..5 mm (21 points; the sizing's grid %.4f)\n", m,
           f1.r.kf_stroke_rel_min);
    assert_true(f1.r.kf_stroke_rel_min >= 0.9 - 1e-3);
    assert_true(m >= 0.9 - 3e-3);
    assert_true(isnan(f1.r.x_bl_m)); /* 0.9 > 0.82: X_Bl is beyond the travel */
    assert_true(f1.r.E_stroke_total_J > f2.r.E_stroke_total_J);
    done(&f2);
    done(&f1);
}

static void write_table(const char *path, const char *rows)
{
    FILE *fp = fopen(path, "w");
    assert_non_null(fp);
    fprintf(fp, "d_mm,d_overall_mm\n%s", rows);
    fclose(fp);
}

/* One wire (0.4 mm, grade 1's 0.442 mm overall): the result is that wire's continuous
 * optimum (the loop converged on its problem, the written design's E_j within 0.5 % of
 * it). A second wire of 0.41 mm copper in a 0.43 mm overall diameter (a thinner enamel
 * than any grade: it fills (0.41 / 0.43)^2 / (0.4 / 0.442)^2 = 1.11 times the copper)
 * lowers E_j and is chosen; the current limit is raised to 3 A so that it is the fill,
 * not the drive, that decides. */
static void test_wire_decision(void **state)
{
    (void)state;
    char one[128], two[128];
    snprintf(one, sizeof one, "/tmp/vctest_wire1_%ld.csv", (long)getpid());
    snprintf(two, sizeof two, "/tmp/vctest_wire2_%ld.csv", (long)getpid());
    write_table(one, "0.4,0.442\n");
    write_table(two, "0.4,0.442\n0.41,0.43\n");
    const char *sets[] = {"limits.current_peak_max=3A"};
    fixture f1, f2;
    run(&f1, sets, 1, one);
    const vc_size_fem_result *r = &f1.r;
    assert_true(r->converged && r->kkt_residual < 5e-3);
    assert_true(fabs(r->wire.d_m - 0.4e-3) < 1e-12 && fabs(r->wire.d_overall_m - 0.442e-3) < 1e-12);
    /* the continuous optimum for that wire: the written design next to it */
    assert_true(r->E_stroke_total_J >= r->fem.pt.E_total_J * (1 - 1e-4));
    assert_true(r->E_stroke_total_J < r->fem.pt.E_total_J * 1.005);
    /* its turns are its packing: N d_overall^2 = S h_b l_b */
    assert_true(fabs(r->wire.N * 0.442e-3 * 0.442e-3 / (r->written.h_b_m * r->written.l_b_m) - 0.8) < 1e-6);
    run(&f2, sets, 1, two);
    printf("#   one wire: E_j %.6g J; with the better-filling wire: %.6g J (%.3g mm chosen)\n",
           f1.r.E_stroke_total_J, f2.r.E_stroke_total_J, f2.r.wire.d_m * 1e3);
    assert_true(f2.r.converged);
    assert_true(fabs(f2.r.wire.d_m - 0.41e-3) < 1e-12);
    assert_true(f2.r.E_stroke_total_J < f1.r.E_stroke_total_J * 0.97);
    done(&f2);
    done(&f1);
    unlink(one);
    unlink(two);
}

int main(void)
{
    gsl_set_error_handler_off(); /* the library's precondition (docs/architecture.md) */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_kf_stroke_min),
        cmocka_unit_test(test_x_bl_shipped),
        cmocka_unit_test(test_wire_decision),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
