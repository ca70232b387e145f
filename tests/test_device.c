/* test_device.c - the device layer (src/device, docs/architecture.md "Device layer"):
 * one plant from the design to the firmware.
 *
 * - The model of each kind is the engines' numbers, bit for bit: the flat device's Kf
 *   and L are the planar FEM's (vc_app_fem at the design current: Kf_N_per_A and the
 *   incremental L with the end turns), R and the mass the analytic model's; the round
 *   device's Bl and Le are vc_fem_round_solve's, R and the mass the winding's. Without
 *   the FEM the flat device is eq. 7 and the ideal-iron L, and says so.
 * - Provenance: a [plant] value is "design", and "measured" with the fit's record and
 *   date when its comment is the one `fit --update` writes.
 * - A caller's FEM solve of the device's inputs (`vcoil run`'s FEM stage) is taken over,
 *   not solved again (a doctored copy of it comes back as the model).
 * - The FEM handle: a re-solve at rest on the kept mesh gives the model's Kf; the
 *   reluctance force (1/2) i^2 dL/dx by virtual work agrees with the even part of the
 *   coupled Lorentz force (F(i) + F(-i)) / 2, two independent routes (3 %, L being the
 *   frozen one).
 * - Every stage uses the same numbers: for grand_key and round_vca, `vcoil fem`, the
 *   standalone `transient` (plant and controller), `firmware` (the header) and
 *   `haptic` (plant and controller; refused for round) give the same Kf and L, to 1e-12.
 * - `vcoil study` at the nominal point: the Bl, L, R and mass of `vcoil fem` and `vcoil
 *   model`, with and without [plant] keys (round_vca, grand_key), to 1e-6.
 * - `vcoil run` on a fitted design verifies the built coil (the measured R, Kf and L in
 *   the checks and the header); --resize drops them and says so.
 * - The refusal table names the kind and the reason (exit 2). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cjson/cJSON.h>
#include <gsl/gsl_errno.h>

#include "app/app.h"
#include "core/fileio.h"
#include "device/device.h"
#include "testutil.h"

#define FLAT "data/designs/grand_key.ini"
#define ROUND "data/designs/round_vca.ini"

static vc_design_file *load(const char *path)
{
    vc_design_file *df = NULL;
    vc_error err;
    vc_error_clear(&err);
    if (vc_design_load(path, NULL, 0, &df, &err) != VC_OK)
        fail_msg("%s: %s", path, err.msg);
    return df;
}

static vc_device *device(const vc_design *d, int fem)
{
    vc_device_opts o;
    vc_device_opts_default(&o);
    o.fem = fem;
    vc_device *dev = NULL;
    vc_error err;
    vc_error_clear(&err);
    if (vc_device_new(d, &o, &dev, &err) != VC_OK)
        fail_msg("device: %s", err.msg);
    return dev;
}

static void test_flat_model(void **state)
{
    (void)state;
    vc_design_file *df = load(FLAT);
    vc_device *dev = device(&df->d, 1);
    const vc_device_plant *m = vc_device_model(dev);
    vc_app_fem_opts fo;
    vc_app_fem_opts_default(&fo);
    fo.current_design = 1;
    vc_app_fem_result *fr = malloc(sizeof *fr);
    assert_non_null(fr);
    vc_error err;
    assert_int_equal(vc_app_fem(&df->d, &fo, fr, &err), VC_OK);
    assert_string_equal(vc_device_kind(dev), "flat");
    assert_true(m->kf_N_per_A.value == vc_fem_kf_along_key(&fr->out)); /* with the end effect */
    assert_true(m->l_H.value == fr->out.L_incremental_total_H);
    assert_true(m->r_ohm.value == fr->a.R_ohm && m->mass_kg.value == fr->a.mass_kg);
    assert_int_equal(m->kf_N_per_A.source, VC_DEVICE_FEM);
    assert_int_equal(m->l_H.source, VC_DEVICE_FEM);
    assert_int_equal(m->r_ohm.source, VC_DEVICE_ANALYTIC);
    /* the FEM handle: the rest position again, on the kept mesh */
    vc_device_point p;
    assert_int_equal(vc_device_solve(dev, 0, 1, 0, &p, &err), VC_OK);
    assert_true(vc_test_reldiff(p.kf_N_per_A, m->kf_N_per_A.value) < 1e-9);
    assert_true(vc_test_reldiff(p.l_H, m->l_H.value) < 1e-9);
    /* without the FEM: eq. 7 and the ideal-iron L, labelled analytic */
    vc_device *an = device(&df->d, 0);
    const vc_device_plant *a = vc_device_model(an);
    assert_true(a->kf_N_per_A.value == fr->a.Kf_N_per_A && a->l_H.value == fr->a.L_H);
    assert_int_equal(a->kf_N_per_A.source, VC_DEVICE_ANALYTIC);
    assert_non_null(strstr(a->kf_N_per_A.note, "no FEM ran"));
    double kfa, la;
    vc_device_analytic(dev, &kfa, &la);
    assert_true(kfa == fr->a.Kf_N_per_A && la == fr->a.L_H);
    print_message("# grand_key: FEM Kf %.6g N/A, L %.6g mH; analytic Kf %.6g N/A, L %.6g mH\n",
                  m->kf_N_per_A.value, m->l_H.value * 1e3, kfa, la * 1e3);
    /* the magnets' reverse field through the device (the demagnetisation check) is the
     * half model's at that current, as `vcoil fem --symmetry half --current 1` solves it,
     * from a device built without the FEM */
    vc_device_magnets mg;
    assert_int_equal(vc_device_magnet_reverse(an, 1.0, &mg, &err), VC_OK);
    vc_app_fem_opts fh;
    vc_app_fem_opts_default(&fh);
    fh.symmetry = (int)VC_SYM_HALF;
    fh.current_A = 1.0;
    assert_int_equal(vc_app_fem(&df->d, &fh, fr, &err), VC_OK);
    assert_true(mg.H_far_reverse_A_per_m == fr->out.H_magnet_far_reverse_A_per_m);
    assert_true(mg.H_reverse_A_per_m == fr->out.H_magnet_reverse_A_per_m);
    assert_true(mg.xy_m[0] == fr->out.H_magnet_far_reverse_xy_m[0] &&
                mg.xy_m[1] == fr->out.H_magnet_far_reverse_xy_m[1]);
    assert_true(mg.H_far_reverse_A_per_m > 0 && mg.H_reverse_A_per_m >= mg.H_far_reverse_A_per_m);
    vc_device_free(&an);
    vc_device_free(&dev);
    /* a caller's solve of the same inputs (vcoil run's FEM stage) is taken, not solved
     * again: a doctored copy of its result comes back as the model, and the actuator
     * taken over re-solves the rest position to the true values */
    fo.keep_act = 1;
    assert_int_equal(vc_app_fem(&df->d, &fo, fr, &err), VC_OK);
    assert_non_null(fr->act);
    vc_fem_actuator_out doctored = fr->out;
    doctored.Kf_end_N_per_A *= 1.01;
    doctored.Kf_N_per_A *= 1.01;
    doctored.L_incremental_total_H *= 1.01;
    vc_device_opts o;
    vc_device_opts_default(&o);
    o.fem_out = &doctored;
    o.fem_act = &fr->act;
    vc_device *took = NULL;
    assert_int_equal(vc_device_new(&df->d, &o, &took, &err), VC_OK);
    assert_null(fr->act);
    const vc_device_plant *t = vc_device_model(took);
    assert_true(t->kf_N_per_A.value == vc_fem_kf_along_key(&doctored));
    assert_true(t->l_H.value == doctored.L_incremental_total_H);
    assert_int_equal(vc_device_solve(took, 0, 1, 0, &p, &err), VC_OK);
    assert_true(vc_test_reldiff(p.kf_N_per_A, vc_fem_kf_along_key(&fr->out)) < 1e-9);
    assert_true(vc_test_reldiff(p.l_H, fr->out.L_incremental_total_H) < 1e-9);
    vc_device_free(&took);
    free(fr);
    vc_design_free(&df);
}

