/* fit_plot.c - the figure of a bench fit (fit.h, vc_fit_plot): the record, the fit and
 * the outliers above, the residuals below (docs/fit.md). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fit/fit.h"
#include "plot/plot.h"

/* A row's abscissa with its index, so qsort (which takes no user pointer) can order
 * rows by x: hall records follow the movement back and forth. */
typedef struct {
    double x;
    int row;
} x_row;

static int cmp_x_row(const void *a, const void *b)
{
    double u = ((const x_row *)a)->x, v = ((const x_row *)b)->x;
    return (u > v) - (u < v);
}

/* The residual panel's scale and label: milli-units when small (hall: % of range). */
static double resid_label(const vc_fit_result *r, int hall, double range, double rmax, char *rl,
                          size_t size)
{
    const char *ru = r->kind == VC_FIT_KFX ? "N/A" : r->resid_unit;
    if (hall) {
        snprintf(rl, size, "deviation (%% of range)");
        return 100.0 / range;
    }
    if (rmax < 0.05 && strcmp(ru, "N/A") != 0) {
        snprintf(rl, size, "residual (m%s)", ru);
        return 1e3;
    }
    snprintf(rl, size, "residual (%s)", ru);
    return 1.0;
}

/* The plot's axes: millimetres for positions, milliseconds for the step's time. */
static void plot_axes(const vc_fit_result *r, double *xs, double *ys, const char **xl,
                      const char **yl)
{
    *xs = 1.0;
    *ys = 1.0;
    *xl = r->xlabel;
    *yl = r->ylabel;
    if (r->kind == VC_FIT_KFX) {
        *xs = 1e3;
        *xl = "position x (mm)";
    } else if (r->kind == VC_FIT_HALL) {
        *ys = 1e3;
        *yl = "reference position x (mm)";
    } else if (r->kind == VC_FIT_L) {
        *xs = 1e3;
        *xl = "time t (ms)";
    }
}

/* The maps of a hall record are functions of s: the fits sorted by x, to draw as lines. */
static void sort_fits(int n, const double *x, const double *f, const double *f2, x_row *idx,
                      double *sx, double *sf, double *sf2)
{
    for (int j = 0; j < n; j++)
        idx[j] = (x_row){x[j], j};
    qsort(idx, (size_t)n, sizeof idx[0], cmp_x_row);
    for (int j = 0; j < n; j++) {
        sx[j] = idx[j].x;
        sf[j] = f[idx[j].row];
        sf2[j] = f2 ? f2[idx[j].row] : 0.0;
    }
}

/* Data, fit, outliers; residuals (hall: deviations of both maps in % of range).
 * Residuals are drawn in milli-units when they are small, so the axis carries its
 * unit in the label and not as a PLplot exponent that collides with the panel above. */
vc_status vc_fit_plot(const char *png, const char *path, const vc_fit_result *r, vc_error *err)
{
    int n = r->n_rows;
    double xs, ys;
    const char *xl, *yl;
    plot_axes(r, &xs, &ys, &xl, &yl);
    size_t nn = (size_t)(n > 0 ? n : 1);
    double *buf = malloc(sizeof(double) * nn * 13);
    x_row *idx = malloc(sizeof(x_row) * nn);
    if (!buf || !idx) {
        free(buf);
        free(idx);
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory for the plot");
    }
    double *x = buf, *y = buf + n, *f = buf + 2 * n, *res = buf + 3 * n, *ox = buf + 4 * n,
           *oy = buf + 5 * n, *f2 = buf + 6 * n, *res2 = buf + 7 * n, *ux = buf + 8 * n,
           *ur = buf + 9 * n, *sx = buf + 10 * n, *sf = buf + 11 * n, *sf2 = buf + 12 * n;
    int no = 0, nu = 0;
    int hall = r->kind == VC_FIT_HALL;
    double range = hall ? r->hall.range_m : 1.0, rmax = 0.0;
    for (int j = 0; j < n; j++)
        if (r->used[j])
            rmax = fmax(rmax, fabs(r->y[j] - r->yfit[j]));
    char rl[64];
    double rs = resid_label(r, hall, range, rmax, rl, sizeof rl);
    for (int j = 0; j < n; j++) {
        x[j] = r->x[j] * xs;
        y[j] = r->y[j] * ys;
        f[j] = r->yfit[j] * ys;
        res[j] = (r->y[j] - r->yfit[j]) * rs;
        if (r->yfit2) {
            f2[j] = r->yfit2[j] * ys;
            res2[j] = (r->y[j] - r->yfit2[j]) * rs;
        }
        if (!r->used[j]) {
            ox[no] = x[j];
            oy[no] = y[j];
            no++;
        } else {
            ux[nu] = x[j];
            ur[nu] = res[j];
            nu++;
        }
    }
    const double *fx = x, *fy = f, *fy2 = f2;
    if (hall) {
        sort_fits(n, x, f, r->yfit2 ? f2 : NULL, idx, sx, sf, sf2);
        fx = sx;
        fy = sf;
        fy2 = sf2;
    }
    int dense = n > 400;
    vc_series top[4];
    int ntop = 0;
    top[ntop++] = (vc_series){"data", x, y, n, dense ? VC_LINE_SOLID : VC_LINE_POINTS, 1};
    /* on a dense record the fit lies on the data: dashed, so both stay visible */
    top[ntop++] = (vc_series){"fit", fx, fy, n, dense && !hall ? VC_LINE_DASHED : VC_LINE_SOLID,
                              3};
    /* l and dynamic leave rows unfitted (before the step, filter ends), not outliers */
    if (r->kind == VC_FIT_L || r->kind == VC_FIT_DYNAMIC)
        no = 0;
    if (no > 0)
        top[ntop++] = (vc_series){"outliers", ox, oy, no, VC_LINE_POINTS, 2};
    if (r->yfit2)
        top[ntop++] = (vc_series){"higher-order map", fx, fy2, n, VC_LINE_SOLID, 4};
    vc_series bot[2] = {
        {hall ? "linear map" : "residual (points used)", ux, ur, nu,
         dense && !hall ? VC_LINE_SOLID : VC_LINE_POINTS, 1},
        {"higher-order map", x, res2, n, VC_LINE_POINTS, 4},
    };
    vc_panel panels[2] = {{yl, top, ntop, 0}, {rl, bot, r->yfit2 ? 2 : 1, 0}};
    char title[512];
    snprintf(title, sizeof title, "vcoil fit %s %s", vc_fit_kind_str(r->kind), path);
    vc_figure fig = {title, xl, 0, 0, 0};
    vc_status s = vc_plot_panels(png, &fig, panels, 2, err);
    free(idx);
    free(buf);
    return s;
}
