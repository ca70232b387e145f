/* test_bad_cases.c - the command-level corpus of tests/data/bad/cases.txt (issue 12):
 * each case runs in a fresh folder and must exit with its code, print its message
 * fragment, leave its `keep` files byte for byte as they were and leave no temporary
 * behind. The format is described at the top of cases.txt. */
#define _GNU_SOURCE
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>

#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "support/testutil.h"

enum { MAX_LINES = 8, MAX_KEEP = 4, MAX_EXPECT = 4, LINE = 1024 };

typedef struct {
    char name[LINE];
    char setup[MAX_LINES][LINE];
    int n_setup;
    char run[LINE];
    int exit_code;
    char expect[MAX_EXPECT][LINE]; /* every one must be in stderr */
    int n_expect;
    char keep[MAX_KEEP][LINE];
    int n_keep;
} bad_case;

/* The checksum line `cksum FILE` prints ("" when the file cannot be read). */
static void checksum(const char *dir, const char *file, char *out, size_t size)
{
    char cmd[3 * LINE], *o = NULL;
    /* in a subshell: vc_test_run appends its own </dev/null, which would win */
    snprintf(cmd, sizeof cmd, "cd '%s' && ( cksum < '%s' )", dir, file);
    out[0] = '\0';
    if (vc_test_run(cmd, &o, NULL) == 0 && o)
        snprintf(out, size, "%s", o);
    free(o);
}

static int run_case(const bad_case *c, const char *vcoil, const char *root)
{
    char dir[] = "/tmp/vc_badXXXXXX";
    if (!mkdtemp(dir))
        fail_msg("mkdtemp");
    char cmd[4 * LINE + 2 * PATH_MAX], *out = NULL, *err = NULL;
    int bad = 0;
    snprintf(cmd, sizeof cmd, "cp '%s/data/designs/grand_key.ini' '%s/d.ini'", root, dir);
    assert_int_equal(vc_test_run(cmd, NULL, NULL), 0);
    for (int i = 0; i < c->n_setup; i++) {
        snprintf(cmd, sizeof cmd, "cd '%s' && V='%s' R='%s' && ( %s )", dir, vcoil, root, c->setup[i]);
        if (vc_test_run(cmd, NULL, NULL) != 0) {
            print_message("%s: setup failed: %s\n", c->name, c->setup[i]);
            bad = 1;
        }
    }
    char before[MAX_KEEP][128];
    for (int k = 0; k < c->n_keep; k++) {
        checksum(dir, c->keep[k], before[k], sizeof before[k]);
        if (!before[k][0]) {
            print_message("%s: keep file %s missing before the run\n", c->name, c->keep[k]);
            bad = 1;
        }
    }
    snprintf(cmd, sizeof cmd, "cd '%s' && V='%s' R='%s' && ( %s )", dir, vcoil, root, c->run);
    int rc = vc_test_run(cmd, &out, &err);
    if (rc != c->exit_code) {
        print_message("%s: exit %d, expected %d; stderr: %s\n", c->name, rc, c->exit_code, err);
        bad = 1;
    }
    for (int k = 0; k < c->n_expect; k++)
        if (!err || !strstr(err, c->expect[k])) {
            print_message("%s: stderr lacks '%s': %s\n", c->name, c->expect[k], err ? err : "");
            bad = 1;
        }
    for (int k = 0; k < c->n_keep; k++) {
        char after[128];
        checksum(dir, c->keep[k], after, sizeof after);
        if (strcmp(before[k], after) != 0) {
            print_message("%s: %s changed (%s -> %s)\n", c->name, c->keep[k], before[k], after);
            bad = 1;
        }
    }
    /* no temporary left: NAME.tmpPID[.ext], anywhere in the folder */
    char *left = NULL;
    snprintf(cmd, sizeof cmd, "find '%s' -name '*.tmp[0-9]*'", dir);
    vc_test_run(cmd, &left, NULL);
    if (left && left[0]) {
        print_message("%s: temporaries left: %s\n", c->name, left);
        bad = 1;
    }
    free(left);
    free(out);
    free(err);
    vc_test_rmtree(dir);
    return bad;
}