static void test_round_model_and_reluctance(void **state)
{
    (void)state;
    /* six in-process round solves: minutes under valgrind (VC_TEST_LIGHT, tests/run.sh);
     * `make asan` runs them */
    if (getenv("VC_TEST_LIGHT")) {
        print_message("skipped under valgrind (VC_TEST_LIGHT)\n");
        return;
    }
    vc_design_file *df = load(ROUND);
    const vc_design *d = &df->d;
    vc_device *dev = device(d, 1);
    const vc_device_plant *m = vc_device_model(dev);
    vc_fem_round_out o;
    vc_error err;
    double z; /* rest, from the field's centre (the travel centred) */
    assert_int_equal(vc_device_field_position(d, 0.0, &z, &err), VC_OK);
    assert_int_equal(vc_fem_round_solve(d, z, 1, 0.0, &o, &err), VC_OK);
    vc_actuator_round w;
    assert_int_equal(vc_actuator_round_eval(d, d->round.coil_depth_m, d->round.coil_height_m, 0, &w,
                                            NULL, NULL, &err),
                     VC_OK);
    assert_string_equal(vc_device_kind(dev), "round");
    assert_true(m->kf_N_per_A.value == o.Kf_N_per_A && m->l_H.value == o.L_incremental_H);
    assert_true(m->r_ohm.value == w.R_ohm && m->mass_kg.value == w.mass_kg);
    /* the reluctance force two ways at 2 A, the coil at rest */
    const double i = 2.0;
    vc_device_point pp, pn;
    assert_int_equal(vc_device_solve(dev, 0, 0, i, &pp, &err), VC_OK);
    assert_int_equal(vc_device_solve(dev, 0, 0, -i, &pn, &err), VC_OK);
    double even = 0.5 * (pp.force_N + pn.force_N), rel = 0;
    assert_int_equal(vc_device_reluctance(dev, 0, i, 0.25e-3, &rel, &err), VC_OK);
    print_message("# round_vca: Bl %.6g N/A, Le %.6g mH; reluctance at 2 A %.5g N (virtual work), "
                  "%.5g N (even part of the Lorentz force)\n",
                  m->kf_N_per_A.value, m->l_H.value * 1e3, rel, even);
    assert_true(fabs(even) > 1e-3);
    assert_true(fabs(rel / even - 1) < 0.03);
    /* without the FEM the round kind has no L, and says so */
    vc_device *an = device(d, 0);
    assert_true(isnan(vc_device_model(an)->l_H.value));
    vc_fw_params *fw = malloc(sizeof *fw);
    assert_non_null(fw);
    vc_tran_params pl;
    vc_ctl_opts co;
    vc_ctl_opts_default(&co);
    assert_int_equal(vc_ctl_from_device(an, &co, fw, &pl, &err), VC_ERR_INPUT);
    assert_non_null(strstr(err.msg, "round"));
    free(fw);
    vc_device_free(&an);
    vc_device_free(&dev);
    vc_design_free(&df);
}

