/* cmd_fem.c - `vcoil fem DESIGN`: one magnetostatic solve of the actuator (paper
 * 2.5.2) with its figures: the JSON keys of docs/architecture.md, the |B| map with flux lines, VTK. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "actuator/actuator.h"
#include "cli/cli.h"
#include "core/consts.h"
#include "core/csv.h"
#include "app/plot.h"
#include "core/units.h"
#include "fem/fem.h"

static const char USAGE[] =
    "usage: vcoil fem DESIGN [--symmetry quarter|half|full] [--current A|design] [--position X]\n"
    "                 [--vtk F.vtu] [--plot F.png] [--sweep S.K=A:B:N | --stroke A:B:N]\n"
    "                 [--csv F.csv]\n"
    "                 [--set S.K=V]... [--json]\n"
    "One nonlinear magnetostatic solve (A_z, first-order triangles, Newton with CHOLMOD):\n"
    "gap field, iron saturation, force on the coil and its Maxwell-stress cross-check, Kf, L.\n"
    "--current A    current through coil.turns turns (design: the one at coil.j_design)\n"
    "--position X   coil displacement along +y (half and full models)\n"
    "--plot F.png   filled |B| map with flux lines over the geometry (with --sweep: the\n"
    "               gap field, iron loading and Kf against the swept key)\n"
    "--sweep K=A:B:N  one solve per value of a design key, e.g. iron.thickness=4mm:20mm:9\n"
    "               (the mesh-independent iron figures show where the iron saturates)\n"
    "--stroke A:B:N  Kf(x): N solves with the coil displaced from A to B (half model, the\n"
    "               design current unless --current): force, Kf, the loss at the ends and\n"
    "               the 82 %% stroke limit (paper Fig. 16); --csv writes x_m,i_A,F_N for\n"
    "               `vcoil fit kfx`\n"
    "--csv F.csv    the sweep or stroke table, SI\n";

typedef struct {
    int symmetry;
    double current, position;
    int current_design;
    const char *vtk, *plot, *sweep, *csv, *stroke;
} fem_opts;

static int on_opt(const char *name, const char *value, void *user)
{
    fem_opts *o = user;
    vc_error err;
    vc_error_clear(&err);
    if (strcmp(name, "--symmetry") == 0) {
        vc_symmetry s;
        if (vc_symmetry_parse(value, &s) != VC_OK) {
            fprintf(stderr, "vcoil: error: --symmetry: '%s' is not quarter, half or full\n", value);
            return 1;
        }
        o->symmetry = (int)s;
    } else if (strcmp(name, "--current") == 0) {
        if (strcmp(value, "design") == 0) {
            o->current_design = 1;
        } else if (vc_units_parse(value, VC_DIM_CURRENT, &o->current, &err) != VC_OK) {
            fprintf(stderr, "vcoil: error: --current: %s\n", err.msg);
            return 1;
        }
    } else if (strcmp(name, "--position") == 0) {
        if (vc_units_parse(value, VC_DIM_LENGTH, &o->position, &err) != VC_OK) {
            fprintf(stderr, "vcoil: error: --position: %s\n", err.msg);
            return 1;
        }
    } else if (strcmp(name, "--vtk") == 0) {
        o->vtk = value;
    } else if (strcmp(name, "--plot") == 0) {
        o->plot = value;
    } else if (strcmp(name, "--sweep") == 0) {
        o->sweep = value;
    } else if (strcmp(name, "--csv") == 0) {
        o->csv = value;
    } else if (strcmp(name, "--stroke") == 0) {
        o->stroke = value;
    }
    return 0;
}

/* Region interfaces and the modelled boundary as segments (for the plot outline):
 * every triangle edge whose neighbour is in another region or absent. */
typedef struct {
    int a, b, tri;
} edge_rec;

static int edge_cmp(const void *x, const void *y)
{
    const edge_rec *e = x, *f = y;
    if (e->a != f->a)
        return e->a < f->a ? -1 : 1;
    return (e->b > f->b) - (e->b < f->b);
}

