/* test_plot.c - the PLplot adapter writes real PNGs of the requested size,
 * atomically, and refuses unknown formats. */
#define _DEFAULT_SOURCE
#include <dirent.h>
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

#include "core/fileio.h"
#include "plot/plot.h"
#include "testutil.h"

static int count_tmp(const char *dir)
{
    DIR *d = opendir(dir);
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d)))
        if (strstr(e->d_name, ".tmp"))
            n++;
    closedir(d);
    return n;
}

/* The tornado's bars and panels with their own x axes: real PNGs of the size asked
 * for; no bars is refused and leaves no file. */
static void test_bars_and_own_x(void **state)
{
    (void)state;
    char dir[] = "/tmp/vctest_plotXXXXXX";
    assert_non_null(mkdtemp(dir));
    const char *labels[3] = {"magnet.br", "coil.clearance", "wire"};
    const double v[3] = {0.75, -0.89, 0.002};
    vc_figure f = {"bars", "SRC", 700, 420, 0};
    char path[256];
    snprintf(path, sizeof path, "%s/b.png", dir);
    vc_error err;
    vc_error_clear(&err);
    assert_int_equal(vc_plot_bars(path, &f, labels, v, 3, &err), VC_OK);
    int w, h;
    vc_test_png_size(path, &w, &h);
    assert_int_equal(w, 700);
    assert_int_equal(h, 420);
    snprintf(path, sizeof path, "%s/none.png", dir);
    assert_int_equal(vc_plot_bars(path, &f, labels, v, 0, &err), VC_ERR_INTERNAL);
    assert_int_equal(access(path, F_OK), -1);
    double x1[3] = {0.01, 0.1, 0.6}, x2[3] = {1, 10, 20}, y[3] = {-1, -5, -9};
    vc_series s1[1] = {{"dip", x1, y, 3, VC_LINE_SOLID, 2}}, s2[1] = {{"press", x2, y, 3, VC_LINE_SOLID, 2}};
    vc_panel p[2] = {{"W (mJ)", s1, 1, 0}, {"W (mJ)", s2, 1, 0}};
    const char *const xl[2] = {"speed (m/s)", "force (N)"};
    snprintf(path, sizeof path, "%s/x.png", dir);
    assert_int_equal(vc_plot_panels_own_x(path, &f, p, 2, xl, &err), VC_OK);
    vc_test_png_size(path, &w, &h);
    assert_int_equal(w, 700);
    assert_int_equal(count_tmp(dir), 0);
    assert_int_equal(vc_test_rmtree(dir), 0);
}

static void test_panels_png(void **state)
{
    (void)state;
    char dir[] = "/tmp/vctest_plotXXXXXX";
    assert_non_null(mkdtemp(dir));
    enum { N = 200 };
    double t[N], a[N], b[N];
    for (int i = 0; i < N; i++) {
        t[i] = i * 1e-3;
        a[i] = sin(40 * t[i]);
        b[i] = exp(-t[i] * 10) + 0.1;
    }
    vc_series s1[2] = {{"sin", t, a, N, VC_LINE_SOLID, 0}, {"dashed", t, b, N, VC_LINE_DASHED, 0}};
    vc_series s2[1] = {{"log", t, b, N, VC_LINE_SOLID, 3}};
    vc_panel p[2] = {{"F (N)", s1, 2, 0}, {"x (m)", s2, 1, 1}};
    vc_figure f = {"test figure", "t (s)", 640, 480, 0};
    char path[256];
    snprintf(path, sizeof path, "%s/p.png", dir);
    vc_error err;
    vc_error_clear(&err);
    assert_int_equal(vc_plot_panels(path, &f, p, 2, &err), VC_OK);
    int w, h;
    vc_test_png_size(path, &w, &h);
    assert_int_equal(w, 640);
    assert_int_equal(h, 480);
    assert_int_equal(count_tmp(dir), 0);
    snprintf(path, sizeof path, "%s/p.bmp", dir);
    assert_int_equal(vc_plot_panels(path, &f, p, 2, &err), VC_ERR_INPUT);
    assert_int_equal(access(path, F_OK), -1);
    assert_int_equal(vc_test_rmtree(dir), 0);
}

static void test_field_png(void **state)
{
    (void)state;
    char dir[] = "/tmp/vctest_plotXXXXXX";
    assert_non_null(mkdtemp(dir));
    enum { NX = 60, NY = 40 };
    static double v[NX * NY], c[NX * NY];
    for (int j = 0; j < NY; j++)
        for (int i = 0; i < NX; i++) {
            double x = i / (NX - 1.0), y = j / (NY - 1.0);
            v[j * NX + i] = (x > 0.8 && y > 0.8) ? (double)NAN : x * x + y;
            c[j * NX + i] = x - y;
        }
    double seg[4] = {0, 0, 1, 1};
    vc_field_plot fp = {.nx = NX, .ny = NY, .x0 = 0, .x1 = 1e-2, .y0 = 0, .y1 = 1e-2,
                       .value = v, .contour = c, .n_contours = 10, .seg = seg, .n_seg = 1,
                       .axis_scale = 1e3, .axis_unit = "mm", .bar_label = "|B| (T)",
                       .title = "field", .width_px = 500, .height_px = 400};
    char path[256];
    snprintf(path, sizeof path, "%s/f.png", dir);
    vc_error err;
    assert_int_equal(vc_plot_field(path, &fp, &err), VC_OK);
    int w, h;
    vc_test_png_size(path, &w, &h);
    assert_int_equal(w, 500);
    assert_int_equal(h, 400);
    assert_int_equal(vc_test_rmtree(dir), 0);
}

int main(void)
{
    gsl_set_error_handler_off(); /* the library's precondition (docs/architecture.md) */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_panels_png),
        cmocka_unit_test(test_bars_and_own_x),
        cmocka_unit_test(test_field_png),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
