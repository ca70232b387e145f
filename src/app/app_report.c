/* app_report.c - report.html of `vcoil run`: one section per stage, its numbers read
 * from the run's result structs, its figures from the run's folder. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "app/app.h"
#include "haptic/haptic.h"
#include "core/fileio.h"

/* Text that came from outside (paths, profile names) is escaped for HTML text and
 * attribute values (the five characters of the HTML5 spec, 13.1.2.6); in a link
 * it is percent-encoded first (RFC 3986 2.1), keeping only unreserved bytes and
 * '/'. Nothing the user names can open a tag or end an attribute. */
void vc_app_html_text(FILE *fp, const char *s)
{
    for (; *s; s++) {
        switch (*s) {
        case '&': fputs("&amp;", fp); break;
        case '<': fputs("&lt;", fp); break;
        case '>': fputs("&gt;", fp); break;
        case '"': fputs("&quot;", fp); break;
        case '\'': fputs("&#39;", fp); break;
        default: fputc(*s, fp);
        }
    }
}

static void put_url(FILE *fp, const char *s)
{
    for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
        unsigned c = *p;
        if ((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
            c == '-' || c == '_' || c == '.' || c == '~' || c == '/')
            fputc((int)c, fp);
        else
            fprintf(fp, "%%%02X", c);
    }
}

static void row(FILE *fp, const char *name, const char *fmt, double v)
{
    fprintf(fp, "<tr><th>%s</th><td>", name);
    fprintf(fp, fmt, v);
    fprintf(fp, "</td></tr>\n");
}

static void model_section(FILE *fp, const vc_actuator *a)
{
    fprintf(fp, "<h2>Analytic actuator (paper 2.5)</h2>\n<table>\n");
    row(fp, "gap e", "%.4g mm", a->e_m * 1e3);
    row(fp, "magnet thickness D", "%.4g mm", a->D_m * 1e3);
    row(fp, "gap field B (analytic)", "%.4g T", a->B_T);
    row(fp, "turns N", "%.6g", a->N);
    row(fp, "resistance R", "%.4g ohm", a->R_ohm);
    row(fp, "coil mass", "%.4g g", a->mass_kg * 1e3);
    row(fp, "force constant Kf", "%.4g N/A", a->Kf_N_per_A);
    row(fp, "inductance L (estimate)", "%.4g mH", a->L_H * 1e3);
    fprintf(fp, "</table>\n");
}

static void profiles_section(FILE *fp, const vc_app_run_opts *o, const vc_app_run_result *r)
{
    if (r->n_profiles == 0)
        return;
    fprintf(fp, "<h2>Force profiles (paper Fig. 10)</h2>\n<table>\n<tr><th>profile</th><th>duration s</th>"
                "<th>F peak N</th><th>F rms N</th><th>peak dF/dt N/ms</th><th>v peak m/s</th>"
                "<th>int F_act^2 dt N^2 s</th><th>E_j at the design J</th></tr>\n");
    for (int k = 0; k < r->n_profiles; k++) {
        const vc_profile_summary *s = &r->prof[k].check.s[0];
        fputs("<tr><td>", fp);
        vc_app_html_text(fp, r->prof[k].name);
        fprintf(fp, "</td><td>%.3g</td><td>%.4g</td><td>%.4g</td><td>%.4g</td><td>%.3g</td>"
                    "<td>%.4g</td><td>%.4g</td></tr>\n",
                s->duration_s, s->F_peak_N, s->F_rms_N, s->dFdt_peak_N_per_s * 1e-3,
                s->v_peak_m_per_s, s->F_act_sq_integral_N2s, r->prof[k].check.E_j_J[0]);
    }
    fprintf(fp, "</table>\n");
    for (int k = 0; k < r->n_profiles; k++) {
        fputs("<p><img src=\"", fp);
        put_url(fp, r->prof[k].plot + strlen(o->out) + 1);
        fputs("\" alt=\"profile\"></p>\n", fp);
    }
}

