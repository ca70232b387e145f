/* cmd_run.c - `vcoil run DESIGN -o DIR`: the whole pipeline, stage by stage, into
 * DIR. Each stage is the sub-command a user would run (same code, same output
 * files), called in-process with its JSON captured; DIR/results.json gathers them
 * and DIR/report.html shows them with the figures. */
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "actuator/actuator.h"
#include "cli/cli.h"
#include "core/fileio.h"

static const char USAGE[] =
    "usage: vcoil run DESIGN -o DIR [--set S.K=V]... [--json]\n"
    "Runs the pipeline on DESIGN into DIR: the effective design (design.ini), the analytic\n"
    "model, the force profiles of optim.profiles (CSV and plots), the presizing with both\n"
    "solvers (size_map.png, size_history.png), the FEM verification at the design\n"
    "(fem_field.png, fem.vtu) and Kf over the stroke (fem_stroke.csv/png), the transient\n"
    "check of every profile with the FEM's Kf(x) where plant.kf / control.kf are auto (the\n"
    "controller compensating it; transient_NAME_*.png), the firmware header with that table\n"
    "(actuator_params.h), then results.json and report.html. Exit 4 when a transient\n"
    "check fails (everything is still written).\n";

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

/* Run a sub-command with `--json` and return its parsed stdout (NULL on failure,
 * *rc its exit code; a failed check, exit 4, still returns its JSON). Its stderr
 * (human summary, progress) goes to ours. */
static cJSON *stage(int (*cmd)(int, char **), const char *const *args, int nargs,
                    const vc_cli_common *c, int *rc)
{
    char *argv[96];
    int n = 0;
    for (int i = 0; i < nargs && n < 80; i++)
        argv[n++] = (char *)args[i];
    for (int i = 0; i < c->n_sets && n < 94; i++) {
        argv[n++] = (char *)"--set";
        argv[n++] = (char *)c->sets[i];
    }
    argv[n++] = (char *)"--json";
    argv[n] = NULL;
    char tmp[] = "/tmp/vcoil_stage_XXXXXX";
    int fd = mkstemp(tmp);
    if (fd < 0) {
        *rc = VC_EXIT_NUMERIC;
        return NULL;
    }
    fflush(stdout);
    int saved = dup(STDOUT_FILENO);
    dup2(fd, STDOUT_FILENO);
    close(fd);
    *rc = cmd(n, argv);
    fflush(stdout);
    dup2(saved, STDOUT_FILENO);
    close(saved);
    char *text = NULL;
    vc_error err;
    cJSON *j = NULL;
    if ((*rc == VC_EXIT_OK || *rc == VC_EXIT_CHECK) && vc_file_read_all(tmp, &text, NULL, &err) == VC_OK)
        j = cJSON_Parse(text);
    free(text);
    unlink(tmp);
    return j;
}

static double jnum(const cJSON *o, const char *key)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, key);
    return cJSON_IsNumber(v) ? v->valuedouble : 0.0 / 0.0;
}

static void row(FILE *fp, const char *name, const char *fmt, double v)
{
    fprintf(fp, "<tr><th>%s</th><td>", name);
    fprintf(fp, fmt, v);
    fprintf(fp, "</td></tr>\n");
}

