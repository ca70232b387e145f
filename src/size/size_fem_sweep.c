/* size_fem_sweep.c - `vcoil fem --sweep KEY=FROM:TO:N`: one planar solve per value of a
 * design key (on o->jobs threads), the gap field, the iron's loading and Kf against it,
 * and for iron.thickness the iron study of paper 2.5.2 as a decision: the wall where the
 * FEM's gap field reaches 90 / 95 / 98 % of ideal iron's, by Brent's method on the FEM
 * (docs/fem.md, "Iron thickness"); with its table and figure. The text and JSON are the
 * app's. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>

#include "size/size.h"
#include "core/csv.h"
#include "device/device.h"
#include "plot/plot.h"

/* One solve per value of a design key: the gap field, the iron's mesh-independent
 * loading and Kf against it (the iron-thickness study of paper 2.5.2). */
enum { SW_KEY, SW_BMEAN, SW_BCENTER, SW_WALL, SW_FAR, SW_PEAK, SW_KF, SW_L, SW_NEWTON, SW_TRI, SW_MASS,
       SW_NCOL };
_Static_assert((int)SW_NCOL == (int)VC_SIZE_FEM_SWEEP_COLS, "fem sweep columns");

static vc_status sweep_plot(const char *path, const vc_sweep *sw, const double *rows, vc_error *err)
{
    int n = sw->steps;
    double *col[SW_NCOL];
    for (int k = 0; k < SW_NCOL; k++) {
        col[k] = malloc((size_t)n * sizeof(double));
        if (!col[k]) {
            for (int q = 0; q < k; q++)
                free(col[q]);
            return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
        }
        for (int i = 0; i < n; i++)
            col[k][i] = k == SW_KEY ? vc_sweep_display(sw, rows[i * SW_NCOL]) : rows[i * SW_NCOL + k];
    }
    double *x = col[SW_KEY];
    vc_series gap[2] = {{"bundle mean", x, col[SW_BMEAN], n, VC_LINE_SOLID, 3},
                        {"centre", x, col[SW_BCENTER], n, VC_LINE_DASHED, 3}};
    vc_series fe[3] = {{"wall, y = 0", x, col[SW_WALL], n, VC_LINE_SOLID, 2},
                       {"far peak", x, col[SW_FAR], n, VC_LINE_DASHED, 2},
                       {"corner", x, col[SW_PEAK], n, VC_LINE_POINTS, 7}};
    vc_series kf[1] = {{"Kf", x, col[SW_KF], n, VC_LINE_SOLID, 4}};
    vc_panel pn[3] = {{"gap Bx (T)", gap, 2, 0}, {"iron |B| (T)", fe, 3, 0}, {"Kf (N/A)", kf, 1, 0}};
    char xl[200], title[200];
    snprintf(xl, sizeof xl, "%s (%s)", sw->key, sw->unit[0] ? sw->unit : "-");
    snprintf(title, sizeof title, "FEM against %s (corner: element peak, mesh-dependent)", sw->key);
    vc_figure f = {title, xl, 900, 900, 0};
    vc_status st = vc_plot_panels(path, &f, pn, 3, err);
    for (int k = 0; k < SW_NCOL; k++)
        free(col[k]);
    return st;
}

static vc_status sweep_csv(const char *path, const vc_sweep *sw, const double *rows, int n,
                           vc_error *err)
{
    char key_col[200];
    vc_sweep_column(sw, key_col, (int)sizeof key_col);
    const char *names[SW_NCOL] = {key_col, "B_gap_mean_T", "B_gap_center_T", "B_wall_mid_T",
                                  "B_iron_far_max_T", "B_iron_max_T", "Kf_N_per_A", "L_H",
                                  "newton_iterations", "triangles", "iron_mass_kg"};
    return vc_csv_write(path, "vcoil fem --sweep", names, SW_NCOL, rows, n, err);
}