static void size_section(FILE *fp, const vc_size_result *s)
{
    fprintf(fp, "<h2>Presizing (paper 2.5.1, Table 1)</h2>\n<table>\n<tr><th>profile</th><th>solver</th>"
                "<th>h_b mm</th><th>l_b mm</th><th>E_j J</th><th>P_j W</th><th>mass g</th>"
                "<th>evaluations</th></tr>\n");
    for (int i = 0; i < s->n_runs; i++) {
        const vc_size_run *run = &s->run[i];
        if (run->combined)
            continue;
        for (int k = 0; k < 2; k++) {
            const vc_size_optimum *q = &run->opt[k == 0 ? 0 : 1];
            if (!q->ok)
                continue;
            fputs("<tr><td>", fp);
            vc_app_html_text(fp, run->name);
            fprintf(fp, "</td><td>%s</td><td>%.3f</td><td>%.3f</td><td>%.4g</td><td>%.4g</td>"
                        "<td>%.4g</td><td>%.0f</td></tr>\n",
                    k ? "NLopt" : "Ipopt", q->pt.h_b_m * 1e3, q->pt.l_b_m * 1e3,
                    q->pt.E_j_J[0], q->pt.P_j_mean_W[0], q->pt.act.mass_kg * 1e3, (double)q->r.evaluations);
        }
    }
    fprintf(fp, "</table>\n<p><img src=\"size_map.png\" alt=\"E_j map\"></p>\n"
                "<p><img src=\"size_history.png\" alt=\"convergence\"></p>\n");
}

/* Table 1 / Table 2 side by side (issue 11): the input design, the analytic optimum,
 * the FEM optimum and what the run wrote and verified. */
static void cell(FILE *fp, const char *fmt, double v)
{
    fprintf(fp, "<td>");
    if (v == v)
        fprintf(fp, fmt, v);
    else
        fprintf(fp, "-");
    fprintf(fp, "</td>");
}

static void cmp_row(FILE *fp, const char *name, const char *fmt, double a, double b, double c, double d)
{
    fputs("<tr><th>", fp); /* a row may name a profile: escaped (issue 27) */
    vc_app_html_text(fp, name);
    fputs("</th>", fp);
    cell(fp, fmt, a);
    cell(fp, fmt, b);
    cell(fp, fmt, c);
    cell(fp, fmt, d);
    fprintf(fp, "</tr>\n");
}

