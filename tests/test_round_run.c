/* test_round_run.c - `vcoil run` on a round design (the one stage table, src/app/app_run.c, with the round stages of src/app/app_run_round.c) and
 * the field map's flux function (fem/fem_axi_map.c).
 *
 * The map: psi = 2 pi r A_phi vanishes on the axis, and Bl follows from it
 * alone, Bl = (N / S) int_{ri}^{ro} [psi(r, z0) - psi(r, z1)] dr (from
 * dpsi/dz = -2 pi r B_r and the Lorentz integral int J B_r dV), against the
 * solver's Lorentz integral of the element fields: the nodal potential and the
 * element B are two routes to one number.
 * The run: round_vca passes the transient check of every profile, every file of the report exists, the report names the figures and
 * the skipped stages, the transient check ran on each profile with the round
 * FEM's Bl and Le in its plant, and its numbers hang together - the stroke's rest sample
 * is the single solve's Bl within the two meshes' difference, F(i)'s odd part over i is Bl within 0.5 % (the
 * armature reaction is small), its even part is the stroke's reluctance force
 * (1/2) i^2 dLe/dx within 5 % (virtual work against the coupled solves), and
 * Lorentz and stress agree within 1 % at every position. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "app/app.h"
#include "core/fileio.h"
#include "fem/fem.h"
#include "mesh/mesh.h"
#include "testutil.h"
#include <cjson/cJSON.h>

static vc_design_file *load(void)
{
    vc_design_file *df = NULL;
    vc_error err;
    vc_error_clear(&err);
    if (vc_design_load("data/designs/round_vca.ini", NULL, 0, &df, &err) != VC_OK)
        fail_msg("load: %s", err.msg);
    return df;
}

/* psi on the grid at (r, z) by bilinear interpolation */
static double psi_at(const vc_fem_round_map *m, double r, double z)
{
    double u = r / m->r1_m * (m->nx - 1), v = (z - m->z0_m) / (m->z1_m - m->z0_m) * (m->ny - 1);
    int i = (int)floor(u), j = (int)floor(v);
    if (i >= m->nx - 1)
        i = m->nx - 2;
    if (j >= m->ny - 1)
        j = m->ny - 2;
    double a = u - i, b = v - j;
    const double *p = m->psi_Wb;
    size_t nx = (size_t)m->nx;
    return (1 - a) * (1 - b) * p[j * nx + i] + a * (1 - b) * p[j * nx + i + 1] +
           (1 - a) * b * p[(j + 1) * nx + i] + a * b * p[(j + 1) * nx + i + 1];
}

static void test_round_map_flux(void **state)
{
    (void)state;
    vc_design_file *df = load();
    const vc_design *d = &df->d;
    vc_error err;
    vc_error_clear(&err);
    vc_fem_round_map m;
    if (vc_fem_round_map_solve(d, 0.0, 0.0, 241, 241, &m, &err) != VC_OK)
        fail_msg("map: %s", err.msg);
    for (int j = 0; j < m.ny; j++)
        assert_true(m.psi_Wb[(size_t)j * (size_t)m.nx] == 0.0);
    vc_axi_geom g;
    assert_int_equal(vc_mesh_axi_geom_from_design(d, 0.0, &g, NULL, NULL, &err), VC_OK);
    const double *c = g.piece[VC_AXI_COIL].rect_m;
    double S = (c[2] - c[0]) * (c[3] - c[1]), N = vc_fem_round_turns(d), bl = 0.0;
    const int K = 64; /* midpoint rule across the winding */
    for (int k = 0; k < K; k++) {
        double r = c[0] + (c[2] - c[0]) * (k + 0.5) / K;
        bl += (psi_at(&m, r, c[1]) - psi_at(&m, r, c[3])) * (c[2] - c[0]) / K;
    }
    bl *= N / S;
    vc_fem_round_out o;
    assert_int_equal(vc_fem_round_solve(d, 0.0, 0, 0.0, &o, &err), VC_OK);
    printf("# Bl from the flux function %.5f N/A, Lorentz %.5f N/A (%.3f %%); the map's "
           "window r < %.1f mm, z %.1f .. %.1f mm\n",
           bl, o.Kf_N_per_A, 100 * (bl / o.Kf_N_per_A - 1), m.r1_m * 1e3, m.z0_m * 1e3,
           m.z1_m * 1e3);
    assert_true(fabs(bl / o.Kf_N_per_A - 1) < 5e-3);
    vc_fem_round_map_free(&m);
    vc_design_free(&df);
}