static const double RATIO_TARGET[3] = {0.90, 0.95, 0.98}; /* of ideal iron's gap field */

/* The iron mass per key at wall thickness t: the two walls, t x the iron's height x its
 * length along the key (iron.length, else magnet.length, else coil.length). */
static double iron_mass(const vc_design *d, const vc_mesh_geom *g, double t)
{
    double len = d->iron.length_m > 0 ? d->iron.length_m
                 : d->magnet.length_m > 0 ? d->magnet.length_m : d->coil.length_m;
    return 2 * t * g->iron_height * len * d->iron.density_kg_per_m3;
}

/* The FEM's gap field over ideal iron's, minus the target, at wall thickness t (the
 * design varied in memory); a failed solve stops the search (NAN, st kept). */
typedef struct {
    vc_design_file *df;
    const vc_size_fem_sweep_opts *o;
    double B_ideal_T, target, mass_kg;
    int solves;
    vc_status st;
    vc_error *err;
} ratio_ctx;

static double ratio_minus_target(double t, void *user)
{
    ratio_ctx *c = user;
    if (c->st != VC_OK)
        return (double)NAN;
    vc_actuator_params p;
    vc_actuator a;
    vc_fem_actuator_in in;
    vc_fem_actuator_out out;
    char iron[600];
    vc_fem_actuator *act = NULL;
    c->st = vc_design_set_value(c->df, c->o->sw->index, t, c->o->set_index, c->err);
    if (c->st == VC_OK)
        c->st = vc_device_fem_request(&c->df->d, &c->o->fem, &p, &a, &in, iron, sizeof iron, c->err);
    if (c->st == VC_OK) {
        /* the gap field only: the rest of the post-processing is not needed */
        in.skip = VC_FEM_SKIP_IRON | VC_FEM_SKIP_L | VC_FEM_SKIP_STRESS | VC_FEM_SKIP_INCREMENTAL |
                  VC_FEM_SKIP_LINKAGE | VC_FEM_SKIP_CENTER;
        c->st = vc_fem_actuator_solve(&in, &out, &act, NULL, NULL, c->err);
        c->mass_kg = iron_mass(&c->df->d, &in.geom, t);
    }
    vc_fem_actuator_free(&act);
    c->solves++;
    return c->st == VC_OK ? out.B_gap_mean_T / c->B_ideal_T - c->target : (double)NAN;
}

/* The wall for target q by Brent's method (GSL; Brent, Algorithms for Minimization
 * without Derivatives, 1973, ch. 4) on the FEM's ratio, bracketed by the sweep's
 * thinnest pair of points around the target, so the answer does not depend on the grid:
 * converged when the bracket is narrower than VC_SIZE_IRON_XTOL_M, at most
 * VC_SIZE_IRON_MAX_ITER iterations; r->ratio_ending[q] says how it ended. */
