/* test_report.c - `vcoil run`'s report.html rendered in headless Chromium: every figure
 * loads (each <img> complete with a natural width) and the page logs nothing to the
 * console. Chromium is not a build dependency (too large for `make deps`): where it is
 * absent the test is skipped (counted so by tests/run.sh) with a message; `apt-get
 * install chromium` (Debian) gets it, and .ci/run installs it so CI renders the report.
 * The page is loaded from file:// with every host name unresolvable, so nothing can come
 * from the network. A copy with one figure renamed proves the check sees a broken one.
 * Before the rendering, without chromium too: the report opens with the verdict (each
 * check's margin, given against sized, the header's constants, X_Bl).
 * Skipped under valgrind (VC_TEST_LIGHT): the work is in the child processes. */
#define _DEFAULT_SOURCE /* mkdtemp */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "testutil.h"

/* Appended before </body>: after the load event, one line the DOM dump carries. */
static const char *check_js =
    "<script>\n"
    "window.addEventListener('load', function () {\n"
    "  var im = document.images, bad = [];\n"
    "  for (var i = 0; i < im.length; i++)\n"
    "    if (!im[i].complete || im[i].naturalWidth == 0) bad.push(im[i].getAttribute('src'));\n"
    "  var p = document.createElement('pre');\n"
    "  p.id = 'vc-check';\n"
    "  p.textContent = 'images=' + im.length + ' broken=' + bad.length + ' ' + bad.join(' ');\n"
    "  document.body.appendChild(p);\n"
    "});\n"
    "</script>\n";

static char *slurp(const char *path)
{
    FILE *fp = fopen(path, "rb");
    if (!fp)
        return NULL;
    fseek(fp, 0, SEEK_END);
    long n = ftell(fp);
    fseek(fp, 0, SEEK_SET);
    char *s = malloc((size_t)n + 1);
    if (s && fread(s, 1, (size_t)n, fp) != (size_t)n) {
        free(s);
        s = NULL;
    }
    if (s)
        s[n] = '\0';
    fclose(fp);
    return s;
}

static int count_of(const char *s, const char *what)
{
    int n = 0;
    for (const char *p = strstr(s, what); p; p = strstr(p + 1, what))
        n++;
    return n;
}

/* html with the check script before </body>, and the first occurrence of `from`
 * replaced by `to` (NULL: no replacement), written to path. */
static void write_checked(const char *html, const char *from, const char *to, const char *path)
{
    const char *body = strstr(html, "</body>");
    assert_non_null(body);
    FILE *fp = fopen(path, "w");
    assert_non_null(fp);
    const char *hit = from ? strstr(html, from) : NULL;
    if (from)
        assert_true(hit && hit < body);
    const char *p = html;
    if (hit) {
        fwrite(p, 1, (size_t)(hit - p), fp);
        fputs(to, fp);
        p = hit + strlen(from);
    }
    fwrite(p, 1, (size_t)(body - p), fp);
    fputs(check_js, fp);
    fputs(body, fp);
    assert_int_equal(fclose(fp), 0);
}

/* Renders path; returns the check line's text (malloc'd) and whether the console
 * logged anything (*console). */
static char *render(const char *chromium, const char *dir, const char *page, int *console)
{
    char cmd[4096];
    snprintf(cmd, sizeof cmd,
             "%s --headless --no-sandbox --disable-gpu --no-first-run --disable-extensions "
             "--user-data-dir=%s/chromium --host-resolver-rules='MAP * ~NOTFOUND' "
             "--enable-logging=stderr --v=0 --virtual-time-budget=5000 --dump-dom "
             "file://%s/%s",
             chromium, dir, dir, page);
    char *out = NULL, *err = NULL;
    int rc = vc_test_run(cmd, &out, &err);
    if (rc != 0)
        print_message("chromium exit %d: %s\n", rc, err ? err : "");
    assert_int_equal(rc, 0);
    /* console messages are logged as `INFO:CONSOLE:LINE] "text", source: ...` */
    *console = strstr(err, ":CONSOLE") != NULL;
    if (*console)
        print_message("console output:\n%s\n", err);
    const char *tag = "<pre id=\"vc-check\">";
    char *p = strstr(out, tag);
    assert_non_null(p);
    p += strlen(tag);
    char *end = strstr(p, "</pre>");
    assert_non_null(end);
    *end = '\0';
    char *line = strdup(p);
    free(out);
    free(err);
    return line;
}

