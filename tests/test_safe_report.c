/* test_safe_report.c - report.html escapes what it did not write (issue 12, 5): a
 * design path and profile names carrying <script> and an onerror attribute come out
 * as text, and the links to their figures percent-encoded; the only tags in the
 * file are the report's own. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "app/app.h"
#include "core/fileio.h"
#include "support/testutil.h"

/* Tags the report writes itself. */
static int own_tag(const char *name)
{
    static const char *const ok[] = {"!doctype", "html", "head", "meta", "title", "style", "body",
                                     "h1", "h2", "h3", "p", "code", "a", "table", "tr", "th", "td",
                                     "img", NULL};
    for (int i = 0; ok[i]; i++)
        if (strcmp(name, ok[i]) == 0)
            return 1;
    return 0;
}

static void test_hostile_names(void **state)
{
    (void)state;
    static const char *const evil = "p<img src=x onerror=alert(1)>\"'&<script>alert(2)</script>";
    char dir[] = "/tmp/vc_reportXXXXXX";
    assert_non_null(mkdtemp(dir));
    char design[1200], report[1200];
    snprintf(design, sizeof design, "%s/<script>alert(3)</script>.ini", dir);
    snprintf(report, sizeof report, "%s/report.html", dir);

    vc_app_run_opts o = {.design = design, .out = dir};
    vc_app_run_result *r = calloc(1, sizeof *r);
    vc_size_result *sz = calloc(1, sizeof *sz);
    vc_device_stroke_result *st = calloc(1, sizeof *st);
    vc_tran_result *tr = calloc(1, sizeof *tr);
    assert_true(r && sz && st && tr);
    r->size = sz;
    r->stroke = st;
    st->n = 1;
    sz->n_runs = 1;
    sz->run[0].name = evil;
    sz->run[0].opt[0].ok = 1;
    r->n_profiles = 1;
    snprintf(r->prof[0].name, sizeof r->prof[0].name, "%s.csv", evil);
    snprintf(r->prof[0].plot, sizeof r->prof[0].plot, "%s/profile_%s.png", dir, evil);
    snprintf(r->prof[0].tran_name, sizeof r->prof[0].tran_name, "%s", evil);
    r->prof[0].tran.r = tr;
    r->have_kf_fem = 1;
    r->have_model = r->have_fem = 1; /* the stages whose sections render the names */
    r->presizing = &vc_app_run_flat_presizing; /* the flat kind's engines' parts */
    r->fem_part = &vc_app_run_planar_fem;
    snprintf(r->kf_source, sizeof r->kf_source, "%s", evil);

    vc_error err;
    vc_error_clear(&err);
    if (vc_app_run_report(report, &o, r, &err) != VC_OK)
        fail_msg("report: %s", err.msg);
    char *html = NULL;
    assert_int_equal(vc_file_read_all(report, &html, NULL, &err), VC_OK);

    assert_null(strstr(html, "<script"));
    assert_null(strstr(html, "<img src=x"));
    /* the names are there, as text */
    assert_non_null(strstr(html, "&lt;script&gt;alert(3)&lt;/script&gt;.ini"));
    assert_non_null(strstr(html, "p&lt;img src=x onerror=alert(1)&gt;&quot;&#39;&amp;"));
    /* and the figure's link percent-encoded: no space, quote or angle bracket */
    assert_non_null(strstr(html, "src=\"profile_p%3Cimg%20src%3Dx%20onerror%3Dalert%281%29%3E%22%27"));
    int tags = 0;
    for (const char *p = strchr(html, '<'); p; p = strchr(p + 1, '<')) {
        char name[32];
        int n = 0;
        const char *q = p + 1;
        if (*q == '/')
            q++;
        while (n < 31 && (isalnum((unsigned char)*q) || *q == '!'))
            name[n++] = (char)tolower((unsigned char)*q++);
        name[n] = '\0';
        if (!own_tag(name))
            fail_msg("foreign tag '%s' at: %.60s", name, p);
        /* inside a tag, every attribute value is quoted and holds no '<' */
        const char *end = strchr(p, '>');
        assert_non_null(end);
        assert_null(memchr(p + 1, '<', (size_t)(end - p - 1)));
        tags++;
    }
    assert_true(tags > 50);
    free(html);
    free(tr);
    free(st);
    free(sz);
    free(r);
    vc_test_rmtree(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_hostile_names),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