static void sized_section(FILE *fp, const vc_app_run_result *r)
{
    const vc_size_result *s = r->size;
    if (!s || !s->fem || !r->sized)
        return;
    const vc_size_fem_result *f = s->fem;
    const vc_actuator *in = &r->model.a;
    const vc_design *w = &r->sized->d;
    const double nan = 0.0 / 0.0;
    fprintf(fp, "<h2>Sized and verified (Table 1 / Table 2)</h2>\n<p>The run wrote "
                "<a href=\"design.sized.ini\">design.sized.ini</a>; the FEM, the stroke study, the "
                "transient check and the firmware header below are of that file.</p>\n");
    fprintf(fp, "<table>\n<tr><th></th><th>input design</th><th>analytic optimum</th>"
                "<th>FEM optimum</th><th>written, FEM and transient</th></tr>\n");
    /* the FEM optimum's column: its whole turns of the chosen wire (the design written) */
    cmp_row(fp, "h_b mm", "%.3f", r->model.h_b_m * 1e3, f->analytic.h_b_m * 1e3, f->written.h_b_m * 1e3,
            w->coil.height_m * 1e3);
    cmp_row(fp, "l_b mm", "%.3f", r->model.l_b_m * 1e3, f->analytic.l_b_m * 1e3, f->written.l_b_m * 1e3,
            w->coil.thickness_m * 1e3);
    cmp_row(fp, "magnet D mm", "%.3f", in->D_m * 1e3, f->analytic.act.D_m * 1e3, f->D_m * 1e3,
            w->magnet.thickness_m * 1e3);
    cmp_row(fp, "magnet height mm", "%.3f", in->magnet_height_m * 1e3,
            f->analytic.act.magnet_height_m * 1e3, f->magnet_height_m * 1e3, w->magnet.height_m * 1e3);
    cmp_row(fp, "iron thickness mm", "%.2f", r->input.iron.thickness_m * 1e3, nan,
            f->iron_thickness_m * 1e3, w->iron.thickness_m * 1e3);
    cmp_row(fp, "turns N", "%.0f", in->N, nan, f->wire.N, w->coil.turns);
    cmp_row(fp, "wire mm", "%.3f", r->input.coil.wire_diameter_m * 1e3, nan, f->wire.d_m * 1e3,
            w->coil.wire_diameter_m * 1e3);
    cmp_row(fp, "R ohm", "%.4g", in->R_ohm, nan, f->wire.R_ohm, r->fem.a.R_ohm);
    cmp_row(fp, "Kf N/A", "%.4g", in->Kf_N_per_A, f->analytic.act.Kf_N_per_A * f->kf_ratio_analytic,
            f->wire.Kf_N_per_A, r->fem.out.Kf_N_per_A);
    cmp_row(fp, "Kf / eq. 7", "%.3f", nan, f->kf_ratio_analytic, f->fem.kf_ratio,
            r->fem.out.Kf_N_per_A / r->fem.a.Kf_N_per_A);
    cmp_row(fp, "coil mass g", "%.4g", in->mass_kg * 1e3, f->analytic.act.mass_kg * 1e3,
            f->wire.mass_kg * 1e3, r->fem.a.mass_kg * 1e3);
    cmp_row(fp, "E_j all profiles J with Kf(x) (the objective)", "%.4g", nan, f->E_fem_at_analytic_J,
            f->E_stroke_total_J, nan);
    cmp_row(fp, "E_j all profiles J, centre Kf alone", "%.4g", nan, nan, f->E_centre_total_J, nan);
    cmp_row(fp, "Kf(x) min / max over the travel", "%.3f", nan, nan, f->kf_stroke_rel_min, nan);
    cmp_row(fp, "X_Bl mm (Kf 82 % of its largest; blank: beyond the travel)", "%.3g", nan, nan,
            f->x_bl_m * 1e3, nan);
    for (int k = 0; k < r->n_profiles && k < s->ss.np; k++) {
        char name[200];
        snprintf(name, sizeof name, "E_j %s J (Kf(x); transient)", s->ss.names[k]);
        cmp_row(fp, name, "%.4g", nan, f->analytic.E_j_J[k], f->E_j_wire_J[k],
                r->prof[k].have_tran ? r->prof[k].tran.r->E_j_J : nan);
    }
    cmp_row(fp, "L mH (end turns; Table 2: 10.64)", "%.4g", in->L_H * 1e3, nan, nan,
            r->fem.out.L_incremental_total_H * 1e3);
    fprintf(fp, "</table>\n<p>KKT residual with the FEM gradients %.2g (%s), %ld FEM solves. The "
                "analytic column's E_j is eq. 7's Kf corrected by the FEM at that point.</p>\n",
            f->kkt_residual, f->status, f->fem_solves);
    if (r->advice[0]) { /* it names profiles: escaped */
        fputs("<p><b>Failed checks:</b> ", fp);
        vc_app_html_text(fp, r->advice);
        fputs("</p>\n", fp);
    }
}

/* The flat presizing's sections (vc_app_run_flat_presizing): the optima, then Table 1
 * / Table 2 side by side. */
void vc_app_run_report_size(FILE *fp, const vc_app_run_result *r)
{
    if (!r->size)
        return;
    size_section(fp, r->size);
    sized_section(fp, r);
}

/* The design the verifying stages ran on, named in their headings: the sized copy once
 * the run has sized the coil (issue 26: the headings named the input). */
static const char *ran_on(const vc_app_run_result *r)
{
    return r->sized ? "design.sized.ini" : "the design as given";
}

/* The planar FEM's sections (vc_app_run_planar_fem): the solve at the design, the
 * magnets' check, Kf over the stroke. */
