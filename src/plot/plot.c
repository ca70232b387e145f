/* plot.c - the PLplot adapter: one private stream per figure, cairo drivers,
 * written to a temporary name and renamed when PLplot has closed the file. */
#include "plot/plot.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <plplot.h>

#include "core/fileio.h"

static const char *driver_for(const char *path)
{
    const char *dot = strrchr(path, '.');
    if (!dot)
        return NULL;
    if (strcmp(dot, ".png") == 0)
        return "pngcairo";
    if (strcmp(dot, ".svg") == 0)
        return "svgcairo";
    if (strcmp(dot, ".pdf") == 0)
        return "pdfcairo";
    return NULL;
}

/* 1 if the finished file ends as its format must (PNG: the IEND chunk; PDF: %%EOF;
 * SVG: the closing tag): PLplot and cairo do not report a short write (a full
 * disk), a truncated file fails this. */
static int complete(const char *tmp)
{
    FILE *fp = fopen(tmp, "rb");
    if (!fp)
        return 0;
    unsigned char tail[64];
    size_t n = 0;
    if (fseek(fp, -(long)sizeof tail, SEEK_END) != 0)
        rewind(fp);
    n = fread(tail, 1, sizeof tail, fp);
    fclose(fp);
    const char *dot = strrchr(tmp, '.');
    if (dot && strcmp(dot, ".png") == 0) {
        static const unsigned char iend[8] = {'I', 'E', 'N', 'D', 0xAE, 0x42, 0x60, 0x82};
        return n >= 8 && memcmp(tail + n - 8, iend, 8) == 0;
    }
    const char *want = dot && strcmp(dot, ".pdf") == 0 ? "%%EOF" : "</svg>";
    size_t wl = strlen(want);
    for (size_t i = 0; i + wl <= n; i++)
        if (memcmp(tail + i, want, wl) == 0)
            return 1;
    return 0;
}

/* Start a private PLplot stream writing t->tmp (white background, black ink). */
static vc_status begin(const char *path, vc_tmpout *t, int w, int h, PLINT *old, vc_error *err)
{
    const char *dev = driver_for(path);
    if (!dev)
        return vc_error_set(err, VC_ERR_INPUT, path, 0,
                            "plot file must end in .png, .svg or .pdf");
    /* the output guard and a registered temporary (core/fileio.h) */
    vc_status s = vc_tmp_begin(t, path, strrchr(path, '.'), err);
    if (s != VC_OK)
        return s;
    PLINT strm;
    plgstrm(old);
    plmkstrm(&strm);
    plsdev(dev);
    plsfnam(t->tmp);
    plspage(0, 0, w, h, 0, 0);
    plscolbg(255, 255, 255);
    plscol0(1, 0, 0, 0);       /* black ink */
    plscol0(2, 200, 30, 30);   /* red */
    plscol0(3, 30, 90, 200);   /* blue */
    plscol0(4, 20, 140, 60);   /* green */
    plscol0(5, 230, 140, 0);   /* orange */
    plscol0(6, 130, 60, 170);  /* purple */
    plscol0(7, 100, 100, 100); /* grey */
    plscol0(8, 0, 150, 150);   /* teal */
    plsetopt("verbose", "0");
    plinit();
    return VC_OK;
}

static vc_status finish(vc_tmpout *t, PLINT old, vc_error *err)
{
    plend1();
    plsstrm(old);
    return vc_tmp_commit(t, complete, err);
}

static void range(const double *v, int n, double *lo, double *hi, int positive_only)
{
    *lo = INFINITY;
    *hi = -INFINITY;
    for (int i = 0; i < n; i++) {
        if (!isfinite(v[i]) || (positive_only && !(v[i] > 0)))
            continue;
        if (v[i] < *lo)
            *lo = v[i];
        if (v[i] > *hi)
            *hi = v[i];
    }
    if (!isfinite(*lo)) {
        *lo = positive_only ? 1 : 0;
        *hi = positive_only ? 10 : 1;
    }
    /* a series constant to round-off (an active limit) would get an axis of identical
     * labels; give it +-5 % instead */
    if (*hi - *lo <= 1e-6 * fmax(fabs(*hi), fabs(*lo))) {
        double pad = fabs(*hi) > 0 ? 0.05 * fabs(*hi) : 1;
        *lo -= pad;
        *hi += pad;
    }
}

/* One series in the current viewport (non-finite points, and non-positive ones on a
 * log axis, skipped); its label in the right margin, row k. */