static double *outline(const vc_mesh *m, int *n_seg)
{
    size_t ne = (size_t)m->n_tri * 3;
    edge_rec *e = malloc(ne * sizeof *e);
    double *seg = malloc(ne * 4 * sizeof *seg);
    *n_seg = 0;
    if (!e || !seg) {
        free(e);
        free(seg);
        return NULL;
    }
    for (int t = 0; t < m->n_tri; t++)
        for (int k = 0; k < 3; k++) {
            int a = m->tri[3 * t + k], b = m->tri[3 * t + (k + 1) % 3];
            e[3 * t + k] = (edge_rec){a < b ? a : b, a < b ? b : a, t};
        }
    qsort(e, ne, sizeof *e, edge_cmp);
    for (size_t i = 0; i < ne;) {
        size_t j = i + 1;
        while (j < ne && e[j].a == e[i].a && e[j].b == e[i].b)
            j++;
        int boundary = j - i == 1;
        int interface = j - i == 2 && m->tri_region[e[i].tri] != m->tri_region[e[i + 1].tri];
        if (boundary || interface) {
            double *q = &seg[4 * (*n_seg)++];
            q[0] = m->xy[2 * e[i].a];
            q[1] = m->xy[2 * e[i].a + 1];
            q[2] = m->xy[2 * e[i].b];
            q[3] = m->xy[2 * e[i].b + 1];
        }
        i = j;
    }
    free(e);
    return seg;
}

static vc_status plot_field(const char *path, vc_fem_actuator *act, const vc_mesh_geom *g,
                            const char *title, vc_error *err)
{
    vc_fem *f = vc_fem_actuator_engine(act);
    const vc_mesh *m = vc_fem_actuator_mesh(act);
    /* frame: the device and a margin of air, within the modelled part */
    double X = 1.35 * (g->coil_thickness / 2 + g->coil_clearance + g->magnet_thickness + g->iron_thickness);
    double Y = 1.25 * fmax(g->iron_height / 2, fmax(g->magnet_gap / 2 + g->magnet_height,
                                                    g->coil_window / 2 + g->coil_height + fabs(g->position)));
    double x0 = g->symmetry == VC_SYM_FULL ? -X : 0, y0 = g->symmetry == VC_SYM_QUARTER ? 0 : -Y;
    int nx = 300, ny = (int)(300 * (Y - y0) / (X - x0));
    if (ny < 50)
        ny = 50;
    if (ny > 900)
        ny = 900;
    double *B = malloc((size_t)nx * (size_t)ny * sizeof *B), *A = malloc((size_t)nx * (size_t)ny * sizeof *A);
    int ns = 0;
    double *seg = outline(m, &ns);
    vc_status st = VC_OK;
    if (!B || !A || !seg)
        st = vc_error_set(err, VC_ERR_NOMEM, path, 0, "out of memory");
    if (st == VC_OK)
        st = vc_fem_sample_grid(f, x0, X, nx, y0, Y, ny, B, A, err);
    /* keep the outline segments inside the frame */
    int k = 0;
    for (int i = 0; seg && i < ns; i++) {
        double *q = &seg[4 * i];
        if (fmax(q[0], q[2]) <= X * 1.0001 && fmax(q[1], q[3]) <= Y * 1.0001 &&
            fmin(q[0], q[2]) >= x0 - 1e-12 && fmin(q[1], q[3]) >= y0 - 1e-12)
            memmove(&seg[4 * k++], q, 4 * sizeof *q);
    }
    if (st == VC_OK) {
        vc_field_plot fp = {nx, ny, x0, X, y0, Y, B, A, 24, seg, k, 1e3, "mm", "|B| (T)", title,
                            900, 0, "x", "y", 0, 0, 0};
        fp.height_px = (int)(900 * (Y - y0) / (X - x0) * 0.9) + 150;
        if (fp.height_px < 500)
            fp.height_px = 500;
        if (fp.height_px > 1600)
            fp.height_px = 1600;
        st = vc_plot_field(path, &fp, err);
    }
    free(B);
    free(A);
    free(seg);
    return st;
}

/* The solver's inputs for a design: the analytic model (turns, design current, the
 * analytic field to compare with), the geometry and the fem keys. iron holds the
 * B-H file's path that in points to. */
static vc_status fem_inputs(const vc_design *d, const fem_opts *o, vc_actuator_params *p,
                            vc_actuator *a, vc_fem_actuator_in *in, char *iron, size_t iron_size,
                            vc_error *err)
{
    double hb, lb;
    vc_actuator_params_from_design(d, p, &hb, &lb);
    vc_status st = vc_actuator_eval(p, hb, lb, a, NULL, NULL, err);
    vc_fem_actuator_in_default(in);
    snprintf(iron, iron_size, "%s", d->files.iron); /* resolved at load */
    if (st == VC_OK)
        st = vc_cli_mesh_geom(d, o->position, o->symmetry, &in->geom, err);
    if (st == VC_OK && in->geom.symmetry == VC_SYM_QUARTER && o->position != 0)
        st = vc_error_set(err, VC_ERR_USAGE, NULL, 0,
                          "--position needs --symmetry half or full (the quarter model has the coil at rest)");
    in->mesh.min_angle_bound_deg = d->fem.min_angle_rad * 180 / VC_PI;
    in->mesh.size_scale = d->fem.size_scale;
    in->iron_path = iron;
    in->Br_T = d->magnet.br_T;
    in->mu_rec = d->magnet.mu_rec;
    in->turns = a->N;
    in->current_A = o->current_design ? a->i_design_A : o->current;
    in->length_m = d->coil.length_m;
    in->open_boundary = d->fem.outer == 1;
    in->corner_exclude_m = d->fem.corner_distance_m;
    in->solve.rtol = d->fem.newton_tol;
    in->solve.max_newton = d->fem.newton_max_iter;
    return st;
}