void vc_app_run_report_fem(FILE *fp, const vc_app_run_result *r)
{
    if (!r->have_fem)
        return;
    const vc_fem_actuator_out *f = &r->fem.out;
    fprintf(fp, "<h2>FEM verification (paper 2.5.2) of %s</h2>\n<table>\n", ran_on(r));
    row(fp, "mean gap field over the upper bundle", "%.4f T", f->B_gap_mean_T);
    row(fp, "analytic gap field", "%.4f T", r->fem.a.B_T);
    row(fp, "iron |B| across the wall at y = 0", "%.3f T", f->B_wall_mid_T);
    row(fp, "force constant Kf (FEM, planar)", "%.4f N/A", f->Kf_N_per_A);
    row(fp, "Kf with the end effect along the key (the plant's)", "%.4f N/A", f->Kf_end_N_per_A);
    row(fp, "force at the design current (Lorentz)", "%.4f N", f->force_N);
    row(fp, "same by Maxwell stress", "%.4f N", f->force_stress_N);
    row(fp, "inductance L (FEM, active length)", "%.4f mH", f->L_H * 1e3);
    row(fp, "end turns (in air)", "%.4f mH", f->L_end_H * 1e3);
    row(fp, "L with the end turns, secant", "%.4f mH", f->L_total_H * 1e3);
    row(fp, "L with the end turns, incremental dpsi/di (Table 2: 10.64 mH)", "%.4f mH",
        f->L_incremental_total_H * 1e3);
    if (r->have_demag && !r->demag.skipped && r->demag.n > 0) {
        const vc_device_demag_row *w = &r->demag.row[r->demag.worst];
        row(fp, "magnets: worst reverse field at a profile's peak current", "%.1f kA/m",
            w->H_reverse_A_per_m * 1e-3);
        row(fp, "knee HcJ at magnet.temperature", "%.1f kA/m", r->demag.hcj_A_per_m * 1e-3);
        row(fp, "demagnetisation margin (below 0: fails)", "%+.1f %%", 100 * w->margin);
    }
    fprintf(fp, "</table>\n<p><img src=\"fem_field.png\" alt=\"field map\"></p>\n");
    const vc_device_stroke_result *s = r->stroke;
    fprintf(fp, "<h3>Kf over the stroke (paper Fig. 16)</h3>\n<table>\n");
    row(fp, "maximum Kf", "%.4f N/A", s->Kf_N_per_A[s->imax]);
    row(fp, "loss at -8 mm / +8 mm", "%.3g %%", 100 * s->loss_lo);
    row(fp, "82 % stroke limit (upper)", "%.3f mm", s->x_limit_hi_m * 1e3);
    fprintf(fp, "</table>\n<p><img src=\"fem_stroke.png\" alt=\"Kf over the stroke\"></p>\n");
}

/* What became of the input's measured values (vcoil run). */
static void measured_note(FILE *fp, const vc_app_run_result *r)
{
    if (r->n_measured == 0)
        return;
    fputs("<p><b>Measured values</b> (", fp);
    for (int k = 0; k < r->n_measured; k++) {
        fputs(k ? ", " : "", fp);
        vc_app_html_text(fp, r->measured[k]);
    }
    fputs(r->dropped ? "): dropped by --resize (they are the measured coil's; the re-sized "
                       "coil runs on the model's).</p>\n"
                     : "): the coil was verified as built, without re-sizing (--resize "
                       "re-sizes and drops them).</p>\n",
          fp);
}

