/* size_plot.c - the figures of `vcoil size` (size.h, docs/sizing.md): the E_j map over
 * the (h_b, l_b) box with the limits and the optima, and the solvers' convergence. */
#include "size/size.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "plot/plot.h"

/* The optima as segments appended to seg from ns (returns the new count): Ipopt a
 * cross, NLopt a plus, the FEM-in-the-loop optimum (--field fem) a square. */
static int mark_optima(double *seg, int ns, const vc_size_optimum opt[2], const vc_sizing_point *fem_opt,
                       const double lo[3], const double hi[3])
{
    for (int k = 0; k < 2; k++) {
        if (!opt[k].ok)
            continue;
        double l = opt[k].pt.l_b_m, h = opt[k].pt.h_b_m, dl = 0.02 * (hi[1] - lo[1]) * 1e-3,
               dh = 0.02 * (hi[0] - lo[0]) * 1e-3;
        if (k == 1) { /* NLopt: a plus, Ipopt: a cross */
            double a1[4] = {l - dl, h, l + dl, h}, a2[4] = {l, h - dh, l, h + dh};
            memcpy(&seg[4 * ns++], a1, sizeof a1);
            memcpy(&seg[4 * ns++], a2, sizeof a2);
        } else {
            double a1[4] = {l - dl, h - dh, l + dl, h + dh}, a2[4] = {l - dl, h + dh, l + dl, h - dh};
            memcpy(&seg[4 * ns++], a1, sizeof a1);
            memcpy(&seg[4 * ns++], a2, sizeof a2);
        }
    }
    if (fem_opt) {
        double l = fem_opt->l_b_m, h = fem_opt->h_b_m, dl = 0.018 * (hi[1] - lo[1]) * 1e-3,
               dh = 0.018 * (hi[0] - lo[0]) * 1e-3;
        const double sq[4][4] = {{l - dl, h - dh, l + dl, h - dh}, {l + dl, h - dh, l + dl, h + dh},
                                 {l + dl, h + dh, l - dl, h + dh}, {l - dl, h + dh, l - dl, h - dh}};
        memcpy(&seg[4 * ns], sq, sizeof sq);
        ns += 4;
    }
    return ns;
}

