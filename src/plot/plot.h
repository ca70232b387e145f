/* plot.h - figures through PLplot's cairo driver (the only file that calls PLplot):
 * stacked line panels and a filled field map with contour lines and a colour bar.
 * The format follows the extension: .png, .svg or .pdf. Files appear atomically. */
#ifndef VC_PLOT_H
#define VC_PLOT_H

#include "core/error.h"

typedef enum { VC_LINE_SOLID = 0, VC_LINE_DASHED = 1, VC_LINE_POINTS = 2 } vc_line_style;

/* One curve; x and y are borrowed for the call. color: 1..15 (PLplot cmap0), 0 = auto. */
typedef struct {
    const char *label;
    const double *x, *y;
    int n;
    vc_line_style style;
    int color;
} vc_series;

/* One panel of a figure: its y label and curves; optional marker points. */
typedef struct {
    const char *ylabel;
    const vc_series *series;
    int n_series;
    int log_y;           /* log10 axis (values must be > 0) */
} vc_panel;

typedef struct {
    const char *title;
    const char *xlabel;
    int width_px, height_px; /* 0: 1000 x (300 per panel, at least 600) */
    int log_x;
} vc_figure;

/* Panels stacked vertically, sharing the x label. */
vc_status vc_plot_panels(const char *path, const vc_figure *fig, const vc_panel *panels,
                         int n_panels, vc_error *err);
/* The same with one x axis per panel: its own range and xlabels[p] (two quantities
 * never share an axis). fig->xlabel is not used. */
vc_status vc_plot_panels_own_x(const char *path, const vc_figure *fig, const vc_panel *panels,
                               int n_panels, const char *const *xlabels, vc_error *err);
/* Horizontal bars (a tornado chart): bar k runs from 0 to values[k], labels[k] beside
 * it, the first on top, its value at its end; fig->title and fig->xlabel (the values'
 * quantity) label it. */
vc_status vc_plot_bars(const char *path, const vc_figure *fig, const char *const *labels,
                       const double *values, int n, vc_error *err);

/* A field on a regular grid (row-major, value[j * nx + i] at x_i, y_j) shown as
 * filled shades with a colour bar (bar_label, e.g. "|B| (T)"); optional contour
 * lines of a second field (contour, NULL for none) at n_contours levels; optional
 * outline segments (n_seg segments, seg[4k..4k+3] = x0 y0 x1 y1) drawn on top.
 * NaN values are left blank (outside the domain). Axis coordinates are scaled
 * by axis_scale (1e3 to draw metres as mm) and labelled with axis_unit. */
typedef struct {
    int nx, ny;
    double x0, x1, y0, y1;
    const double *value;
    const double *contour;
    int n_contours;
    const double *seg;
    int n_seg;
    double axis_scale;
    const char *axis_unit;
    const char *bar_label;
    const char *title;
    int width_px, height_px;
    const char *xlabel, *ylabel; /* default "x (unit)", "y (unit)" */
    int free_aspect;             /* 1: fill the frame (parameter maps); 0: true aspect (geometry) */
    int seg_color;               /* ink of the segments (plot.c palette: 1 black, 2 red, 7 grey); 0: grey */
    double seg_width;            /* pen width of the segments; 0: 1.2 */
} vc_field_plot;

vc_status vc_plot_field(const char *path, const vc_field_plot *fp, vc_error *err);

#endif