/* One solve for a design, the actuator freed again (sweeps and strokes keep only the
 * figures). in is filled as fem_inputs does, without the B-H path. */
static vc_status fem_solve_once(const vc_design *d, const fem_opts *o, vc_fem_actuator_in *in,
                                vc_fem_actuator_out *out, vc_error *err)
{
    vc_actuator_params p;
    vc_actuator a;
    char iron[VC_PATH_MAX];
    memset(out, 0, sizeof *out);
    vc_fem_actuator *act = NULL;
    vc_status st = fem_inputs(d, o, &p, &a, in, iron, sizeof iron, err);
    if (st == VC_OK)
        st = vc_fem_actuator_solve(in, out, &act, NULL, NULL, err);
    vc_fem_actuator_free(&act);
    in->iron_path = NULL;
    return st;
}

/* One solve per value of a design key: the gap field, the iron's mesh-independent
 * loading and Kf against it (the iron-thickness study of paper 2.5.2). */
enum { SW_KEY, SW_BMEAN, SW_BCENTER, SW_WALL, SW_FAR, SW_PEAK, SW_KF, SW_L, SW_NEWTON, SW_TRI, SW_NCOL };

static vc_status sweep_plot(const char *path, const vc_cli_sweep *sw, const double *rows, vc_error *err)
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
            col[k][i] = k == SW_KEY ? vc_cli_sweep_display(sw, rows[i * SW_NCOL]) : rows[i * SW_NCOL + k];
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