/* [plant] values given in a file: "design", or "measured" with the record's comment. */
static void test_provenance(void **state)
{
    (void)state;
    char dir[] = "/tmp/vctest_device_XXXXXX", path[300];
    assert_non_null(mkdtemp(dir));
    snprintf(path, sizeof path, "%s/d.ini", dir);
    char *text = NULL;
    vc_error err;
    assert_int_equal(vc_file_read_all(FLAT, &text, NULL, &err), VC_OK);
    FILE *fp = fopen(path, "w");
    assert_non_null(fp);
    /* the files the design names stay found: the shipped data is by bare name */
    fprintf(fp, "%s\n[plant]\nkf = 33 N/A ; vcoil fit kf bench/kf.csv 2026-12-01T10:00:00Z: "
                "95 %% interval [32.9, 33.1] N/A\nl = 4 mH\n",
            text);
    fclose(fp);
    free(text);
    vc_design_file *df = NULL;
    assert_int_equal(vc_design_load(path, NULL, 0, &df, &err), VC_OK);
    vc_device_opts o;
    vc_device_opts_default(&o);
    o.fem = 0;
    o.design_path = path;
    vc_device *dev = NULL;
    assert_int_equal(vc_device_new(&df->d, &o, &dev, &err), VC_OK);
    const vc_device_plant *p = vc_device_plant_of(dev), *c = vc_device_control(dev);
    assert_true(p->kf_N_per_A.value == 33 && p->kf_N_per_A.source == VC_DEVICE_MEASURED);
    assert_non_null(strstr(p->kf_N_per_A.note, "2026-12-01T10:00:00Z"));
    assert_true(p->l_H.value == 4e-3 && p->l_H.source == VC_DEVICE_GIVEN);
    /* the controller keeps the model where [control] is auto */
    assert_int_equal(c->kf_N_per_A.source, VC_DEVICE_ANALYTIC);
    vc_device_free(&dev);
    vc_design_free(&df);
    assert_int_equal(vc_test_rmtree(dir), 0);
}