static vc_status draw_series(const vc_figure *fig, const vc_panel *pn, int k)
{
    const vc_series *sr = &pn->series[k];
    if (sr->n < 1)
        return VC_OK;
    PLFLT *xs = malloc((size_t)sr->n * sizeof *xs), *ys = malloc((size_t)sr->n * sizeof *ys);
    if (!xs || !ys) {
        free(xs);
        free(ys);
        return VC_ERR_NOMEM;
    }
    int m = 0;
    for (int i = 0; i < sr->n; i++) {
        double xv = sr->x[i], yv = sr->y[i];
        if (!isfinite(xv) || !isfinite(yv))
            continue;
        if ((fig->log_x && !(xv > 0)) || (pn->log_y && !(yv > 0)))
            continue;
        xs[m] = fig->log_x ? log10(xv) : xv;
        ys[m] = pn->log_y ? log10(yv) : yv;
        m++;
    }
    plcol0(sr->color > 0 ? sr->color : 2 + k % 7);
    plwidth(2.0);
    if (sr->style == VC_LINE_DASHED)
        pllsty(2);
    if (sr->style == VC_LINE_POINTS)
        plpoin(m, xs, ys, 17);
    else
        plline(m, xs, ys);
    pllsty(1);
    plwidth(1.0);
    free(xs);
    free(ys);
    return VC_OK;
}

/* The fraction of a panel's points (x, y in world units, every series, non-finite
 * ones left out) that fall in one corner box of width w and height h (fractions of
 * the window) at corner c: 0 top right, 1 top left, 2 bottom right, 3 bottom left. */
static double corner_load(const vc_figure *fig, const vc_panel *pn, const double win[4], int c,
                          double w, double h)
{
    long in = 0, all = 0;
    for (int k = 0; k < pn->n_series; k++) {
        const vc_series *sr = &pn->series[k];
        for (int i = 0; i < sr->n; i++) {
            double xv = sr->x[i], yv = sr->y[i];
            if (fig->log_x)
                xv = xv > 0 ? log10(xv) : (double)NAN;
            if (pn->log_y)
                yv = yv > 0 ? log10(yv) : (double)NAN;
            if (!isfinite(xv) || !isfinite(yv))
                continue;
            double u = (xv - win[0]) / (win[1] - win[0]), v = (yv - win[2]) / (win[3] - win[2]);
            int right = c % 2 == 0, top = c < 2;
            all++;
            in += (right ? u >= 1.0 - w : u <= w) && (top ? v >= 1.0 - h : v <= h);
        }
    }
    return all ? (double)in / (double)all : 0.0;
}

/* The legend's rows: a line sample per labelled series (a symbol for points). */
typedef struct {
    int n;
    size_t longest;
    PLINT opt[16], lcol[16], lsty[16], tcol[16], scol[16], snum[16];
    PLFLT lw[16], ssc[16];
    const char *text[16], *sym[16];
} legend_rows;

static void legend_rows_of(const vc_panel *pn, legend_rows *L)
{
    memset(L, 0, sizeof *L);
    for (int k = 0; k < pn->n_series && L->n < 16; k++) {
        const vc_series *sr = &pn->series[k];
        if (!sr->label || !sr->label[0])
            continue;
        int n = L->n++;
        PLINT col = sr->color > 0 ? sr->color : 2 + k % 7;
        L->opt[n] = sr->style == VC_LINE_POINTS ? PL_LEGEND_SYMBOL : PL_LEGEND_LINE;
        L->lcol[n] = L->tcol[n] = L->scol[n] = col;
        L->lsty[n] = sr->style == VC_LINE_DASHED ? 2 : 1;
        L->lw[n] = 2.0;
        L->ssc[n] = 1.0;
        L->snum[n] = 1;
        L->sym[n] = "#(728)";
        L->text[n] = sr->label;
        L->longest = strlen(sr->label) > L->longest ? strlen(sr->label) : L->longest;
    }
}

enum { LEGEND_NONE = -2, LEGEND_OUTSIDE = -1 };

/* Where the panel's legend goes: inside the frame, in the corner its curves leave
 * emptiest (0 top right, 1 top left, 2 bottom right, 3 bottom left) when that corner
 * holds at most 2 % of the points; else outside, right of the frame (a legend over the
 * data hides it); LEGEND_NONE without labels. */