static int do_sweep(const char *design, const vc_cli_common *c, const fem_opts *o)
{
    vc_cli_sweep sw;
    int rc = vc_cli_sweep_parse(o->sweep, &sw);
    if (rc)
        return rc;
    if (o->vtk)
        return vc_cli_usage("--vtk writes one solve's field: not with --sweep");
    double *rows = calloc((size_t)sw.steps * SW_NCOL, sizeof *rows);
    if (!rows)
        return VC_EXIT_NUMERIC;
    FILE *hum = c->json ? stderr : stdout;
    fprintf(hum, "FEM sweep of %s over %s from %.6g to %.6g%s%s in %d steps\n", design, sw.key,
            vc_cli_sweep_display(&sw, sw.from), vc_cli_sweep_display(&sw, sw.to),
            sw.unit[0] ? " " : "", sw.unit, sw.steps);
    char label[64];
    snprintf(label, sizeof label, "%s %s", sw.name, sw.unit);
    fprintf(hum, "  %14s %9s %9s %9s %9s %9s %9s %8s %6s %8s\n", label, "Bgap_T", "Bctr_T", "wall_T",
            "far_T", "elem_T", "Kf_N/A", "L_mH", "Newton", "tri");
    vc_error err;
    vc_error_clear(&err);
    for (int i = 0; i < sw.steps && rc == VC_EXIT_OK; i++) {
        vc_cli_common c2 = *c;
        char set[200];
        if ((rc = vc_cli_sweep_add_set(&sw, i, &c2, set, sizeof set)) != 0)
            break;
        vc_design_file *df = NULL;
        if ((rc = vc_cli_load_design(design, &c2, &df)) != 0)
            break;
        vc_fem_actuator_in in;
        vc_fem_actuator_out out;
        vc_status st = fem_solve_once(&df->d, o, &in, &out, &err);
        vc_design_free(&df);
        if (st != VC_OK) {
            vc_error_prefix(&err, "%s = %.6g %s", sw.key, vc_cli_sweep_display(&sw, vc_cli_sweep_value(&sw, i)),
                            sw.unit);
            rc = vc_cli_fail(&err);
            break;
        }
        double *r = &rows[i * SW_NCOL];
        r[SW_KEY] = vc_cli_sweep_value(&sw, i);
        r[SW_BMEAN] = out.B_gap_mean_T;
        r[SW_BCENTER] = out.B_gap_center_T;
        r[SW_WALL] = out.B_wall_mid_T;
        r[SW_FAR] = out.B_iron_far_max_T;
        r[SW_PEAK] = out.B_iron_max_T;
        r[SW_KF] = out.Kf_N_per_A;
        r[SW_L] = out.L_H;
        r[SW_NEWTON] = out.newton_iterations;
        r[SW_TRI] = out.triangles;
        fprintf(hum, "  %14.6g %9.4f %9.4f %9.4f %9.4f %9.4f %9.4f %8.4f %6d %8d\n",
                vc_cli_sweep_display(&sw, r[SW_KEY]), r[SW_BMEAN], r[SW_BCENTER], r[SW_WALL], r[SW_FAR],
                r[SW_PEAK], r[SW_KF], r[SW_L] * 1e3, out.newton_iterations, out.triangles);
    }
    if (rc == VC_EXIT_OK && o->csv) {
        char key_col[200];
        snprintf(key_col, sizeof key_col, "%s_%s", sw.key, vc_dim_si_unit(vc_design_key(sw.index)->dim));
        for (char *q = key_col; *q; q++)
            if (*q == '.' || *q == '/' || *q == ' ')
                *q = '_';
        const char *names[SW_NCOL] = {key_col, "B_gap_mean_T", "B_gap_center_T", "B_wall_mid_T",
                                      "B_iron_far_max_T", "B_iron_max_T", "Kf_N_per_A", "L_H",
                                      "newton_iterations", "triangles"};
        if (vc_csv_write(o->csv, "vcoil fem --sweep", names, SW_NCOL, rows, sw.steps, &err) != VC_OK)
            rc = vc_cli_fail(&err);
    }
    if (rc == VC_EXIT_OK && o->plot && sweep_plot(o->plot, &sw, rows, &err) != VC_OK)
        rc = vc_cli_fail(&err);
    if (rc == VC_EXIT_OK && c->json) {
        cJSON *root = cJSON_CreateObject();
        cJSON_AddStringToObject(root, "sweep", sw.key);
        cJSON *arr = cJSON_AddArrayToObject(root, "points");
        static const char *const keys[SW_NCOL] = {"value_si", "B_gap_mean_T", "B_gap_center_T",
                                                  "B_wall_mid_T", "B_iron_far_max_T", "B_iron_max_T",
                                                  "Kf_N_per_A", "L_H", "newton_iterations", "triangles"};
        for (int i = 0; i < sw.steps; i++) {
            cJSON *j = cJSON_CreateObject();
            for (int k = 0; k < SW_NCOL; k++)
                vc_cli_json_num(j, keys[k], rows[i * SW_NCOL + k]);
            cJSON_AddItemToArray(arr, j);
        }
        free(rows);
        return vc_cli_print_json(root);
    }
    free(rows);
    return rc;
}

/* Kf over the stroke (paper 3.1, Fig. 16): the coil displaced through the gap, one
 * coupled solve (magnets and coil current, half model) per position. */
enum { ST_X, ST_I, ST_F, ST_FS, ST_KF, ST_NCOL };

static int parse_stroke(const char *spec, double *a, double *b, int *n)
{
    char buf[200];
    snprintf(buf, sizeof buf, "%s", spec);
    char *c1 = strchr(buf, ':'), *c2 = c1 ? strchr(c1 + 1, ':') : NULL, *end;
    if (!c1 || !c2)
        return -1;
    *c1 = *c2 = '\0';
    vc_error err;
    if (vc_units_parse(buf, VC_DIM_LENGTH, a, &err) != VC_OK ||
        vc_units_parse(c1 + 1, VC_DIM_LENGTH, b, &err) != VC_OK) {
        fprintf(stderr, "vcoil: error: --stroke: %s\n", err.msg);
        return -1;
    }
    long k = strtol(c2 + 1, &end, 10);
    if (*end || end == c2 + 1 || k < 2 || k > 200 || !(*b > *a))
        return -1;
    *n = (int)k;
    return 0;
}

/* Where Kf(x)/Kf_max crosses `frac`, by linear interpolation between samples, walking
 * out from the maximum towards index `to` (-1: 0, +1: n-1); NAN when it never does. */
static double stroke_limit(const double *x, const double *kf, int n, int imax, int dir, double frac)
{
    double target = frac * kf[imax];
    for (int i = imax; i + dir >= 0 && i + dir < n; i += dir) {
        int j = i + dir;
        if (kf[j] <= target)
            return x[i] + (x[j] - x[i]) * (kf[i] - target) / (kf[i] - kf[j]);
    }
    return NAN;
}

