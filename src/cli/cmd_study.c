/* cmd_study.c - `vcoil study DESIGN` and `vcoil study merge DIR... -o DIR`: parsing and
 * rendering only (src/study/study.c does the work; docs/study.md). */
#include <ctype.h>
#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "app/app.h"
#include "cli/cli.h"
#include "core/units.h"

static const char USAGE[] =
    "usage: vcoil study DESIGN [--vary KEY=normal(M,SD)|uniform(A,B)|list(V,...)]...\n"
    "                          [--grid KEY=A:B:N]... [--tolerances FILE] [--lhs N]\n"
    "                          [--samples N] [--seed S] [--jobs J] [--shard K/N] -o DIR\n"
    "       vcoil study merge DIR... -o DIR\n"
    "Many-point studies (docs/study.md): per point the design values, the FEM gap field,\n"
    "Kf at the centre and at the stroke end, L, R, mass, the transient check (pass and\n"
    "worst margin) and the force error of a single nominal Kf against a per-key fit kf.\n"
    "DIR gets study.csv (a row per point, in point order), study.json (mean, SD,\n"
    "percentiles, pass fraction, sensitivity ranking) and study_hist.png, study_tornado.png.\n"
    "--vary KEY=DIST     a random variable (Monte-Carlo, or --lhs); units allowed\n"
    "--grid KEY=A:B:N    N equally spaced values: full factorial over the grid keys\n"
    "--tolerances FILE   --vary lines from a file (data/studies/keyboard_tolerances.ini)\n"
    "--lhs N             Latin hypercube of N points over the --vary variables\n"
    "--samples N         Monte-Carlo points (100)\n"
    "--seed S            the draw: point i's values depend only on (S, i) (1)\n"
    "--jobs J            threads; the files are the same bytes for every J (1)\n"
    "--shard K/N         only points i = K (mod N) into DIR/study.csv; join with merge\n"
    "--stroke MM         Kf at this coil position too (8 mm)\n";

typedef struct {
    vc_study_opts so;
    const char *out, *tol;
    int bad;
} study_cli;

static int on_opt(const char *name, const char *value, void *user)
{
    study_cli *s = user;
    vc_study_opts *o = &s->so;
    vc_error err;
    vc_error_clear(&err);
    char *end = NULL;
    if (strcmp(name, "-o") == 0)
        s->out = value;
    else if (strcmp(name, "--tolerances") == 0)
        s->tol = value;
    else if (strcmp(name, "--vary") == 0 || strcmp(name, "--grid") == 0) {
        if (o->n_vars == VC_STUDY_MAX_VARS)
            return vc_cli_usage("at most %d variables", VC_STUDY_MAX_VARS);
        if (vc_study_parse_var(value, name[2] == 'g', &o->var[o->n_vars], &err) != VC_OK)
            return vc_cli_fail(&err);
        o->n_vars++;
    } else if (strcmp(name, "--lhs") == 0 || strcmp(name, "--samples") == 0) {
        long n = strtol(value, &end, 10);
        if (*end || n < 1 || n > VC_STUDY_MAX_POINTS)
            return vc_cli_usage("%s: 1..%d points", name, VC_STUDY_MAX_POINTS);
        o->samples = (int)n;
        o->lhs = o->lhs || name[2] == 'l';
    } else if (strcmp(name, "--seed") == 0) {
        errno = 0; /* strtoull would take "-1" as 2^64 - 1 and " 5" as 5 */
        o->seed = strtoull(value, &end, 10);
        if (*end || !isdigit((unsigned char)value[0]) || errno)
            return vc_cli_usage("--seed: '%s' is not a whole number 0..%llu", value, ULLONG_MAX);
    } else if (strcmp(name, "--jobs") == 0) {
        long n = strtol(value, &end, 10);
        if (*end || n < 1 || n > 256)
            return vc_cli_usage("--jobs: 1..256");
        o->jobs = (int)n;
    } else if (strcmp(name, "--shard") == 0) {
        char *slash = NULL; /* strict: digits '/' digits, nothing after */
        long k = isdigit((unsigned char)value[0]) ? strtol(value, &slash, 10) : -1;
        long n = slash && *slash == '/' && isdigit((unsigned char)slash[1]) ? strtol(slash + 1, &end, 10) : 0;
        if (!end || *end || n < 1 || n > VC_STUDY_MAX_POINTS || k < 0 || k >= n)
            return vc_cli_usage("--shard: '%s' is not K/N with 0 <= K < N", value);
        o->shard_k = (int)k;
        o->shard_n = (int)n;
    } else if (strcmp(name, "--stroke") == 0) {
        if (vc_units_parse(value, VC_DIM_LENGTH, &o->stroke_m, &err) != VC_OK)
            return vc_cli_fail(&err);
        if (!(o->stroke_m > 0 && o->stroke_m <= 0.1)) /* a coil position, bounded before use */
            return vc_cli_usage("--stroke: '%s' is out of range (0..100 mm)", value);
    }
    return 0;
}