static int legend_place(const vc_figure *fig, const vc_panel *pn, const double win[4])
{
    legend_rows L;
    legend_rows_of(pn, &L);
    if (L.n == 0)
        return LEGEND_NONE;
    /* the box's size as a fraction of the panel, estimated from the text */
    double w = fmin(0.9, 0.08 + 0.008 * (double)L.longest), h = fmin(0.9, 0.06 + 0.07 * L.n);
    int best = 0;
    double load = 2.0;
    for (int c = 0; c < 4; c++) {
        double l = corner_load(fig, pn, win, c, w, h);
        if (l < load - 1e-12) {
            load = l;
            best = c;
        }
    }
    return load <= 0.02 ? best : LEGEND_OUTSIDE;
}

/* The legend on an opaque box (PLplot's pllegend) at place (legend_place); labels in
 * the page's right margin were clipped at its edge and overlapped. */
static void draw_legend(const vc_panel *pn, int place)
{
    if (place == LEGEND_NONE)
        return;
    legend_rows L;
    legend_rows_of(pn, &L);
    static const PLINT pos[4] = {PL_POSITION_TOP | PL_POSITION_RIGHT, PL_POSITION_TOP | PL_POSITION_LEFT,
                                 PL_POSITION_BOTTOM | PL_POSITION_RIGHT,
                                 PL_POSITION_BOTTOM | PL_POSITION_LEFT};
    PLINT where = place == LEGEND_OUTSIDE ? PL_POSITION_OUTSIDE | PL_POSITION_RIGHT
                                          : PL_POSITION_INSIDE | pos[place];
    PLFLT lw_out, lh_out;
    plschr(0, 0.7);
    pllegend(&lw_out, &lh_out, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX,
             PL_POSITION_VIEWPORT | where, 0.01, place == LEGEND_OUTSIDE ? 0.0 : 0.02, 0.05, 0, 1, 1,
             0, 0, L.n, L.opt, 0.6, 0.6, 1.8, 0.0, L.tcol, L.text, NULL, NULL, NULL, NULL, L.lcol,
             L.lsty, L.lw, L.scol, L.ssc, L.snum, L.sym);
    plschr(0, 0.8);
}

/* The world window of a panel: the shared or its own x range, its y range padded. */
static void panel_window(const vc_panel *pn, double xlo, double xhi, double win[4])
{
    double ylo = INFINITY, yhi = -INFINITY;
    for (int k = 0; k < pn->n_series; k++) {
        double lo, hi;
        range(pn->series[k].y, pn->series[k].n, &lo, &hi, pn->log_y);
        ylo = fmin(ylo, lo);
        yhi = fmax(yhi, hi);
    }
    if (pn->log_y) {
        ylo = log10(ylo);
        yhi = log10(yhi);
    }
    double pad = 0.05 * (yhi - ylo);
    win[0] = xlo;
    win[1] = xhi;
    win[2] = ylo - pad;
    win[3] = yhi + pad;
}

/* Panel p of n in window win: its viewport under the ones before it (right edge
 * right), x labels on the last panel only (or on each with its own x label). */
static vc_status draw_panel(const vc_figure *fig, const vc_panel *pn, int p, int n_panels,
                            const double win[4], double right, int place, const char *own_xlabel)
{
    double top = 0.93, bottom = 0.12, gap = own_xlabel ? 0.11 : 0.03;
    double ph = (top - bottom - gap * (n_panels - 1)) / n_panels;
    double vtop = top - p * (ph + gap);
    plvpor(0.10, right, vtop - ph, vtop);
    plwind(win[0], win[1], win[2], win[3]);
    plcol0(1);
    plschr(0, 0.8);
    const char *xopt = fig->log_x ? "bcgstl" : "bcgst";
    char xo[16];
    snprintf(xo, sizeof xo, "%s%s", xopt, p == n_panels - 1 || own_xlabel ? "n" : "");
    plbox(xo, 0, 0, pn->log_y ? "bcgnstvl" : "bcgnstv", 0, 0);
    plmtex("l", 5.0, 0.5, 0.5, pn->ylabel ? pn->ylabel : "");
    if (p == 0 && fig->title)
        plmtex("t", 1.5, 0.5, 0.5, fig->title);
    if (own_xlabel)
        plmtex("b", 3.0, 0.5, 0.5, own_xlabel);
    else if (p == n_panels - 1 && fig->xlabel)
        plmtex("b", 3.0, 0.5, 0.5, fig->xlabel);
    for (int k = 0; k < pn->n_series; k++)
        if (draw_series(fig, pn, k) != VC_OK)
            return VC_ERR_NOMEM;
    draw_legend(pn, place);
    return VC_OK;
}