void vc_app_report_plant(FILE *fp, const vc_app_transient_result *t)
{
    const vc_device_plant *p = &t->plant_src, *c = &t->ctl_src;
    const struct {
        const char *name, *unit;
        double scale;
        const vc_device_value *v;
    } R[] = {{"plant Kf", "N/A", 1, &p->kf_N_per_A},      {"plant L", "mH", 1e3, &p->l_H},
             {"plant R", "ohm", 1, &p->r_ohm},            {"plant mass", "g", 1e3, &p->mass_kg},
             {"controller Kf", "N/A", 1, &c->kf_N_per_A}, {"controller L", "mH", 1e3, &c->l_H},
             {"controller R", "ohm", 1, &c->r_ohm}};
    fputs("<h3>The plant the checks used</h3>\n<table>\n<tr><th></th><th>value</th><th>from</th>"
          "<th>what</th></tr>\n", fp);
    for (size_t k = 0; k < sizeof R / sizeof R[0]; k++) {
        fprintf(fp, "<tr><td>%s</td><td>%.6g %s</td><td>%s</td><td>", R[k].name,
                R[k].v->value * R[k].scale, R[k].unit, vc_device_source_str(R[k].v->source));
        vc_app_html_text(fp, R[k].v->note);
        fputs("</td></tr>\n", fp);
    }
    fputs("</table>\n", fp);
}

static void transient_section(FILE *fp, const vc_app_run_result *r)
{
    if (r->n_profiles == 0)
        return;
    fprintf(fp, "<h2>Transient check (paper 2.6, 3.2) of %s</h2>\n<p>Kf of the plant and the "
                "controller: ", ran_on(r));
    vc_app_html_text(fp, r->have_kf_fem ? r->kf_source : "the design's");
    fputs(".</p>\n", fp);
    measured_note(fp, r);
    if (r->prof[0].have_tran)
        vc_app_report_plant(fp, &r->prof[0].tran);
    fprintf(fp, "<table>\n<tr><th>profile</th><th>V peak V</th>"
                "<th>i peak A</th><th>j peak A/mm2</th><th>j rms A/mm2</th><th>P_j mean W</th>"
                "<th>force error rms / peak N</th><th>pass</th></tr>\n");
    for (int k = 0; k < r->n_profiles; k++) {
        const vc_tran_result *t = r->prof[k].tran.r;
        fputs("<tr><td>", fp);
        vc_app_html_text(fp, r->prof[k].tran_name);
        fprintf(fp, "</td><td>%.4g</td><td>%.4g</td><td>%.3g</td><td>%.3g</td><td>%.3g</td>"
                    "<td>%.3g / %.3g</td><td>%s</td></tr>\n",
                t->V_peak_V, t->i_peak_A, t->j_peak_A_per_m2 * 1e-6,
                t->j_rms_A_per_m2 * 1e-6, t->P_j_mean_W, t->force_rms_error_N, t->force_peak_error_N,
                t->pass ? "yes" : "NO");
    }
    fprintf(fp, "</table>\n");
    for (int k = 0; k < r->n_profiles; k++) {
        static const char *const fig[3][2] = {
            {"voltage", "voltage"}, {"force", "force"}, {"j", "current density"}};
        fputs("<p>", fp);
        for (int q = 0; q < 3; q++) {
            fputs(q ? " <img src=\"transient_" : "<img src=\"transient_", fp);
            put_url(fp, r->prof[k].tran_name);
            fprintf(fp, "_%s.png\" alt=\"%s\">", fig[q][0], fig[q][1]);
        }
        fputs("</p>\n", fp);
    }
    const vc_fw_params *fw = &r->fw.fw;
    fprintf(fp, "<p>Firmware parameters: <a href=\"actuator_params.h\">actuator_params.h</a>: Kf "
                "%.4f N/A, R %.4f ohm, L %.4g mH, m %.4g g; Kf(x) compensation over %d points</p>\n",
            fw->kf_N_per_A, fw->r_ohm, fw->l_H * 1e3, fw->mass_kg * 1e3, fw->kfx_n);
}

/* The tolerance study (docs/study.md): the summary as vcoil study prints it, the plots. */
static void study_section(FILE *fp, const vc_app_run_opts *o, const vc_app_run_result *r)
{
    fprintf(fp, "<h2>Tolerance study (study.tolerances)</h2>\n<p>Points in "
                "<a href=\"study/study.csv\">study/study.csv</a>, statistics in "
                "<a href=\"study/study.json\">study/study.json</a>.</p>\n<pre>");
    char *txt = NULL;
    size_t n = 0;
    FILE *m = open_memstream(&txt, &n);
    if (m) {
        vc_app_study_render_text(m, o->design, r->study);
        fclose(m);
        for (const char *c = txt; c && *c; c++) /* HTML-escape */
            if (*c == '<')
                fputs("&lt;", fp);
            else if (*c == '>')
                fputs("&gt;", fp);
            else if (*c == '&')
                fputs("&amp;", fp);
            else
                fputc(*c, fp);
        free(txt);
    }
    fprintf(fp, "</pre>\n<p><img src=\"study/study_hist.png\" alt=\"Kf histogram\"> "
                "<img src=\"study/study_tornado.png\" alt=\"sensitivity of Kf\"></p>\n");
}

