/* wire.c - turns and wire after the geometry (paper 2.6): drive figures for a
 * (wire, N) and the choice with the largest voltage/current margin. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/consts.h"
#include "core/csv.h"
#include "optim/optim_int.h"

vc_status vc_wire_table_load(const char *path, vc_wire_table *t, vc_error *err)
{
    memset(t, 0, sizeof *t);
    vc_csv *c = NULL;
    vc_status st = vc_csv_read(path, &c, err);
    if (st != VC_OK)
        return st;
    int idx[2];
    const char *need[] = {"d_mm", "d_overall_mm"};
    st = vc_csv_require(c, need, 2, idx, err);
    if (st == VC_OK)
        st = vc_csv_check_increasing(c, idx[0], err);
    if (st != VC_OK) {
        vc_csv_free(&c);
        return st;
    }
    t->w = calloc((size_t)c->n_rows, sizeof *t->w);
    if (!t->w) {
        vc_csv_free(&c);
        return vc_error_set(err, VC_ERR_NOMEM, path, 0, "out of memory");
    }
    for (int r = 0; r < c->n_rows; r++) {
        double d = vc_csv_at(c, r, idx[0]), o = vc_csv_at(c, r, idx[1]);
        if (!(d > 0) || !(o >= d)) {
            st = vc_error_set(err, VC_ERR_INPUT, path, c->line[r],
                              "need 0 < d_mm <= d_overall_mm (got %g, %g)", d, o);
            vc_wire_table_clear(t);
            vc_csv_free(&c);
            return st;
        }
        t->w[r].d_m = d * 1e-3;
        t->w[r].d_overall_m = o * 1e-3;
    }
    t->n = c->n_rows;
    snprintf(t->source, sizeof t->source, "%s", path);
    vc_csv_free(&c);
    return VC_OK;
}

void vc_wire_table_clear(vc_wire_table *t)
{
    free(t->w);
    memset(t, 0, sizeof *t);
}

vc_status vc_wire_eval(const vc_sizing *s, double h_b_m, double l_b_m, double d_m,
                       double d_overall_m, int N, double V_max, double I_max, double L_per_turn2,
                       vc_wire_choice *out, vc_error *err)
{
    memset(out, 0, sizeof *out);
    vc_actuator_params p = s->p;
    p.wire_d_m = d_m;
    p.turns = N;
    vc_actuator a;
    vc_status st = vc_actuator_eval(&p, h_b_m, l_b_m, &a, NULL, NULL, err);
    if (st != VC_OK)
        return st;
    /* the sizing's Kf correction (optim.h; e.g. the FEM's) applies to the chosen wire too */
    double kc = 1;
    if (s->have_corr)
        kc = s->corr.c0 + s->corr.dc_dh_per_m * (h_b_m - s->corr.h0_m) +
            s->corr.dc_dl_per_m * (l_b_m - s->corr.l0_m);
    double R = a.R_ohm, Kf = kc * a.Kf_N_per_A, L = L_per_turn2 > 0 ? L_per_turn2 * N * (double)N : a.L_H;
    double m = a.mass_kg, den = 2 * p.length_m * kc * a.B_T * a.A_bundle_m2;
    double Vp = 0, Ip = 0, jrms = 0, jpk = 0, P = 0;
    for (int k = 0; k < s->np; k++) {
        const sz_profile *q = &s->prof[k];
        double Q = q->IFF - 2 * m * q->IFG + m * m * q->IGG; /* integral of F_act^2 */
        for (int i = 0; i < q->n; i++) {
            /* Kf(x(t)) = Kf / sw (vc_sizing_set_kf_along) */
            double fa = q->sw[i] * (q->F[i] - m * q->G[i]), dfa = q->sw[i] * (q->dF[i] - m * q->dG[i]);
            /* eq. (4) with i = F_act / Kf (eq. 5); back-EMF -Kf v because v is along
             * the press and the force against it (see voltage() in sizing.c) */
            double V = R * fa / Kf + L * dfa / Kf - Kf * q->v[i] / q->sw[i];
            Vp = fmax(Vp, fabs(V));
            Ip = fmax(Ip, fabs(fa) / Kf);
            jpk = fmax(jpk, fabs(fa) / den);
        }
        if (q->T > 0) {
            jrms = fmax(jrms, sqrt(fmax(Q, 0) / q->T) / den);
            P = fmax(P, R * Q / (Kf * Kf) / q->T);
        }
    }
    out->d_m = d_m;
    out->d_overall_m = d_overall_m;
    out->N = N;
    out->R_ohm = R;
    out->Kf_N_per_A = Kf;
    out->L_H = L;
    out->mass_kg = m;
    out->V_peak_V = Vp;
    out->I_peak_A = Ip;
    out->j_rms_A_per_m2 = jrms;
    out->j_peak_A_per_m2 = jpk;
    out->P_j_mean_W = P;
    out->margin = fmin(1 - Vp / V_max, 1 - Ip / I_max);
    out->space_factor = N * d_overall_m * d_overall_m / (h_b_m * l_b_m);
    return VC_OK;
}

vc_status vc_wire_choose(const vc_sizing *s, double h_b_m, double l_b_m, const vc_wire_table *t,
                         double V_max, double I_max, double fill_min, vc_wire_choice *best,
                         vc_error *err)
{
    memset(best, 0, sizeof *best);
    best->margin = -INFINITY;
    int found = 0;
    for (int w = 0; w < t->n; w++) {
        double d = t->w[w].d_m;
        double Aw = VC_PI * d * d / 4;
        int Nmax = (int)floor(s->p.fill_factor * h_b_m * l_b_m / Aw + 1e-9);
        if (Nmax < 1)
            continue;
        int Nmin = (int)ceil(fill_min * Nmax - 1e-9);
        if (Nmin < 1)
            Nmin = 1;
        /* The peak voltage grows with N (L di/dt and Kf v scale with N, R i does
         * not) and the peak current falls as 1/N, so the margin is unimodal in N:
         * a ternary search on integers, capped. */
        int lo = Nmin, hi = Nmax;
        vc_wire_choice c1, c2;
        for (int it = 0; it < 100 && hi - lo > 2; it++) {
            int m1 = lo + (hi - lo) / 3, m2 = hi - (hi - lo) / 3;
            vc_status st = vc_wire_eval(s, h_b_m, l_b_m, d, t->w[w].d_overall_m, m1, V_max, I_max, 0, &c1, err);
            if (st == VC_OK)
                st = vc_wire_eval(s, h_b_m, l_b_m, d, t->w[w].d_overall_m, m2, V_max, I_max, 0, &c2, err);
            if (st != VC_OK)
                return st;
            if (c1.margin < c2.margin)
                lo = m1 + 1;
            else
                hi = m2 - 1 >= lo ? m2 - 1 : lo;
        }
        for (int N = lo; N <= hi; N++) {
            vc_status st = vc_wire_eval(s, h_b_m, l_b_m, d, t->w[w].d_overall_m, N, V_max, I_max, 0, &c1, err);
            if (st != VC_OK)
                return st;
            if (c1.margin > best->margin) {
                *best = c1;
                found = 1;
            }
        }
    }
    if (!found)
        return vc_error_set(err, VC_ERR_CHECK, t->source, 0, "no wire of the table fits the bundle");
    if (best->margin < 0)
        return vc_error_set(err, VC_ERR_CHECK, t->source, 0,
                            "no wire and turns keep within %.4g V and %.4g A: best %.4g mm x %d turns "
                            "needs %.4g V and %.4g A",
                            V_max, I_max, best->d_m * 1e3, best->N, best->V_peak_V, best->I_peak_A);
    return VC_OK;
}
