/* test_rest_offset.c - coil.rest_offset (docs/fem.md, "Rest position"): the key's
 * parsing, auto as the middle of the profiles' travel, one place adding it (a device at
 * rest offset o solved at x from rest is the centred design solved at x + o), and the
 * prototype's reconstruction against paper Fig. 16 (4-8 % force reduction at both ends
 * of the profiles' travel at 0.5 A). */
#define _DEFAULT_SOURCE
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cjson/cJSON.h>
#include <cmocka.h>
#include <gsl/gsl_errno.h>

#include "app/app.h"
#include "control/control.h"
#include "device/device.h"
#include "testutil.h"

#define D "data/designs/grand_key.ini"

static vc_design_file *load(const char *path, const char *const *sets, int n)
{
    vc_design_file *df = NULL;
    vc_error err;
    vc_error_clear(&err);
    if (vc_design_load(path, sets, n, &df, &err) != VC_OK)
        fail_msg("%s: %s", path, err.msg);
    return df;
}

/* The profiles' travel, read here from optim.profiles independently of the device. */
static void travel(const vc_design_file *df, double *lo, double *hi)
{
    char prof[8][VC_PATH_MAX];
    vc_error err;
    vc_error_clear(&err);
    int n = vc_design_profiles(df, prof, 8, &err);
    assert_true(n >= 1);
    *lo = INFINITY;
    *hi = -INFINITY;
    for (int k = 0; k < n; k++) {
        vc_profile *p = NULL;
        assert_int_equal(vc_device_get_profile(prof[k], df->d.files.action, &p, &err), VC_OK);
        for (int i = 0; i < p->n; i++) {
            *lo = fmin(*lo, p->x_m[i]);
            *hi = fmax(*hi, p->x_m[i]);
        }
        vc_profile_free(&p);
    }
    assert_true(*hi > *lo);
}

/* auto is held apart from 0 (a value: the coil centred), both print back as written;
 * units, sign and range are checked with the key named; the round kind takes a given
 * offset as the flat one. */
static void test_key(void **state)
{
    (void)state;
    vc_design_file *df = load(D, NULL, 0);
    int i = vc_design_find("coil", "rest_offset");
    assert_true(i >= 0);
    char buf[64];
    assert_true(isnan(df->d.coil.rest_offset_m));
    assert_string_equal(vc_design_format(df, i, buf, sizeof buf), "auto");
    vc_error err;
    vc_error_clear(&err);
    assert_int_equal(vc_design_set(df, "coil.rest_offset=-1.5mm", 1, &err), VC_OK);
    assert_true(fabs(df->d.coil.rest_offset_m + 1.5e-3) < 1e-15);
    assert_int_equal(vc_design_set(df, "coil.rest_offset=0", 2, &err), VC_OK);
    assert_true(df->d.coil.rest_offset_m == 0.0);
    assert_string_equal(vc_design_format(df, i, buf, sizeof buf), "0 mm");
    double off = 1;
    assert_int_equal(vc_device_rest_offset(&df->d, &off, &err), VC_OK);
    assert_true(off == 0.0); /* 0 is the centre, not auto */
    assert_int_equal(vc_design_set(df, "coil.rest_offset=auto", 3, &err), VC_OK);
    assert_true(isnan(df->d.coil.rest_offset_m));
    assert_int_equal(vc_design_set(df, "coil.rest_offset=200mm", 4, &err), VC_ERR_INPUT);
    assert_non_null(strstr(err.msg, "coil.rest_offset"));
    vc_error_clear(&err);
    assert_int_equal(vc_design_set(df, "coil.rest_offset=3 T", 5, &err), VC_ERR_INPUT);
    assert_non_null(strstr(err.msg, "coil.rest_offset"));
    vc_design_free(&df);

    /* the round kind takes a given offset as the flat one does (docs/round.md) */
    const char *given[] = {"coil.rest_offset=1mm"};
    vc_design_file *rd = NULL;
    vc_error_clear(&err);
    assert_int_equal(vc_design_load("data/designs/round_vca.ini", given, 1, &rd, &err), VC_OK);
    assert_true(vc_device_rest_offset_of(&rd->d, 0, 5e-3) == 1e-3);
    vc_design_free(&rd);
}