static cJSON *json_of(const char *args)
{
    char *out = NULL, *err = NULL;
    int rc = vc_test_vcoil_run(args, &out, &err);
    if (rc != 0 && rc != 4)
        fail_msg("vcoil %s: exit %d: %s", args, rc, err ? err : "");
    cJSON *j = cJSON_Parse(out);
    if (!j)
        fail_msg("vcoil %s: not JSON", args);
    free(out);
    free(err);
    return j;
}

static double num(const cJSON *j, const char *obj, const char *key)
{
    return vc_test_json_num(obj ? cJSON_GetObjectItem(j, obj) : j, key);
}

/* fem, transient (plant and controller), firmware (the header), haptic: one Kf, one L. */
static void same_plant(const char *design, int haptic)
{
    char cmd[600], hdr[300], dir[] = "/tmp/vctest_device_XXXXXX";
    assert_non_null(mkdtemp(dir));
    snprintf(cmd, sizeof cmd, "fem %s --current design --json", design); /* the plant's point */
    cJSON *f = json_of(cmd);
    int round = cJSON_GetObjectItem(f, "kind") != NULL;
    double kf = num(f, NULL, "Kf_N_per_A"), L = num(f, NULL, round ? "L_incremental_H" : "L_incremental_total_H");
    cJSON_Delete(f);
    snprintf(cmd, sizeof cmd, "transient %s --profile soft --json", design);
    cJSON *t = json_of(cmd);
    snprintf(hdr, sizeof hdr, "%s/p.h", dir);
    snprintf(cmd, sizeof cmd, "firmware %s -o %s --json", design, hdr);
    cJSON *w = json_of(cmd);
    const double got[6] = {num(t, "plant", "Kf_N_per_A"), num(t, "controller", "Kf_N_per_A"),
                           num(w, NULL, "Kf_N_per_A"), num(t, "plant", "L_H"),
                           num(t, "controller", "L_H"), num(w, NULL, "L_H")};
    print_message("# %s: fem Kf %.9g N/A L %.9g mH; transient plant %.9g / %.9g, controller "
                  "%.9g / %.9g, header %.9g / %.9g\n",
                  design, kf, L * 1e3, got[0], got[3] * 1e3, got[1], got[4] * 1e3, got[2],
                  got[5] * 1e3);
    for (int k = 0; k < 3; k++) {
        assert_true(vc_test_reldiff(got[k], kf) < 1e-12);
        assert_true(vc_test_reldiff(got[3 + k], L) < 1e-12);
    }
    assert_string_equal(cJSON_GetObjectItem(cJSON_GetObjectItem(t, "controller"), "L_source")->valuestring,
                        "fem");
    cJSON_Delete(t);
    cJSON_Delete(w);
    if (haptic) {
        snprintf(cmd, sizeof cmd, "haptic %s --drive press --json", design);
        cJSON *h = json_of(cmd);
        assert_true(vc_test_reldiff(num(h, "plant", "Kf_N_per_A"), kf) < 1e-12);
        assert_true(vc_test_reldiff(num(h, "controller", "Kf_N_per_A"), kf) < 1e-12);
        assert_true(vc_test_reldiff(num(h, "plant", "L_H"), L) < 1e-12);
        assert_true(vc_test_reldiff(num(h, "controller", "L_H"), L) < 1e-12);
        cJSON_Delete(h);
    }
    assert_int_equal(vc_test_rmtree(dir), 0);
}

static void test_same_plant_flat(void **state)
{
    (void)state;
    same_plant(FLAT, 1);
}

static void test_same_plant_round(void **state)
{
    (void)state;
    same_plant(ROUND, 0);
}

/* The study's row at the nominal point (a one-point grid at the design's own coil
 * temperature) has the Bl, L, R and mass `vcoil fem` and `vcoil model` give, with and
 * without [plant] keys (they are the simulated actuator's, not the key's model). */
