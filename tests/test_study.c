/* test_study.c - vcoil study (src/study/study.c, docs/study.md):
 * - Br alone varying with linear iron: the magnets-only field is linear in Br, so every
 *   point's Kf is Kf_nominal Br / Br_nominal (to 1e-7) and the summary's mean and SD are
 *   the closed forms Kf0 mean(Br) / Br0 and Kf0 SD(Br) / Br0 of the drawn Br; the drawn
 *   Br itself has the asked mean and SD within their sampling error; every point
 *   reuses the nominal mesh, and --jobs 2 writes the same bytes; with the real,
 *   saturating iron at Br 1.4 T the same 1e-7 check would fail (test_br_saturating).
 * - the sensitivity ranking on Kf = c Br l (the planar depth l does not change the
 *   cross-section): SRC_j = (dKf/dx_j) s_j / s_Kf from the drawn inputs' SDs, and the
 *   coil temperature (R only) ranks last with SRC ~ 0;
 * - --jobs 1, --jobs 2 and 4 merged shards write the same bytes (a geometry key
 *   varies, so points re-mesh);
 * - bad specs and incomplete merges are refused. */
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

#include <cmocka.h>
#include <gsl/gsl_errno.h>

#include "app/app.h"

static char g_iron[600], g_tmp[400];

/* A linear "B-H curve" (mu_r 1000 up to 2.9 T, under the B-H reader's 3 T cap for
 * tables in tesla): the linear-iron limit, as the iron here stays below 2 T. */
static void write_linear_iron(void)
{
    snprintf(g_tmp, sizeof g_tmp, "/tmp/vc_test_study_%d", (int)getpid());
    char cmd[700];
    snprintf(cmd, sizeof cmd, "mkdir -p %s", g_tmp);
    assert_int_equal(system(cmd), 0);
    snprintf(g_iron, sizeof g_iron, "%s/linear_iron.csv", g_tmp);
    FILE *fp = fopen(g_iron, "w");
    assert_non_null(fp);
    fprintf(fp, "H_A_per_m,B_T\n");
    for (int k = 0; k <= 8; k++) {
        double H = k * (2.9 / (1000 * 1.25663706212e-6)) / 8;
        fprintf(fp, "%.17g,%.17g\n", H, 1000 * 1.25663706212e-6 * H);
    }
    fclose(fp);
}

/* linear 1: the linear iron at Br 0.8 T; 0: the design (1010 steel, Br 1.3 T); -1:
 * 1010 steel at Br 1.4 T (saturating: Kf not proportional to Br). */
static vc_design_file *load(int linear)
{
    char set1[700];
    snprintf(set1, sizeof set1, "iron.material=%s", g_iron);
    /* with linear iron the magnets at Br 0.8 T (no grade): the iron's corner elements
     * stay under the 2.9 T end of the table (at 1.3 T they reach 2.92 T and saturate) */
    const char *sets[] = {"fem.size_scale=2", set1, "magnet.grade=", "magnet.br=0.8 T"};
    const char *sat[] = {"fem.size_scale=2", "magnet.grade=", "magnet.br=1.4 T"};
    vc_design_file *df = NULL;
    vc_error err;
    vc_error_clear(&err);
    vc_status st = vc_design_load("data/designs/grand_key.ini", linear < 0 ? sat : sets,
                                  linear < 0 ? 3 : linear ? 4 : 1, &df, &err);
    if (st != VC_OK)
        fail_msg("%s", err.msg);
    return df;
}

static char *slurp(const char *path);

static void add_var(vc_study_opts *o, const char *spec, int grid)
{
    vc_error err;
    vc_error_clear(&err);
    if (vc_study_parse_var(spec, grid, &o->var[o->n_vars], &err) != VC_OK)
        fail_msg("%s", err.msg);
    o->n_vars++;
}

static double col(const vc_study_result *r, int i, const char *name)
{
    for (int k = 0; k < r->n_cols; k++)
        if (strcmp(r->names[k], name) == 0)
            return r->rows[(size_t)i * r->n_cols + k];
    fail_msg("no column %s", name);
    return NAN;
}

static double jnum(const cJSON *j, const char *a, const char *b, const char *c)
{
    const cJSON *x = cJSON_GetObjectItem(j, a);
    if (b)
        x = cJSON_GetObjectItem(x, b);
    if (c)
        x = cJSON_GetObjectItem(x, c);
    assert_true(cJSON_IsNumber(x));
    return x->valuedouble;
}

