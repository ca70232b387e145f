/* app_run_round.c - `vcoil run` on a round design (docs/round.md, "vcoil run"):
 * the round FEM at rest, Bl(x), Le(x) and the force over the stroke, F(i), and
 * the field map with flux lines (contours of psi = 2 pi r A_phi), into the
 * run's folder with report.html and results.json. The stages of the flat
 * pipeline whose models are planar (the analytic circuit, the haptic loop) are
 * skipped, each with a line saying so: a result, not a failure. The presizing
 * stage evaluates the round winding and disc circuit. The profiles are generated, the transient check runs on the round
 * plant (Kf(x) = Bl(x), Le, the winding's R and mass) and the firmware header
 * is written for that plant. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "app/app.h"
#include "app/plot.h"
#include "core/fileio.h"

#define TEXT(o, ...) ((o)->text ? fprintf((o)->text, __VA_ARGS__) : 0)

static void skip(const vc_app_run_opts *o, vc_app_run_round *rr, int k, const char *stage,
                 const char *why)
{
    TEXT(o, "[%d/7] %s: skipped for a round design (%s)\n", k, stage, why);
    if (rr->n_skipped < VC_APP_RUN_ROUND_SKIP)
        snprintf(rr->skipped[rr->n_skipped++], sizeof rr->skipped[0], "%s: %s", stage, why);
}

static vc_status field_plot(const vc_design *d, const vc_app_run_opts *o, vc_app_run_round *rr,
                            vc_error *err)
{
    vc_fem_round_map map;
    rr->map_current_A = rr->fem.out.current_A;
    vc_status st = vc_fem_round_map_solve(d, 0.0, rr->map_current_A, 160, 200, &map, err);
    if (st != VC_OK)
        return st;
    char path[1200], title[160];
    snprintf(path, sizeof path, "%s/fem_field.png", o->out);
    snprintf(title, sizeof title, "|B| and flux lines (2 pi r A_phi), coil at rest, %.3g A",
             rr->map_current_A);
    st = vc_app_round_plot_map(&map, path, title, err);
    vc_fem_round_map_free(&map);
    return st;
}

static vc_status stroke_plot(const vc_app_run_opts *o, const vc_app_run_round *rr, vc_error *err)
{
    const vc_app_round_stroke_result *s = &rr->stroke;
    double x[VC_APP_STROKE_MAX], le[VC_APP_STROKE_MAX];
    for (int i = 0; i < s->n; i++) {
        x[i] = s->x_m[i] * 1e3;
        le[i] = s->Le_H[i] * 1e3;
    }
    vc_series bl = {"Bl", x, s->Bl_N_per_A, s->n, VC_LINE_SOLID, 1};
    vc_series l = {"Le", x, le, s->n, VC_LINE_SOLID, 2};
    vc_series f[3] = {{"Lorentz", x, s->F_N, s->n, VC_LINE_SOLID, 1},
                      {"stress", x, s->F_stress_N, s->n, VC_LINE_DASHED, 9},
                      {"i^2 dLe/dx / 2", x, s->F_rel_N, s->n, VC_LINE_SOLID, 3}};
    vc_panel p[3] = {{"Bl (N/A)", &bl, 1, 0}, {"Le (mH)", &l, 1, 0}, {"F (N)", f, 3, 0}};
    char path[1200], title[120];
    snprintf(path, sizeof path, "%s/fem_stroke.png", o->out);
    snprintf(title, sizeof title, "Bl(x), Le(x) and the force at %.3g A (round FEM)", s->i_A[0]);
    vc_figure fig = {title, "coil position x (mm)", 0, 0, 0};
    return vc_plot_panels(path, &fig, p, 3, err);
}

static vc_status current_plot(const vc_app_run_opts *o, const vc_app_run_round *rr, vc_error *err)
{
    const vc_app_round_current_result *c = &rr->cur;
    double bl0[VC_APP_STROKE_MAX];
    for (int k = 0; k < c->n; k++)
        bl0[k] = c->Bl0_N_per_A;
    vc_series f[2] = {{"Lorentz", c->i_A, c->F_N, c->n, VC_LINE_SOLID, 1},
                      {"stress", c->i_A, c->F_stress_N, c->n, VC_LINE_DASHED, 9}};
    vc_series b[2] = {{"F / i", c->i_A, c->Bl_eff_N_per_A, c->n, VC_LINE_POINTS, 2},
                      {"Bl(0 A)", c->i_A, bl0, c->n, VC_LINE_DASHED, 1}};
    vc_panel p[2] = {{"F (N)", f, 2, 0}, {"F / i (N/A)", b, 2, 0}};
    char path[1200];
    snprintf(path, sizeof path, "%s/fem_current.png", o->out);
    vc_figure fig = {"F(i) with the coil at rest (round FEM)", "current i (A)", 0, 0, 0};
    return vc_plot_panels(path, &fig, p, 2, err);
}

/* optim.profiles as files: a built-in kind generated into the folder, a CSV as
 * vc_design_profiles resolved it. */
