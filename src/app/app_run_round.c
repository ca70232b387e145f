/* app_run_round.c - the disc circuit's and the axisymmetric FEM's parts of `vcoil run`
 * (app_run.h vc_app_run_part; docs/round.md, "vcoil run"; the one stage table is
 * app_run.c's): the presizing stage's winding and disc circuit at the design's coil,
 * the FEM stage's solve at rest, Bl(x), Le(x) and the force over the stroke, F(i), and
 * the field map with flux lines (contours of psi = 2 pi r A_phi); and their sections
 * of report.html and results.json. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "app/app.h"
#include "plot/plot.h"
#include "core/fileio.h"

#define TEXT(o, ...) ((o)->text ? fprintf((o)->text, __VA_ARGS__) : 0)

static vc_status field_plot(const vc_design *d, const vc_app_run_opts *o, vc_app_run_round *rr,
                            vc_error *err)
{
    vc_fem_round_map map;
    rr->map_current_A = rr->fem.out.current_A;
    double z; /* at rest, from the field's centre */
    vc_status st = vc_device_field_position(d, 0.0, &z, err);
    if (st == VC_OK)
        st = vc_fem_round_map_solve(d, z, rr->map_current_A, 160, 200, &map, err);
    if (st != VC_OK)
        return st;
    char path[1200], title[160];
    snprintf(path, sizeof path, "%s/fem_field.png", o->out);
    snprintf(title, sizeof title, "|B| and flux lines (2 pi r A_phi), coil at rest, %.3g A",
             rr->map_current_A);
    st = vc_fem_round_plot_map(&map, path, title, err);
    vc_fem_round_map_free(&map);
    return st;
}