static void study_nominal(const char *design, const char *extra)
{
    char dir[] = "/tmp/vctest_device_XXXXXX", cmd[1200], csv[400];
    assert_non_null(mkdtemp(dir));
    /* the flat coil at the field's centre: the study's Bl is the magnets' at 0 A, the
     * plant's the design current's, the same only where the quarter model superposes the
     * coil (off the centre the half model's coupled solve differs by ~4e-4: docs/fem.md,
     * "Rest position") */
    const char *at = strcmp(design, FLAT) == 0 ? "--set coil.temperature=20degC --set coil.rest_offset=0"
                                               : "--set coil.temperature=20degC";
    snprintf(cmd, sizeof cmd, "fem %s %s --current design --json", design, at);
    cJSON *f = json_of(cmd);
    int round = cJSON_GetObjectItem(f, "kind") != NULL;
    double kf = num(f, NULL, "Kf_N_per_A"), L = num(f, NULL, round ? "L_incremental_H" : "L_incremental_total_H");
    cJSON_Delete(f);
    snprintf(cmd, sizeof cmd, "model %s %s --json", design, at);
    cJSON *m = json_of(cmd);
    double R = num(m, NULL, "R_ohm"), mass = num(m, NULL, "mass_kg");
    cJSON_Delete(m);
    snprintf(cmd, sizeof cmd, "study %s %s %s --grid coil.temperature=20degC:20degC:1 -o %s/s --json",
             design, at, extra, dir);
    cJSON_Delete(json_of(cmd));
    snprintf(csv, sizeof csv, "%s/s/study.csv", dir);
    char *text = NULL;
    vc_error err;
    assert_int_equal(vc_file_read_all(csv, &text, NULL, &err), VC_OK);
    /* "# meta", the header, one row: point, coil.temperature, B_gap, Kf, Kf_end, L, R, mass */
    char *row = strchr(strchr(text, '\n') + 1, '\n') + 1;
    double v[8];
    char *p = row;
    for (int k = 0; k < 8; k++) {
        v[k] = strtod(p, &p);
        p++;
    }
    print_message("# study %s %s: Bl %.9g (fem %.9g), L %.9g (fem %.9g), R %.9g (model %.9g), "
                  "mass %.9g (model %.9g)\n",
                  design, extra, v[3], kf, v[5], L, v[6], R, v[7], mass);
    assert_true(vc_test_reldiff(v[3], kf) < 1e-6);
    /* L: the device's at the design current, the nominal point's own (the JSON's 15 digits) */
    assert_true(vc_test_reldiff(v[5], L) <= DBL_EPSILON);
    assert_true(vc_test_reldiff(v[6], R) < 1e-6);
    assert_true(vc_test_reldiff(v[7], mass) < 1e-6);
    free(text);
    assert_int_equal(vc_test_rmtree(dir), 0);
}

static void test_study_nominal(void **state)
{
    (void)state;
    study_nominal(ROUND, "");
    study_nominal(ROUND, "--set plant.kf=8N/A --set plant.l=3mH");
    study_nominal(FLAT, "");
    study_nominal(FLAT, "--set plant.kf=30N/A --set plant.l=5mH");
}

/* The #define NAME value of a header. */
static double header_value(const char *path, const char *name)
{
    char *text = NULL, def[96];
    vc_error err;
    assert_int_equal(vc_file_read_all(path, &text, NULL, &err), VC_OK);
    snprintf(def, sizeof def, "#define %s ", name);
    const char *at = strstr(text, def);
    assert_non_null(at);
    double v = strtod(at + strlen(def), NULL);
    free(text);
    return v;
}

/* fit kf, r and dynamic --update on design (written beside it as *.fitted.ini): the
 * dynamic fit's Kf and L (the last written), and each measured value's model beside it is
 * the device's (the FEM's Kf and L, the numbers vcoil fem gives). */