static int do_stroke(const char *design, const vc_cli_common *c, const fem_opts *o)
{
    double xa, xb;
    int n;
    if (parse_stroke(o->stroke, &xa, &xb, &n) != 0)
        return vc_cli_usage("--stroke: '%s' is not FROM:TO:STEPS (lengths, FROM < TO, 2..200 steps)",
                            o->stroke);
    if (o->vtk)
        return vc_cli_usage("--vtk writes one solve's field: not with --stroke");
    if (o->symmetry == (int)VC_SYM_QUARTER)
        return vc_cli_usage("--stroke moves the coil: it needs --symmetry half or full");
    fem_opts o2 = *o;
    if (o2.symmetry < 0)
        o2.symmetry = (int)VC_SYM_HALF;
    if (o2.current == 0)
        o2.current_design = 1;
    vc_design_file *df = NULL;
    int rc = vc_cli_load_design(design, c, &df);
    if (rc)
        return rc;
    double *rows = calloc((size_t)n * ST_NCOL, sizeof *rows);
    if (!rows) {
        vc_design_free(&df);
        return VC_EXIT_NUMERIC;
    }
    FILE *hum = c->json ? stderr : stdout;
    vc_error err;
    vc_error_clear(&err);
    for (int i = 0; i < n && rc == VC_EXIT_OK; i++) {
        o2.position = xa + (xb - xa) * i / (n - 1);
        vc_fem_actuator_in in;
        vc_fem_actuator_out out;
        vc_status st = fem_solve_once(&df->d, &o2, &in, &out, &err);
        if (st != VC_OK) {
            vc_error_prefix(&err, "coil at %.4g mm: ", o2.position * 1e3);
            rc = vc_cli_fail(&err);
            break;
        }
        if (i == 0) {
            fprintf(hum, "Kf over the stroke of %s (%s model, %.4g A through %.0f turns; paper Fig. 16)\n",
                    design, vc_symmetry_str(in.geom.symmetry), in.current_A, in.turns);
            fprintf(hum, "  %8s %10s %10s %10s %8s\n", "x mm", "F_N", "F_stress_N", "Kf_N/A", "Kf/max");
        }
        double *r = &rows[i * ST_NCOL];
        r[ST_X] = o2.position;
        r[ST_I] = in.current_A;
        r[ST_F] = out.force_N;
        r[ST_FS] = out.force_stress_N;
        r[ST_KF] = out.force_N / in.current_A;
    }
    vc_design_free(&df);
    double *x = malloc((size_t)n * sizeof *x), *kf = malloc((size_t)n * sizeof *kf);
    int imax = 0;
    if (rc == VC_EXIT_OK && (!x || !kf))
        rc = VC_EXIT_NUMERIC;
    if (rc == VC_EXIT_OK) {
        for (int i = 0; i < n; i++) {
            x[i] = rows[i * ST_NCOL + ST_X];
            kf[i] = rows[i * ST_NCOL + ST_KF];
            if (kf[i] > kf[imax])
                imax = i;
        }
        for (int i = 0; i < n; i++)
            fprintf(hum, "  %8.3f %10.4f %10.4f %10.4f %7.2f%%\n", x[i] * 1e3, rows[i * ST_NCOL + ST_F],
                    rows[i * ST_NCOL + ST_FS], kf[i], 100 * kf[i] / kf[imax]);
    }
    double lo = NAN, hi = NAN, loss_lo = NAN, loss_hi = NAN;
    if (rc == VC_EXIT_OK) {
        loss_lo = 1 - kf[0] / kf[imax];
        loss_hi = 1 - kf[n - 1] / kf[imax];
        lo = stroke_limit(x, kf, n, imax, -1, 0.82);
        hi = stroke_limit(x, kf, n, imax, +1, 0.82);
        fprintf(hum, "  maximum Kf %.4f N/A at x = %.3f mm; loss at the ends %.2f %% (%.3g mm) and %.2f %% "
                     "(%.3g mm)\n",
                kf[imax], x[imax] * 1e3, 100 * loss_lo, x[0] * 1e3, 100 * loss_hi, x[n - 1] * 1e3);
        if (isfinite(lo) || isfinite(hi))
            fprintf(hum, "  82 %% stroke limit (Kf down to 82 %% of its maximum): %s%.3f mm and %s%.3f mm\n",
                    isfinite(lo) ? "" : "beyond ", (isfinite(lo) ? lo : x[0]) * 1e3,
                    isfinite(hi) ? "" : "beyond ", (isfinite(hi) ? hi : x[n - 1]) * 1e3);
        else
            fprintf(hum, "  82 %% stroke limit: not reached within %.3g..%.3g mm\n", x[0] * 1e3,
                    x[n - 1] * 1e3);
    }
    if (rc == VC_EXIT_OK && o->csv) {
        const char *names[ST_NCOL] = {"x_m", "i_A", "F_N", "F_stress_N", "Kf_N_per_A"};
        if (vc_csv_write(o->csv, "vcoil fem --stroke: FEM force over the stroke (fit with vcoil fit kfx)",
                         names, ST_NCOL, rows, n, &err) != VC_OK)
            rc = vc_cli_fail(&err);
    }
    if (rc == VC_EXIT_OK && o->plot) {
        double *xm = malloc((size_t)n * sizeof *xm), *lim = malloc((size_t)n * sizeof *lim);
        if (!xm || !lim) {
            rc = VC_EXIT_NUMERIC;
        } else {
            for (int i = 0; i < n; i++) {
                xm[i] = x[i] * 1e3;
                lim[i] = 0.82 * kf[imax];
            }
            vc_series sk[2] = {{"Kf (Lorentz)", xm, kf, n, VC_LINE_SOLID, 3},
                               {"82 % of the maximum", xm, lim, n, VC_LINE_DASHED, 7}};
            vc_panel pn[1] = {{"Kf (N/A)", sk, 2, 0}};
            vc_figure f = {"Kf over the stroke (FEM; paper Fig. 16)", "coil position x (mm)", 900, 500, 0};
            if (vc_plot_panels(o->plot, &f, pn, 1, &err) != VC_OK)
                rc = vc_cli_fail(&err);
        }
        free(xm);
        free(lim);
    }
    if (rc == VC_EXIT_OK && c->json) {
        cJSON *root = cJSON_CreateObject();
        cJSON *arr = cJSON_AddArrayToObject(root, "points");
        static const char *const keys[ST_NCOL] = {"x_m", "i_A", "F_N", "F_stress_N", "Kf_N_per_A"};
        for (int i = 0; i < n; i++) {
            cJSON *j = cJSON_CreateObject();
            for (int k = 0; k < ST_NCOL; k++)
                vc_cli_json_num(j, keys[k], rows[i * ST_NCOL + k]);
            cJSON_AddItemToArray(arr, j);
        }
        vc_cli_json_num(root, "Kf_max_N_per_A", kf[imax]);
        vc_cli_json_num(root, "x_max_m", x[imax]);
        vc_cli_json_num(root, "loss_x_min", loss_lo);
        vc_cli_json_num(root, "loss_x_max", loss_hi);
        if (isfinite(lo))
            vc_cli_json_num(root, "x_limit_lo_m", lo);
        else
            cJSON_AddNullToObject(root, "x_limit_lo_m");
        if (isfinite(hi))
            vc_cli_json_num(root, "x_limit_hi_m", hi);
        else
            cJSON_AddNullToObject(root, "x_limit_hi_m");
        free(rows);
        free(x);
        free(kf);
        return vc_cli_print_json(root);
    }
    free(rows);
    free(x);
    free(kf);
    return rc;
}