static vc_status stroke_plot(const vc_app_run_opts *o, const vc_app_run_round *rr, vc_error *err)
{
    const vc_device_round_stroke_result *s = &rr->stroke;
    double x[VC_DEVICE_STROKE_MAX], le[VC_DEVICE_STROKE_MAX];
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
    const vc_device_current_result *c = &rr->cur;
    double bl0[VC_DEVICE_CURRENT_MAX];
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

/* The round presizing models at the design's coil (whole turns, as the FEM counts):
 * the winding and the disc circuit (actuator_round.c); a design they do not cover (a
 * ring magnet, a top plate) says why and the stage goes on without them. */
static vc_status presizing(const vc_design_file *df, const vc_app_run_opts *o,
                           vc_app_run_result *r, vc_error *err)
{
    const vc_design *d = &df->d;
    if (!r->round && !(r->round = calloc(1, sizeof *r->round)))
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    vc_app_run_round *rr = r->round;
    vc_error e;
    vc_error_clear(&e);
    vc_app_model_result mr; /* the winding and the circuit as `vcoil model` has them */
    int ok = vc_app_model(d, NULL, &mr, &e) == VC_OK;
    if (!ok || !mr.have_circuit) {
        TEXT(o, "  the round presizing models do not cover this design: %.150s\n",
             ok ? mr.circuit_note : e.msg);
        return VC_OK;
    }
    rr->winding = mr.w;
    rr->circuit = mr.c;
    rr->have_circuit = 1;
    const vc_actuator_round *w = &rr->winding;
    const vc_actuator_round_circuit *c = &rr->circuit;
    TEXT(o, "  round: the winding and the disc circuit with leakage (`vcoil size` sizes the "
            "winding: docs/round.md, \"Sizing\")\n");
    TEXT(o, "  winding  %.0f turns, R %.4g ohm, moving mass %.4g g\n", w->N, w->R_ohm,
         w->mass_kg * 1e3);
    TEXT(o, "  circuit  leakage factor %.3f, B_gap %.4f T at the mean radius, Bl %.4f N/A\n",
         c->leakage_factor, c->B_gap_T, c->Bl_N_per_A);
    return VC_OK;
}

/* The device the transient and firmware stages share (device.h): its FEM at rest is
 * this stage's solve (the same inputs, handed over: vc_device_opts.fem_round_out); the
 * plant Kf(x) = the stroke's Bl(x) (the controller compensates it with the same table),
 * L = Le at rest, R and the moving mass of the winding (src/actuator/actuator_round.c). */
static vc_status round_plant(const vc_design_file *df, const vc_app_run_opts *o,
                             vc_app_run_result *r, vc_error *err)
{
    vc_device_opts dop;
    vc_device_opts_default(&dop);
    dop.design_path = df->path[0] ? df->path : NULL;
    dop.fem_round_out = &r->round->fem.out; /* taken, not solved again */
    vc_status st = vc_device_new(&df->d, &dop, &r->dev, err);
    if (st != VC_OK)
        return st;
    const vc_device_plant *pp = vc_device_plant_of(r->dev);
    r->dt = df->d;
    r->dt.plant.kf_N_per_A = pp->kf_N_per_A.value;
    r->dt.plant.l_H = pp->l_H.value;
    vc_status st2 = vc_app_run_set_kfx(r, r->round->stroke.n, r->round->stroke.x_m,
                                       r->round->stroke.Bl_N_per_A, err);
    if (st2 != VC_OK)
        return st2;
    r->plant_kfx = !df->d.plant.kfx[0];
    r->ctl_kfx = df->d.control.kf_N_per_A == 0 && !df->d.plant.kfx[0];
    TEXT(o, "  the plant: Kf(x) = the stroke's Bl(x) (Bl %.4g N/A at rest, %s), L = Le at rest "
            "%.4g mH (%s)\n", r->dt.plant.kf_N_per_A, vc_device_source_str(pp->kf_N_per_A.source),
         r->dt.plant.l_H * 1e3, vc_device_source_str(pp->l_H.source));
    return VC_OK;
}

static vc_status fem_stage(const vc_design_file *df, const vc_app_run_opts *o,
                           vc_app_run_result *r, vc_error *err)
{
    const vc_design *d = &df->d;
    if (!r->round && !(r->round = calloc(1, sizeof *r->round)))
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    vc_app_run_round *rr = r->round;
    vc_app_fem_opts fo;
    vc_app_fem_opts_default(&fo);
    fo.current_design = 1;
    vc_status st = vc_app_round_fem(d, &fo, &rr->fem, err);
    if (st != VC_OK)
        return st;
    if (o->text)
        vc_app_round_fem_render_text(o->text, o->design, &rr->fem);
    if (rr->have_circuit)
        TEXT(o, "  the circuit's Bl %.4f N/A against the FEM's: %+.2f %%\n",
             rr->circuit.Bl_N_per_A, 100 * (rr->circuit.Bl_N_per_A / rr->fem.out.Kf_N_per_A - 1));
    double imax = d->drive.current_max_A > 0 ? d->drive.current_max_A : rr->fem.out.current_A;
    char ccsv[1200];
    snprintf(r->kfx_csv, sizeof r->kfx_csv, "%s/fem_stroke.csv", o->out);
    snprintf(ccsv, sizeof ccsv, "%s/fem_current.csv", o->out);
    vc_app_stroke_opts so;
    memset(&so, 0, sizeof so);
    vc_app_fem_opts_default(&so.fem);
    so.fem.current_A = imax;
    /* round.stroke about the field's centre (the cup's bottom bounds it there), from rest
     * as the plant takes it */
    double xs = d->round.stroke_m > 0 ? d->round.stroke_m : 2e-3;
    double off = rr->fem.rest_offset_m;
    so.x_from_m = -xs - off + 0.0;
    so.x_to_m = xs - off + 0.0;
    so.steps = 21; /* 0.5 mm steps over +-5 mm: rest (2.5 mm off the centre) on the grid */
    so.csv = r->kfx_csv;
    if ((st = vc_app_round_stroke(d, &so, &rr->stroke, err)) != VC_OK)
        return st;
    if (o->text)
        vc_app_round_stroke_render_text(o->text, o->design, &rr->stroke);
    if ((st = vc_device_current_sweep(d, 0.0, -imax, imax, 5, ccsv, &rr->cur, err)) != VC_OK)
        return st;
    if (o->text)
        vc_app_round_current_render_text(o->text, o->design, &rr->cur);
    if ((st = field_plot(d, o, rr, err)) != VC_OK || (st = stroke_plot(o, rr, err)) != VC_OK ||
        (st = current_plot(o, rr, err)) != VC_OK)
        return st;
    TEXT(o, "  wrote %s, %s, fem_field.png, fem_stroke.png, fem_current.png\n", r->kfx_csv, ccsv);
    return round_plant(df, o, r, err);
}

static void mm_cell(FILE *fp, double x)
{
    char buf[48];
    fprintf(fp, "<td>%s</td>", vc_app_limit_mm(buf, sizeof buf, x));
}

/* report.html's sections */

/* The axisymmetric FEM's lines of the report's first screen: X_Bl, the travel over
 * which Bl keeps 82 % of its rest value (the loudspeaker convention), and Bl at the
 * stroke's ends. */
static void fem_verdict(FILE *fp, const vc_app_run_result *r)
{
    if (!r->round)
        return;
    const vc_device_round_stroke_result *s = &r->round->stroke;
    fprintf(fp, "<p>Stroke: X_Bl (Bl at 82 %% of rest): ");
    if (isfinite(s->X_Bl_lo_m) && isfinite(s->X_Bl_hi_m))
        fprintf(fp, "%.4g mm to %+.4g mm", s->X_Bl_lo_m * 1e3, s->X_Bl_hi_m * 1e3);
    else
        fprintf(fp, "beyond the computed stroke on at least one side");
    if (s->n > 1)
        fprintf(fp, "; Bl %.4g N/A at %.4g mm and %.4g N/A at %+.4g mm", s->Bl_N_per_A[0],
                s->x_m[0] * 1e3, s->Bl_N_per_A[s->n - 1], s->x_m[s->n - 1] * 1e3);
    fprintf(fp, ".</p>\n");
}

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

static void report_stroke(FILE *fp, const vc_device_round_stroke_result *s)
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

static void report_current(FILE *fp, const vc_device_current_result *c)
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

/* report.html's FEM sections: the solve at rest, the stroke, F(i) */
static void fem_report(FILE *fp, const vc_app_run_result *r)
{
    const vc_app_run_round *rr = r->round;
    if (!rr)
        return;
    report_fem(fp, &rr->fem.out);
    report_stroke(fp, &rr->stroke);
    report_current(fp, &rr->cur);
}

/* report.html's presizing section: the disc circuit against the FEM's Bl */
static void presizing_report(FILE *fp, const vc_app_run_result *r)
{
    const vc_app_run_round *rr = r->round;
    if (rr && rr->have_circuit)
        fprintf(fp, "<h2>Presizing</h2>\n<p>The disc circuit with leakage: leakage factor %.3f, "
                    "B_gap %.4f T, Bl %.4f N/A (the FEM's %.4f N/A, %+.2f %%); the winding: %.0f "
                    "turns, R %.4g ohm, moving mass %.4g g</p>\n",
                rr->circuit.leakage_factor, rr->circuit.B_gap_T, rr->circuit.Bl_N_per_A,
                rr->fem.out.Kf_N_per_A,
                100 * (rr->circuit.Bl_N_per_A / rr->fem.out.Kf_N_per_A - 1), rr->winding.N,
                rr->winding.R_ohm, rr->winding.mass_kg * 1e3);
}

static void fem_json(cJSON *root, const vc_app_run_opts *o, const vc_app_run_result *r)
{
    (void)o;
    const vc_app_run_round *rr = r->round;
    if (!rr)
        return;
    cJSON_AddItemToObject(root, "fem", vc_app_round_fem_render_json(&rr->fem));
    cJSON_AddItemToObject(root, "fem_stroke", vc_app_round_stroke_render_json(&rr->stroke));
    cJSON_AddItemToObject(root, "fem_current", vc_app_round_current_render_json(&rr->cur));
    vc_app_json_num(root, "field_map_current_A", rr->map_current_A);
}

static void presizing_json(cJSON *root, const vc_app_run_opts *o, const vc_app_run_result *r)
{
    (void)o;
    const vc_app_run_round *rr = r->round;
    if (!rr || !rr->have_circuit)
        return;
    cJSON *p = cJSON_AddObjectToObject(root, "presizing");
    vc_app_json_num(p, "turns", rr->winding.N);
    vc_app_json_num(p, "R_ohm", rr->winding.R_ohm);
    vc_app_json_num(p, "mass_kg", rr->winding.mass_kg);
    vc_app_json_num(p, "leakage_factor", rr->circuit.leakage_factor);
    vc_app_json_num(p, "B_gap_T", rr->circuit.B_gap_T);
    vc_app_json_num(p, "Kf_N_per_A", rr->circuit.Bl_N_per_A);
}

/* The disc circuit does not size: the presizing models report at the design's coil
 * (`vcoil size` sizes the winding, docs/round.md "Sizing"). */
const vc_app_run_part vc_app_run_disc_presizing = {
    .title = "presizing (the winding and the disc circuit)",
    .details = "the presizing",
    .not_sized = "given (run does not size a round design)",
    .run = presizing,
    .report = presizing_report,
    .json = presizing_json,
};

const vc_app_run_part vc_app_run_axisymmetric_fem = {
    .title = "FEM at the design, over the stroke and the current (axisymmetric)",
    .details = "the axisymmetric FEM",
    .run = fem_stage,
    .report = fem_report,
    .verdict = fem_verdict,
    .json = fem_json,
};