/* The x range of panels [p0, p1) (log10 on a log axis). */
static void x_range(const vc_figure *fig, const vc_panel *panels, int p0, int p1, double *xlo,
                    double *xhi)
{
    *xlo = INFINITY;
    *xhi = -INFINITY;
    for (int p = p0; p < p1; p++)
        for (int k = 0; k < panels[p].n_series; k++) {
            double lo, hi;
            range(panels[p].series[k].x, panels[p].series[k].n, &lo, &hi, fig->log_x);
            *xlo = fmin(*xlo, lo);
            *xhi = fmax(*xhi, hi);
        }
    if (fig->log_x) {
        *xlo = log10(*xlo);
        *xhi = log10(*xhi);
    }
}

/* xlabels NULL: one x axis shared by every panel; else panel p has its own x range
 * and xlabels[p]. */
static vc_status plot_panels(const char *path, const vc_figure *fig, const vc_panel *panels,
                             int n_panels, const char *const *xlabels, vc_error *err)
{
    enum { MAXP = 16 };
    if (n_panels < 1 || n_panels > MAXP)
        return vc_error_set(err, VC_ERR_INTERNAL, path, 0, "a figure has 1 to %d panels, not %d",
                            MAXP, n_panels);
    int w = fig->width_px > 0 ? fig->width_px : 1000;
    int h = fig->height_px > 0 ? fig->height_px : (n_panels * 300 < 600 ? 600 : n_panels * 300);
    vc_tmpout tmp;
    PLINT old;
    vc_status s = begin(path, &tmp, w, h, &old, err);
    if (s != VC_OK)
        return s;
    double xlo, xhi;
    x_range(fig, panels, 0, n_panels, &xlo, &xhi);
    /* every panel's window and legend first: one legend outside the frame narrows all
     * panels alike, so a shared x axis stays aligned */
    double win[MAXP][4];
    int place[MAXP], outside = 0;
    for (int p = 0; p < n_panels; p++) {
        double a = xlo, b = xhi;
        if (xlabels)
            x_range(fig, panels, p, p + 1, &a, &b);
        panel_window(&panels[p], a, b, win[p]);
        place[p] = legend_place(fig, &panels[p], win[p]);
        outside |= place[p] == LEGEND_OUTSIDE;
    }
    double right = outside ? 0.74 : 0.95;
    pladv(0);
    for (int p = 0; p < n_panels; p++) {
        if (draw_panel(fig, &panels[p], p, n_panels, win[p], right, place[p],
                       xlabels ? xlabels[p] : NULL) != VC_OK) {
            plend1();
            plsstrm(old);
            vc_tmp_abort(&tmp); /* the old file stays */
            return vc_error_set(err, VC_ERR_NOMEM, path, 0, "out of memory");
        }
    }
    return finish(&tmp, old, err);
}

vc_status vc_plot_panels(const char *path, const vc_figure *fig, const vc_panel *panels,
                         int n_panels, vc_error *err)
{
    return plot_panels(path, fig, panels, n_panels, NULL, err);
}

vc_status vc_plot_panels_own_x(const char *path, const vc_figure *fig, const vc_panel *panels,
                               int n_panels, const char *const *xlabels, vc_error *err)
{
    return plot_panels(path, fig, panels, n_panels, xlabels, err);
}

vc_status vc_plot_bars(const char *path, const vc_figure *fig, const char *const *labels,
                       const double *values, int n, vc_error *err)
{
    if (n < 1)
        return vc_error_set(err, VC_ERR_INTERNAL, path, 0, "a bar chart needs at least one bar");
    int w = fig->width_px > 0 ? fig->width_px : 900;
    int h = fig->height_px > 0 ? fig->height_px : (n * 60 + 160 < 400 ? 400 : n * 60 + 160);
    vc_tmpout tmp;
    PLINT old;
    vc_status s = begin(path, &tmp, w, h, &old, err);
    if (s != VC_OK)
        return s;
    double lo = 0.0, hi = 0.0;
    for (int k = 0; k < n; k++)
        if (isfinite(values[k])) {
            lo = fmin(lo, values[k]);
            hi = fmax(hi, values[k]);
        }
    if (!(hi > lo))
        hi = lo + 1.0;
    double pad = 0.15 * (hi - lo);
    pladv(0);
    plvpor(0.30, 0.95, 0.14, 0.90);
    plwind(lo < 0.0 ? lo - pad : 0.0, hi > 0.0 ? hi + pad : 0.0, 0.5, n + 0.5);
    plcol0(1);
    plschr(0, 0.8);
    plbox("bcgnst", 0, 0, "bc", 0, 0);
    if (fig->title)
        plmtex("t", 1.5, 0.5, 0.5, fig->title);
    if (fig->xlabel)
        plmtex("b", 3.0, 0.5, 0.5, fig->xlabel);
    for (int k = 0; k < n; k++) {
        double y = n - k, v = isfinite(values[k]) ? values[k] : 0.0;
        PLFLT bx[4] = {0.0, v, v, 0.0}, by[4] = {y - 0.32, y - 0.32, y + 0.32, y + 0.32};
        plcol0(3);
        plfill(4, bx, by);
        plcol0(1);
        plline(4, bx, by);
        char num[32];
        snprintf(num, sizeof num, " %.3f ", values[k]);
        plptex(v, y, 1.0, 0.0, v < 0.0 ? 1.0 : 0.0, num);
        plmtex("lv", 0.8, (y - 0.5) / n, 1.0, labels[k] ? labels[k] : "");
    }
    plline(2, (PLFLT[]){0.0, 0.0}, (PLFLT[]){0.5, n + 0.5});
    return finish(&tmp, old, err);
}