static int exists(const char *dir, const char *name)
{
    char p[1100];
    struct stat sb;
    snprintf(p, sizeof p, "%s/%s", dir, name);
    return stat(p, &sb) == 0 && sb.st_size > 0;
}

/* fw_host.c built against DIR/actuator_params.h: its --dump prints the header's
 * Kf, R, L, mass and the Kf(x) table's length as the in-memory parameters say */
static void header_compiles(const char *dir, const char *hdir, const vc_fw_params *fw)
{
    char cmd[3000], host[700], want[400];
    snprintf(host, sizeof host, "%s/fw_host", dir);
    snprintf(cmd, sizeof cmd,
             "cc -std=c11 -O1 -Wall -Wextra -Wpedantic -Wshadow -Wdouble-promotion -Werror "
             "-I'%s' -Isrc/firmware tests/firmware/fw_host.c src/firmware/vc_fw.c -o '%s' && "
             "'%s' --dump",
             hdir, host, host);
    char *out = NULL, *errs = NULL;
    int rc = vc_test_run(cmd, &out, &errs);
    if (rc != 0)
        print_message("host build failed:\n%s\n", errs ? errs : "");
    assert_int_equal(rc, 0);
    snprintf(want, sizeof want, "kf %a\nr %a\nl %a\nmass %a\n", (double)fw->kf_N_per_A,
             (double)fw->r_ohm, (double)fw->l_H, (double)fw->mass_kg);
    assert_non_null(strstr(out, want));
    snprintf(want, sizeof want, "kfx %d ", fw->kfx_n);
    assert_non_null(strstr(out, want));
    free(out);
    free(errs);
}

/* vcoil firmware on a round design: control.kf / control.l auto take the FEM's Bl and
 * Le at rest (the device's model, device.h), as on a flat design; [plant] values are the
 * simulated actuator's and leave the header alone; given control.* values are kept */
static void test_round_firmware(void **state)
{
    (void)state;
    vc_design_file *df = load();
    char dir[] = "/tmp/vctest_round_fw_XXXXXX";
    assert_non_null(mkdtemp(dir));
    char hdr[600];
    snprintf(hdr, sizeof hdr, "%s/actuator_params.h", dir);
    vc_app_firmware_opts fo;
    memset(&fo, 0, sizeof fo);
    vc_ctl_opts_default(&fo.co);
    fo.out = hdr;
    vc_app_firmware_result r;
    vc_error err;
    vc_error_clear(&err);
    if (vc_app_firmware(&df->d, "round_vca.ini", &fo, &r, &err) != VC_OK)
        fail_msg("firmware: %s", err.msg);
    vc_fem_round_out o;
    double z; /* the coil at rest, from the field's centre */
    assert_int_equal(vc_device_field_position(&df->d, 0.0, &z, &err), VC_OK);
    assert_int_equal(vc_fem_round_solve(&df->d, z, 1, 0.0, &o, &err), VC_OK);
    vc_actuator_round w;
    assert_int_equal(vc_actuator_round_eval(&df->d, df->d.round.coil_depth_m,
                                            df->d.round.coil_height_m, 0, &w, NULL, NULL, &err),
                     VC_OK);
    assert_int_equal(r.ctl.kf_N_per_A.source, VC_DEVICE_FEM);
    assert_int_equal(r.ctl.l_H.source, VC_DEVICE_FEM);
    assert_true(r.fw.kf_N_per_A == o.Kf_N_per_A && r.fw.l_H == o.L_incremental_H);
    assert_true(r.fw.r_ohm == w.R_ohm && r.fw.mass_kg == w.mass_kg);
    struct stat sb;
    assert_int_equal(stat(hdr, &sb), 0);
    df->d.plant.kf_N_per_A = 5.5;
    df->d.plant.l_H = 2e-3;
    assert_int_equal(vc_app_firmware(&df->d, "round_vca.ini", &fo, &r, &err), VC_OK);
    assert_true(r.fw.kf_N_per_A == o.Kf_N_per_A && r.fw.l_H == o.L_incremental_H);
    df->d.control.kf_N_per_A = 5.5;
    df->d.control.l_H = 2e-3;
    df->d.control.r_ohm = 6.0;
    assert_int_equal(vc_app_firmware(&df->d, "round_vca.ini", &fo, &r, &err), VC_OK);
    assert_int_equal(r.ctl.l_H.source, VC_DEVICE_GIVEN);
    assert_true(r.fw.kf_N_per_A == 5.5 && r.fw.l_H == 2e-3 && r.fw.r_ohm == 6.0);
    assert_int_equal(r.ctl.kf_N_per_A.source, VC_DEVICE_GIVEN);
    vc_design_free(&df);
    assert_int_equal(vc_test_rmtree(dir), 0);
}