/* auto: the middle of the profiles' travel at the field's centre. */
static void test_auto(void **state)
{
    (void)state;
    vc_design_file *df = load(D, NULL, 0);
    double lo, hi, off;
    travel(df, &lo, &hi);
    vc_error err;
    vc_error_clear(&err);
    assert_int_equal(vc_device_rest_offset(&df->d, &off, &err), VC_OK);
    assert_true(fabs(off + (lo + hi) / 2) < 1e-15);
    assert_true(off < 0); /* the profiles go down from rest: the coil rests above the centre */
    vc_design_free(&df);
}

/* One place adds the offset: the device at its rest offset o solved at x from rest, and
 * the same design centred (rest_offset = 0) solved at x + o, are the same geometry and
 * give the same Kf; so are the plant's Kf at rest and the centred design's at o. */
static void test_one_place(void **state)
{
    (void)state;
    const char *coarse[] = {"fem.size_scale=2"};
    const char *centred[] = {"fem.size_scale=2", "coil.rest_offset=0"};
    vc_design_file *da = load(D, coarse, 1), *d0 = load(D, centred, 2);
    vc_device_opts o;
    vc_device_opts_default(&o);
    vc_device *a = NULL, *z = NULL;
    vc_error err;
    vc_error_clear(&err);
    assert_int_equal(vc_device_new(&da->d, &o, &a, &err), VC_OK);
    assert_int_equal(vc_device_new(&d0->d, &o, &z, &err), VC_OK);
    double off;
    assert_int_equal(vc_device_rest_offset(&da->d, &off, &err), VC_OK);
    assert_true(off != 0);
    vc_device_point pa, pz;
    assert_int_equal(vc_device_solve(a, 1e-3, 0, 0.5, &pa, &err), VC_OK);
    assert_int_equal(vc_device_solve(z, 1e-3 + off, 0, 0.5, &pz, &err), VC_OK);
    assert_true(fabs(pa.kf_N_per_A / pz.kf_N_per_A - 1) < 1e-9);
    assert_int_equal(vc_device_solve(z, off, 1, 0, &pz, &err), VC_OK);
    assert_true(fabs(vc_device_model(a)->kf_N_per_A.value / pz.kf_N_per_A - 1) < 1e-9);
    /* and the centred design's Kf at rest (the centre) is the larger one */
    assert_true(vc_device_model(z)->kf_N_per_A.value > vc_device_model(a)->kf_N_per_A.value);
    vc_device_free(&a);
    vc_device_free(&z);
    vc_design_free(&da);
    vc_design_free(&d0);
}

/* vcoil fem --stroke lo:hi:n --current i_A (the design's model: the half one). */
static vc_status stroke(const vc_design *d, double lo, double hi, int n, double i_A,
                        vc_device_stroke_result *r)
{
    vc_app_stroke_opts so;
    memset(&so, 0, sizeof so);
    vc_app_fem_opts_default(&so.fem);
    so.fem.current_A = i_A;
    so.x_from_m = lo;
    so.x_to_m = hi;
    so.steps = n;
    vc_error err;
    vc_error_clear(&err);
    vc_status st = vc_app_stroke(d, &so, r, &err);
    if (st != VC_OK)
        fail_msg("stroke: %s", err.msg);
    return st;
}

/* Paper Fig. 16: the prototype (0.5 A) loses "about 6 %" of its largest force at both
 * the maximal and the minimal key positions. The reconstruction (grand_key.ini's
 * magnet.height and rest offset, the shipped mesh) over the profiles' travel: both ends
 * within 4-8 %, the largest Kf in the travel's middle at the field's centre; with the
 * coil centred at rest (the previous layout) the far end loses far more. */
static void test_fig16(void **state)
{
    (void)state;
    vc_design_file *df = load(D, NULL, 0);
    double lo, hi, off;
    travel(df, &lo, &hi);
    vc_error err;
    vc_error_clear(&err);
    assert_int_equal(vc_device_rest_offset(&df->d, &off, &err), VC_OK);
    vc_device_stroke_result *r = malloc(sizeof *r);
    assert_non_null(r);
    stroke(&df->d, lo, hi, 11, 0.5, r);
    assert_int_equal(r->n, 11);
    for (int i = 0; i < r->n; i++)
        assert_true(fabs(r->x_centre_m[i] - (r->x_m[i] + off)) < 1e-15);
    assert_true(fabs(r->rest_offset_m - off) < 1e-15);
    printf("  Fig. 16 over %.3g..%.3g mm from rest: loss %.2f %% and %.2f %%\n", lo * 1e3, hi * 1e3,
           100 * r->loss_lo, 100 * r->loss_hi);
    assert_true(r->loss_lo >= 0.04 && r->loss_lo <= 0.08);
    assert_true(r->loss_hi >= 0.04 && r->loss_hi <= 0.08);
    assert_true(fabs(r->x_centre_m[r->imax]) <= (hi - lo) / 10 / 2 + 1e-12);
    const char *centred[] = {"coil.rest_offset=0"};
    vc_design_file *d0 = load(D, centred, 1);
    stroke(&d0->d, lo, hi, 3, 0.5, r);
    assert_true(r->loss_hi > 0.08 && r->loss_lo < 1e-3);
    vc_design_free(&d0);
    free(r);
    vc_design_free(&df);
}