/* The report opens with the verdict (before the first stage's section): each check
 * with its value, limit and margin 1 - value/limit, given against sized, the firmware
 * header's constants (as the header file has them) and the stroke's X_Bl. */
static void verdict_first(const char *html, const char *dir)
{
    const char *v = strstr(html, "<h2>Verdict: PASS"), *a = strstr(html, "<h2>Analytic actuator");
    assert_non_null(v);
    assert_non_null(a);
    assert_true(v < a);
    size_t n = (size_t)(a - v);
    char *head = strndup(v, n);
    const char *const want[] = {"<th>margin</th>", "voltage peak", "current peak", "as given",
                                "as sized", "actuator_params.h", "X_Bl", NULL};
    for (int i = 0; want[i]; i++)
        if (!strstr(head, want[i]))
            fail_msg("'%s' not in the verdict: %s", want[i], head);
    /* a margin is what is left of the limit */
    const char *row = strstr(head, "<td>voltage peak</td>");
    double val, lim, margin;
    assert_non_null(row);
    assert_int_equal(sscanf(row, "<td>voltage peak</td><td>%lf V</td><td>%lf V</td><td>%lf %%", &val,
                            &lim, &margin),
                     3);
    assert_true(fabs(margin - 100.0 * (1.0 - val / lim)) < 0.6);
    /* the header's Kf, as the file the firmware builds from has it */
    double kf_report = 0.0, kf_header = 0.0;
    const char *fw = strstr(head, "actuator_params.h</a>: Kf ");
    assert_non_null(fw);
    assert_int_equal(sscanf(fw, "actuator_params.h</a>: Kf %lf", &kf_report), 1);
    char file[600];
    snprintf(file, sizeof file, "%s/actuator_params.h", dir);
    char *h = slurp(file);
    assert_non_null(h);
    const char *k = strstr(h, "#define VC_FW_KF_N_PER_A");
    assert_non_null(k);
    assert_int_equal(sscanf(k, "#define VC_FW_KF_N_PER_A %lf", &kf_header), 1);
    assert_true(fabs(kf_report - kf_header) < 1e-5 * kf_header);
    free(h);
    free(head);
    /* the verifying stages ran on the sized copy, and their headings say so */
    assert_non_null(strstr(html, "<h2>FEM verification (paper 2.5.2) of design.sized.ini</h2>"));
    assert_non_null(strstr(html, "<h2>Transient check (paper 2.6, 3.2) of design.sized.ini</h2>"));
}

/* The Chromium binary (malloc'd), or NULL after removing dir and skipping the test (a
 * failure where CI says it installed it). */
static char *chromium_or_skip(char *html, const char *dir)
{
    char *path = NULL;
    if (vc_test_run("{ command -v chromium || command -v chromium-browser; }", &path, NULL) != 0) {
        free(path);
        free(html);
        assert_int_equal(vc_test_rmtree(dir), 0);
        /* CI installs it and says so: there a missing chromium is a failure */
        if (getenv("VC_REQUIRE_CHROMIUM"))
            fail_msg("chromium not found and VC_REQUIRE_CHROMIUM is set (.ci/run installs it)");
        print_message("chromium not found: report rendering skipped (Debian: apt-get install "
                      "chromium; .ci/run installs it)\n");
        /* cmocka's TAP line `not ok N # SKIP`: tests/run.sh counts it as skipped */
        skip();
    }
    path[strcspn(path, "\n")] = '\0';
    return path;
}

/* The report as written in Chromium: every one of its n_img figures loads, nothing on the
 * console. */