static vc_status round_profiles(const vc_design_file *df, const vc_app_run_opts *o,
                                vc_app_run_round *rr, vc_error *err)
{
    char resolved[VC_APP_RUN_ROUND_PROFILES][VC_PATH_MAX];
    int n_res = vc_design_profiles(df, resolved, VC_APP_RUN_ROUND_PROFILES, err);
    if (n_res < 0)
        return err->status;
    char list[VC_DESIGN_STR];
    snprintf(list, sizeof list, "%s", df->d.optim.profiles);
    int k = 0;
    for (char *save = NULL, *tok = strtok_r(list, ",", &save); tok && k < n_res;
         tok = strtok_r(NULL, ",", &save), k++) {
        while (*tok == ' ')
            tok++;
        const char *base = strrchr(tok, '/');
        snprintf(rr->tran_name[k], sizeof rr->tran_name[k], "%.200s", base ? base + 1 : tok);
        char *dot = strstr(rr->tran_name[k], ".csv");
        if (dot)
            *dot = '\0';
        snprintf(rr->tran_src[k], sizeof rr->tran_src[k], "%.1100s", resolved[k]);
        if (strchr(tok, '/') || strstr(tok, ".csv"))
            continue;
        vc_app_profile_gen_opts go;
        memset(&go, 0, sizeof go);
        snprintf(rr->tran_src[k], sizeof rr->tran_src[k], "%s/profile_%.200s.csv", o->out, tok);
        go.out = rr->tran_src[k];
        go.data_dir = df->d.files.data;
        vc_error e;
        vc_error_clear(&e);
        if (vc_profile_kind_parse(tok, &go.kind, &e) != VC_OK)
            return vc_error_set(err, VC_ERR_USAGE, NULL, 0, "%s", e.msg);
        vc_gen_opts_default(&go.go);
        vc_app_profile_gen_result g;
        vc_status st = vc_app_profile_gen(&go, &g, err);
        vc_app_profile_gen_free(&g);
        if (st != VC_OK)
            return st;
        TEXT(o, "  wrote %s\n", rr->tran_src[k]);
    }
    rr->n_tran = k;
    return VC_OK;
}

/* The transient check of each profile on the round plant: Kf(x) the stroke's Bl(x)
 * (the controller compensates it with the same table), L the FEM's Le at rest, R and
 * the moving mass of the winding (src/actuator/actuator_round.c). A failed check is
 * a result, not a stop. */
static vc_status round_transient(const vc_design_file *df, const vc_app_run_opts *o,
                                 vc_app_run_round *rr, vc_error *err)
{
    rr->dt = df->d;
    if (rr->dt.plant.kf_N_per_A == 0)
        rr->dt.plant.kf_N_per_A = rr->fem.out.Kf_N_per_A;
    if (rr->dt.plant.l_H == 0)
        rr->dt.plant.l_H = rr->fem.out.L_incremental_H; /* dpsi/di at the design current */
    TEXT(o, "  the plant: Kf(x) = the stroke's Bl(x) (Bl %.4g N/A at rest), L = Le at rest "
            "%.4g mH\n", rr->dt.plant.kf_N_per_A, rr->dt.plant.l_H * 1e3);
    for (int k = 0; k < rr->n_tran; k++) {
        vc_profile *prof = NULL;
        vc_status st = vc_app_get_profile(rr->tran_src[k], df->d.files.action, &prof, err);
        if (st != VC_OK)
            return st;
        char plot[1400];
        snprintf(plot, sizeof plot, "%s/transient_%s", o->out, rr->tran_name[k]);
        vc_app_transient_opts to;
        memset(&to, 0, sizeof to);
        vc_ctl_opts_default(&to.co);
        to.profile = prof;
        to.profile_name = rr->tran_src[k];
        to.plot = plot;
        to.kfx_n = rr->stroke.n;
        to.kfx_y = rr->stroke.x_m;
        to.kfx_k = rr->stroke.Bl_N_per_A;
        to.kfx_comp = df->d.control.kf_N_per_A == 0;
        st = vc_app_transient(&rr->dt, o->design, &to, &rr->tran[k], err);
        if (st == VC_OK && o->text)
            vc_app_transient_render_text(o->text, o->design, &to, &rr->tran[k]);
        vc_profile_free(&prof);
        if (st != VC_OK)
            return st;
        const vc_tran_result *t = rr->tran[k].r;
        if (!t->pass) {
            rr->checks_failed = 1;
            size_t len = strlen(rr->advice);
            for (int f = 0; f < t->n_failed && len + 80 < sizeof rr->advice; f++) {
                snprintf(rr->advice + len, sizeof rr->advice - len, "%s%s: %s",
                         len ? "; " : "", rr->tran_name[k], t->failed[f]);
                len = strlen(rr->advice);
            }
        }
    }
    return VC_OK;
}

