/* test_golden.c - the JSON of model, size, fem, transient, fit and run on the shipped
 * design and bench records, compared number by number with golden files made by the
 * code at main (tests/data/golden/NAME.json). A refactoring that changes a result
 * beyond the tolerance of the method that computes it fails here.
 *
 * Regenerate (only when a result changes on purpose, and say why in the commit):
 *   VC_GOLDEN_WRITE=1 VCOIL=path/to/vcoil build/tests/test_golden
 *
 * Tolerances |a - b| <= abs + rel max(|a|, |b|), per case and per key:
 * - model, profile summaries: closed forms (paper eqs. 6-8), so only floating-point
 *   reordering can move them: rel 1e-12.
 * - fit: deterministic least squares on fixed records (QR, bisquare IRLS to 1e-10):
 *   rel 1e-9.
 * - size: Ipopt and NLopt stop at optim.xtol = 1e-10 relative on h_b and l_b, and the
 *   two solvers agree to about 1e-8 on the same problem, so 1e-6 relative leaves room
 *   for a different but converged path while catching any change of the problem.
 * - fem: Newton stops at a relative residual of 1e-10, far below the mesh error; what
 *   can move in a refactoring is the mesh (CGAL refines with floating-point
 *   predicates, so the last bit of a rectangle corner can move nodes), which shifts
 *   integrals over the gap by ~1e-4. 1e-3 relative (0.807 T +- 0.0008 T) is the
 *   tolerance; node and triangle counts 1 % (a moved node changes a few triangles).
 * - transient: a seeded, deterministic simulation, but its plant and controller take
 *   the device's Kf and L (device.h: the FEM's), standalone as in `run`, so they
 *   inherit the FEM's 1e-3.
 * - haptic: seeded and deterministic, but the plant is the FEM's (1e-3) and many
 *   figures are small differences (phase shifts in um): rel 1e-3, abs 1e-6.
 * - wall-clock figures, iteration counts and solver residuals are not results: skipped.
 */
#define _DEFAULT_SOURCE
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>
#include <cmocka.h>

#include "core/fileio.h"
#include "testutil.h"

#define D "data/designs/grand_key.ini"
#define RD "data/designs/round_vca.ini"
#define B "data/bench/"
#define GOLDEN_DIR "tests/data/golden/"

typedef struct {
    double rel, abs;
} tol;

enum { SKIP = -1 };

/* Keys with their own tolerance, whatever the case: rel SKIP means not compared. */
static const struct {
    const char *key;
    tol t;
} KEY_TOL[] = {
    {"mesh_s", {SKIP, 0}}, {"solve_s", {SKIP, 0}}, {"time_s", {SKIP, 0}}, {"cpu_s", {SKIP, 0}},
    {"update_time_worst_s", {SKIP, 0}}, {"update_time_worst_raw_s", {SKIP, 0}},
    {"update_time_mean_s", {SKIP, 0}}, {"sample_time_mean_s", {SKIP, 0}},
    /* solver bookkeeping: how the answer was reached, not the answer */
    {"residual", {SKIP, 0}}, {"newton_iterations", {SKIP, 0}}, {"kkt_residual", {SKIP, 0}},
    {"max_violation", {SKIP, 0}}, {"evaluations", {SKIP, 0}}, {"iterations", {SKIP, 0}},
    /* constraint values at an optimum are zero to the solver's feasibility tolerance
     * (1e-8 of the constraint's scale) */
    {"value", {1e-3, 1e-7}}, {"multiplier", {1e-4, 1e-9}},
    /* an energy balance closes to round-off of the stored and dissipated energies */
    {"energy_residual_J", {0, 1e-9}},
    {"nodes", {1e-2, 0}}, {"triangles", {1e-2, 0}}, {"boundary_edges", {2e-2, 0}},
};

typedef struct {
    const char *name;          /* golden file NAME.json */
    const char *args[16];      /* vcoil arguments, NULL-terminated; "@OUT" a temp dir */
    tol t;                     /* default for this case's numbers */
} golden_case;