static vc_status ratio_root(vc_design_file *df, const vc_size_fem_sweep_opts *o,
                            vc_size_fem_sweep_result *r, int q, vc_error *err)
{
    int n = r->n, up = r->rows[(n - 1) * SW_NCOL] >= r->rows[0];
    double want = RATIO_TARGET[q] * r->B_ideal_T;
    const double *thin = &r->rows[(up ? 0 : n - 1) * SW_NCOL];
    r->t_ratio_m[q] = r->mass_ratio_kg[q] = NAN;
    r->ratio_solves[q] = 0;
    if (thin[SW_BMEAN] >= want) {
        snprintf(r->ratio_ending[q], sizeof r->ratio_ending[q],
                 "not bracketed: already %.4f at the thinnest wall (sweep thinner walls)",
                 thin[SW_BMEAN] / r->B_ideal_T);
        return VC_OK;
    }
    const double *q0 = NULL, *q1 = NULL; /* the thinnest crossing, walking thin to thick */
    for (int j = 1; j < n && !q1; j++) {
        const double *a = &r->rows[(up ? j - 1 : n - j) * SW_NCOL], *b = &r->rows[(up ? j : n - 1 - j) * SW_NCOL];
        if (a[SW_BMEAN] < want && b[SW_BMEAN] >= want) {
            q0 = a;
            q1 = b;
        }
    }
    if (!q1) {
        const double *thick = &r->rows[(up ? n - 1 : 0) * SW_NCOL];
        snprintf(r->ratio_ending[q], sizeof r->ratio_ending[q],
                 "not bracketed: %.4f at the thickest wall (sweep thicker walls)",
                 thick[SW_BMEAN] / r->B_ideal_T);
        return VC_OK;
    }
    ratio_ctx c = {df, o, r->B_ideal_T, RATIO_TARGET[q], NAN, 0, VC_OK, err};
    gsl_function F = {ratio_minus_target, &c};
    gsl_root_fsolver *s = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
    if (!s)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    int gs = gsl_root_fsolver_set(s, &F, q0[SW_KEY], q1[SW_KEY]), it = 0, done = 0;
    while (gs == GSL_SUCCESS && c.st == VC_OK && !done && it < VC_SIZE_IRON_MAX_ITER) {
        it++;
        gs = gsl_root_fsolver_iterate(s);
        done = gs == GSL_SUCCESS &&
               gsl_root_test_interval(gsl_root_fsolver_x_lower(s), gsl_root_fsolver_x_upper(s),
                                      VC_SIZE_IRON_XTOL_M, 0) == GSL_SUCCESS;
    }
    double t = gsl_root_fsolver_root(s);
    gsl_root_fsolver_free(s);
    r->ratio_solves[q] = c.solves;
    if (c.st != VC_OK) {
        vc_error_prefix(err, "iron for %.0f %% of ideal iron, at %.4g mm: ", 100 * RATIO_TARGET[q], t * 1e3);
        return c.st;
    }
    if (gs != GSL_SUCCESS)
        return vc_error_set(err, VC_ERR_NUMERIC, NULL, 0, "iron for %.0f %% of ideal iron: the root "
                            "search failed (GSL: %s)", 100 * RATIO_TARGET[q], gsl_strerror(gs));
    /* the mass at the root itself (the last solve may have been at another point) */
    r->t_ratio_m[q] = t;
    vc_mesh_geom g;
    vc_status st = vc_design_set_value(df, o->sw->index, t, o->set_index, err);
    if (st == VC_OK)
        st = vc_device_mesh_geom(&df->d, o->fem.position_m, o->fem.symmetry, &g, err);
    if (st != VC_OK)
        return st;
    r->mass_ratio_kg[q] = iron_mass(&df->d, &g, t);
    snprintf(r->ratio_ending[q], sizeof r->ratio_ending[q],
             done ? "converged: bracket below %.3g mm after %d iterations"
                  : "iteration cap: bracket still above %.3g mm after %d iterations",
             VC_SIZE_IRON_XTOL_M * 1e3, it);
    return VC_OK;
}

/* The iron study as a decision (issue 11): the field against ideal iron's at the
 * design's own wall (ideal iron's field depends on the wall only through leakage), and
 * for each target the wall where the FEM's field reaches it (ratio_root). */
static vc_status ideal_ratio(vc_design_file *df, const vc_size_fem_sweep_opts *o, double t_design,
                             vc_size_fem_sweep_result *r, vc_error *err)
{
    vc_status st = vc_design_set_value(df, o->sw->index, t_design, o->set_index, err);
    vc_fem_bh *ideal = NULL;
    if (st == VC_OK)
        st = vc_size_fem_ideal_iron(&ideal, err);
    vc_fem_actuator_in in;
    vc_fem_actuator_out out;
    vc_actuator_params p;
    vc_actuator a;
    char iron[600];
    vc_fem_actuator *act = NULL;
    if (st == VC_OK)
        st = vc_device_fem_request(&df->d, &o->fem, &p, &a, &in, iron, sizeof iron, err);
    if (st == VC_OK) {
        in.iron = ideal;
        in.iron_mu_r = 0.0; /* the ideal curve, not iron.mu_r */
        in.iron_path = NULL;
        st = vc_fem_actuator_solve(&in, &out, &act, NULL, NULL, err);
    }
    vc_fem_actuator_free(&act);
    vc_fem_bh_free(&ideal);
    if (st != VC_OK) {
        vc_error_prefix(err, "ideal iron: ");
        return st;
    }
    r->have_ideal = 1;
    r->B_ideal_T = out.B_gap_mean_T;
    r->t_ideal_m = t_design;
    for (int q = 0; q < 3 && st == VC_OK; q++)
        st = ratio_root(df, o, r, q, err);
    return st;
}