/* The firmware header on the transient's plant (rr->dt: plant.kf / plant.l the FEM's
 * where the design leaves them auto) with the stroke's Bl(x) as its Kf(x) table when
 * the controller's Kf is auto, as the transient check ran. */
static vc_status round_firmware(const vc_design_file *df, const vc_app_run_opts *o,
                                vc_app_run_round *rr, vc_error *err)
{
    snprintf(rr->fw_path, sizeof rr->fw_path, "%s/actuator_params.h", o->out);
    vc_app_firmware_opts *fo = &rr->fw_opts;
    vc_ctl_opts_default(&fo->co);
    fo->out = rr->fw_path;
    fo->kfx_source = "fem_stroke.csv";
    if (df->d.control.kf_N_per_A == 0) {
        fo->co.kfx_n = rr->stroke.n;
        fo->co.kfx_y_m = rr->stroke.x_m;
        fo->co.kfx_N_per_A = rr->stroke.Bl_N_per_A;
    }
    vc_status st = vc_app_firmware(&rr->dt, o->design, fo, &rr->fw, err);
    if (st != VC_OK && err->file[0] == '\0')
        snprintf(err->file, sizeof err->file, "%s", o->design);
    if (st == VC_OK && o->text)
        vc_app_firmware_render_text(o->text, o->design, fo, &rr->fw);
    return st;
}

/* The round presizing models at the design's coil (whole turns, as the FEM counts):
 * the winding and the disc circuit (actuator_round.c); a design they do not cover (a
 * ring magnet, a top plate) skips the stage with the reason. */
static void presizing(const vc_design *d, const vc_app_run_opts *o, vc_app_run_round *rr)
{
    vc_error e;
    vc_error_clear(&e);
    double dep = d->round.coil_depth_m, hei = d->round.coil_height_m;
    if (vc_actuator_round_eval(d, dep, hei, 0, &rr->winding, NULL, NULL, &e) != VC_OK ||
        vc_actuator_round_circuit_eval(d, dep, hei, &rr->winding, NULL, NULL, &rr->circuit,
                                       NULL, NULL, &e) != VC_OK) {
        char why[160]; /* the message, bounded for the skipped list */
        snprintf(why, sizeof why, "%.150s", e.msg);
        skip(o, rr, 3, "presizing", why);
        return;
    }
    rr->have_circuit = 1;
    const vc_actuator_round *w = &rr->winding;
    const vc_actuator_round_circuit *c = &rr->circuit;
    TEXT(o, "[3/7] presizing (round: the winding and the disc circuit with leakage; `vcoil size` "
            "sizes the winding: docs/round.md, \"Sizing\")\n");
    TEXT(o, "  winding  %.0f turns, R %.4g ohm, moving mass %.4g g\n", w->N, w->R_ohm,
         w->mass_kg * 1e3);
    TEXT(o, "  circuit  leakage factor %.3f, B_gap %.4f T at the mean radius, Bl %.4f N/A\n",
         c->leakage_factor, c->B_gap_T, c->Bl_N_per_A);
}