/* Progress with the time left on stderr, at most every 2 % (the app serialises calls). */
static void progress(int done, int total, double elapsed, void *user)
{
    int *last = user;
    if (done != total && done * 50 / total == *last)
        return;
    *last = done * 50 / total;
    double left = done ? elapsed * (total - done) / done : 0;
    fprintf(stderr, "\rstudy: %d/%d points, %.0f s, about %.0f s left   %s", done, total, elapsed,
            left, done == total ? "\n" : "");
    fflush(stderr);
}

static int merge(int argc, char **argv)
{
    const char *dirs[256], *out = NULL;
    int n = 0;
    for (int i = 0; i < argc; i++) {
        if (strcmp(argv[i], "-o") == 0 && i + 1 < argc)
            out = argv[++i];
        else if (n < 256)
            dirs[n++] = argv[i];
    }
    if (!out || n < 1)
        return vc_cli_usage_text(USAGE);
    vc_study_result r;
    vc_error err;
    vc_error_clear(&err);
    if (vc_study_merge(dirs, n, out, &r, &err) != VC_OK) {
        vc_study_free(&r);
        return vc_cli_fail(&err);
    }
    vc_app_study_render_text(stdout, NULL, &r);
    vc_study_free(&r);
    return VC_EXIT_OK;
}

int vc_cli_study(int argc, char **argv)
{
    if (argc >= 2 && strcmp(argv[1], "merge") == 0)
        return merge(argc - 2, argv + 2);
    static const char *const own[] = {"-o", "--vary", "--grid", "--tolerances", "--lhs", "--samples",
                                      "--seed", "--jobs", "--shard", "--stroke", NULL};
    vc_cli_common c;
    study_cli s;
    memset(&s, 0, sizeof s);
    vc_study_opts_default(&s.so);
    const vc_cli_cmd cmd = {USAGE, own, NULL, on_opt, 1, 1, &s.out};
    int rc = vc_cli_begin(argc, argv, &cmd, &s, &c, NULL);
    if (rc != VC_CLI_GO_ON)
        return rc;
    vc_error err;
    vc_error_clear(&err);
    if (s.tol && vc_study_read_tolerances(s.tol, s.so.var, &s.so.n_vars, VC_STUDY_MAX_VARS,
                                              &err) != VC_OK)
        return vc_cli_fail(&err);
    vc_design_file *df = NULL;
    rc = vc_cli_load_design(c.pos[0], &c, &df);
    if (rc)
        return rc;
    int last = -1;
    s.so.out = s.out;
    s.so.progress = progress;
    s.so.progress_user = &last;
    vc_study_result r;
    vc_status st = vc_study_run(df, &s.so, &r, &err);
    vc_design_free(&df);
    if (st != VC_OK) {
        vc_study_free(&r);
        return vc_cli_fail(&err);
    }
    vc_app_study_render_text(vc_cli_text(&c), c.pos[0], &r);
    rc = c.json ? vc_cli_print_json(vc_app_study_render_json(&r)) : VC_EXIT_OK;
    vc_study_free(&r);
    return rc;
}