static void fit_measured(const char *design, double *kf_m, double *l_m)
{
    char cmd[1400];
    static const char *const fits[3][2] = {
        {"kf", "data/bench/kf.csv"}, {"r", "data/bench/r.csv"}, {"dynamic", "data/bench/dynamic.csv"}};
    cJSON *fd = NULL;
    for (int k = 0; k < 3; k++) {
        snprintf(cmd, sizeof cmd, "fit %s %s --update %s --json", fits[k][0], fits[k][1], design);
        cJSON_Delete(fd);
        fd = json_of(cmd);
    }
    /* the dynamic fit's R, L, Kf are the last written */
    *kf_m = vc_test_json_num(fd, "Kf_N_per_A");
    *l_m = vc_test_json_num(fd, "L_H");
    /* fit --update sets each measured value beside the device's model value: Kf and L
     * the FEM's (the numbers vcoil fem gives) */
    cJSON *ff = json_of("fem " FLAT " --current design --json");
    double kf_fem0 = num(ff, NULL, "Kf_N_per_A"), l_fem0 = num(ff, NULL, "L_incremental_total_H");
    cJSON_Delete(ff);
    const cJSON *me;
    int seen = 0;
    cJSON_ArrayForEach(me, cJSON_GetObjectItem(fd, "model"))
    {
        const char *key = cJSON_GetObjectItem(me, "key")->valuestring;
        double mv = vc_test_json_num(me, "model");
        if (strcmp(key, "plant.kf") == 0 || strcmp(key, "plant.l") == 0) {
            assert_string_equal(cJSON_GetObjectItem(me, "source")->valuestring, "fem");
            assert_true(vc_test_reldiff(mv, key[6] == 'k' ? kf_fem0 : l_fem0) < 1e-12);
            seen++;
        }
    }
    assert_int_equal(seen, 2);
    cJSON_Delete(fd);
}

/* run as built: no re-sizing, the plant's and the header's Kf and L the measured ones. */
static void check_as_built(const char *design, const char *dir, double kf_m, double l_m)
{
    char cmd[1400], path[600];
    snprintf(cmd, sizeof cmd, "run %s -o %s/built --set fem.size_scale=2 --json", design, dir);
    char *out = NULL, *err = NULL;
    int rc = vc_test_vcoil_run(cmd, &out, &err);
    assert_true(rc == 0 || rc == 4);
    cJSON *j = cJSON_Parse(out);
    assert_non_null(j);
    assert_non_null(strstr(err, "verifying the coil as built, no re-sizing"));
    const cJSON *m = cJSON_GetObjectItem(j, "measured");
    assert_true(cJSON_IsTrue(cJSON_GetObjectItem(m, "as_built")));
    assert_null(cJSON_GetObjectItem(j, "sized_design"));
    const cJSON *t = cJSON_GetArrayItem(cJSON_GetObjectItem(j, "transient"), 0);
    const cJSON *pl = cJSON_GetObjectItem(t, "plant"), *ct = cJSON_GetObjectItem(t, "controller");
    assert_true(vc_test_reldiff(vc_test_json_num(pl, "Kf_N_per_A"), kf_m) < 1e-5);
    assert_true(vc_test_reldiff(vc_test_json_num(pl, "L_H"), l_m) < 1e-5);
    assert_true(vc_test_json_num(pl, "N_turns") == 218);
    assert_string_equal(cJSON_GetObjectItem(pl, "Kf_source")->valuestring, "measured");
    snprintf(path, sizeof path, "%s/built/actuator_params.h", dir);
    double hkf = header_value(path, "VC_FW_KF_N_PER_A"), hl = header_value(path, "VC_FW_L_H");
    double hr = header_value(path, "VC_FW_R_OHM");
    print_message("# as built: measured Kf %.6g N/A, L %.6g mH; header %.6g N/A, %.6g mH, %.6g ohm\n",
                  kf_m, l_m * 1e3, hkf, hl * 1e3, hr);
    assert_true(hkf == vc_test_json_num(ct, "Kf_N_per_A") && hl == vc_test_json_num(ct, "L_H"));
    assert_true(hr == vc_test_json_num(ct, "R_ohm") && hr == vc_test_json_num(pl, "R_ohm"));
    assert_true(vc_test_reldiff(hkf, kf_m) < 1e-5 && vc_test_reldiff(hl, l_m) < 1e-5);
    cJSON_Delete(j);
    free(out);
    free(err);
    char *rep = NULL;
    vc_error e;
    snprintf(path, sizeof path, "%s/built/report.html", dir);
    assert_int_equal(vc_file_read_all(path, &rep, NULL, &e), VC_OK);
    assert_non_null(strstr(rep, "verified as built"));
    assert_non_null(strstr(rep, "The plant the checks used"));
    free(rep);
}