vc_status vc_size_fem_sweep(vc_design_file *df, const vc_size_fem_sweep_opts *o,
                            vc_size_fem_sweep_result *r, vc_error *err)
{
    const vc_sweep *sw = o->sw;
    r->n = 0;
    r->have_ideal = 0;
    memcpy(r->ratio_target, RATIO_TARGET, sizeof RATIO_TARGET);
    double t_design = df->d.iron.thickness_m; /* ideal iron's wall (ideal_ratio) */
    r->rows = calloc((size_t)sw->steps * SW_NCOL, sizeof *r->rows);
    if (!r->rows)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    /* every value's inputs first (the design is changed in place), then the solves on
     * o->jobs threads (fem/fem.h vc_fem_actuator_solve_many) */
    int n = sw->steps, failed = -1;
    vc_fem_actuator_in *in = calloc((size_t)n, sizeof *in);
    vc_fem_actuator_out *out = calloc((size_t)n, sizeof *out);
    char (*iron)[600] = calloc((size_t)n, sizeof *iron);
    vc_status st = in && out && iron ? VC_OK
                                     : vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    for (int i = 0; i < n && st == VC_OK; i++) {
        vc_actuator_params p;
        vc_actuator a;
        double v = vc_sweep_value(sw, i);
        if ((st = vc_design_set_value(df, sw->index, v, o->set_index, err)) == VC_OK &&
            (st = vc_device_fem_request(&df->d, &o->fem, &p, &a, &in[i], iron[i], sizeof iron[i], err)) != VC_OK)
            failed = i;
    }
    if (st == VC_OK)
        st = vc_fem_actuator_solve_many(in, n, o->jobs, out, &failed, err);
    if (st != VC_OK && failed >= 0)
        vc_error_prefix(err, "%s = %.6g %s", sw->key,
                        vc_sweep_display(sw, vc_sweep_value(sw, failed)), sw->unit);
    for (int i = 0; i < n && st == VC_OK; i++) {
        double row[SW_NCOL] = {vc_sweep_value(sw, i), out[i].B_gap_mean_T,
                               out[i].B_gap_center_T, out[i].B_wall_mid_T, out[i].B_iron_far_max_T,
                               out[i].B_iron_max_T, out[i].Kf_N_per_A, out[i].L_H,
                               out[i].newton_iterations, out[i].triangles,
                               iron_mass(&df->d, &in[i].geom, in[i].geom.iron_thickness)};
        memcpy(&r->rows[i * SW_NCOL], row, sizeof row);
        r->n = i + 1;
    }
    free(in);
    free(out);
    free(iron);
    if (st != VC_OK)
        return st;
    st = strcmp(sw->key, "iron.thickness") == 0 ? ideal_ratio(df, o, t_design, r, err) : VC_OK;
    if (st == VC_OK && o->csv)
        st = sweep_csv(o->csv, sw, r->rows, r->n, err);
    if (st == VC_OK && o->plot)
        st = sweep_plot(o->plot, sw, r->rows, err);
    return st;
}

void vc_size_fem_sweep_free(vc_size_fem_sweep_result *r)
{
    free(r->rows);
    r->rows = NULL;
    r->n = 0;
}