/* `vcoil fem D --stroke travel:3` sweeps the profiles' own travel (from rest): its ends
 * are the travel's, read here independently, and both lose 4-8 % (the reconstruction);
 * a bad step count is a usage error. */
static void test_cli_travel(void **state)
{
    (void)state;
    vc_design_file *df = load(D, NULL, 0);
    double lo, hi;
    travel(df, &lo, &hi);
    vc_design_free(&df);
    char *out = NULL, *err = NULL;
    assert_int_equal(vc_test_vcoil_run("fem " D " --stroke travel:3 --current 0.5 --json", &out, &err), 0);
    cJSON *j = cJSON_Parse(out);
    assert_non_null(j);
    cJSON *pts = cJSON_GetObjectItem(j, "points");
    assert_int_equal(cJSON_GetArraySize(pts), 3);
    assert_true(fabs(vc_test_json_num(cJSON_GetArrayItem(pts, 0), "x_m") - lo) < 1e-15);
    assert_true(fabs(vc_test_json_num(cJSON_GetArrayItem(pts, 2), "x_m") - hi) < 1e-15);
    double l0 = vc_test_json_num(j, "loss_x_min"), l1 = vc_test_json_num(j, "loss_x_max");
    assert_true(l0 >= 0.04 && l0 <= 0.08 && l1 >= 0.04 && l1 <= 0.08);
    cJSON_Delete(j);
    free(out);
    free(err);
    assert_int_equal(vc_test_vcoil_run("fem " D " --stroke travel:1", &out, &err), 1);
    assert_non_null(strstr(err, "travel[:STEPS]"));
    free(out);
    free(err);
}

/* A quarter model asked for explicitly where the coil is off the field's centre is a
 * usage error naming --symmetry; the design's quarter (symmetry -1) becomes the half. */
static void test_quarter(void **state)
{
    (void)state;
    const char *coarse[] = {"fem.size_scale=2"};
    vc_design_file *df = load(D, coarse, 1);
    assert_int_equal(df->d.fem.symmetry, (int)VC_SYM_QUARTER);
    vc_mesh_geom g;
    vc_error err;
    vc_error_clear(&err);
    assert_int_equal(vc_device_mesh_geom(&df->d, 0, (int)VC_SYM_QUARTER, &g, &err), VC_ERR_USAGE);
    assert_non_null(strstr(err.msg, "half"));
    vc_error_clear(&err);
    assert_int_equal(vc_device_mesh_geom(&df->d, 0, -1, &g, &err), VC_OK);
    assert_int_equal(g.symmetry, VC_SYM_HALF);
    double off;
    assert_int_equal(vc_device_rest_offset(&df->d, &off, &err), VC_OK);
    assert_true(fabs(g.position - off) < 1e-15);
    /* at the centre (x = -offset from rest) the quarter model is the design's again */
    assert_int_equal(vc_device_mesh_geom(&df->d, -off, -1, &g, &err), VC_OK);
    assert_int_equal(g.symmetry, VC_SYM_QUARTER);
    assert_true(g.position == 0.0);
    vc_design_free(&df);
}

/* The one travel (vc_profile_travel over loaded profiles; the plant's y = -x view of
 * it) and the one offset rule (vc_device_rest_offset_of), which the device's resolver
 * and the sizing both apply. */