/* One check of the verdict: the value against its limit (none: not checked) and the
 * margin 1 - value / limit, the fraction of the limit left (negative: exceeded). */
static int verdict_row(FILE *fp, const char *profile, const char *check, double v, double lim,
                       double scale, const char *unit)
{
    if (!(lim > 0.0))
        return 0;
    double margin = 1.0 - fabs(v) / lim;
    fputs("<tr><td>", fp);
    vc_app_html_text(fp, profile);
    fprintf(fp, "</td><td>%s</td><td>%.4g %s</td><td>%.4g %s</td><td>%+.0f %%</td><td>%s</td></tr>\n",
            check, fabs(v) * scale, unit, lim * scale, unit, 100.0 * margin,
            margin >= 0.0 ? "pass" : "<b>FAIL</b>");
    return 1;
}

void vc_app_html_verdict(FILE *fp, const vc_design *dt, int n, const char *const *names,
                         const vc_tran_result *const *t, int checks_failed, const char *advice)
{
    fprintf(fp, "<h2>Verdict: %s</h2>\n",
            n == 0 ? "no transient check ran"
            : checks_failed ? "FAIL: a check exceeds its limit" : "PASS: every check within its limit");
    if (advice && advice[0]) {
        fputs("<p><b>What to change:</b> ", fp);
        vc_app_html_text(fp, advice);
        fputs("</p>\n", fp);
    }
    if (n == 0)
        return;
    vc_tran_limits lim;
    vc_ctl_limits_from_design(dt, &lim);
    fprintf(fp, "<h3>Checks (transient, per profile)</h3>\n<table>\n<tr><th>profile</th>"
                "<th>check</th><th>value</th><th>limit</th><th>margin</th><th></th></tr>\n");
    for (int k = 0; k < n; k++) {
        const vc_tran_result *q = t[k];
        const char *p = names[k];
        verdict_row(fp, p, "voltage peak", q->V_peak_V, lim.voltage_peak_V, 1.0, "V");
        verdict_row(fp, p, "current peak", q->i_peak_A, lim.current_peak_A, 1.0, "A");
        verdict_row(fp, p, "current density peak", q->j_peak_A_per_m2, lim.j_peak_A_per_m2, 1e-6,
                    "A/mm2");
        verdict_row(fp, p, "current density rms", q->j_rms_A_per_m2, lim.j_rms_A_per_m2, 1e-6,
                    "A/mm2");
        verdict_row(fp, p, "temperature rise", q->T_rise_K, lim.temperature_rise_K, 1.0, "K");
        verdict_row(fp, p, "force error rms", q->force_rms_error_N, lim.force_rms_error_N, 1.0,
                    "N");
        verdict_row(fp, p, "force error peak", q->force_peak_error_N, lim.force_peak_error_N,
                    1.0, "N");
        verdict_row(fp, p, "latency", q->latency_s, lim.latency_s, 1e6, "us");
    }
    fprintf(fp, "</table>\n");
}

