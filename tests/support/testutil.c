/* testutil.c - running the binary, temporary files, comparisons. */
#define _DEFAULT_SOURCE
#include "testutil.h"

#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cjson/cJSON.h>
#include <cmocka.h>

#include "core/consts.h"
#include "core/csv.h"
#include "core/fileio.h"

const char *vc_test_vcoil(void)
{
    const char *v = getenv("VCOIL");
    return v && *v ? v : "build/vcoil";
}

static char *slurp(const char *path)
{
    char *text = NULL;
    vc_error err;
    if (vc_file_read_all(path, &text, NULL, &err) != VC_OK)
        return strdup("");
    return text;
}

int vc_test_run(const char *cmd, char **out, char **err)
{
    char o[] = "/tmp/vctest_outXXXXXX", e[] = "/tmp/vctest_errXXXXXX";
    int fo = mkstemp(o), fe = mkstemp(e);
    if (fo < 0 || fe < 0)
        return -1;
    close(fo);
    close(fe);
    size_t n = strlen(cmd) + strlen(o) + strlen(e) + 32;
    char *full = malloc(n);
    snprintf(full, n, "%s >%s 2>%s </dev/null", cmd, o, e);
    int st = system(full);
    free(full);
    if (out)
        *out = slurp(o);
    if (err)
        *err = slurp(e);
    unlink(o);
    unlink(e);
    if (st == -1 || !WIFEXITED(st))
        return -1;
    return WEXITSTATUS(st);
}

int vc_test_vcoil_argv(int argc, const char *const *argv, char **out, char **err)
{
    /* each word single-quoted for the shell, a quote inside as '\'' */
    size_t n = strlen(vc_test_vcoil()) + 3;
    for (int i = 0; i < argc; i++)
        n += 4 * strlen(argv[i]) + 3;
    char *cmd = malloc(n), *w = cmd;
    if (!cmd)
        return -1;
    w += sprintf(w, "%s", vc_test_vcoil());
    for (int i = 0; i < argc; i++) {
        *w++ = ' ';
        *w++ = '\'';
        for (const char *c = argv[i]; *c; c++)
            w += *c == '\'' ? sprintf(w, "'\\''") : sprintf(w, "%c", *c);
        *w++ = '\'';
    }
    *w = '\0';
    int rc = vc_test_run(cmd, out, err);
    free(cmd);
    return rc;
}

char *vc_test_tmpfile(const char *text, const char *suffix)
{
    char *path = malloc(64);
    snprintf(path, 64, "/tmp/vctest_XXXXXX%s", suffix);
    int fd = mkstemps(path, (int)strlen(suffix));
    if (fd < 0) {
        free(path);
        return NULL;
    }
    size_t len = strlen(text);
    if (write(fd, text, len) != (ssize_t)len) {
        close(fd);
        free(path);
        return NULL;
    }
    close(fd);
    return path;
}

double vc_test_reldiff(double a, double b)
{
    double s = fmax(fmax(fabs(a), fabs(b)), 1e-300);
    return fabs(a - b) / s;
}

long vc_test_same_bytes(const char *a, const char *b)
{
    FILE *f1 = fopen(a, "rb"), *f2 = fopen(b, "rb");
    long n = -1;
    if (f1 && f2) {
        for (n = 0;; n++) {
            int c1 = fgetc(f1), c2 = fgetc(f2);
            if (c1 != c2) {
                n = -1;
                break;
            }
            if (c1 == EOF)
                break;
        }
    }
    if (f1)
        fclose(f1);
    if (f2)
        fclose(f2);
    return n;
}

int vc_test_vcoil_run(const char *args, char **out, char **err)
{
    char cmd[8192];
    snprintf(cmd, sizeof cmd, "%s %s", vc_test_vcoil(), args);
    return vc_test_run(cmd, out, err);
}

double vc_test_json_num(const cJSON *o, const char *key)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, key);
    if (!cJSON_IsNumber(v))
        fail_msg("JSON key %s missing or not a number", key);
    return v->valuedouble;
}

int vc_test_rmtree(const char *dir)
{
    char cmd[1200];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    return system(cmd) == 0 ? 0 : -1;
}

void vc_test_png_size(const char *path, int *w, int *h)
{
    char *data = NULL;
    size_t len = 0;
    vc_error err;
    assert_int_equal(vc_file_read_all(path, &data, &len, &err), VC_OK);
    assert_true(len > 1000);
    const unsigned char *u = (const unsigned char *)data;
    assert_memory_equal(u, "\x89PNG\r\n\x1a\n", 8);
    *w = (u[16] << 24) | (u[17] << 16) | (u[18] << 8) | u[19];
    *h = (u[20] << 24) | (u[21] << 16) | (u[22] << 8) | u[23];
    free(data);
}

int vc_test_write_strike(const char *path)
{
    enum { N = 2001 };
    static double rows[N * 5];
    const double T = 0.4;
    for (int i = 0; i < N; i++) {
        double t = T * i / (N - 1), w = 2 * VC_PI / T, u = (t - 0.12) / 0.01;
        rows[5 * i + 0] = t;
        rows[5 * i + 1] = 3e-3 * (1 - cos(w * t));
        rows[5 * i + 2] = 3e-3 * w * sin(w * t);
        rows[5 * i + 3] = 3e-3 * w * w * cos(w * t);
        rows[5 * i + 4] = 3 + 40 * exp(-u * u);
    }
    const char *names[5] = {"t_s", "x_m", "v_m_per_s", "a_m_per_s2", "F_N"};
    vc_error err;
    return vc_csv_write(path, "synthetic strike", names, 5, rows, N, &err) == VC_OK ? 0 : -1;
}