static void test_rule(void **state)
{
    (void)state;
    vc_profile *p[2] = {NULL, NULL};
    vc_error err;
    vc_error_clear(&err);
    assert_int_equal(vc_profile_new(8, 0, 1e-3, &p[0], &err), VC_OK);
    assert_int_equal(vc_profile_new(8, 0, 1e-3, &p[1], &err), VC_OK);
    for (int i = 0; i < 8; i++) {
        p[0]->x_m[i] = 1e-3 * i;        /* 0 .. 7 mm */
        p[1]->x_m[i] = -0.5e-3 * i;     /* 0 .. -3.5 mm */
    }
    const vc_profile *const *pp = (const vc_profile *const *)p;
    double lo, hi, ylo, yhi;
    vc_profile_travel(pp, 2, &lo, &hi);
    assert_true(lo == -3.5e-3 && hi == 7e-3);
    vc_ctl_profiles_travel(pp, 2, &ylo, &yhi);
    assert_true(ylo == -7e-3 && yhi == 3.5e-3);
    vc_profile_travel(pp, 0, &lo, &hi);
    assert_true(lo == 0 && hi == 0);
    vc_profile_free(&p[0]);
    vc_profile_free(&p[1]);

    vc_design_file *df = load(D, NULL, 0);
    assert_true(vc_device_rest_offset_of(&df->d, -3.5e-3, 7e-3) == -1.75e-3);
    double off, lo2, hi2;
    assert_int_equal(vc_device_rest_offset(&df->d, &off, &err), VC_OK);
    assert_int_equal(vc_device_travel(&df->d, &lo2, &hi2, &err), VC_OK);
    assert_true(off == vc_device_rest_offset_of(&df->d, lo2, hi2));
    df->d.coil.rest_offset_m = 1e-3; /* a given offset whatever the travel */
    assert_true(vc_device_rest_offset_of(&df->d, -3.5e-3, 7e-3) == 1e-3);
    vc_design_free(&df);
    vc_design_file *rd = load("data/designs/round_vca.ini", NULL, 0);
    assert_true(isnan(rd->d.coil.rest_offset_m));
    assert_true(vc_device_rest_offset_of(&rd->d, -3.5e-3, 7e-3) == -1.75e-3); /* as flat */
    vc_design_free(&rd);
}

/* Resolved once: vc_device_resolve_rest_offset writes auto's value into the design (and
 * leaves the design alone when a profile cannot be read); a device reads the profiles
 * at its build only, so its later meshes (a coupled solve off rest) work with the
 * profile gone, where reading them again would fail. */
static void test_read_once(void **state)
{
    (void)state;
    char *text = NULL;
    assert_int_equal(vc_test_run("cat data/profiles/soft.csv", &text, NULL), 0);
    char *csv = vc_test_tmpfile(text, ".csv");
    free(text);
    char set[VC_PATH_MAX + 32];
    snprintf(set, sizeof set, "optim.profiles=%s", csv);
    const char *sets[] = {"fem.size_scale=2", set};
    vc_design_file *df = load(D, sets, 2);
    vc_error err;
    vc_error_clear(&err);
    double off, lo, hi;
    assert_int_equal(vc_device_rest_offset(&df->d, &off, &err), VC_OK);
    assert_int_equal(vc_device_travel(&df->d, &lo, &hi, &err), VC_OK);
    assert_true(off == -(lo + hi) / 2 && hi > lo);
    vc_device *dev = NULL;
    assert_int_equal(vc_device_new(&df->d, NULL, &dev, &err), VC_OK);
    vc_design d2 = df->d;
    assert_int_equal(vc_device_resolve_rest_offset(&d2, &err), VC_OK);
    assert_true(d2.coil.rest_offset_m == off);
    unlink(csv);
    /* the design file's auto cannot be resolved now, and stays auto */
    vc_design d3 = df->d;
    assert_int_equal(vc_device_resolve_rest_offset(&d3, &err), VC_ERR_IO);
    assert_non_null(strstr(err.msg, "coil.rest_offset = auto"));
    assert_true(isnan(d3.coil.rest_offset_m));
    vc_error_clear(&err);
    /* the device at 1 mm from rest is the resolved design's mesh there */
    vc_device_coupled c;
    assert_int_equal(vc_device_solve_coupled(dev, 1e-3, 0.0, &c, &err), VC_OK);
    vc_mesh_geom g;
    assert_int_equal(vc_device_mesh_geom(&d2, 1e-3, (int)VC_SYM_HALF, &g, &err), VC_OK);
    assert_true(fabs(g.position - (1e-3 + off)) < 1e-15);
    assert_true(c.kf_magnets_N_per_A > 0);
    vc_device_free(&dev);
    vc_design_free(&df);
    free(csv);
}

int main(void)
{
    gsl_set_error_handler_off();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_key),      cmocka_unit_test(test_auto),
        cmocka_unit_test(test_one_place), cmocka_unit_test(test_fig16),
        cmocka_unit_test(test_quarter), cmocka_unit_test(test_cli_travel),
        cmocka_unit_test(test_rule),    cmocka_unit_test(test_read_once),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