vc_status vc_app_run_round_stages(const vc_design_file *df, const vc_app_run_opts *o,
                                  vc_app_run_round *rr, vc_error *err)
{
    const vc_design *d = &df->d;
    const char *later = "docs/round.md, \"Not done yet\"";
    memset(rr, 0, sizeof *rr);
    skip(o, rr, 1, "analytic model", "the circuit model is the flat actuator's; the round FEM "
                                     "gives Bl, Le and the force below");
    TEXT(o, "[2/7] force profiles (%s)\n", d->optim.profiles);
    vc_status st = round_profiles(df, o, rr, err);
    if (st != VC_OK)
        return st;
    presizing(d, o, rr);
    TEXT(o, "[4/7] FEM at the design, over the stroke and the current (round, axisymmetric)\n");
    vc_app_fem_opts fo;
    vc_app_fem_opts_default(&fo);
    fo.current_design = 1;
    st = vc_app_round_fem(d, &fo, &rr->fem, err);
    if (st != VC_OK)
        return st;
    if (o->text)
        vc_app_round_fem_render_text(o->text, o->design, &rr->fem);
    if (rr->have_circuit)
        TEXT(o, "  the circuit's Bl %.4f N/A against the FEM's: %+.2f %%\n",
             rr->circuit.Bl_N_per_A, 100 * (rr->circuit.Bl_N_per_A / rr->fem.out.Kf_N_per_A - 1));
    double imax = d->drive.current_max_A > 0 ? d->drive.current_max_A : rr->fem.out.current_A;
    char csv[1200], ccsv[1200];
    snprintf(csv, sizeof csv, "%s/fem_stroke.csv", o->out);
    snprintf(ccsv, sizeof ccsv, "%s/fem_current.csv", o->out);
    vc_app_stroke_opts so;
    memset(&so, 0, sizeof so);
    vc_app_fem_opts_default(&so.fem);
    so.fem.current_A = imax;
    double xs = d->round.stroke_m > 0 ? d->round.stroke_m : 2e-3;
    so.x_from_m = -xs;
    so.x_to_m = xs;
    so.steps = 11;
    so.csv = csv;
    if ((st = vc_app_round_stroke(d, &so, &rr->stroke, err)) != VC_OK)
        return st;
    if (o->text)
        vc_app_round_stroke_render_text(o->text, o->design, &rr->stroke);
    vc_app_fem_opts co;
    vc_app_fem_opts_default(&co);
    if ((st = vc_app_round_current(d, &co, -imax, imax, 5, ccsv, &rr->cur, err)) != VC_OK)
        return st;
    if (o->text)
        vc_app_round_current_render_text(o->text, o->design, &rr->cur);
    if ((st = field_plot(d, o, rr, err)) != VC_OK || (st = stroke_plot(o, rr, err)) != VC_OK ||
        (st = current_plot(o, rr, err)) != VC_OK)
        return st;
    TEXT(o, "  wrote %s, %s, fem_field.png, fem_stroke.png, fem_current.png\n", csv, ccsv);
    TEXT(o, "[5/7] transient check (drive, coil circuit, firmware loop; the round plant)\n");
    if ((st = round_transient(df, o, rr, err)) != VC_OK)
        return st;
    TEXT(o, "[6/7] firmware parameter header (the round plant, Kf(x) = the stroke's Bl(x))\n");
    if ((st = round_firmware(df, o, rr, err)) != VC_OK)
        return st;
    skip(o, rr, 7, "haptic loop", later);
    return VC_OK;
}

static void mm_cell(FILE *fp, double x)
{
    if (isnan(x))
        fputs("<td>beyond the sweep</td>", fp);
    else
        fprintf(fp, "<td>%+.3f mm</td>", x * 1e3);
}

/* report.html's sections (vc_app_run_round_report) */
static void report_fem(FILE *fp, const vc_fem_round_out *q)
{
    fprintf(fp, "<h2>Axisymmetric FEM at rest</h2>\n<table>\n"
                "<tr><th>mesh</th><td>%d nodes, %d triangles</td></tr>\n"
                "<tr><th>gap field (mean B_r over the coil)</th><td>%.4f T</td></tr>\n"
                "<tr><th>iron peak |B| (away from corners)</th><td>%.3f T</td></tr>\n"
                "<tr><th>Bl</th><td>%.4f N/A (%.0f turns)</td></tr>\n"
                "<tr><th>Le (incremental, frozen permeability)</th><td>%.4g mH (energy), %.4g mH "
                "(flux linkage)</td></tr>\n"
                "<tr><th>force at %.4g A</th><td>%.4f N (Lorentz), %.4f N (Maxwell stress)</td></tr>\n"
                "</table>\n",
            q->nodes, q->triangles, q->B_gap_mean_T, q->B_iron_max_T, q->Kf_N_per_A, q->turns,
            q->L_H * 1e3, q->L_flux_H * 1e3, q->current_A, q->force_N, q->force_stress_N);
    fprintf(fp, "<p><img src=\"fem_field.png\" alt=\"|B| and flux lines\"></p>\n");
}

