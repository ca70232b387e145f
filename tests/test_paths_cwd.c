/* test_paths_cwd.c - one path resolver (core/paths.h, docs/architecture.md "Data
 * files"): a path a design names resolves against the design's folder, a shipped name
 * through the data directory, never the working directory by accident.
 *
 * In memory: a design whose d->files entries are empty (built, not loaded) resolves
 * its iron, wire and study names as the load does (vc_design_data_file), whatever the
 * working directory. From another working directory: `vcoil fem` on a copy of
 * grand_key in a folder of its own, whose iron curve is a path beside it, gives the
 * same Kf (bit for bit: the same curve) as the shipped design, run from a folder that
 * holds no data/ - a resolution against the working directory would find no file. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cjson/cJSON.h>
#include <cmocka.h>

#include "app/app.h"
#include "core/design.h"
#include "core/fileio.h"
#include "core/paths.h"
#include "testutil.h"

/* Both resolvers from a working directory that is neither the design's nor the data's. */
static void test_in_memory(void **state)
{
    (void)state;
    char cwd[512], away[] = "/tmp/vc_cwd_XXXXXX", b[VC_PATH_MAX], want[VC_PATH_MAX + 64];
    assert_non_null(getcwd(cwd, sizeof cwd));
    assert_non_null(mkdtemp(away));
    vc_design_file *df = NULL;
    vc_error err;
    vc_error_clear(&err);
    assert_int_equal(vc_design_new(&df, &err), VC_OK);
    vc_design *d = &df->d;
    snprintf(d->files.dir, sizeof d->files.dir, "/designs/key");
    snprintf(d->files.data, sizeof d->files.data, "%s/data", cwd);
    assert_int_equal(chdir(away), 0);
    vc_status s1 = vc_design_data_file(d, "materials", "1010", ".csv", b, sizeof b, &err);
    snprintf(want, sizeof want, "%s/data/materials/1010.csv", cwd);
    int ok1 = s1 == VC_OK && strcmp(b, want) == 0;
    vc_status s2 = vc_design_data_file(d, "wires", "bh/my.csv", ".csv", b, sizeof b, &err);
    int ok2 = s2 == VC_OK && strcmp(b, "/designs/key/bh/my.csv") == 0;
    snprintf(d->study.tolerances, sizeof d->study.tolerances, "keyboard_tolerances");
    vc_status s3 = vc_study_tolerance_path(d, b, sizeof b, &err);
    snprintf(want, sizeof want, "%s/data/studies/keyboard_tolerances.ini", cwd);
    int ok3 = s3 == VC_OK && strcmp(b, want) == 0;
    snprintf(d->study.tolerances, sizeof d->study.tolerances, "tol/mine.ini");
    vc_status s4 = vc_study_tolerance_path(d, b, sizeof b, &err);
    int ok4 = s4 == VC_OK && strcmp(b, "/designs/key/tol/mine.ini") == 0;
    /* no data directory: the library's default (core/paths.h), spelled in one place */
    d->files.data[0] = '\0';
    vc_status s5 = vc_design_data_file(d, "materials", "1010", ".csv", b, sizeof b, &err);
    int ok5 = s5 == VC_OK && strcmp(b, VC_PATH_DATA_DEFAULT "/materials/1010.csv") == 0;
    assert_int_equal(chdir(cwd), 0);
    assert_int_equal(vc_test_rmtree(away), 0);
    vc_design_free(&df);
    assert_true(ok1);
    assert_true(ok2);
    assert_true(ok3);
    assert_true(ok4);
    assert_true(ok5);
}

static double fem_kf(const char *vcoil, const char *design)
{
    char *out = NULL, *er = NULL;
    char cmd[3 * VC_PATH_MAX];
    snprintf(cmd, sizeof cmd, "'%s' fem '%s' --json", vcoil, design);
    int rc = vc_test_run(cmd, &out, &er);
    if (rc != 0)
        fail_msg("vcoil fem %s: exit %d: %s", design, rc, er);
    cJSON *j = cJSON_Parse(out);
    assert_non_null(j);
    double kf = cJSON_GetObjectItem(j, "Kf_N_per_A")->valuedouble;
    cJSON_Delete(j);
    free(out);
    free(er);
    return kf;
}

/* vcoil fem from a folder without data/: the design's own iron curve beside it, the
 * shipped wire table and magnet grades through the data directory (beside the binary). */
static void test_cli_elsewhere(void **state)
{
    (void)state;
    char cwd[512], vcoil[VC_PATH_MAX], dir[] = "/tmp/vc_cwdA_XXXXXX", away[] = "/tmp/vc_cwdB_XXXXXX";
    assert_non_null(getcwd(cwd, sizeof cwd));
    const char *v = vc_test_vcoil(); /* the binary, found from here before leaving */
    snprintf(vcoil, sizeof vcoil, "%s%s%s", v[0] == '/' ? "" : cwd, v[0] == '/' ? "" : "/", v);
    assert_non_null(mkdtemp(dir));
    assert_non_null(mkdtemp(away));
    vc_error err;
    vc_error_clear(&err);
    char *text = NULL, *bh = NULL, p[VC_PATH_MAX + 64];
    assert_int_equal(vc_file_read_all("data/designs/grand_key.ini", &text, NULL, &err), VC_OK);
    assert_int_equal(vc_file_read_all("data/materials/1010.csv", &bh, NULL, &err), VC_OK);
    char *m = strstr(text, "material = 1010 ");
    assert_non_null(m);
    size_t len = strlen(text) + 64;
    char *mine = malloc(len);
    snprintf(mine, len, "%.*smaterial = bh/iron.csv%s", (int)(m - text), text, m + 15);
    snprintf(p, sizeof p, "%s/bh", dir);
    assert_int_equal(vc_mkdir_p(p, &err), VC_OK);
    snprintf(p, sizeof p, "%s/bh/iron.csv", dir);
    assert_int_equal(vc_file_write_all(p, bh, strlen(bh), &err), VC_OK);
    snprintf(p, sizeof p, "%s/design.ini", dir);
    assert_int_equal(vc_file_write_all(p, mine, strlen(mine), &err), VC_OK);
    char shipped[VC_PATH_MAX + 64];
    snprintf(shipped, sizeof shipped, "%s/data/designs/grand_key.ini", cwd);
    assert_int_equal(chdir(away), 0);
    double kf_mine = fem_kf(vcoil, p), kf_shipped = fem_kf(vcoil, shipped);
    assert_int_equal(chdir(cwd), 0);
    printf("# from %s: Kf %.9g N/A with the design's own curve, %.9g N/A shipped\n", away,
           kf_mine, kf_shipped);
    assert_true(kf_mine > 20 && kf_mine == kf_shipped);
    assert_int_equal(vc_test_rmtree(dir), 0);
    assert_int_equal(vc_test_rmtree(away), 0);
    free(text);
    free(bh);
    free(mine);
}

int main(void)
{
    const struct CMUnitTest t[] = {
        cmocka_unit_test(test_in_memory),
        cmocka_unit_test(test_cli_elsewhere),
    };
    return cmocka_run_group_tests(t, NULL, NULL);
}