/* The shaded values z (NaN cells set below the lowest shade) and the contour field c
 * (may be NULL), PLplot's [i][j] layout, with the finite range of z in *lo, *hi. */
static void field_grids(const vc_field_plot *fp, int nx, int ny, PLFLT **z, PLFLT **c, double *lo,
                        double *hi)
{
    *lo = INFINITY;
    *hi = -INFINITY;
    for (int i = 0; i < nx; i++)
        for (int j = 0; j < ny; j++) {
            double v = fp->value[j * nx + i];
            z[i][j] = v;
            if (isfinite(v)) {
                *lo = fmin(*lo, v);
                *hi = fmax(*hi, v);
            }
            if (c)
                c[i][j] = isfinite(fp->contour[j * nx + i]) ? fp->contour[j * nx + i] : (double)NAN;
        }
    if (!isfinite(*lo)) {
        *lo = 0;
        *hi = 1;
    }
    if (*hi <= *lo)
        *hi = *lo + 1;
    /* Blank cells below the lowest shade: mark NaN as lo - 1 and start the shades at lo. */
    for (int i = 0; i < nx; i++)
        for (int j = 0; j < ny; j++)
            if (!isfinite(z[i][j]))
                z[i][j] = *lo - (*hi - *lo);
}

/* n_contours equally spaced lines of c (flux lines when c is A_z). */
static void draw_contours(const vc_field_plot *fp, PLFLT **c, int nx, int ny, PLcGrid *grid)
{
    double clo = INFINITY, chi = -INFINITY;
    for (int i = 0; i < nx; i++)
        for (int j = 0; j < ny; j++)
            if (isfinite(c[i][j])) {
                clo = fmin(clo, c[i][j]);
                chi = fmax(chi, c[i][j]);
            }
    for (int i = 0; i < nx; i++)
        for (int j = 0; j < ny; j++)
            if (!isfinite(c[i][j]))
                c[i][j] = clo - (chi - clo); /* outside: below every level */
    int nc = fp->n_contours > 200 ? 200 : fp->n_contours;
    PLFLT lev[200];
    for (int k = 0; k < nc; k++)
        lev[k] = clo + (chi - clo) * (k + 0.5) / nc;
    plcol0(1);
    plwidth(0.8);
    plcont((PLFLT_MATRIX)c, nx, ny, 1, nx, 1, ny, lev, nc, pltr1, grid);
}

