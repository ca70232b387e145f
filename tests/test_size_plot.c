/* test_size_plot.c - the figures of `vcoil size` (size/size.h, size_plot.c): the E_j
 * map and the convergence plot of a real sizing come out as PNGs of their sizes, a
 * figure that cannot be written is an error that leaves no file, and a convergence plot
 * with no solver that ran writes nothing. */
#define _DEFAULT_SOURCE
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>

#include "core/fileio.h"
#include "size/size.h"
#include "testutil.h"

#define DESIGN "data/designs/grand_key.ini"

/* The analytic sizing of the shipped design with both solvers on its own profiles. */
static void size_it(vc_design_file **df, vc_size_result *r)
{
    vc_error err;
    assert_int_equal(vc_design_load(DESIGN, NULL, 0, df, &err), VC_OK);
    memset(r, 0, sizeof *r);
    assert_int_equal(vc_size_profiles(&r->ss, *df, NULL, 0, &err), VC_OK);
    const vc_size_opts o = {.optimizer = 2, .field_set = 1, .field = VC_FIELD_ANALYTIC};
    if (vc_size(*df, &o, r, &err) != VC_OK)
        fail_msg("size: %s", err.msg);
    assert_true(r->complete);
}

static void test_map_and_history(void **state)
{
    (void)state;
    vc_design_file *df = NULL;
    vc_size_result r;
    size_it(&df, &r);
    const vc_size_run *last = &r.run[r.n_runs - 1];
    assert_true(last->opt[0].ok && last->opt[1].ok);
    char map[64], hist[64];
    snprintf(map, sizeof map, "/tmp/vctest_szmap_%ld.png", (long)getpid());
    snprintf(hist, sizeof hist, "/tmp/vctest_szhist_%ld.png", (long)getpid());
    vc_error err;
    assert_int_equal(vc_size_plot_map(map, last->s, &r.p, &r.lim, last->opt, NULL, &err), VC_OK);
    assert_int_equal(vc_size_plot_history(hist, last->opt, &err), VC_OK);
    int w = 0, h = 0;
    vc_test_png_size(map, &w, &h);
    assert_int_equal(w, 900);
    assert_int_equal(h, 800);
    vc_test_png_size(hist, &w, &h);
    assert_int_equal(w, 1000);
    assert_int_equal(h, 500);
    unlink(map);
    unlink(hist);

    /* a folder that does not exist: an error naming the path, no file */
    const char *bad = "/tmp/vctest_no_such_dir_zz/map.png";
    assert_int_not_equal(vc_size_plot_map(bad, last->s, &r.p, &r.lim, last->opt, NULL, &err), VC_OK);
    assert_true(strstr(err.msg, "map.png") || strstr(err.file, "map.png"));
    assert_int_equal(access(bad, F_OK), -1);

    /* no solver ran: nothing to draw, nothing written */
    vc_size_optimum none[2];
    memset(none, 0, sizeof none);
    assert_int_equal(vc_size_plot_history(hist, none, &err), VC_OK);
    assert_int_equal(access(hist, F_OK), -1);
    vc_size_free(&r);
    vc_design_free(&df);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_map_and_history),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
