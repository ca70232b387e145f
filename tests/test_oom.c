/* test_oom.c - the allocation-failure sweep (tests/oom/run.sh) as part of `make test`:
 * over the main commands, the k-th allocation fails for every k, and every run must
 * refuse with a message (exit 2 or 3) or, when the allocation was optional, give the
 * reference output; never a signal. In the ASan build (`make asan`) a leak or a memory
 * error also fails it. The binary is the test build next to $VCOIL (BUILD/oom/vcoil,
 * linked with the malloc wrappers of tests/oom/oom_wrap.c). Skipped under valgrind
 * (VC_TEST_LIGHT): the commands it runs are not traced there. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "testutil.h"

/* BUILD from $VCOIL = BUILD/vcoil. */
static void build_dir(char *buf, size_t size)
{
    snprintf(buf, size, "%s", vc_test_vcoil());
    char *slash = strrchr(buf, '/');
    if (slash)
        *slash = '\0';
    else
        snprintf(buf, size, ".");
}

static void test_oom_sweep(void **state)
{
    (void)state;
    if (getenv("VC_TEST_LIGHT")) {
        print_message("allocation-failure sweep skipped under valgrind (make test runs it)\n");
        return;
    }
    char build[512], cmd[1200];
    build_dir(build, sizeof build);
    snprintf(cmd, sizeof cmd, "sh tests/oom/run.sh %s", build);
    char *out = NULL, *err = NULL;
    int rc = vc_test_run(cmd, &out, &err);
    /* the closing line, and every failing run's lines */
    const char *last = strstr(out, " passed, ");
    while (last && last > out && last[-1] != '\n')
        last--;
    print_message("%s", last ? last : out);
    if (rc != 0)
        print_message("%s%s", out, err);
    assert_int_equal(rc, 0);
    assert_null(strstr(out, "FAIL"));
    /* the sweep ran: a count above the 14 commands' reference runs */
    int pass = 0, fail = -1;
    assert_non_null(last);
    assert_int_equal(sscanf(last, "%d passed, %d failed", &pass, &fail), 2);
    assert_true(pass > 100);
    assert_int_equal(fail, 0);
    free(out);
    free(err);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_oom_sweep),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