static void report_stroke(FILE *fp, const vc_app_round_stroke_result *s)
{
    fprintf(fp, "<h2>Bl(x), Le(x) and the force over the stroke at %.4g A</h2>\n", s->i_A[0]);
    fputs("<table>\n<tr><th>x (mm)</th><th>Bl (N/A)</th><th>Le (mH)</th><th>F (N)</th>"
          "<th>F stress (N)</th><th>reluctance (N)</th></tr>\n", fp);
    for (int i = 0; i < s->n; i++)
        fprintf(fp, "<tr><td>%.3f</td><td>%.4f</td><td>%.4f</td><td>%.4f</td><td>%.4f</td>"
                    "<td>%.5f</td></tr>\n",
                s->x_m[i] * 1e3, s->Bl_N_per_A[i], s->Le_H[i] * 1e3, s->F_N[i], s->F_stress_N[i],
                s->F_rel_N[i]);
    fputs("</table>\n<table>\n<tr><th>X_Bl (Bl at 82 % of rest)</th>", fp);
    mm_cell(fp, s->X_Bl_lo_m);
    mm_cell(fp, s->X_Bl_hi_m);
    fputs("</tr>\n<tr><th>X_L (Le changed by 10 %)</th>", fp);
    mm_cell(fp, s->X_L_lo_m);
    mm_cell(fp, s->X_L_hi_m);
    fputs("</tr>\n</table>\n<p>CSV: <a href=\"fem_stroke.csv\">fem_stroke.csv</a> "
          "(<code>vcoil fit kfx</code> reads it)</p>\n"
          "<p><img src=\"fem_stroke.png\" alt=\"Bl(x), Le(x), F(x)\"></p>\n", fp);
}

static void report_current(FILE *fp, const vc_app_round_current_result *c)
{
    fprintf(fp, "<h2>F(i) at rest</h2>\n<table>\n<tr><th>i (A)</th><th>F (N)</th>"
                "<th>F stress (N)</th><th>F / i (N/A)</th></tr>\n");
    for (int k = 0; k < c->n; k++)
        fprintf(fp, "<tr><td>%.4g</td><td>%.4f</td><td>%.4f</td><td>%.4f</td></tr>\n", c->i_A[k],
                c->F_N[k], c->F_stress_N[k], c->Bl_eff_N_per_A[k]);
    fprintf(fp, "</table>\n<p>The magnets' Bl at rest: %.4f N/A. CSV: "
                "<a href=\"fem_current.csv\">fem_current.csv</a></p>\n"
                "<p><img src=\"fem_current.png\" alt=\"F(i)\"></p>\n",
            c->Bl0_N_per_A);
}

static void report_transient(FILE *fp, const vc_app_run_round *rr)
{
    fputs("<h2>Transient check on the round plant</h2>\n<table>\n<tr><th>profile</th>"
          "<th>V peak (V)</th><th>i peak (A)</th><th>j RMS (A/mm2)</th><th>force error RMS (N)"
          "</th><th>checks</th></tr>\n", fp);
    for (int k = 0; k < rr->n_tran; k++) {
        const vc_tran_result *t = rr->tran[k].r;
        fputs("<tr><td>", fp);
        vc_app_html_text(fp, rr->tran_name[k]);
        fprintf(fp, "</td><td>%.4g</td><td>%.4g</td><td>%.4g</td><td>%.4g</td><td>", t->V_peak_V,
                t->i_peak_A, t->j_rms_A_per_m2 * 1e-6, t->force_rms_error_N);
        if (t->pass)
            fputs("pass", fp);
        for (int m = 0; m < t->n_failed; m++)
            fprintf(fp, "%sFAIL %s", m ? ", " : "", t->failed[m]);
        fputs("</td></tr>\n", fp);
    }
    fputs("</table>\n", fp);
    for (int k = 0; k < rr->n_tran; k++) {
        fputs("<p><img src=\"transient_", fp);
        vc_app_html_text(fp, rr->tran_name[k]);
        fputs("_force.png\" alt=\"force\"></p>\n", fp);
    }
}