/* report.html names every figure, the header and the transient's plot */
static void check_report(const char *out)
{
    vc_error err;
    vc_error_clear(&err);
    char *html = NULL;
    char path[700];
    snprintf(path, sizeof path, "%s/report.html", out);
    size_t len = 0;
    assert_int_equal(vc_file_read_all(path, &html, &len, &err), VC_OK);
    assert_non_null(strstr(html, "fem_field.png"));
    assert_non_null(strstr(html, "fem_stroke.png"));
    assert_non_null(strstr(html, "fem_current.png"));
    assert_non_null(strstr(html, "actuator_params.h"));
    assert_null(strstr(html, "firmware parameter header: "));
    assert_non_null(strstr(html, "transient_soft_force.png"));
    /* the verdict first: the checks with their margins, the header's constants, X_Bl */
    const char *v = strstr(html, "<h2>Verdict: "), *fem = strstr(html, "<h2>Axisymmetric FEM");
    assert_non_null(v);
    assert_non_null(fem);
    assert_true(v < fem);
    const char *m = strstr(v, "<th>margin</th>"), *x = strstr(v, "X_Bl (Bl at 82 % of rest): ");
    assert_true(m && m < fem && x && x < fem);
    /* the sections in the stages' order, each named by its engine's part (app_run.h) */
    const char *d = strstr(v, "The details follow: the presizing, the axisymmetric FEM and the "
                              "transient check.");
    const char *pre = strstr(html, "<h2>Presizing</h2>");
    assert_true(d && d < fem && pre && d < pre && pre < fem);
    assert_non_null(strstr(v, "Verified as given (run does not size a round design)"));
    free(html);
}

/* results.json: the round document with the planar key names */
static void check_results(const char *out, const vc_app_run_round *rr)
{
    vc_error err;
    vc_error_clear(&err);
    char path[700];
    size_t len = 0;
    char *js = NULL;
    snprintf(path, sizeof path, "%s/results.json", out);
    assert_int_equal(vc_file_read_all(path, &js, &len, &err), VC_OK);
    cJSON *root = cJSON_Parse(js);
    assert_non_null(root);
    assert_string_equal(cJSON_GetObjectItem(root, "kind")->valuestring, "round");
    const cJSON *fem = cJSON_GetObjectItem(root, "fem");
    assert_true(fabs(vc_test_json_num(fem, "Kf_N_per_A") / rr->fem.out.Kf_N_per_A - 1) < 1e-9);
    assert_true(vc_test_json_num(fem, "L_H") > 0);
    assert_int_equal(cJSON_GetArraySize(cJSON_GetObjectItem(root, "skipped")), 2);
    const cJSON *jp = cJSON_GetObjectItem(root, "presizing");
    assert_true(fabs(vc_test_json_num(jp, "Kf_N_per_A") / rr->circuit.Bl_N_per_A - 1) < 1e-9);
    const cJSON *jf = cJSON_GetObjectItem(root, "firmware");
    assert_true(fabs(vc_test_json_num(jf, "Kf_N_per_A") / rr->fem.out.Kf_N_per_A - 1) < 1e-9);
    assert_int_equal(cJSON_GetArraySize(cJSON_GetObjectItem(root, "transient")), 2);
    cJSON_Delete(root);
    free(js);
}