/* The design as given beside the design as sized (what the run changed). */
static void verdict_sized(FILE *fp, const vc_app_run_result *r)
{
    if (!r->sized) {
        fprintf(fp, "<p>Verified as %s: nothing was sized.</p>\n",
                r->presizing && r->presizing->not_sized ? r->presizing->not_sized
                : r->as_built ? "built (the design carries measured values; <code>--resize</code> "
                                "re-sizes)"
                              : "given (<code>--as-is</code>)");
        return;
    }
    const vc_design *g = &r->input, *w = &r->sized->d;
    fprintf(fp, "<h3>What the sizing changed</h3>\n<p>The FEM, stroke, transient, firmware and "
                "haptic stages ran on the sized design.</p>\n");
    fprintf(fp, "<table>\n<tr><th></th><th>as given</th><th>as sized "
                "(<a href=\"design.sized.ini\">design.sized.ini</a>)</th></tr>\n");
    fprintf(fp, "<tr><th>coil h_b x l_b</th><td>%.3f x %.3f mm</td><td>%.3f x %.3f mm</td></tr>\n",
            g->coil.height_m * 1e3, g->coil.thickness_m * 1e3, w->coil.height_m * 1e3,
            w->coil.thickness_m * 1e3);
    fprintf(fp, "<tr><th>magnet D x height</th><td>%.3f x %.3f mm</td><td>%.3f x %.3f mm</td></tr>\n",
            r->model.a.D_m * 1e3, r->model.a.magnet_height_m * 1e3, w->magnet.thickness_m * 1e3,
            w->magnet.height_m * 1e3);
    fprintf(fp, "<tr><th>iron</th><td>%.2f mm</td><td>%.2f mm</td></tr>\n",
            g->iron.thickness_m * 1e3, w->iron.thickness_m * 1e3);
    fprintf(fp, "<tr><th>wire, turns</th><td>%.3f mm, %.0f</td><td>%.3f mm, %d</td></tr>\n",
            g->coil.wire_diameter_m * 1e3, r->model.a.N, w->coil.wire_diameter_m * 1e3,
            w->coil.turns);
    fprintf(fp, "<tr><th>Kf</th><td>%.4g N/A (eq. 7)</td><td>%.4g N/A (FEM)</td></tr>\n",
            r->model.a.Kf_N_per_A, r->fem.out.Kf_N_per_A);
    fprintf(fp, "<tr><th>coil mass</th><td>%.4g g</td><td>%.4g g</td></tr>\n</table>\n",
            r->model.a.mass_kg * 1e3, r->fem.a.mass_kg * 1e3);
}

/* "The details follow: ...": the sections below, in their order, the engines' parts in
 * their own words. */
static void details(FILE *fp, const vc_app_run_result *r)
{
    const char *w[6];
    int n = 0;
    if (r->have_model) {
        w[n++] = "the analytic model";
        w[n++] = "the profiles";
    }
    if (r->presizing)
        w[n++] = r->presizing->details;
    if (r->fem_part)
        w[n++] = r->fem_part->details;
    w[n++] = "the transient check";
    if (r->haptic)
        w[n++] = "the haptic loop";
    fputs("<p>The details follow: ", fp);
    for (int k = 0; k < n; k++)
        fprintf(fp, "%s%s", k == 0 ? "" : k == n - 1 ? " and " : ", ", w[k]);
    fputs(".</p>\n", fp);
}

/* The first screen (docs/architecture.md, run): the verdict per check with its margin,
 * given against sized, the firmware header's constants and the stroke (the FEM
 * engine's part: X_Bl and Kf or Bl at the stroke's ends). The details follow. */
static void verdict_section(FILE *fp, const vc_app_run_result *r)
{
    const char *names[VC_SIZE_MAX_PROFILES];
    const vc_tran_result *t[VC_SIZE_MAX_PROFILES];
    int n = 0;
    for (int k = 0; k < r->n_profiles; k++)
        if (r->prof[k].have_tran) {
            names[n] = r->prof[k].tran_name;
            t[n++] = r->prof[k].tran.r;
        }
    vc_app_html_verdict(fp, &r->dt, n, names, t, r->checks_failed, r->advice);
    verdict_sized(fp, r);
    const vc_fw_params *fw = &r->fw.fw;
    fprintf(fp, "<h3>Firmware and stroke</h3>\n<p>Firmware header "
                "<a href=\"actuator_params.h\">actuator_params.h</a>: "
                "Kf %.6g N/A, R %.6g ohm, L %.6g mH, m %.4g g.</p>\n",
            (double)fw->kf_N_per_A, (double)fw->r_ohm, (double)fw->l_H * 1e3,
            (double)fw->mass_kg * 1e3);
    for (int k = 0; k < 2; k++) { /* the presizing's and the FEM's lines, by their engines */
        const vc_app_run_part *p = k ? r->fem_part : r->presizing;
        if (p && p->verdict)
            p->verdict(fp, r);
    }
    details(fp, r);
}