static int write_report(const char *path, const char *design, const cJSON *root, vc_error *err)
{
    vc_afile f;
    if (vc_afile_open(&f, path, &design, 1, err) != VC_OK)
        return -1;
    FILE *fp = f.fp;
    fprintf(fp, "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>vcoil report</title>\n"
                "<style>body{font-family:sans-serif;max-width:60em;margin:2em auto}"
                "td,th{padding:2px 10px;text-align:left}img{max-width:100%%}</style></head><body>\n");
    fprintf(fp, "<h1>vcoil report</h1>\n<p>Design: <code>%s</code> (effective values in "
                "<a href=\"design.ini\">design.ini</a>, all numbers in "
                "<a href=\"results.json\">results.json</a>)</p>\n",
            design);
    const cJSON *m = cJSON_GetObjectItem(root, "model");
    if (m) {
        fprintf(fp, "<h2>Analytic actuator (paper 2.5)</h2>\n<table>\n");
        row(fp, "gap e", "%.4g mm", jnum(m, "e_m") * 1e3);
        row(fp, "magnet thickness D", "%.4g mm", jnum(m, "D_m") * 1e3);
        row(fp, "gap field B (analytic)", "%.4g T", jnum(m, "B_gap_T"));
        row(fp, "turns N", "%.6g", jnum(m, "N_turns"));
        row(fp, "resistance R", "%.4g ohm", jnum(m, "R_ohm"));
        row(fp, "coil mass", "%.4g g", jnum(m, "mass_kg") * 1e3);
        row(fp, "force constant Kf", "%.4g N/A", jnum(m, "Kf_N_per_A"));
        row(fp, "inductance L (estimate)", "%.4g mH", jnum(m, "L_H") * 1e3);
        fprintf(fp, "</table>\n");
    }
    const cJSON *pl = cJSON_GetObjectItem(root, "profiles");
    if (pl && cJSON_GetArraySize(pl) > 0) {
        fprintf(fp, "<h2>Force profiles (paper Fig. 10)</h2>\n<table>\n<tr><th>profile</th><th>duration s</th>"
                    "<th>F peak N</th><th>F rms N</th><th>peak dF/dt N/ms</th><th>v peak m/s</th>"
                    "<th>int F_act^2 dt N^2 s</th><th>E_j at the design J</th></tr>\n");
        const cJSON *q;
        cJSON_ArrayForEach(q, pl)
        {
            fprintf(fp, "<tr><td>%s</td><td>%.3g</td><td>%.4g</td><td>%.4g</td><td>%.4g</td><td>%.3g</td>"
                        "<td>%.4g</td><td>%.4g</td></tr>\n",
                    cJSON_GetObjectItem(q, "name")->valuestring, jnum(q, "duration_s"), jnum(q, "F_peak_N"),
                    jnum(q, "F_rms_N"), jnum(q, "dFdt_peak_N_per_s") * 1e-3, jnum(q, "v_peak_m_per_s"),
                    jnum(q, "F_act_sq_integral_N2s"), jnum(q, "E_j_J"));
        }
        fprintf(fp, "</table>\n");
        cJSON_ArrayForEach(q, pl)
        {
            const cJSON *img = cJSON_GetObjectItem(q, "plot");
            if (cJSON_IsString(img))
                fprintf(fp, "<p><img src=\"%s\" alt=\"profile\"></p>\n", img->valuestring);
        }
    }
    const cJSON *s = cJSON_GetObjectItem(root, "size");
    if (s) {
        fprintf(fp, "<h2>Presizing (paper 2.5.1, Table 1)</h2>\n<table>\n<tr><th>profile</th><th>solver</th>"
                    "<th>h_b mm</th><th>l_b mm</th><th>E_j J</th><th>P_j W</th><th>mass g</th>"
                    "<th>evaluations</th></tr>\n");
        const cJSON *pr;
        cJSON_ArrayForEach(pr, cJSON_GetObjectItem(s, "profiles"))
        {
            for (int k = 0; k < 2; k++) {
                const cJSON *o = cJSON_GetObjectItem(pr, k ? "nlopt" : "ipopt");
                if (!o)
                    continue;
                fprintf(fp, "<tr><td>%s</td><td>%s</td><td>%.3f</td><td>%.3f</td><td>%.4g</td><td>%.4g</td>"
                            "<td>%.4g</td><td>%.0f</td></tr>\n",
                        cJSON_GetObjectItem(pr, "name")->valuestring, k ? "NLopt" : "Ipopt",
                        jnum(o, "h_b_m") * 1e3, jnum(o, "l_b_m") * 1e3, jnum(o, "E_j_J"),
                        jnum(o, "P_j_mean_W"), jnum(o, "mass_kg") * 1e3, jnum(o, "evaluations"));
            }
        }
        fprintf(fp, "</table>\n<p><img src=\"size_map.png\" alt=\"E_j map\"></p>\n"
                    "<p><img src=\"size_history.png\" alt=\"convergence\"></p>\n");
    }
    const cJSON *fe = cJSON_GetObjectItem(root, "fem");
    if (fe) {
        fprintf(fp, "<h2>FEM verification (paper 2.5.2)</h2>\n<table>\n");
        row(fp, "mean gap field over the upper bundle", "%.4f T", jnum(fe, "B_gap_mean_T"));
        row(fp, "analytic gap field", "%.4f T", jnum(fe, "B_gap_analytic_T"));
        row(fp, "iron |B| across the wall at y = 0", "%.3f T", jnum(fe, "B_wall_mid_T"));
        row(fp, "force constant Kf (FEM)", "%.4f N/A", jnum(fe, "Kf_N_per_A"));
        row(fp, "force at the design current (Lorentz)", "%.4f N", jnum(fe, "force_N"));
        row(fp, "same by Maxwell stress", "%.4f N", jnum(fe, "force_stress_N"));
        row(fp, "inductance L (FEM, active length)", "%.4f mH", jnum(fe, "L_H") * 1e3);
        fprintf(fp, "</table>\n<p><img src=\"fem_field.png\" alt=\"field map\"></p>\n");
        const cJSON *fs = cJSON_GetObjectItem(root, "fem_stroke");
        if (fs) {
            fprintf(fp, "<h3>Kf over the stroke (paper Fig. 16)</h3>\n<table>\n");
            row(fp, "maximum Kf", "%.4f N/A", jnum(fs, "Kf_max_N_per_A"));
            row(fp, "loss at -8 mm / +8 mm", "%.3g %%", 100 * jnum(fs, "loss_x_min"));
            row(fp, "82 % stroke limit (upper)", "%.3f mm", jnum(fs, "x_limit_hi_m") * 1e3);
            fprintf(fp, "</table>\n<p><img src=\"fem_stroke.png\" alt=\"Kf over the stroke\"></p>\n");
        }
    }
    const cJSON *tl = cJSON_GetObjectItem(root, "transient");
    if (tl && cJSON_GetArraySize(tl) > 0) {
        const cJSON *ks = cJSON_GetObjectItem(root, "transient_kf_source");
        fprintf(fp, "<h2>Transient check (paper 2.6, 3.2)</h2>\n<p>Kf of the plant and the controller: %s.</p>\n",
                cJSON_IsString(ks) ? ks->valuestring : "the design's");
        fprintf(fp, "<table>\n<tr><th>profile</th><th>V peak V</th>"
                    "<th>i peak A</th><th>j peak A/mm2</th><th>j rms A/mm2</th><th>P_j mean W</th>"
                    "<th>force error rms / peak N</th><th>pass</th></tr>\n");
        const cJSON *q;
        cJSON_ArrayForEach(q, tl)
        {
            fprintf(fp, "<tr><td>%s</td><td>%.4g</td><td>%.4g</td><td>%.3g</td><td>%.3g</td><td>%.3g</td>"
                        "<td>%.3g / %.3g</td><td>%s</td></tr>\n",
                    cJSON_GetObjectItem(q, "name")->valuestring, jnum(q, "V_peak_V"), jnum(q, "i_peak_A"),
                    jnum(q, "j_peak_A_per_mm2"), jnum(q, "j_rms_A_per_mm2"), jnum(q, "P_j_mean_W"),
                    jnum(q, "force_rms_error_N"), jnum(q, "force_peak_error_N"),
                    cJSON_IsTrue(cJSON_GetObjectItem(q, "pass")) ? "yes" : "NO");
        }
        fprintf(fp, "</table>\n");
        cJSON_ArrayForEach(q, tl)
        {
            const char *nm = cJSON_GetObjectItem(q, "name")->valuestring;
            fprintf(fp, "<p><img src=\"transient_%s_voltage.png\" alt=\"voltage\"> "
                        "<img src=\"transient_%s_force.png\" alt=\"force\"> "
                        "<img src=\"transient_%s_j.png\" alt=\"current density\"></p>\n",
                    nm, nm, nm);
        }
        fprintf(fp, "<p>Firmware parameters: <a href=\"actuator_params.h\">actuator_params.h</a></p>\n");
    }
    fprintf(fp, "</body></html>\n");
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
    char path[1200], p2[1200], p3[1200];
    cJSON *root = cJSON_CreateObject();
    char *ini = NULL;
    cJSON_AddStringToObject(root, "design", design);
    if (vc_mkdir_p(o.out, &err) != VC_OK)
        goto fail;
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

    enum { N_STAGES = 6 };
    fprintf(stderr, "[1/%d] analytic model\n", N_STAGES);
    const char *a_model[] = {"model", design};
    cJSON *j = stage(vc_cli_model, a_model, 2, &c, &rc);
    if (!j)
        goto stage_failed;
    cJSON_AddItemToObject(root, "model", j);

    /* the profiles the sizing uses: built-in kinds are generated into DIR (so the
     * run is reproducible from its own files), CSVs are checked where they are */
    fprintf(stderr, "[2/%d] force profiles (%s)\n", N_STAGES, df->d.optim.profiles);
    cJSON *jp = cJSON_AddArrayToObject(root, "profiles");
    char list[VC_DESIGN_STR], used[8192] = "";
    snprintf(list, sizeof list, "%s", df->d.optim.profiles);
    int np = 0;
    char resolved[8][VC_PATH_MAX]; /* CSV entries against the design's folder (core) */
    int n_res = vc_design_profiles(df, resolved, 8, &err);
    for (char *save = NULL, *tok = strtok_r(list, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        while (*tok == ' ')
            tok++;
        char csv[1200], png[1200];
        const char *src = np < n_res ? resolved[np] : tok;
        if (!strchr(tok, '/') && !strstr(tok, ".csv")) {
            snprintf(csv, sizeof csv, "%s/profile_%s.csv", o.out, tok);
            const char *a_gen[] = {"profile", "gen", tok, "-o", csv};
            cJSON *jg = stage(vc_cli_profile, a_gen, 5, &(vc_cli_common){0}, &rc);
            if (!jg)
                goto stage_failed;
            cJSON_Delete(jg);
            src = csv;
        }
        const char *base = strrchr(tok, '/');
        snprintf(png, sizeof png, "%s/profile_%.200s.png", o.out, base ? base + 1 : tok);
        const char *a_chk[] = {"profile", "check", src, "--plot", png, "--design", design};
        cJSON *jc = stage(vc_cli_profile, a_chk, 7, &c, &rc);
        if (!jc)
            goto stage_failed;
        cJSON_AddStringToObject(jc, "name", tok);
        cJSON_AddStringToObject(jc, "plot", png + strlen(o.out) + 1);
        cJSON_AddItemToArray(jp, jc);
        size_t u = strlen(used);
        if (u + strlen(src) + 2 >= sizeof used) {
            vc_error_set(&err, VC_ERR_INPUT, design, 0, "optim.profiles: too many or too long names");
            goto fail;
        }
        snprintf(used + u, sizeof used - u, "%s%s", np++ ? "," : "", src);
    }

    fprintf(stderr, "[3/%d] presizing (Ipopt and NLopt)\n", N_STAGES);
    snprintf(path, sizeof path, "%s/size_map.png", o.out);
    snprintf(p2, sizeof p2, "%s/size_history.png", o.out);
    /* the sizing reads the profiles just written, as optim.profiles */
    vc_cli_common cs = c;
    char set_prof[8192 + 32];
    snprintf(set_prof, sizeof set_prof, "optim.profiles=%s", used);
    if (cs.n_sets < VC_CLI_MAX_SETS)
        cs.sets[cs.n_sets++] = set_prof;
    const char *a_size[] = {"size", design, "--optimizer", "both", "--plot", path, "--history", p2};
    j = stage(vc_cli_size, a_size, 8, &cs, &rc);
    if (!j)
        goto stage_failed;
    cJSON_AddItemToObject(root, "size", j);

    fprintf(stderr, "[4/%d] FEM verification at the design (magnets and coil current)\n", N_STAGES);
    snprintf(path, sizeof path, "%s/fem_field.png", o.out);
    snprintf(p3, sizeof p3, "%s/fem.vtu", o.out);
    const char *a_fem[] = {"fem", design, "--current", "design", "--plot", path, "--vtk", p3};
    j = stage(vc_cli_fem, a_fem, 8, &c, &rc);
    if (!j)
        goto stage_failed;
    cJSON_AddItemToObject(root, "fem", j);

    /* The transient check and the firmware header use the FEM's Kf where the design
     * leaves plant.kf / control.kf at auto: the FEM sees the iron's saturation and the
     * fringing that the circuit formula ignores (paper 2.5.2 verifies the presizing the
     * same way). L stays the analytic estimate: the 2-D FEM's L leaves out the end turns
     * (paper Table 2: 10.3 mH FEM 3-D, 10.6 mH measured), so it would understate L di/dt. */
    vc_cli_common ct = c;
    char set_pkf[96], set_ckf[96];
    double kf_fem = jnum(j, "Kf_N_per_A");
    if (isfinite(kf_fem) && kf_fem > 0) {
        snprintf(set_pkf, sizeof set_pkf, "plant.kf=%.17g N/A", kf_fem);
        snprintf(set_ckf, sizeof set_ckf, "control.kf=%.17g N/A", kf_fem);
        if (df->d.plant.kf_N_per_A == 0 && ct.n_sets < VC_CLI_MAX_SETS)
            ct.sets[ct.n_sets++] = set_pkf;
        if (df->d.control.kf_N_per_A == 0 && ct.n_sets < VC_CLI_MAX_SETS)
            ct.sets[ct.n_sets++] = set_ckf;
        fprintf(stderr, "  transient and firmware use the FEM's Kf %.4g N/A where the design says auto\n",
                kf_fem);
        char src_txt[256];
        snprintf(src_txt, sizeof src_txt, "%s, %s",
                 df->d.plant.kf_N_per_A == 0 ? "plant: the FEM's Kf over the stroke (fem_stroke.csv)"
                                             : "plant: the design's plant.kf",
                 df->d.control.kf_N_per_A == 0
                     ? "controller: the FEM's Kf at rest, compensating Kf(x) with the same table"
                     : "controller: the design's control.kf");
        cJSON_AddStringToObject(root, "transient_kf_source", src_txt);
    }

    /* Kf over the stroke (paper Fig. 16): where Kf is the FEM's, the plant gets the
     * whole Kf(x) and the firmware compensates it */
    char kfx_csv[1200];
    snprintf(kfx_csv, sizeof kfx_csv, "%s/fem_stroke.csv", o.out);
    snprintf(path, sizeof path, "%s/fem_stroke.png", o.out);
    const char *a_st[] = {"fem", design, "--stroke", "-8mm:8mm:17", "--csv", kfx_csv, "--plot", path};
    j = stage(vc_cli_fem, a_st, 8, &c, &rc);
    if (!j)
        goto stage_failed;
    cJSON_AddItemToObject(root, "fem_stroke", j);
    int plant_kfx = df->d.plant.kf_N_per_A == 0, ctl_kfx = df->d.control.kf_N_per_A == 0;

    /* the transient check of every profile: a failed check is a result, not a stop */
    fprintf(stderr, "[5/%d] transient check (drive, coil circuit, firmware loop)\n", N_STAGES);
    int checks_failed = 0;
    cJSON *jt = cJSON_AddArrayToObject(root, "transient");
    for (char *save = NULL, *tok = strtok_r(used, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        const char *base = strrchr(tok, '/');
        char name[300], prefix[1200];
        snprintf(name, sizeof name, "%s", base ? base + 1 : tok);
        char *dot = strstr(name, ".csv");
        if (dot)
            *dot = '\0';
        if (strncmp(name, "profile_", 8) == 0)
            memmove(name, name + 8, strlen(name + 8) + 1);
        snprintf(prefix, sizeof prefix, "%s/transient_%s", o.out, name);
        const char *a_tr[] = {"transient", design, "--profile", tok, "--plot", prefix,
                              "--kfx", kfx_csv, "--kfx-comp"};
        cJSON *jr = stage(vc_cli_transient, a_tr, plant_kfx ? (ctl_kfx ? 9 : 8) : 6, &ct, &rc);
        if (!jr)
            goto stage_failed;
        if (rc == VC_EXIT_CHECK)
            checks_failed = 1;
        cJSON_AddStringToObject(jr, "name", name);
        cJSON_AddItemToArray(jt, jr);
    }

    fprintf(stderr, "[6/%d] firmware parameter header\n", N_STAGES);
    snprintf(path, sizeof path, "%s/actuator_params.h", o.out);
    const char *a_fw[] = {"firmware", design, "-o", path, "--kfx", kfx_csv};
    j = stage(vc_cli_firmware, a_fw, ctl_kfx ? 6 : 4, &ct, &rc);
    if (!j)
        goto stage_failed;
    cJSON_AddItemToObject(root, "firmware", j);

    snprintf(path, sizeof path, "%s/report.html", o.out);
    if (write_report(path, design, root, &err) != 0)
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
    fprintf(stderr, "wrote %s/results.json and %s/report.html with its figures\n", o.out, o.out);
    cJSON_Delete(root);
    free(ini);
    vc_design_free(&df);
    if (checks_failed) {
        fprintf(stderr, "vcoil: error: a transient check failed (see the report)\n");
        return VC_EXIT_CHECK;
    }
    return VC_EXIT_OK;
stage_failed:
    fprintf(stderr, "vcoil: error: run stopped: a stage failed (exit %d); see the message above\n", rc);
    cJSON_Delete(root);
    free(ini);
    vc_design_free(&df);
    return rc ? rc : VC_EXIT_NUMERIC;
fail:
    cJSON_Delete(root);
    free(ini);
    vc_design_free(&df);
    return vc_cli_fail(&err);
}