static void test_round_run(void **state)
{
    (void)state;
    vc_design_file *df = load();
    char dir[] = "/tmp/vctest_round_run_XXXXXX";
    assert_non_null(mkdtemp(dir));
    char out[600];
    snprintf(out, sizeof out, "%s/run", dir);
    vc_app_run_opts o = {"data/designs/round_vca.ini", out, NULL, NULL, NULL, 0, 0};
    vc_app_run_result *r = calloc(1, sizeof *r);
    vc_error err;
    vc_error_clear(&err);
    if (vc_app_run(df, &o, r, &err) != VC_OK)
        fail_msg("run: %s", err.msg);
    assert_non_null(r->round);
    /* the presizing and FEM stages ran the parts of round's engines (vc_device_engines):
     * the disc circuit and the axisymmetric FEM */
    assert_ptr_equal(r->presizing, &vc_app_run_disc_presizing);
    assert_ptr_equal(r->fem_part, &vc_app_run_axisymmetric_fem);
    const char *files[] = {"design.ini",      "results.json",    "report.html",
                           "fem_field.png",   "fem_stroke.png",  "fem_current.png",
                           "fem_stroke.csv",  "fem_current.csv"};
    for (size_t k = 0; k < sizeof files / sizeof *files; k++)
        if (!exists(out, files[k]))
            fail_msg("run wrote no %s", files[k]);
    check_report(out);
    const vc_app_run_round *rr = r->round;
    const vc_device_round_stroke_result *s = &rr->stroke;
    const vc_device_current_result *c = &rr->cur;
    /* the one stage table skipped what the device layer's table refuses for round:
     * the analytic model and the haptic loop, each with the table's reason */
    assert_int_equal(r->n_skipped, 2);
    assert_non_null(strstr(r->skipped[0], "analytic model: "));
    assert_non_null(strstr(r->skipped[1], "haptic loop"));
    assert_non_null(r->dev);
    assert_string_equal(vc_device_kind(r->dev), "round");
    /* the presizing stage: the disc circuit's Bl near the FEM's, the winding's turns the FEM's */
    assert_true(rr->have_circuit);
    assert_true(fabs(rr->circuit.Bl_N_per_A / rr->fem.out.Kf_N_per_A - 1) < 0.10);
    assert_true(rr->winding.N == rr->fem.out.turns);
    /* the firmware header: the transient's plant (the FEM's Bl and Le at rest, the
     * winding's R and mass) and the stroke's Bl(x); it compiles with the loop's sources
     * alone (-Werror) and reads back the same doubles */
    const vc_fw_params *fw = &r->fw.fw;
    assert_true(fw->kf_N_per_A == rr->fem.out.Kf_N_per_A && fw->l_H == rr->fem.out.L_incremental_H);
    assert_true(fw->r_ohm == r->prof[0].tran.pl.r_ref_ohm && fw->mass_kg == r->prof[0].tran.pl.mass_kg);
    assert_true(fw->kfx_n > 0);
    header_compiles(dir, out, fw);
    /* the transient check ran on every profile, on the round plant: the FEM's Bl and
     * Le, the winding's R and mass (the same numbers the plant reports) */
    assert_int_equal(r->n_profiles, 2);
    /* round_vca is sized for the key: every profile passes every check (the run exits 0) */
    assert_int_equal(r->checks_failed, 0);
    for (int k = 0; k < r->n_profiles; k++)
        assert_true(r->prof[k].tran.r->pass);
    for (int k = 0; k < r->n_profiles; k++) {
        assert_non_null(r->prof[k].tran.r);
        assert_true(r->prof[k].tran.pl.kf_N_per_A == rr->fem.out.Kf_N_per_A);
        assert_true(r->prof[k].tran.pl.l_H == rr->fem.out.L_incremental_H);
        assert_true(r->prof[k].tran.pl.turns == rr->fem.out.turns);
        char f[400];
        snprintf(f, sizeof f, "transient_%s_force.png", r->prof[k].tran_name);
        assert_true(exists(out, f));
    }
    assert_true(fabs(s->x_m[s->i0]) < 1e-12);
    /* the stroke's sliding mesh (its cuts refine the clearances) against the single
     * solve's: their discretisations differ by up to 0.25 % (docs/fem.md "Stroke sweeps") */
    assert_true(fabs(s->Bl_N_per_A[s->i0] / rr->fem.out.Kf_N_per_A - 1) < 2.5e-3);
    int n = c->n;
    assert_int_equal(n % 2, 1);
    double imax = c->i_A[n - 1];
    assert_true(imax > 0 && fabs(c->i_A[0] + imax) < 1e-12 && s->i_A[s->i0] == imax);
    double odd = 0.5 * (c->F_N[n - 1] - c->F_N[0]) / imax;
    double even = 0.5 * (c->F_N[n - 1] + c->F_N[0]);
    printf("# round run: Bl %.4f N/A, F(i) odd part / i %.4f N/A (%.3f %%), even part %.4f N vs "
           "(1/2) i^2 dLe/dx %.4f N (%.2f %%) at %.3g A\n",
           c->Bl0_N_per_A, odd, 100 * (odd / c->Bl0_N_per_A - 1), even, s->F_rel_N[s->i0],
           100 * (even / s->F_rel_N[s->i0] - 1), imax);
    assert_true(fabs(odd / c->Bl0_N_per_A - 1) < 5e-3);
    assert_true(even < 0 && fabs(even / s->F_rel_N[s->i0] - 1) < 0.05);
    double worst = 0.0;
    for (int i = 0; i < s->n; i++)
        worst = fmax(worst, fabs(s->F_stress_N[i] / s->F_N[i] - 1));
    printf("# round run: Lorentz vs stress at %.3g A, worst over the stroke %.3f %%\n", imax,
           100 * worst);
    assert_true(worst < 0.01);
    check_results(out, rr);
    vc_app_run_free(r);
    free(r);
    vc_design_free(&df);
    assert_int_equal(vc_test_rmtree(dir), 0);
}