/* the presizing circuit, the header and the stages left out */
static void report_rest(FILE *fp, const vc_app_run_round *rr)
{
    if (rr->have_circuit)
        fprintf(fp, "<h2>Presizing</h2>\n<p>The disc circuit with leakage: leakage factor %.3f, "
                    "B_gap %.4f T, Bl %.4f N/A (the FEM's %.4f N/A, %+.2f %%); the winding: %.0f "
                    "turns, R %.4g ohm, moving mass %.4g g</p>\n",
                rr->circuit.leakage_factor, rr->circuit.B_gap_T, rr->circuit.Bl_N_per_A,
                rr->fem.out.Kf_N_per_A,
                100 * (rr->circuit.Bl_N_per_A / rr->fem.out.Kf_N_per_A - 1), rr->winding.N,
                rr->winding.R_ohm, rr->winding.mass_kg * 1e3);
    const vc_fw_params *fw = &rr->fw.fw;
    fprintf(fp, "<h2>Firmware parameter header</h2>\n<p><a href=\"actuator_params.h\">"
                "actuator_params.h</a>: Kf %.4f N/A, R %.4f ohm, L %.4g mH, m %.4g g; Kf(x) "
                "compensation over %d points</p>\n",
            fw->kf_N_per_A, fw->r_ohm, fw->l_H * 1e3, fw->mass_kg * 1e3, fw->kfx_n);
    fputs("<h2>Stages skipped for a round design</h2>\n<ul>\n", fp);
    for (int k = 0; k < rr->n_skipped; k++) {
        fputs("<li>", fp);
        vc_app_html_text(fp, rr->skipped[k]);
        fputs("</li>\n", fp);
    }
    fputs("</ul>\n", fp);
}

vc_status vc_app_run_round_report(const char *path, const vc_app_run_opts *o,
                                  const vc_app_run_round *rr, vc_error *err)
{
    vc_afile f;
    const char *inputs[1] = {o->design};
    vc_status st = vc_afile_open(&f, path, inputs, 1, err);
    if (st != VC_OK)
        return st;
    FILE *fp = f.fp;
    vc_app_html_head(fp, "vcoil report (round actuator)", o->design);
    fputs("</code> (effective values in <a href=\"design.ini\">design.ini</a>, all numbers in "
          "<a href=\"results.json\">results.json</a>)</p>\n", fp);
    report_fem(fp, &rr->fem.out);
    report_stroke(fp, &rr->stroke);
    report_current(fp, &rr->cur);
    report_transient(fp, rr);
    report_rest(fp, rr);
    fputs("</body></html>\n", fp);
    return vc_afile_commit(&f, err);
}

cJSON *vc_app_run_round_render_json(const vc_app_run_opts *o, const vc_app_run_round *rr)
{
    cJSON *root = cJSON_CreateObject();
    cJSON_AddStringToObject(root, "design", o->design);
    cJSON_AddStringToObject(root, "kind", "round");
    cJSON_AddItemToObject(root, "fem", vc_app_round_fem_render_json(&rr->fem));
    cJSON_AddItemToObject(root, "fem_stroke", vc_app_round_stroke_render_json(&rr->stroke));
    cJSON_AddItemToObject(root, "fem_current", vc_app_round_current_render_json(&rr->cur));
    vc_app_json_num(root, "field_map_current_A", rr->map_current_A);
    cJSON *jt = cJSON_AddArrayToObject(root, "transient");
    for (int k = 0; k < rr->n_tran; k++) {
        cJSON *j = vc_app_transient_render_json(&rr->tran[k]);
        cJSON_AddStringToObject(j, "name", rr->tran_name[k]);
        cJSON_AddItemToArray(jt, j);
    }
    cJSON_AddItemToObject(root, "firmware", vc_app_firmware_render_json(&rr->fw));
    if (rr->have_circuit) {
        cJSON *p = cJSON_AddObjectToObject(root, "presizing");
        vc_app_json_num(p, "turns", rr->winding.N);
        vc_app_json_num(p, "R_ohm", rr->winding.R_ohm);
        vc_app_json_num(p, "mass_kg", rr->winding.mass_kg);
        vc_app_json_num(p, "leakage_factor", rr->circuit.leakage_factor);
        vc_app_json_num(p, "B_gap_T", rr->circuit.B_gap_T);
        vc_app_json_num(p, "Kf_N_per_A", rr->circuit.Bl_N_per_A);
    }
    if (rr->advice[0])
        cJSON_AddStringToObject(root, "failed_checks", rr->advice);
    cJSON *sk = cJSON_AddArrayToObject(root, "skipped");
    for (int k = 0; k < rr->n_skipped; k++)
        cJSON_AddItemToArray(sk, cJSON_CreateString(rr->skipped[k]));
    return root;
}