#define T_CLOSED {1e-12, 1e-15}
#define T_FIT {1e-9, 1e-12}
#define T_SIZE {1e-6, 1e-12}
#define T_FEM {1e-3, 1e-9}
/* the haptic loop is seeded and deterministic, but its plant takes the FEM's Kf and L
 * (docs/haptic.md), and phase shifts and energies are differences of near-equal
 * figures: the FEM's 1e-3 relative with an absolute floor of 1 um, 1 mN, 0.1 mJ scale */
#define T_HAPTIC {1e-3, 1e-6}

static const golden_case CASES[] = {
    {"model", {"model", D, "--current", "1", "--json", NULL}, T_CLOSED},
    {"size", {"size", D, "--optimizer", "both", "--json", NULL}, T_SIZE},
    {"fem", {"fem", D, "--json", NULL}, T_FEM},
    {"fem_design", {"fem", D, "--current", "design", "--json", NULL}, T_FEM},
    {"fem_stroke", {"fem", D, "--stroke", "-8mm:8mm:5", "--json", NULL}, T_FEM},
    {"transient_soft", {"transient", D, "--profile", "soft", "--json", NULL}, T_FEM},
    {"transient_double", {"transient", D, "--profile", "double-blow", "--json", NULL}, T_FEM},
    {"fit_kf", {"fit", "kf", B "kf.csv", "--json", NULL}, T_FIT},
    {"fit_r", {"fit", "r", B "r.csv", "--json", NULL}, T_FIT},
    {"fit_l", {"fit", "l", B "l_step.csv", "--json", NULL}, T_FIT},
    {"fit_dynamic", {"fit", "dynamic", B "dynamic.csv", "--json", NULL}, T_FIT},
    {"fit_kfx", {"fit", "kfx", B "kfx.csv", "--json", NULL}, T_FIT},
    {"fit_hall", {"fit", "hall", B "hall_slow.csv", "--json", NULL}, T_FIT},
    {"fit_compare", {"fit", "compare", B "kf.csv", B "dynamic.csv", "--json", NULL}, T_FIT},
    {"run", {"run", D, "-o", "@OUT", "--json", NULL}, T_FEM},
    /* round (axisymmetric FEM, docs/round.md) and the haptic loop (docs/haptic.md) */
    {"round_fem", {"fem", RD, "--json", NULL}, T_FEM},
    {"round_fem_stroke", {"fem", RD, "--stroke", "-3mm:3mm:5", "--json", NULL}, T_FEM},
    {"round_run", {"run", RD, "-o", "@OUT", "--json", NULL}, T_FEM},
    {"haptic_dip", {"haptic", D, "--drive", "dip", "--json", NULL}, T_HAPTIC},
    {"haptic_press", {"haptic", D, "--drive", "press", "--json", NULL}, T_HAPTIC},
    {"haptic_passivity", {"haptic", D, "--drive", "dip", "--passivity", "--json", NULL}, T_HAPTIC},
};

/* In `run`, each top-level section keeps the tolerance of the method behind it. */
static tol run_section_tol(const char *section, tol dflt)
{
    static const struct {
        const char *name;
        tol t;
    } S[] = {{"model", T_CLOSED}, {"profiles", T_CLOSED}, {"size", T_SIZE}};
    for (size_t i = 0; i < sizeof S / sizeof S[0]; i++)
        if (strcmp(section, S[i].name) == 0)
            return S[i].t;
    return dflt; /* fem, fem_stroke, transient, firmware: the FEM's Kf */
}

static tol key_tol(const char *key, tol dflt)
{
    for (size_t i = 0; key && i < sizeof KEY_TOL / sizeof KEY_TOL[0]; i++)
        if (strcmp(key, KEY_TOL[i].key) == 0)
            return KEY_TOL[i].t;
    return dflt;
}

typedef struct {
    char msg[1200]; /* the first difference */
    int checked;    /* numbers compared */
} cmp_state;