/* fit, then transient and firmware, on a round design unchanged (issue 16): `fit dynamic
 * --update` writes R, L and Kf into a copy of round_vca.ini, and the transient's plant
 * and the header take exactly the fitted values (the same commands as for a flat key). */
static void test_round_fit_update(void **state)
{
    (void)state;
    char dir[] = "/tmp/vc_rfit_XXXXXX", cmd[1200], design[600], fitted[600];
    assert_non_null(mkdtemp(dir));
    snprintf(design, sizeof design, "%s/r.ini", dir);
    snprintf(fitted, sizeof fitted, "%s/r.fitted.ini", dir);
    char *out = NULL, *er = NULL;
    snprintf(cmd, sizeof cmd, "cp data/designs/round_vca.ini '%s'", design);
    assert_int_equal(vc_test_run(cmd, &out, &er), 0);
    free(out);
    free(er);
    snprintf(cmd, sizeof cmd, "fit dynamic data/bench/dynamic.csv --update '%s' --json", design);
    assert_int_equal(vc_test_vcoil_run(cmd, &out, &er), 0);
    cJSON *jf = cJSON_Parse(out);
    assert_non_null(jf);
    free(out);
    free(er);
    snprintf(cmd, sizeof cmd, "transient '%s' --profile soft --json", fitted);
    int rc = vc_test_vcoil_run(cmd, &out, &er);
    assert_true(rc == 0 || rc == 4);
    cJSON *jt = cJSON_Parse(out);
    assert_non_null(jt);
    const cJSON *pl = cJSON_GetObjectItem(jt, "plant");
    free(out);
    free(er);
    snprintf(cmd, sizeof cmd, "firmware '%s' -o '%s/p.h' --json", fitted, dir);
    assert_int_equal(vc_test_vcoil_run(cmd, &out, &er), 0);
    cJSON *jw = cJSON_Parse(out);
    assert_non_null(jw);
    static const char *const tk[3] = {"R_ohm", "L_H", "Kf_N_per_A"};
    for (int k = 0; k < 3; k++) {
        double fit_v = vc_test_json_num(jf, tk[k]);
        print_message("round fit %s: %.6g, transient plant %.6g, header %.6g\n", tk[k], fit_v,
                      vc_test_json_num(pl, tk[k]), vc_test_json_num(jw, tk[k]));
        /* the fitted file keeps 6 significant digits */
        assert_true(fabs(vc_test_json_num(pl, tk[k]) / fit_v - 1) < 1e-5);
        assert_true(vc_test_json_num(jw, tk[k]) == vc_test_json_num(pl, tk[k]));
    }
    assert_string_equal(cJSON_GetObjectItem(pl, "L_source")->valuestring, "plant.l");
    cJSON_Delete(jf);
    cJSON_Delete(jt);
    cJSON_Delete(jw);
    free(out);
    free(er);
    assert_int_equal(vc_test_rmtree(dir), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_round_map_flux),
        cmocka_unit_test(test_round_firmware),
        cmocka_unit_test(test_round_run),
        cmocka_unit_test(test_round_fit_update),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