vc_status vc_size_plot_map(const char *path, const vc_sizing *s, const vc_actuator_params *p,
                           const vc_sizing_limits *lim, const vc_size_optimum opt[2],
                           const vc_sizing_point *fem_opt, vc_error *err)
{
    enum { NX = 240, NY = 240 }; /* fine enough that the blank region's edge follows the limit */
    double lo[3], hi[3];
    vc_sizing_bounds(s, lo, hi);
    double *val = malloc(NX * NY * sizeof *val);
    double *seg = malloc(2000 * 4 * sizeof *seg);
    if (!val || !seg) {
        free(val);
        free(seg);
        return vc_error_set(err, VC_ERR_NOMEM, path, 0, "out of memory");
    }
    /* width boundary: 2 D + l_b + 2 g = w with D at its minimum (or fixed) */
    double D = p->magnet_thickness_m > 0 ? p->magnet_thickness_m : lim->magnet_min_m;
    double lw = p->width_m - 2 * p->clearance_m - 2 * D;
    /* x: l_b (mm), y: h_b (mm); the field is log10 E_j so the valley shows, drawn over
     * the feasible region only (heavier than m_max or wider than the key: blank) */
    for (int j = 0; j < NY; j++)
        for (int i = 0; i < NX; i++) {
            double l = (lo[1] + (hi[1] - lo[1]) * i / (NX - 1)) * 1e-3;
            double h = (lo[0] + (hi[0] - lo[0]) * j / (NY - 1)) * 1e-3;
            vc_sizing_point pt;
            int ok = vc_sizing_point_eval(s, h, l, &pt, NULL) == VC_OK && pt.E_total_J > 0 &&
                     !(pt.act.mass_kg > lim->mass_max_kg) && !(l > lw);
            val[j * NX + i] = ok ? log10(pt.E_total_J) : (double)NAN;
        }
    int ns = 0;
    /* mass boundary: for each l_b, the h_b where m = m_max (bisection) */
    double prev_l = NAN, prev_h = NAN;
    for (int i = 0; i < 200; i++) {
        double l = (lo[1] + (hi[1] - lo[1]) * i / 199.0) * 1e-3;
        double a = lo[0] * 1e-3, b = hi[0] * 1e-3;
        vc_sizing_point pa, pb;
        if (vc_sizing_point_eval(s, a, l, &pa, NULL) != VC_OK || vc_sizing_point_eval(s, b, l, &pb, NULL) != VC_OK)
            continue;
        double h = NAN;
        if ((pa.act.mass_kg - lim->mass_max_kg) * (pb.act.mass_kg - lim->mass_max_kg) < 0) {
            for (int it = 0; it < 60; it++) {
                double mid = 0.5 * (a + b);
                vc_sizing_point pm;
                vc_sizing_point_eval(s, mid, l, &pm, NULL);
                if ((pm.act.mass_kg - lim->mass_max_kg) * (pa.act.mass_kg - lim->mass_max_kg) > 0)
                    a = mid;
                else
                    b = mid;
            }
            h = 0.5 * (a + b);
        }
        if (isfinite(h) && isfinite(prev_h)) {
            double *q = &seg[4 * ns++];
            q[0] = prev_l;
            q[1] = prev_h;
            q[2] = l;
            q[3] = h;
        }
        prev_l = l;
        prev_h = h;
    }
    if (lw > lo[1] * 1e-3 && lw < hi[1] * 1e-3) {
        double *q = &seg[4 * ns++];
        q[0] = lw;
        q[1] = lo[0] * 1e-3;
        q[2] = lw;
        q[3] = hi[0] * 1e-3;
    }
    ns = mark_optima(seg, ns, opt, fem_opt, lo, hi);
    vc_field_plot fp = {.nx = NX, .ny = NY, .x0 = lo[1] * 1e-3, .x1 = hi[1] * 1e-3,
                        .y0 = lo[0] * 1e-3, .y1 = hi[0] * 1e-3, .value = val, .contour = val,
                        .n_contours = 16, .seg = seg, .n_seg = ns, .axis_scale = 1e3,
                        .axis_unit = "mm", .bar_label = "log10 E_j (J)",
                        .title = fem_opt ? "E_j of the feasible coils (limits red): x Ipopt, + NLopt, square FEM"
                                : "E_j of the feasible coils (limits red): x Ipopt, + NLopt",
                        .width_px = 900, .height_px = 800, .xlabel = "l_b", .ylabel = "h_b",
                        .free_aspect = 1, .seg_color = 2, .seg_width = 2.0};
    vc_status st = vc_plot_field(path, &fp, err);
    free(val);
    free(seg);
    return st;
}

vc_status vc_size_plot_history(const char *path, const vc_size_optimum opt[2], vc_error *err)
{
    vc_series sr[2];
    int n = 0;
    double *xs[2] = {NULL, NULL}, *ys[2] = {NULL, NULL};
    double Estar = INFINITY;
    for (int k = 0; k < 2; k++)
        if (opt[k].ok)
            Estar = fmin(Estar, opt[k].pt.E_total_J);
    for (int k = 0; k < 2; k++) {
        int m = opt[k].r.n_hist;
        if (!opt[k].ok || m < 1)
            continue;
        xs[k] = malloc((size_t)m * sizeof(double));
        ys[k] = malloc((size_t)m * sizeof(double));
        if (!xs[k] || !ys[k])
            continue;
        for (int i = 0; i < m; i++) {
            xs[k][i] = i + 1;
            ys[k][i] = (opt[k].r.hist_f[i] - Estar) / Estar; /* <= 0 values are skipped on a log axis */
        }
        sr[n++] = (vc_series){k == 0 ? "Ipopt" : "NLopt (global, then local)", xs[k], ys[k], m,
                              VC_LINE_SOLID, 2 + k};
    }
    vc_panel p = {"(E_j - E_j*) / E_j*", sr, n, 1};
    vc_figure f = {"Convergence of the sizing: best feasible point so far", "objective evaluations",
                   1000, 500, 1};
    vc_status st = n > 0 ? vc_plot_panels(path, &f, &p, 1, err) : VC_OK;
    for (int k = 0; k < 2; k++) {
        free(xs[k]);
        free(ys[k]);
    }
    return st;
}
