/* app_study_out.c - the rendering of a study's result for `vcoil study`: the summary
 * text and the JSON, both read from the statistics study.json holds (study/study.h,
 * docs/study.md). */
#include <math.h>
#include <stdio.h>

#include "app/app.h"

/* ---- rendering ---- */

static const cJSON *get(const cJSON *j, const char *a, const char *b)
{
    const cJSON *x = cJSON_GetObjectItemCaseSensitive(j, a);
    return b ? cJSON_GetObjectItemCaseSensitive(x, b) : x;
}

static double num(const cJSON *j, const char *k)
{
    const cJSON *x = cJSON_GetObjectItemCaseSensitive(j, k);
    return cJSON_IsNumber(x) ? x->valuedouble : (double)NAN;
}

void vc_app_study_render_text(FILE *fp, const char *design, const vc_study_result *r)
{
    fprintf(fp, "study of %s: %d of %d points (%s)\n", design ? design : "(merged shards)", r->n_rows,
            r->n_points, r->meta);
    if (r->solves)
        fprintf(fp, "  FEM solves          %d (%d on the nominal mesh, reused), %.1f s: %.1f solves/s\n",
                r->solves, r->reused, r->elapsed_s, r->solves / fmax(r->elapsed_s, 1e-9));
    if (!r->summary)
        return;
    const cJSON *kf = get(r->summary, "outputs", "Kf_N_per_A");
    double m = num(kf, "mean"), sd = num(kf, "sd");
    fprintf(fp, "  Kf                  mean %.4f N/A, SD %.4f N/A (%.2f %%), 5..95 %% %.4f..%.4f, "
                "range %.4f..%.4f\n",
            m, sd, 100 * sd / m, num(kf, "p05"), num(kf, "p95"), num(kf, "min"), num(kf, "max"));
    const cJSON *ke = get(r->summary, "outputs", "Kf_end_N_per_A");
    fprintf(fp, "  Kf at the stroke end mean %.4f N/A, SD %.4f N/A\n", num(ke, "mean"), num(ke, "sd"));
    const cJSON *mg = get(r->summary, "outputs", "margin");
    fprintf(fp, "  transient check     %.1f %% pass; worst margin mean %.3f, 5 %% %.3f (closest to its limit:",
            100 * num(r->summary, "pass_fraction"), num(mg, "mean"), num(mg, "p05"));
    const cJSON *e;
    cJSON_ArrayForEach(e, cJSON_GetObjectItemCaseSensitive(r->summary, "worst_check_points"))
    {
        fprintf(fp, " %s %d", e->string, e->valueint);
    }
    fprintf(fp, ")\n");
    const cJSON *fn = get(r->summary, "force_error", "nominal_kf");
    const cJSON *fc = get(r->summary, "force_error", "per_key_fit_kf");
    fprintf(fp, "  force error         one nominal Kf: RMS %.2f %%, worst %.2f %%; per-key fit kf: "
                "RMS %.3f %%, worst %.3f %%\n",
            100 * num(fn, "rms"), 100 * num(fn, "max_abs"), 100 * num(fc, "rms"), 100 * num(fc, "max_abs"));
    const cJSON *sk = get(r->summary, "sensitivity", "Kf_N_per_A");
    fprintf(fp, "  sensitivity of Kf   (standardised regression coefficients, R^2 %.5f)\n",
            num(sk, "r2"));
    int q = 0;
    cJSON_ArrayForEach(e, cJSON_GetObjectItemCaseSensitive(sk, "ranking"))
    {
        fprintf(fp, "    %d. %-28s %+.3f", ++q, cJSON_GetObjectItemCaseSensitive(e, "key")->valuestring,
                num(e, "src"));
        if (cJSON_GetObjectItemCaseSensitive(e, "src_lo"))
            fprintf(fp, "  (95 %% bootstrap interval %+.3f..%+.3f)", num(e, "src_lo"), num(e, "src_hi"));
        fprintf(fp, "\n");
    }
}

cJSON *vc_app_study_render_json(const vc_study_result *r)
{
    cJSON *j = r->summary ? cJSON_Duplicate(r->summary, 1) : cJSON_CreateObject();
    cJSON_AddNumberToObject(j, "rows", r->n_rows);
    cJSON_AddNumberToObject(j, "fem_solves", r->solves);
    cJSON_AddNumberToObject(j, "fem_solves_mesh_reused", r->reused);
    vc_app_json_num(j, "elapsed_s", r->elapsed_s);
    return j;
}