static void mean_sd(const vc_study_result *r, const char *name, double *m, double *s)
{
    double a = 0, q = 0;
    for (int i = 0; i < r->n_rows; i++)
        a += col(r, i, name);
    *m = a / r->n_rows;
    for (int i = 0; i < r->n_rows; i++)
        q += (col(r, i, name) - *m) * (col(r, i, name) - *m);
    *s = sqrt(q / (r->n_rows - 1));
}

/* A study of Br alone (normal(br0, br0 / 100)), its points' largest departure from
 * Kf = Kf(br0) Br / br0 (the nominal by `vcoil fem`), with jobs threads into DIR/name. */
static double br_study(vc_design_file *df, double br0, int n, int jobs, const char *name,
                       vc_study_result *r)
{
    vc_study_opts o;
    vc_study_opts_default(&o);
    char spec[200];
    snprintf(spec, sizeof spec, "magnet.br=normal(%.17g T, %.17g T)", br0, br0 / 100);
    add_var(&o, spec, 0);
    o.samples = n;
    o.seed = 7;
    o.jobs = jobs;
    char out[700];
    snprintf(out, sizeof out, "%s/%s", g_tmp, name);
    o.out = out;
    vc_error err;
    vc_error_clear(&err);
    if (vc_study_run(df, &o, r, &err) != VC_OK)
        fail_msg("%s", err.msg);
    assert_int_equal(r->n_rows, n);
    vc_app_fem_opts fo;
    vc_app_fem_opts_default(&fo);
    vc_app_fem_result fr;
    assert_int_equal(vc_app_fem(&df->d, &fo, &fr, &err), VC_OK);
    double dev = 0;
    for (int i = 0; i < r->n_rows; i++) {
        assert_true(col(r, i, "mesh_reused") == 1);
        double want = vc_fem_kf_along_key(&fr.out) * col(r, i, "magnet.br") / br0; /* along the key */
        dev = fmax(dev, fabs(col(r, i, "Kf_N_per_A") / want - 1));
    }
    return dev;
}

/* The 1e-7 of test_br_alone's proportionality is the strict test intended: with the
 * linear iron the points depart from Kf0 Br / Br0 by 4e-14 (rounding; the Newton
 * tolerance is 1e-10), while with the real 1010 curve at Br 1.4 T (saturating walls)
 * the same study departs by 6e-4, four orders above it. A Kf that were not
 * proportional to Br fails it; this test asserts the departure is there (> 1e-5). */
static void test_br_saturating(void **state)
{
    (void)state;
    vc_design_file *df = load(-1);
    vc_study_result r;
    double dev = br_study(df, 1.4, 8, 1, "br_sat", &r);
    if (!(dev > 1e-5))
        fail_msg("saturating iron: Kf departs from Kf0 Br / Br0 by %.3g only", dev);
    vc_study_free(&r);
    vc_design_free(&df);
}

static void test_br_alone(void **state)
{
    (void)state;
    vc_design_file *df = load(1);
    vc_study_result r, r2;
    double br0 = 0.8;
    double dev = br_study(df, br0, 40, 1, "br", &r);
    if (!(dev < 1e-7)) /* the strict proportionality (test_br_saturating: it can fail) */
        fail_msg("linear iron: Kf departs from Kf0 Br / Br0 by %.3g", dev);
    /* the points on the reused mesh, on two threads: the same bytes */
    br_study(df, br0, 40, 2, "br2", &r2);
    vc_study_free(&r2);
    char p1[800], p2[800];
    snprintf(p1, sizeof p1, "%s/br/study.csv", g_tmp);
    snprintf(p2, sizeof p2, "%s/br2/study.csv", g_tmp);
    char *a = slurp(p1), *b = slurp(p2);
    assert_string_equal(a, b);
    free(a);
    free(b);
    vc_app_fem_opts fo;
    vc_app_fem_opts_default(&fo);
    vc_app_fem_result fr;
    vc_error err;
    vc_error_clear(&err);
    assert_int_equal(vc_app_fem(&df->d, &fo, &fr, &err), VC_OK);
    double kf0 = vc_fem_kf_along_key(&fr.out); /* along the key, as the study reports */
    double mb, sb;
    mean_sd(&r, "magnet.br", &mb, &sb);
    double mk = jnum(r.summary, "outputs", "Kf_N_per_A", "mean");
    double sk = jnum(r.summary, "outputs", "Kf_N_per_A", "sd");
    assert_true(fabs(mk - kf0 * mb / br0) < 1e-7 * mk);
    assert_true(fabs(sk - kf0 * sb / br0) < 1e-6 * sk);
    /* the draw: mean within 4 standard errors, SD within 4 of its (sd / sqrt(2 (n-1))) */
    assert_true(fabs(mb - 0.8) < 4 * 0.008 / sqrt(40));
    assert_true(fabs(sb - 0.008) < 4 * 0.008 / sqrt(78));
    /* Kf alone varies with Br: its SRC is 1 and the force error of one nominal Kf is
     * Br / Br0 - 1 */
    assert_true(fabs(jnum(r.summary, "sensitivity", "Kf_N_per_A", "r2") - 1) < 1e-9);
    for (int i = 0; i < r.n_rows; i++)
        assert_true(fabs(col(&r, i, "force_err_nominal") - (col(&r, i, "magnet.br") / br0 - 1)) < 1e-7);
    vc_study_free(&r);
    vc_design_free(&df);
}