/* The region outlines, the axes and labels, and the colour bar of the shades. */
static void draw_frame(const vc_field_plot *fp, double sc, const PLFLT *shade, int n_shade)
{
    if (fp->seg && fp->n_seg > 0) {
        plcol0(fp->seg_color > 0 ? fp->seg_color : 7);
        plwidth(fp->seg_width > 0 ? fp->seg_width : 1.2);
        for (int k = 0; k < fp->n_seg; k++) {
            PLFLT xs[2] = {fp->seg[4 * k] * sc, fp->seg[4 * k + 2] * sc};
            PLFLT ys[2] = {fp->seg[4 * k + 1] * sc, fp->seg[4 * k + 3] * sc};
            plline(2, xs, ys);
        }
    }
    plcol0(1);
    plwidth(1.0);
    plschr(0, 0.8);
    plbox("bcnst", 0, 0, "bcnstv", 0, 0);
    char xl[64], yl[64];
    snprintf(xl, sizeof xl, "%s (%s)", fp->xlabel ? fp->xlabel : "x", fp->axis_unit ? fp->axis_unit : "m");
    snprintf(yl, sizeof yl, "%s (%s)", fp->ylabel ? fp->ylabel : "y", fp->axis_unit ? fp->axis_unit : "m");
    plmtex("b", 3.0, 0.5, 0.5, xl);
    plmtex("l", 4.0, 0.5, 0.5, yl);
    if (fp->title)
        plmtex("t", 1.5, 0.5, 0.5, fp->title);
    const char *axis_opts[] = {"bcvtm"};
    PLINT n_values[1] = {n_shade};
    const PLFLT *values[1] = {shade};
    const char *labels[1] = {fp->bar_label ? fp->bar_label : ""};
    PLINT label_opts[1] = {PL_COLORBAR_LABEL_TOP};
    PLFLT cw, ch;
    plcolorbar(&cw, &ch, PL_COLORBAR_SHADE, PL_POSITION_RIGHT, 0.04, 0,
               0.04, 0.8, 0, 1, 1, 0, 0, 0, 0, 1, label_opts, labels, 1, axis_opts,
               (PLFLT[]){0}, (PLINT[]){0}, n_values, (PLFLT_MATRIX)values);
}

vc_status vc_plot_field(const char *path, const vc_field_plot *fp, vc_error *err)
{
    enum { NS = 24, MAXN = 4096 };
    int nx = fp->nx, ny = fp->ny;
    if (nx < 2 || ny < 2 || nx > MAXN || ny > MAXN)
        return vc_error_set(err, VC_ERR_INTERNAL, path, 0, "field grid %d x %d outside 2..%d", nx, ny,
                            MAXN);
    double sc = fp->axis_scale > 0 ? fp->axis_scale : 1;
    PLFLT **z = NULL, **c = NULL;
    plAlloc2dGrid(&z, nx, ny);
    if (fp->contour)
        plAlloc2dGrid(&c, nx, ny);
    double lo, hi;
    field_grids(fp, nx, ny, z, c, &lo, &hi);
    int w = fp->width_px > 0 ? fp->width_px : 900;
    int h = fp->height_px > 0 ? fp->height_px : 800;
    vc_tmpout tmp;
    PLINT old;
    vc_status s = begin(path, &tmp, w, h, &old, err);
    if (s == VC_OK) {
        PLFLT shade[NS + 1], xg[MAXN], yg[MAXN];
        for (int k = 0; k <= NS; k++)
            shade[k] = lo + (hi - lo) * k / NS;
        for (int i = 0; i < nx; i++)
            xg[i] = (fp->x0 + (fp->x1 - fp->x0) * i / (nx - 1)) * sc;
        for (int j = 0; j < ny; j++)
            yg[j] = (fp->y0 + (fp->y1 - fp->y0) * j / (ny - 1)) * sc;
        PLcGrid grid = {xg, yg, NULL, nx, ny, 0};
        pladv(0);
        /* keep the aspect ratio true: the viewport fits the page */
        if (fp->free_aspect)
            plvpor(0.10, 0.80, 0.10, 0.90);
        else
            plvpas(0.08, 0.82, 0.08, 0.92, (fp->y1 - fp->y0) / (fp->x1 - fp->x0));
        plwind(xg[0], xg[nx - 1], yg[0], yg[ny - 1]);
        /* a perceptual-ish blue-to-yellow map in cmap1 */
        PLFLT pos[3] = {0, 0.5, 1}, r[3] = {0.15, 0.1, 1.0}, g[3] = {0.1, 0.6, 0.9}, b[3] = {0.45, 0.55, 0.1};
        plscmap1n(256);
        plscmap1l(1, 3, pos, r, g, b, NULL);
        plshades((PLFLT_MATRIX)z, nx, ny, NULL, xg[0], xg[nx - 1], yg[0], yg[ny - 1], shade, NS + 1, 0,
                 0, 0, plfill, 1, pltr1, &grid);
        if (c && fp->n_contours > 0)
            draw_contours(fp, c, nx, ny, &grid);
        draw_frame(fp, sc, shade, NS + 1);
    }
    plFree2dGrid(z, nx, ny);
    if (c)
        plFree2dGrid(c, nx, ny);
    if (s != VC_OK) {
        plend1();
        plsstrm(old);
        vc_tmp_abort(&tmp); /* the old file stays */
        return s;
    }
    return finish(&tmp, old, err);
}
