/* test_firmware_target.c - `vcoil firmware` shows the Cortex-M4F figures that `make
 * target` wrote (docs/firmware.md): the file's text lines as they are, its '#' comments
 * left out, at most 40 lines each cut at 299 characters; nothing for a missing file. */
#define _DEFAULT_SOURCE
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "app/app.h"

static char *render(const char *path, size_t *len)
{
    char *buf = NULL;
    FILE *mem = open_memstream(&buf, len);
    assert_non_null(mem);
    vc_error err;
    vc_error_clear(&err);
    assert_int_equal(vc_app_firmware_render_target(mem, path, &err), VC_OK);
    assert_int_equal(fclose(mem), 0);
    return buf;
}

static void test_figures_shown_as_written(void **state)
{
    (void)state;
    char path[] = "/tmp/vctest_figXXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    FILE *fp = fdopen(fd, "w");
    assert_non_null(fp);
    fputs("# a comment of the file\nCortex-M4F target:\n  update 1466 insn\n", fp);
    fclose(fp);
    size_t len = 0;
    char *out = render(path, &len);
    assert_string_equal(out, "Cortex-M4F target:\n  update 1466 insn\n");
    free(out);

    /* a long line is cut (and ended), a flood stops at 40 lines */
    fp = fopen(path, "w");
    assert_non_null(fp);
    for (int i = 0; i < 500; i++)
        fputc('x', fp);
    fputc('\n', fp);
    for (int i = 0; i < 100; i++)
        fprintf(fp, "line %d\n", i);
    fclose(fp);
    out = render(path, &len);
    int lines = 0;
    for (size_t i = 0; i < len; i++)
        lines += out[i] == '\n';
    assert_int_equal(lines, 40);
    assert_int_equal((int)(strchr(out, '\n') - out), 299); /* fgets' 300-byte line */
    assert_non_null(strstr(out, "\nline 38\n"));
    assert_null(strstr(out, "line 39"));
    free(out);
    unlink(path);

    /* no file (the target build has not run) or no path: nothing */
    out = render(path, &len);
    assert_int_equal((int)len, 0);
    free(out);
    out = render(NULL, &len);
    assert_int_equal((int)len, 0);
    free(out);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_figures_shown_as_written),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