/* The planar FEM's lines of the first screen (vc_app_run_planar_fem): Kf at its maximum,
 * its loss at the stroke's ends and X_Bl, where Kf falls to 82 % of its maximum (paper
 * Fig. 16). */
void vc_app_run_verdict_stroke(FILE *fp, const vc_app_run_result *r)
{
    const vc_device_stroke_result *s = r->stroke;
    if (s && s->n > 1) {
        fprintf(fp, "<p>Stroke: Kf %.4g N/A at its maximum, %.3g %% less at %.4g mm and %.3g %% "
                    "less at %+.4g mm; X_Bl (the travel over which Kf keeps 82 %% of it): ",
                s->Kf_N_per_A[s->imax], 100.0 * s->loss_lo, s->x_m[0] * 1e3, 100.0 * s->loss_hi,
                s->x_m[s->n - 1] * 1e3);
        if (isfinite(s->x_limit_lo_m) || isfinite(s->x_limit_hi_m))
            fprintf(fp, "%.4g mm to %+.4g mm.</p>\n", s->x_limit_lo_m * 1e3, s->x_limit_hi_m * 1e3);
        else
            fprintf(fp, "beyond the %.4g..%+.4g mm computed.</p>\n", s->x_m[0] * 1e3,
                    s->x_m[s->n - 1] * 1e3);
    }
}

/* report.html's head: the page's style, the heading h1 and "Design: <code>design"
 * (escaped); the caller closes the code element. */
void vc_app_html_head(FILE *fp, const char *h1, const char *design)
{
    fprintf(fp, "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>vcoil report</title>\n"
                "<style>body{font-family:sans-serif;max-width:60em;margin:2em auto}"
                "td,th{padding:2px 10px;text-align:left}img{max-width:100%%}</style></head><body>\n");
    fprintf(fp, "<h1>%s</h1>\n<p>Design: <code>", h1);
    vc_app_html_text(fp, design);
}

vc_status vc_app_run_report(const char *path, const vc_app_run_opts *o, const vc_app_run_result *r,
                            vc_error *err)
{
    vc_afile f;
    const char *inputs[1] = {o->design};
    vc_status st = vc_afile_open(&f, path, inputs, 1, err);
    if (st != VC_OK)
        return st;
    FILE *fp = f.fp;
    char h1[80];
    snprintf(h1, sizeof h1, "vcoil report (%s actuator)", r->dev ? vc_device_kind(r->dev) : "?");
    vc_app_html_head(fp, h1, o->design);
    fputs("</code> (effective values in "
          "<a href=\"design.ini\">design.ini</a>, all numbers in "
          "<a href=\"results.json\">results.json</a>)</p>\n",
          fp);
    verdict_section(fp, r);
    if (r->have_model) {
        model_section(fp, &r->model.a);
        profiles_section(fp, o, r);
    }
    if (r->presizing)
        r->presizing->report(fp, r);
    if (r->fem_part)
        r->fem_part->report(fp, r);
    transient_section(fp, r);
    if (r->haptic)
        vc_app_run_haptic_report(fp, r->haptic);
    if (r->study && r->study->summary)
        study_section(fp, o, r);
    if (r->n_skipped > 0) {
        fputs("<h2>Stages skipped for this kind</h2>\n<ul>\n", fp);
        for (int k = 0; k < r->n_skipped; k++) {
            fputs("<li>", fp);
            vc_app_html_text(fp, r->skipped[k]);
            fputs("</li>\n", fp);
        }
        fputs("</ul>\n", fp);
    }
    fprintf(fp, "</body></html>\n");
    return vc_afile_commit(&f, err);
}
