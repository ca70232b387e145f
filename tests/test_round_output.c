/* test_round_output.c - `vcoil fem` on a round design writes what it is asked for:
 * the field map as VTK and PNG (docs/round.md, "FEM"), never silently nothing. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "core/error.h"
#include "core/fileio.h"
#include "testutil.h"
#include <cjson/cJSON.h>

/* --vtk and --plot: the VTK holds the solve's mesh (its cell count is the JSON's
 * triangles, a second mesh would differ) with |B| per cell, and the PNG is a PNG. */
static void test_vtk_and_plot(void **state)
{
    (void)state;
    char dir[] = "/tmp/vctest_roundoutXXXXXX";
    assert_non_null(mkdtemp(dir));
    char args[1000], vtu[200], png[200], *out = NULL, *err = NULL;
    snprintf(vtu, sizeof vtu, "%s/f.vtu", dir);
    snprintf(png, sizeof png, "%s/f.png", dir);
    snprintf(args, sizeof args,
             "fem data/designs/round_msl.ini --current 3A --position 2mm --vtk %s --plot %s --json",
             vtu, png);
    assert_int_equal(vc_test_vcoil_run(args, &out, &err), 0);
    cJSON *j = cJSON_Parse(out);
    int tri = (int)vc_test_json_num(j, "triangles");
    cJSON_Delete(j);
    char *text = NULL;
    vc_error e;
    assert_int_equal(vc_file_read_all(vtu, &text, NULL, &e), VC_OK);
    char want[64];
    snprintf(want, sizeof want, "NumberOfCells=\"%d\"", tri);
    const char *cell = "<DataArray type=\"Float64\" Name=\"absB_T\"";
    printf("# round VTK: %s, |B| data arrays %s\n", want, strstr(text, cell) ? "present" : "missing");
    assert_non_null(strstr(text, want));
    assert_non_null(strstr(text, "<PointData Scalars=\"absB_T\""));
    assert_non_null(strstr(strstr(text, "<CellData"), cell));
    free(text);
    size_t len = 0;
    assert_int_equal(vc_file_read_all(png, &text, &len, &e), VC_OK);
    assert_true(len > 1000 && memcmp(text, "\x89PNG", 4) == 0);
    free(text);
    free(out);
    free(err);
    vc_test_rmtree(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_vtk_and_plot),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