static void test_ranking(void **state)
{
    (void)state;
    vc_design_file *df = load(1);
    vc_study_opts o;
    vc_study_opts_default(&o);
    add_var(&o, "coil.temperature=normal(20 degC, 5 K)", 0);
    add_var(&o, "coil.length=normal(100 mm, 1 mm)", 0);
    add_var(&o, "magnet.br=normal(0.8 T, 0.016 T)", 0);
    o.samples = 60;
    o.lhs = 1;
    char out[700];
    snprintf(out, sizeof out, "%s/rank", g_tmp);
    o.out = out;
    vc_study_result r;
    vc_error err;
    vc_error_clear(&err);
    if (vc_study_run(df, &o, &r, &err) != VC_OK)
        fail_msg("%s", err.msg);
    const cJSON *rk = cJSON_GetObjectItem(cJSON_GetObjectItem(cJSON_GetObjectItem(r.summary, "sensitivity"),
                                                              "Kf_N_per_A"),
                                          "ranking");
    assert_int_equal(cJSON_GetArraySize(rk), 3);
    assert_string_equal(cJSON_GetObjectItem(cJSON_GetArrayItem(rk, 0), "key")->valuestring, "magnet.br");
    assert_string_equal(cJSON_GetObjectItem(cJSON_GetArrayItem(rk, 1), "key")->valuestring, "coil.length");
    assert_string_equal(cJSON_GetObjectItem(cJSON_GetArrayItem(rk, 2), "key")->valuestring,
                        "coil.temperature");
    /* Kf = c Br l f(l), f the end effect along the key (docs/fem.md): SRC_j = e_j (Kf / x_j)
     * s_j / s_Kf at the means, to first order, with the elasticity e_j = d ln Kf / d ln x_j:
     * 1 for Br, and for l one plus f's own, from two solves 1 % apart */
    double e_l;
    {
        vc_design *d2 = malloc(sizeof *d2);
        assert_non_null(d2);
        vc_app_fem_opts fo;
        vc_app_fem_opts_default(&fo);
        vc_app_fem_result *fr = malloc(sizeof *fr);
        assert_non_null(fr);
        double kf[2];
        for (int k = 0; k < 2; k++) {
            *d2 = df->d;
            d2->coil.length_m = df->d.coil.length_m * (k ? 1.01 : 0.99);
            assert_int_equal(vc_app_fem(d2, &fo, fr, &err), VC_OK);
            kf[k] = vc_fem_kf_along_key(&fr->out);
        }
        e_l = log(kf[1] / kf[0]) / log(1.01 / 0.99);
        free(fr);
        free(d2);
    }
    assert_true(e_l > 1.0 && e_l < 1.2); /* the ends matter less on a longer coil */
    double mb, sb, ml, sl, mk, sk;
    mean_sd(&r, "magnet.br", &mb, &sb);
    mean_sd(&r, "coil.length", &ml, &sl);
    mean_sd(&r, "Kf_N_per_A", &mk, &sk);
    double src_b = cJSON_GetObjectItem(cJSON_GetArrayItem(rk, 0), "src")->valuedouble;
    double src_l = cJSON_GetObjectItem(cJSON_GetArrayItem(rk, 1), "src")->valuedouble;
    double src_t = cJSON_GetObjectItem(cJSON_GetArrayItem(rk, 2), "src")->valuedouble;
    assert_true(fabs(src_b - mk / mb * sb / sk) < 0.01);
    assert_true(fabs(src_l - e_l * mk / ml * sl / sk) < 0.01);
    assert_true(fabs(src_t) < 0.01);
    assert_true(src_b > 0.8 && src_l > 0.35); /* about 0.894 and 0.447 for 2 % and 1 % */
    /* the bootstrap intervals: around each estimate, the temperature's around 0 and
     * narrow (it has no effect), the others of some width (resampling moves the SDs) */
    for (int q = 0; q < 3; q++) {
        const cJSON *e = cJSON_GetArrayItem(rk, q);
        double s = cJSON_GetObjectItem(e, "src")->valuedouble;
        double lo = cJSON_GetObjectItem(e, "src_lo")->valuedouble;
        double hi = cJSON_GetObjectItem(e, "src_hi")->valuedouble;
        assert_true(lo <= s && s <= hi);
        if (q == 2)
            assert_true(lo < 1e-9 && hi > -1e-9 && hi - lo < 0.01);
        else
            assert_true(hi - lo > 1e-4 && hi - lo < 0.2);
    }
    vc_study_free(&r);
    vc_design_free(&df);
}