/* run --resize: the measured values dropped, the re-sized coil's FEM Kf in the header. */
static void check_resized(const char *design, const char *dir, double l_m)
{
    char cmd[1400], path[600], *out = NULL, *err = NULL, *rep = NULL;
    vc_error e;
    snprintf(cmd, sizeof cmd, "run %s -o %s/resized --resize --set fem.size_scale=2 --json", design, dir);
    int rc = vc_test_vcoil_run(cmd, &out, &err);
    assert_true(rc == 0 || rc == 4);
    cJSON *j = cJSON_Parse(out);
    assert_non_null(j);
    assert_non_null(strstr(err, "--resize: the measured values"));
    const cJSON *m = cJSON_GetObjectItem(j, "measured");
    assert_true(cJSON_IsTrue(cJSON_GetObjectItem(m, "dropped")));
    const cJSON *t = cJSON_GetArrayItem(cJSON_GetObjectItem(j, "transient"), 0);
    const cJSON *pl = cJSON_GetObjectItem(t, "plant");
    double kf_fem = vc_test_json_num(cJSON_GetObjectItem(j, "fem"), "Kf_N_per_A");
    assert_string_equal(cJSON_GetObjectItem(pl, "Kf_source")->valuestring, "fem");
    assert_true(vc_test_json_num(pl, "Kf_N_per_A") == kf_fem);
    assert_true(vc_test_json_num(pl, "N_turns") != 218);
    snprintf(path, sizeof path, "%s/resized/actuator_params.h", dir);
    /* the header's Kf (%.17g) is the FEM stage's solve, taken by the device (test_flat_model);
     * the JSON is cJSON's 15 digits when they read back within DBL_EPSILON */
    assert_true(vc_test_reldiff(header_value(path, "VC_FW_KF_N_PER_A"), kf_fem) <= DBL_EPSILON);
    assert_true(vc_test_reldiff(header_value(path, "VC_FW_L_H"), l_m) > 0.1);
    cJSON_Delete(j);
    free(out);
    free(err);
    snprintf(path, sizeof path, "%s/resized/report.html", dir);
    assert_int_equal(vc_file_read_all(path, &rep, NULL, &e), VC_OK);
    assert_non_null(strstr(rep, "dropped by --resize"));
    free(rep);
}

/* Measured values belong to the built coil: a design fitted by fit kf, r and dynamic
 * --update runs as built (218 turns, no re-sizing), the checks and the header use the
 * measured R, Kf and L, and the report says so; with --resize they are dropped, the
 * re-sized coil's own (FEM) values are used, and output, results.json and the report
 * say so. fem.size_scale 2 keeps the sizing quick (the numbers compared are exact). */
static void test_run_measured(void **state)
{
    (void)state;
    char dir[] = "/tmp/vctest_device_XXXXXX", cmd[1400], design[400];
    assert_non_null(mkdtemp(dir));
    snprintf(cmd, sizeof cmd, "cp " FLAT " %s/g.ini", dir);
    assert_int_equal(system(cmd), 0);
    snprintf(design, sizeof design, "%s/g.ini", dir);
    double kf_m, l_m;
    fit_measured(design, &kf_m, &l_m);
    snprintf(design, sizeof design, "%s/g.fitted.ini", dir);
    check_as_built(design, dir, kf_m, l_m);
    check_resized(design, dir, l_m);
    assert_int_equal(vc_test_rmtree(dir), 0);
}

/* One table: the kind and the reason, exit 2 from the command line. */
static void test_refusals(void **state)
{
    (void)state;
    vc_error err;
    assert_int_equal(vc_device_supports(VC_KIND_FLAT, "haptic", &err), VC_OK);
    assert_int_equal(vc_device_supports(VC_KIND_ROUND, "haptic", &err), VC_ERR_INPUT);
    assert_non_null(strstr(err.msg, "actuator.kind = round: haptic is not supported: "));
    assert_int_equal(vc_device_supports(99, "fem", &err), VC_ERR_INPUT);
    char *out = NULL, *e = NULL;
    assert_int_equal(vc_test_vcoil_run("haptic " ROUND, &out, &e), 2);
    assert_non_null(strstr(e, "actuator.kind = round: haptic is not supported"));
    free(out);
    free(e);
}

int main(void)
{
    gsl_set_error_handler_off();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_flat_model),       cmocka_unit_test(test_round_model_and_reluctance),
        cmocka_unit_test(test_provenance),       cmocka_unit_test(test_same_plant_flat),
        cmocka_unit_test(test_same_plant_round), cmocka_unit_test(test_study_nominal),
        cmocka_unit_test(test_run_measured),     cmocka_unit_test(test_refusals),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