static void all_figures_load(const char *chromium, const char *html, const char *dir, int n_img)
{
    char file[600];
    snprintf(file, sizeof file, "%s/check.html", dir);
    write_checked(html, NULL, NULL, file);
    int console = 0;
    char *line = render(chromium, dir, "check.html", &console);
    print_message("%s/report.html: %s (%d <img> in the file)\n", dir, line, n_img);
    char want[64];
    snprintf(want, sizeof want, "images=%d broken=0 ", n_img);
    assert_string_equal(line, want);
    assert_false(console);
    free(line);
}

static void test_report_in_chromium(void **state)
{
    (void)state;
    if (getenv("VC_TEST_LIGHT")) {
        print_message("report rendering skipped under valgrind (make test runs it)\n");
        return;
    }
    char dir[] = "/tmp/vcoil_report_XXXXXX";
    assert_non_null(mkdtemp(dir));
    char args[512], *err = NULL;
    snprintf(args, sizeof args, "run data/designs/grand_key.ini -o %s", dir);
    int rc = vc_test_vcoil_run(args, NULL, &err);
    if (rc != 0)
        print_message("vcoil run: %s\n", err);
    assert_int_equal(rc, 0);
    free(err);
    char file[600];
    snprintf(file, sizeof file, "%s/report.html", dir);
    char *html = slurp(file);
    assert_non_null(html);
    verdict_first(html, dir);
    char *path = chromium_or_skip(html, dir);
    int n_img = count_of(html, "<img ");
    assert_true(n_img >= 1);
    all_figures_load(path, html, dir, n_img); /* the report as written */
    int console = 0;
    char want[64], *line;
    /* the check itself: one figure pointing at a missing file is reported broken */
    snprintf(file, sizeof file, "%s/broken.html", dir);
    write_checked(html, "src=\"size_map.png\"", "src=\"no_such_figure.png\"", file);
    line = render(path, dir, "broken.html", &console);
    snprintf(want, sizeof want, "images=%d broken=1 no_such_figure.png", n_img);
    assert_string_equal(line, want);
    free(line);
    free(html);
    free(path);
    assert_int_equal(vc_test_rmtree(dir), 0);
}

/* The round kind's report is the same report (one report for both kinds): its first
 * screen states the verdict with the margins, what was sized (nothing: run verifies a
 * round design as given), the header's constants and X_Bl, before the first stage; in
 * Chromium every figure loads. A coarse mesh keeps the run short. */
static void test_round_report_in_chromium(void **state)
{
    (void)state;
    if (getenv("VC_TEST_LIGHT")) {
        print_message("report rendering skipped under valgrind (make test runs it)\n");
        return;
    }
    char dir[] = "/tmp/vcoil_report_round_XXXXXX";
    assert_non_null(mkdtemp(dir));
    char args[512], *err = NULL;
    snprintf(args, sizeof args, "run data/designs/round_vca.ini -o %s --set fem.size_scale=2", dir);
    int rc = vc_test_vcoil_run(args, NULL, &err);
    if (rc != 0)
        print_message("vcoil run: %s\n", err);
    assert_int_equal(rc, 0);
    free(err);
    char file[600];
    snprintf(file, sizeof file, "%s/report.html", dir);
    char *html = slurp(file);
    assert_non_null(html);
    const char *v = strstr(html, "<h2>Verdict: PASS"), *f = strstr(html, "<h2>Axisymmetric FEM");
    assert_non_null(v);
    assert_non_null(f);
    assert_true(v < f);
    char *head = strndup(v, (size_t)(f - v));
    const char *const want[] = {"<th>margin</th>", "voltage peak", "current peak",
                                "Verified as given (run does not size a round design)",
                                "actuator_params.h</a>: Kf ", "X_Bl (Bl at 82 % of rest): ",
                                NULL};
    for (int i = 0; want[i]; i++)
        if (!strstr(head, want[i]))
            fail_msg("'%s' not in the round verdict: %s", want[i], head);
    free(head);
    char *path = chromium_or_skip(html, dir);
    int n_img = count_of(html, "<img ");
    assert_true(n_img >= 3); /* the field map, Bl(x)/Le(x), F(i), the transients */
    all_figures_load(path, html, dir, n_img);
    free(html);
    free(path);
    assert_int_equal(vc_test_rmtree(dir), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_report_in_chromium),
        cmocka_unit_test(test_round_report_in_chromium),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