static char *slurp(const char *path)
{
    FILE *fp = fopen(path, "rb");
    assert_non_null(fp);
    fseek(fp, 0, SEEK_END);
    long n = ftell(fp);
    fseek(fp, 0, SEEK_SET);
    char *s = calloc((size_t)n + 1, 1);
    assert_int_equal(fread(s, 1, (size_t)n, fp), (size_t)n);
    fclose(fp);
    return s;
}

static void run_into(vc_design_file *df, int jobs, int k, int n, const char *dir)
{
    vc_study_opts o;
    vc_study_opts_default(&o);
    add_var(&o, "magnet.br=normal(1.3 T, 0.013 T)", 0);
    add_var(&o, "coil.clearance=uniform(0.95 mm, 1.05 mm)", 0);
    o.samples = 8;
    o.seed = 3;
    o.jobs = jobs;
    o.shard_k = k;
    o.shard_n = n;
    o.out = dir;
    vc_study_result r;
    vc_error err;
    vc_error_clear(&err);
    if (vc_study_run(df, &o, &r, &err) != VC_OK)
        fail_msg("%s", err.msg);
    assert_int_equal(r.n_rows, (8 - k + n - 1) / n);
    vc_study_free(&r);
}

static void test_bytes(void **state)
{
    (void)state;
    vc_design_file *df = load(0);
    char d1[700], d2[700], sh[4][700], m[700];
    snprintf(d1, sizeof d1, "%s/j1", g_tmp);
    snprintf(d2, sizeof d2, "%s/j2", g_tmp);
    snprintf(m, sizeof m, "%s/merged", g_tmp);
    run_into(df, 1, 0, 1, d1);
    run_into(df, 2, 0, 1, d2);
    const char *dirs[4];
    for (int k = 0; k < 4; k++) {
        snprintf(sh[k], sizeof sh[k], "%s/shard%d", g_tmp, k);
        run_into(df, 1, k, 4, sh[k]);
        dirs[k] = sh[k];
    }
    vc_study_result r;
    vc_error err;
    vc_error_clear(&err);
    /* three shards are not the study */
    assert_int_equal(vc_study_merge(dirs, 3, m, &r, &err), VC_ERR_INPUT);
    assert_non_null(strstr(err.msg, "missing"));
    vc_study_free(&r);
    if (vc_study_merge(dirs, 4, m, &r, &err) != VC_OK)
        fail_msg("%s", err.msg);
    vc_study_free(&r);
    const char *files[] = {"study.csv", "study.json"};
    for (int f = 0; f < 2; f++) {
        char p1[800], p2[800], p3[800];
        snprintf(p1, sizeof p1, "%s/%s", d1, files[f]);
        snprintf(p2, sizeof p2, "%s/%s", d2, files[f]);
        snprintf(p3, sizeof p3, "%s/%s", m, files[f]);
        char *a = slurp(p1), *b = slurp(p2), *c = slurp(p3);
        assert_string_equal(a, b);
        assert_string_equal(a, c);
        free(a);
        free(b);
        free(c);
    }
    vc_design_free(&df);
}