static int differs(cmp_state *cs, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
static int differs(cmp_state *cs, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(cs->msg, sizeof cs->msg, fmt, ap);
    va_end(ap);
    return 1;
}

/* Compare got against want under path: 0 when equal within tolerance, else 1 with
 * the first difference in cs->msg. */
static int compare(const cJSON *want, const cJSON *got, const char *path, const char *key, tol t,
                   const char *out_dir, cmp_state *cs)
{
    char sub[512];
    if (!got)
        return differs(cs, "%s: missing in the output", path);
    if (cJSON_IsNumber(want)) {
        if (!cJSON_IsNumber(got))
            return differs(cs, "%s: not a number in the output", path);
        tol k = key_tol(key, t);
        if (k.rel == SKIP)
            return 0;
        double a = want->valuedouble, b = got->valuedouble;
        if (!(fabs(a - b) <= k.abs + k.rel * fmax(fabs(a), fabs(b))))
            return differs(cs, "%s: %.17g, golden %.17g (rel %.3g, tolerance rel %.3g abs %.3g)", path, b, a,
                     vc_test_reldiff(a, b), k.rel, k.abs);
        cs->checked++;
    } else if (cJSON_IsString(want)) {
        if (!cJSON_IsString(got))
            return differs(cs, "%s: not a string in the output", path);
        /* the run's folder differs from run to run: golden files say @OUT */
        char norm[1024];
        const char *s = got->valuestring, *at = out_dir ? strstr(s, out_dir) : NULL;
        if (at)
            snprintf(norm, sizeof norm, "%.*s@OUT%s", (int)(at - s), s, at + strlen(out_dir));
        else
            snprintf(norm, sizeof norm, "%s", s);
        if (strcmp(norm, want->valuestring) != 0)
            return differs(cs, "%s: \"%s\", golden \"%s\"", path, norm, want->valuestring);
    } else if (cJSON_IsArray(want)) {
        if (!cJSON_IsArray(got) || cJSON_GetArraySize(got) != cJSON_GetArraySize(want))
            return differs(cs, "%s: array of another length in the output", path);
        for (int i = 0; i < cJSON_GetArraySize(want); i++) {
            snprintf(sub, sizeof sub, "%s[%d]", path, i);
            if (compare(cJSON_GetArrayItem(want, i), cJSON_GetArrayItem(got, i), sub, key, t, out_dir, cs))
                return 1;
        }
    } else if (cJSON_IsObject(want)) {
        if (!cJSON_IsObject(got) || cJSON_GetArraySize(got) != cJSON_GetArraySize(want))
            return differs(cs, "%s: object with other keys in the output", path);
        const cJSON *w;
        cJSON_ArrayForEach(w, want)
        {
            snprintf(sub, sizeof sub, "%s.%s", path, w->string);
            tol tt = path[0] == '\0' && out_dir ? run_section_tol(w->string, t) : t;
            if (compare(w, cJSON_GetObjectItemCaseSensitive(got, w->string), sub, w->string, tt, out_dir, cs))
                return 1;
        }
    } else if (cJSON_IsBool(want)) {
        if (cJSON_IsTrue(want) != cJSON_IsTrue(got) || !cJSON_IsBool(got))
            return differs(cs, "%s: another boolean in the output", path);
    } else if (cJSON_IsNull(want) && !cJSON_IsNull(got)) {
        return differs(cs, "%s: golden null, the output is not", path);
    }
    return 0;
}

/* Run one case; returns its parsed stdout (the command's exit code asserted 0 or 4). */
static cJSON *run_case(const golden_case *gc, char *out_dir)
{
    const char *argv[16];
    int argc = 0;
    for (; gc->args[argc]; argc++)
        argv[argc] = strcmp(gc->args[argc], "@OUT") == 0 ? out_dir : gc->args[argc];
    char *out = NULL, *err = NULL;
    int rc = vc_test_vcoil_argv(argc, argv, &out, &err);
    if (rc != 0)
        fail_msg("%s: exit %d: %s", gc->name, rc, err ? err : "");
    cJSON *j = cJSON_Parse(out);
    if (!j)
        fail_msg("%s: stdout is not JSON", gc->name);
    free(out);
    free(err);
    return j;
}

/* VC_GOLDEN_WRITE=1: write the golden file from this binary, with @OUT for the folder. */
static void write_golden(const char *path, const char *out_dir, cJSON *j)
{
    char *printed = cJSON_Print(j);
    assert_non_null(printed);
    size_t n = strlen(printed), ol = strlen(out_dir);
    char *text = malloc(n + 2); /* room for the final newline */
    assert_non_null(text);
    memcpy(text, printed, n + 1);
    cJSON_free(printed);
    char *w = text, *r = text;
    while (*r) { /* out_dir is longer than "@OUT": rewrite in place */
        if (strncmp(r, out_dir, ol) == 0) {
            memcpy(w, "@OUT", 4);
            w += 4;
            r += ol;
        } else {
            *w++ = *r++;
        }
    }
    *w++ = '\n';
    *w = '\0';
    vc_error err;
    assert_int_equal(vc_file_write_all(path, text, strlen(text), &err), VC_OK);
    free(text);
}

static void test_golden(void **state)
{
    const golden_case *gc = *state;
    char out_dir[] = "/tmp/vc_golden_XXXXXX";
    assert_non_null(mkdtemp(out_dir));
    cJSON *got = run_case(gc, out_dir);
    char path[256];
    snprintf(path, sizeof path, GOLDEN_DIR "%s.json", gc->name);
    const char *wr = getenv("VC_GOLDEN_WRITE");
    if (wr && strcmp(wr, "1") == 0)
        write_golden(path, out_dir, got);
    char *text = NULL;
    vc_error err;
    if (vc_file_read_all(path, &text, NULL, &err) != VC_OK)
        fail_msg("%s: %s", path, err.msg);
    cJSON *want = cJSON_Parse(text);
    free(text);
    assert_non_null(want);
    cmp_state cs = {.checked = 0};
    if (compare(want, got, "", NULL, gc->t, strcmp(gc->args[0], "run") == 0 ? out_dir : NULL, &cs))
        fail_msg("%s: %s", gc->name, cs.msg);
    print_message("# %s: %d numbers within tolerance\n", gc->name, cs.checked);
    assert_true(cs.checked > 5);
    cJSON_Delete(want);
    cJSON_Delete(got);
    assert_int_equal(vc_test_rmtree(out_dir), 0);
}

/* The comparison itself passes a difference inside the tolerance and catches a wrong
 * number, a missing key, a changed string and a wrong boolean. */
static void test_compare_rejects(void **state)
{
    (void)state;
    static const char WANT[] = "{\"B_gap_mean_T\": 0.807, \"name\": \"soft\", \"mesh_s\": 1, \"pass\": true}";
    static const struct {
        const char *got;
        int differs;
    } C[] = {
        {"{\"B_gap_mean_T\": 0.8075, \"name\": \"soft\", \"mesh_s\": 9, \"pass\": true}", 0},
        {"{\"B_gap_mean_T\": 0.809, \"name\": \"soft\", \"mesh_s\": 1, \"pass\": true}", 1},
        {"{\"B_gap_mean_T\": 0.807, \"name\": \"loud\", \"mesh_s\": 1, \"pass\": true}", 1},
        {"{\"B_gap_mean_T\": 0.807, \"name\": \"soft\", \"pass\": true}", 1},
        {"{\"B_gap_mean_T\": 0.807, \"name\": \"soft\", \"mesh_s\": 1, \"pass\": false}", 1},
    };
    cJSON *want = cJSON_Parse(WANT);
    assert_non_null(want);
    for (size_t i = 0; i < sizeof C / sizeof C[0]; i++) {
        cJSON *got = cJSON_Parse(C[i].got);
        assert_non_null(got);
        cmp_state cs = {.checked = 0};
        /* 0.8075 is 6e-4 from 0.807 (inside 1e-3), 0.809 is 2.5e-3 (outside) */
        assert_int_equal(compare(want, got, "", NULL, (tol)T_FEM, NULL, &cs), C[i].differs);
        if (!C[i].differs)
            assert_int_equal(cs.checked, 1); /* mesh_s skipped */
        cJSON_Delete(got);
    }
    cJSON_Delete(want);
}

int main(void)
{
    enum { N = sizeof CASES / sizeof CASES[0] };
    struct CMUnitTest t[N + 1];
    for (int i = 0; i < N; i++) {
        t[i] = (struct CMUnitTest)cmocka_unit_test_prestate(test_golden, (void *)&CASES[i]);
        t[i].name = CASES[i].name;
    }
    t[N] = (struct CMUnitTest)cmocka_unit_test(test_compare_rejects);
    return cmocka_run_group_tests(t, NULL, NULL);
}
