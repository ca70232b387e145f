/* cmd_run.c - `vcoil run DESIGN -o DIR`: the pipeline, stage by stage, into DIR.
 * Stages that exist today: the effective design and the analytic model. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "actuator/actuator.h"
#include "cli/cli.h"
#include "core/fileio.h"

static const char USAGE[] =
    "usage: vcoil run DESIGN -o DIR [--set S.K=V]... [--json]\n"
    "Runs the pipeline on DESIGN and writes DIR/results.json, DIR/design.ini (the\n"
    "effective design) and DIR/report.html. Stages: analytic model.\n";

typedef struct {
    const char *out;
} run_opts;

static int on_opt(const char *name, const char *value, void *user)
{
    run_opts *o = user;
    if (strcmp(name, "-o") == 0)
        o->out = value;
    return 0;
}

static int write_report(const char *path, const char *design, const vc_actuator *a,
                        const vc_actuator_params *p, vc_error *err)
{
    vc_afile f;
    if (vc_afile_open(&f, path, &design, 1, err) != VC_OK)
        return -1;
    FILE *fp = f.fp;
    fprintf(fp, "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>vcoil report</title>\n"
                "<style>body{font-family:sans-serif;max-width:50em;margin:2em auto}"
                "td,th{padding:2px 10px;text-align:left}</style></head><body>\n");
    fprintf(fp, "<h1>vcoil report</h1>\n<p>Design: <code>%s</code></p>\n", design);
    fprintf(fp, "<h2>Analytic actuator (paper 2.5)</h2>\n<table>\n");
    fprintf(fp, "<tr><th>gap e</th><td>%.4g mm</td></tr>\n", a->e_m * 1e3);
    fprintf(fp, "<tr><th>magnet thickness D</th><td>%.4g mm</td></tr>\n", a->D_m * 1e3);
    fprintf(fp, "<tr><th>gap field B (%s)</th><td>%.4g T</td></tr>\n",
            vc_b_formula_str(p->b_formula), a->B_T);
    fprintf(fp, "<tr><th>turns N</th><td>%.6g</td></tr>\n", a->N);
    fprintf(fp, "<tr><th>resistance R</th><td>%.4g ohm</td></tr>\n", a->R_ohm);
    fprintf(fp, "<tr><th>coil mass</th><td>%.4g g</td></tr>\n", a->mass_kg * 1e3);
    fprintf(fp, "<tr><th>force constant Kf</th><td>%.4g N/A</td></tr>\n", a->Kf_N_per_A);
    fprintf(fp, "<tr><th>inductance L (estimate)</th><td>%.4g mH</td></tr>\n", a->L_H * 1e3);
    fprintf(fp, "</table>\n</body></html>\n");
    return vc_afile_commit(&f, err) == VC_OK ? 0 : -1;
}

int vc_cli_run(int argc, char **argv)
{
    static const char *const own[] = {"-o", NULL};
    vc_cli_common c;
    run_opts o = {0};
    int rc = vc_cli_parse(argc, argv, own, NULL, &c, on_opt, &o);
    if (rc)
        return rc;
    if (c.help) {
        fputs(USAGE, stdout);
        return VC_EXIT_OK;
    }
    if (c.n_pos != 1 || !o.out) {
        fputs(USAGE, stderr);
        return VC_EXIT_USAGE;
    }
    const char *design = c.pos[0];
    vc_design_file *df = NULL;
    rc = vc_cli_load_design(design, &c, &df);
    if (rc)
        return rc;
    vc_error err;
    vc_error_clear(&err);
    char path[1200];
    cJSON *root = NULL;
    char *ini = NULL;
    if (vc_mkdir_p(o.out, &err) != VC_OK)
        goto fail;

    fprintf(stderr, "[1/1] analytic model\n");
    vc_actuator_params p;
    double h_b, l_b;
    vc_actuator_params_from_design(&df->d, &p, &h_b, &l_b);
    vc_actuator a;
    if (vc_actuator_eval(&p, h_b, l_b, &a, NULL, NULL, &err) != VC_OK) {
        snprintf(err.file, sizeof err.file, "%s", design);
        goto fail;
    }
    root = cJSON_CreateObject();
    cJSON_AddStringToObject(root, "design", design);
    cJSON_AddItemToObject(root, "model", vc_cli_model_json(df, &a, &p));

    ini = vc_design_to_ini(df);
    if (!ini) {
        vc_error_set(&err, VC_ERR_NOMEM, NULL, 0, "out of memory");
        goto fail;
    }
    snprintf(path, sizeof path, "%s/design.ini", o.out);
    if (vc_file_same(path, design)) {
        vc_error_set(&err, VC_ERR_INPUT, path, 0, "refusing to overwrite the input design");
        goto fail;
    }
    if (vc_file_write_all(path, ini, strlen(ini), &err) != VC_OK)
        goto fail;
    snprintf(path, sizeof path, "%s/report.html", o.out);
    if (write_report(path, design, &a, &p, &err) != 0)
        goto fail;
    char *text = cJSON_Print(root);
    if (!text) {
        vc_error_set(&err, VC_ERR_NOMEM, NULL, 0, "out of memory");
        goto fail;
    }
    snprintf(path, sizeof path, "%s/results.json", o.out);
    vc_status s = vc_file_write_all(path, text, strlen(text), &err);
    if (s == VC_OK && c.json)
        puts(text);
    cJSON_free(text);
    if (s != VC_OK)
        goto fail;
    fprintf(stderr, "wrote %s/results.json, %s/design.ini, %s/report.html\n", o.out, o.out, o.out);
    fprintf(stderr, "R = %.4g ohm, Kf = %.4g N/A, B = %.4g T, mass = %.4g g, L = %.4g mH\n", a.R_ohm,
            a.Kf_N_per_A, a.B_T, a.mass_kg * 1e3, a.L_H * 1e3);
    cJSON_Delete(root);
    free(ini);
    vc_design_free(&df);
    return VC_EXIT_OK;
fail:
    cJSON_Delete(root);
    free(ini);
    vc_design_free(&df);
    return vc_cli_fail(&err);
}