int vc_cli_fem(int argc, char **argv)
{
    static const char *const own[] = {"--symmetry", "--current", "--position", "--vtk",
                                      "--plot", "--sweep", "--csv", "--stroke", NULL};
    vc_cli_common c;
    fem_opts o = {.symmetry = -1};
    int rc = vc_cli_parse(argc, argv, own, NULL, &c, on_opt, &o);
    if (rc)
        return rc;
    if (c.help) {
        fputs(USAGE, stdout);
        return VC_EXIT_OK;
    }
    if (c.n_pos != 1) {
        fputs(USAGE, stderr);
        return VC_EXIT_USAGE;
    }
    if (o.sweep && o.stroke)
        return vc_cli_usage("--sweep and --stroke: one at a time");
    if (o.sweep)
        return do_sweep(c.pos[0], &c, &o);
    if (o.stroke)
        return do_stroke(c.pos[0], &c, &o);
    if (o.csv)
        return vc_cli_usage("--csv writes the table of a --sweep or --stroke");
    vc_design_file *df = NULL;
    rc = vc_cli_load_design(c.pos[0], &c, &df);
    if (rc)
        return rc;
    const vc_design *d = &df->d;
    vc_error err;
    vc_error_clear(&err);
    vc_fem_actuator *act = NULL;
    vc_fem_actuator_out out;
    memset(&out, 0, sizeof out);
    vc_actuator_params p;
    vc_actuator a;
    vc_fem_actuator_in in;
    char iron[VC_PATH_MAX];
    vc_status st = fem_inputs(d, &o, &p, &a, &in, iron, sizeof iron, &err);
    if (st == VC_OK) {
        fprintf(stderr, "fem: meshing and solving the %s model (%s iron, %s boundary)...\n",
                vc_symmetry_str(in.geom.symmetry), d->iron.material, in.open_boundary ? "open" : "box");
        st = vc_fem_actuator_solve(&in, &out, &act, vc_cli_log, NULL, &err);
    }
    if (st == VC_OK && o.vtk) {
        const vc_mesh *m = vc_fem_actuator_mesh(act);
        double *nb = malloc((size_t)m->n_nodes * sizeof *nb), *cb = malloc((size_t)m->n_tri * sizeof *cb);
        if (!nb || !cb) {
            st = vc_error_set(&err, VC_ERR_NOMEM, NULL, 0, "out of memory");
        } else {
            vc_fem_node_absB(vc_fem_actuator_engine(act), nb);
            vc_fem_element_absB(vc_fem_actuator_engine(act), cb);
            st = vc_mesh_write_vtu(m, o.vtk, "absB_T", nb, "absB_T", cb, &err);
        }
        free(nb);
        free(cb);
    }
    if (st == VC_OK && o.plot) {
        char title[200];
        snprintf(title, sizeof title, "|B| and flux lines, %s model, %.4g mm iron%s", vc_symmetry_str(in.geom.symmetry),
                 d->iron.thickness_m * 1e3, in.current_A != 0 && in.geom.symmetry != VC_SYM_QUARTER ? ", with coil current" : ", magnets");
        st = plot_field(o.plot, act, &in.geom, title, &err);
    }
    if (st != VC_OK) {
        vc_fem_actuator_free(&act);
        vc_design_free(&df);
        return vc_cli_fail(&err);
    }
    FILE *hum = c.json ? stderr : stdout;
    int row = out.n_keys > 1;
    char row_txt[96] = "";
    if (row)
        snprintf(row_txt, sizeof row_txt, ", a row of %d keys sharing their magnets", out.n_keys);
    fprintf(hum, "FEM of %s (%s model%s, %d nodes, %d triangles; mesh %.3f s, solve %.3f s)\n", c.pos[0],
            vc_symmetry_str(in.geom.symmetry), row_txt, out.nodes, out.triangles, out.mesh_s, out.solve_s);
    fprintf(hum, "  Newton                   %d iterations, relative residual %.2e\n", out.newton_iterations,
            out.residual);
    fprintf(hum, "  gap field                %smean Bx over the upper bundle %.4f T, at its centre %.4f T\n",
            row ? "middle key: " : "", out.B_gap_mean_T, out.B_gap_center_T);
    if (row) {
        /* an endless row, one magnet of thickness D per gap e: zero net H around a period
         * and flux continuity give B = Br / (1 + mu_rec e / D) (tests/test_fem_multikey.c) */
        double B_row = d->magnet.br_T / (1 + d->magnet.mu_rec * a.e_m / a.D_m);
        fprintf(hum, "                           endless-row circuit Br/(1 + mu_rec e/D) %.4f T (one key with "
                     "iron walls: %.4f T)\n",
                B_row, a.B_T);
    } else {
        fprintf(hum, "                           analytic (%s, ideal iron) %.4f T: FEM is %.1f %% lower\n",
                vc_b_formula_str(p.b_formula), a.B_T, 100 * (1 - out.B_gap_mean_T / a.B_T));
    }
    fprintf(hum, "  iron |B|                 wall section at y = 0: %.3f T (mesh-independent)\n", out.B_wall_mid_T);
    fprintf(hum, "                           peak %.3f T at (%.2f, %.2f) mm, more than %.3g mm from corners and junctions (mesh-independent)\n",
            out.B_iron_far_max_T, out.B_iron_far_max_xy_m[0] * 1e3, out.B_iron_far_max_xy_m[1] * 1e3,
            in.corner_exclude_m * 1e3);
    fprintf(hum, "                           peak element %.3f T at (%.2f, %.2f) mm (grows with refinement at corners)\n",
            out.B_iron_max_T, out.B_iron_max_xy_m[0] * 1e3, out.B_iron_max_xy_m[1] * 1e3);
    fprintf(hum, "  force constant Kf        %.4f N/A (%sN = %.0f, l = %.4g mm)\n", out.Kf_N_per_A,
            row ? "middle key's coil; " : "", in.turns, in.length_m * 1e3);
    fprintf(hum, "                           %sLorentz %.4f N/A, Maxwell stress %.4f N/A\n",
            row ? "whole row, coils in series: " : "", out.Kf_lorentz_N_per_A, out.Kf_stress_N_per_A);
    if (in.current_A != 0) {
        char label[64];
        snprintf(label, sizeof label, "force at %.4g A", in.current_A);
        fprintf(hum, "  %-24s %.4f N (Lorentz), %.4f N (Maxwell stress)\n", label, out.force_N,
                out.force_stress_N);
    }
    fprintf(hum, "  inductance L             %s%.4f mH (flux linkage), %.4f mH (energy); analytic estimate %.4f mH\n",
            row ? "whole row in series: " : "", out.L_H * 1e3, out.L_energy_H * 1e3, a.L_H * 1e3);
    if (row) {
        fprintf(hum, "  per key                  %3s %9s %11s %11s %9s\n", "k", "x mm", "<Bx> T", "Bx ctr T",
                "Kf N/A");
        for (int k = 0; k < out.n_keys; k++)
            fprintf(hum, "                           %3d %9.3f %11.4f %11.4f %9.4f\n", k,
                    out.key[k].x_center_m * 1e3, out.key[k].B_gap_mean_T, out.key[k].B_gap_center_T,
                    out.key[k].Kf_N_per_A);
    }
    if (c.json) {
        cJSON *j = cJSON_CreateObject();
        cJSON_AddStringToObject(j, "symmetry", vc_symmetry_str(in.geom.symmetry));
        cJSON_AddNumberToObject(j, "nodes", out.nodes);
        cJSON_AddNumberToObject(j, "triangles", out.triangles);
        cJSON_AddNumberToObject(j, "newton_iterations", out.newton_iterations);
        vc_cli_json_num(j, "residual", out.residual);
        vc_cli_json_num(j, "B_gap_mean_T", out.B_gap_mean_T);
        vc_cli_json_num(j, "B_gap_center_T", out.B_gap_center_T);
        vc_cli_json_num(j, "B_gap_analytic_T", a.B_T);
        vc_cli_json_num(j, "B_iron_max_T", out.B_iron_max_T);
        cJSON *xy = cJSON_AddArrayToObject(j, "B_iron_max_xy_m");
        cJSON_AddItemToArray(xy, cJSON_CreateNumber(out.B_iron_max_xy_m[0]));
        cJSON_AddItemToArray(xy, cJSON_CreateNumber(out.B_iron_max_xy_m[1]));
        vc_cli_json_num(j, "B_iron_far_max_T", out.B_iron_far_max_T);
        xy = cJSON_AddArrayToObject(j, "B_iron_far_max_xy_m");
        cJSON_AddItemToArray(xy, cJSON_CreateNumber(out.B_iron_far_max_xy_m[0]));
        cJSON_AddItemToArray(xy, cJSON_CreateNumber(out.B_iron_far_max_xy_m[1]));
        vc_cli_json_num(j, "B_wall_mid_T", out.B_wall_mid_T);
        vc_cli_json_num(j, "current_A", in.current_A);
        vc_cli_json_num(j, "force_N", out.force_N);
        vc_cli_json_num(j, "force_stress_N", out.force_stress_N);
        vc_cli_json_num(j, "Kf_N_per_A", out.Kf_N_per_A);
        vc_cli_json_num(j, "Kf_lorentz_N_per_A", out.Kf_lorentz_N_per_A);
        vc_cli_json_num(j, "Kf_stress_N_per_A", out.Kf_stress_N_per_A);
        vc_cli_json_num(j, "L_H", out.L_H);
        vc_cli_json_num(j, "L_energy_H", out.L_energy_H);
        vc_cli_json_num(j, "flux_linkage_Wb", out.flux_linkage_Wb);
        vc_cli_json_num(j, "N_turns", in.turns);
        cJSON_AddNumberToObject(j, "n_keys", out.n_keys > 1 ? out.n_keys : 1);
        if (row) {
            cJSON *ks = cJSON_AddArrayToObject(j, "keys");
            for (int k = 0; k < out.n_keys; k++) {
                cJSON *q = cJSON_CreateObject();
                vc_cli_json_num(q, "x_center_m", out.key[k].x_center_m);
                vc_cli_json_num(q, "B_gap_mean_T", out.key[k].B_gap_mean_T);
                vc_cli_json_num(q, "B_gap_center_T", out.key[k].B_gap_center_T);
                vc_cli_json_num(q, "Kf_N_per_A", out.key[k].Kf_N_per_A);
                cJSON_AddItemToArray(ks, q);
            }
        }
        vc_cli_json_num(j, "mesh_s", out.mesh_s);
        vc_cli_json_num(j, "solve_s", out.solve_s);
        vc_fem_actuator_free(&act);
        vc_design_free(&df);
        return vc_cli_print_json(j);
    }
    vc_fem_actuator_free(&act);
    vc_design_free(&df);
    return VC_EXIT_OK;
}