/* Per class (the case name's part before a '/', "issue12" without one): cases and
 * how many were correct, printed as the table of issue 27 (run with VCOIL=an older
 * binary for its "correct before" column). */
enum { MAX_CLASSES = 32 };
typedef struct {
    char name[64];
    int n, ok;
} class_tally;

static void tally(class_tally *t, int *nt, const char *case_name, int bad)
{
    char cls[64] = "issue12";
    const char *sl = strchr(case_name, '/');
    if (sl && (size_t)(sl - case_name) < sizeof cls)
        snprintf(cls, sizeof cls, "%.*s", (int)(sl - case_name), case_name);
    int k = 0;
    while (k < *nt && strcmp(t[k].name, cls) != 0)
        k++;
    if (k == *nt) {
        if (*nt == MAX_CLASSES)
            return;
        snprintf(t[*nt].name, sizeof t[0].name, "%s", cls);
        t[*nt].n = t[*nt].ok = 0; /* a new class starts at zero (valgrind: uninitialised) */
        (*nt)++;
    }
    t[k].n++;
    t[k].ok += !bad;
}

static void test_corpus(void **state)
{
    (void)state;
    FILE *fp = fopen("tests/data/bad/cases.txt", "r");
    assert_non_null(fp);
    char root[PATH_MAX], vcoil[PATH_MAX];
    assert_non_null(realpath(".", root));
    assert_non_null(realpath(vc_test_vcoil(), vcoil));
    bad_case c;
    class_tally t[MAX_CLASSES];
    int have = 0, n = 0, failed = 0, nt = 0;
    const char *only = getenv("BAD_CASES");
    char line[LINE - 16];
    for (int eof = 0; !eof;) {
        eof = !fgets(line, sizeof line, fp);
        if (!eof) {
            line[strcspn(line, "\n")] = '\0';
            if (line[0] == '#' || line[0] == '\0')
                continue;
        }
        if (eof || strncmp(line, "case ", 5) == 0) {
            if (have && only && strncmp(c.name, only, strlen(only)) != 0)
                have = 0; /* BAD_CASES=PREFIX: only the cases whose name starts so */
            if (have) {
                if (!c.run[0] || c.n_expect == 0)
                    fail_msg("%s: a case needs run and expect", c.name);
                int bad = run_case(&c, vcoil, root);
                tally(t, &nt, c.name, bad);
                failed += bad;
                n++;
            }
            if (eof)
                break;
            memset(&c, 0, sizeof c);
            c.exit_code = -100;
            snprintf(c.name, sizeof c.name, "%s", line + 5);
            have = 1;
            continue;
        }
        if (!have)
            fail_msg("cases.txt: '%s' before the first case", line);
        if (strncmp(line, "setup ", 6) == 0 && c.n_setup < MAX_LINES)
            snprintf(c.setup[c.n_setup++], LINE, "%s", line + 6);
        else if (strncmp(line, "run ", 4) == 0)
            snprintf(c.run, sizeof c.run, "%s", line + 4);
        else if (strncmp(line, "exit ", 5) == 0)
            c.exit_code = atoi(line + 5);
        else if (strncmp(line, "expect ", 7) == 0 && c.n_expect < MAX_EXPECT)
            snprintf(c.expect[c.n_expect++], LINE, "%s", line + 7);
        else if (strncmp(line, "keep ", 5) == 0 && c.n_keep < MAX_KEEP)
            snprintf(c.keep[c.n_keep++], sizeof c.keep[0], "%s", line + 5);
        else
            fail_msg("cases.txt: cannot read '%s'", line);
    }
    fclose(fp);
    print_message("# %-14s %5s %8s\n", "class", "cases", "correct");
    for (int k = 0; k < nt; k++)
        print_message("# %-14s %5d %8d\n", t[k].name, t[k].n, t[k].ok);
    print_message("# %d cases, %d failed\n", n, failed);
    assert_true(n >= 20 || only);
    assert_int_equal(failed, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_corpus),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