static void test_bad(void **state)
{
    (void)state;
    vc_study_var v;
    vc_error err;
    vc_error_clear(&err);
    assert_int_equal(vc_study_parse_var("magnet.br=normal(1.3 T)", 0, &v, &err), VC_ERR_USAGE);
    assert_int_equal(vc_study_parse_var("magnet.nope=normal(1,2)", 0, &v, &err), VC_ERR_USAGE);
    assert_int_equal(vc_study_parse_var("magnet.br=normal(1.3 T, -1 T)", 0, &v, &err), VC_ERR_USAGE);
    assert_int_equal(vc_study_parse_var("magnet.br=1:2", 1, &v, &err), VC_ERR_USAGE);
    assert_int_equal(vc_study_parse_var("coil.clearance=0.9 mm:1.1 mm:3", 1, &v, &err), VC_OK);
    assert_true(fabs(v.a - 0.9e-3) < 1e-15 && fabs(v.b - 1.1e-3) < 1e-15 && v.n == 3);
    /* a spread is a difference: 0.1 degC is 0.1 K (not 273.25 K), the mean absolute */
    assert_int_equal(vc_study_parse_var("coil.temperature=normal(20degC, 0.1 degC)", 0, &v, &err), VC_OK);
    assert_true(fabs(v.a - 293.15) < 1e-9 && fabs(v.b - 0.1) < 1e-9);
    assert_int_equal(vc_study_parse_var("coil.temperature=normal(300 K, 2 K)", 0, &v, &err), VC_OK);
    assert_true(fabs(v.b - 2) < 1e-12);
    assert_int_equal(vc_study_parse_var("magnet.br=list(1.28 T, 1.3 T, 1.32 T)", 0, &v, &err), VC_OK);
    assert_int_equal(v.n, 3);
    assert_true(fabs(v.list[2] - 1.32) < 1e-15);
}

/* An output folder that cannot be made is refused before any point is solved. */
static void test_bad_out(void **state)
{
    (void)state;
    vc_design_file *df = load(0);
    vc_study_opts o;
    vc_study_opts_default(&o);
    add_var(&o, "magnet.br=normal(1.3 T, 0.013 T)", 0);
    o.samples = 8;
    char out[700];
    snprintf(out, sizeof out, "%s/a_file", g_tmp); /* a folder under a file cannot be made */
    FILE *fp = fopen(out, "w");
    assert_non_null(fp);
    fclose(fp);
    snprintf(out, sizeof out, "%s/a_file/folder", g_tmp);
    o.out = out;
    vc_study_result r;
    vc_error err;
    vc_error_clear(&err);
    assert_int_equal(vc_study_run(df, &o, &r, &err), VC_ERR_IO);
    assert_non_null(strstr(err.msg, "cannot create"));
    assert_int_equal(r.solves, 0);
    vc_study_free(&r);
    vc_design_free(&df);
}

/* The shipped tolerance file parses to its five variables; a bad line is named. */
static void test_tolerance_file(void **state)
{
    (void)state;
    vc_study_var v[VC_STUDY_MAX_VARS];
    int n = 0;
    vc_error err;
    vc_error_clear(&err);
    if (vc_study_read_tolerances("data/studies/keyboard_tolerances.ini", v, &n, VC_STUDY_MAX_VARS,
                                     &err) != VC_OK)
        fail_msg("%s", err.msg);
    assert_int_equal(n, 5);
    assert_string_equal(v[0].key, "magnet.br");
    assert_true(v[0].dist == VC_STUDY_NORMAL && fabs(v[0].a - 1.3) < 1e-15 && fabs(v[0].b - 0.0065) < 1e-15);
    assert_string_equal(v[2].key, "coil.clearance");
    assert_true(fabs(v[2].b - 0.033e-3) < 1e-18);
    char bad[600];
    snprintf(bad, sizeof bad, "%s/bad.ini", g_tmp);
    FILE *fp = fopen(bad, "w");
    assert_non_null(fp);
    fprintf(fp, "# ok\nmagnet.br = normal(1.3 T, 0.01 T)\nmagnet.br = gauss(1, 2)\n");
    fclose(fp);
    n = 0;
    assert_int_equal(vc_study_read_tolerances(bad, v, &n, VC_STUDY_MAX_VARS, &err), VC_ERR_INPUT);
    assert_int_equal(err.line, 3);
    assert_int_equal(n, 1);
}

int main(void)
{
    gsl_set_error_handler_off();
    write_linear_iron();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_bad),
        cmocka_unit_test(test_tolerance_file),
        cmocka_unit_test(test_bad_out),
        cmocka_unit_test(test_br_alone),
        cmocka_unit_test(test_br_saturating),
        cmocka_unit_test(test_ranking),
        cmocka_unit_test(test_bytes),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    char cmd[700];
    snprintf(cmd, sizeof cmd, "rm -rf %s", g_tmp);
    if (system(cmd) != 0)
        rc = 1;
    return rc;
}
