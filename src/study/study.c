/* study.c - the study engine: many-point studies of a design (docs/study.md): Monte-Carlo tolerance
 * studies, full-factorial grids and Latin hypercubes, on threads and in shards.
 *
 * Determinism: point i's values depend only on (seed, i) (a counter-based generator,
 * SplitMix64 of seed, point, variable), each point is evaluated from the same start
 * whatever thread runs it (a fresh mesh, or the nominal mesh with the nominal solution
 * as the Newton start), and rows are kept in point order, so the files are the same
 * bytes for every --jobs and every sharding. */
#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include <gsl/gsl_cdf.h>

#include "study/study_int.h"
#include "control/control.h"
#include "core/clock.h"
#include "core/fileio.h"
#include "core/units.h"
#include "device/device.h"
#include "fit/fit.h"
#include "transient/transient.h"

void vc_study_opts_default(vc_study_opts *o)
{
    memset(o, 0, sizeof *o);
    o->samples = 100;
    o->seed = 1;
    o->jobs = 1;
    o->shard_n = 1;
    o->stroke_m = 8e-3;
}

/* ---- the draw ---- */

/* SplitMix64 (Steele, Lea, Flood, "Fast splittable pseudorandom number generators",
 * OOPSLA 2014): a bijective mix, so (seed, point, stream) -> u is a pure function. */
static uint64_t mix64(uint64_t z)
{
    z += 0x9e3779b97f4a7c15ULL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

/* u in (0, 1), 53 bits. */
double vc_study_u01(uint64_t seed, uint64_t point, uint64_t stream)
{
    uint64_t h = mix64(mix64(mix64(seed) ^ point) ^ (stream * 0x632be59bd9b4e019ULL));
    return ((double)(h >> 11) + 0.5) * (1.0 / 9007199254740992.0);
}

static double quantile(const vc_study_var *v, double u)
{
    switch (v->dist) {
    case VC_STUDY_NORMAL:
        return v->a + v->b * gsl_cdf_ugaussian_Pinv(u);
    case VC_STUDY_UNIFORM:
        return v->a + (v->b - v->a) * u;
    case VC_STUDY_LIST: {
        int k = (int)(u * v->n);
        return v->list[k < v->n ? k : v->n - 1];
    }
    default:
        return v->a;
    }
}

/* The Latin hypercube's stratum of point i for variable j: a permutation of 0..n-1
 * drawn from (seed, j) alone (Fisher-Yates with the counter generator). */
static vc_status lhs_perms(const vc_study_opts *o, int n, int **perm, vc_error *err)
{
    *perm = malloc((size_t)n * (size_t)o->n_vars * sizeof **perm);
    if (!*perm)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory (Latin hypercube)");
    for (int j = 0; j < o->n_vars; j++) {
        int *p = *perm + (size_t)j * (size_t)n;
        for (int i = 0; i < n; i++)
            p[i] = i;
        for (int i = n - 1; i > 0; i--) {
            int k = (int)(vc_study_u01(o->seed, (uint64_t)i, 1000 + (uint64_t)j) * (i + 1));
            if (k > i)
                k = i;
            int t = p[i];
            p[i] = p[k];
            p[k] = t;
        }
    }
    return VC_OK;
}

/* Number of points: the grid's product, else samples. */
static int n_points(const vc_study_opts *o)
{
    long long n = 1;
    int grid = 0;
    for (int j = 0; j < o->n_vars; j++)
        if (o->var[j].dist == VC_STUDY_GRID) {
            n *= o->var[j].n;
            grid = 1;
            if (n > VC_STUDY_MAX_POINTS)
                return -1;
        }
    return grid ? (int)n : o->samples;
}

void vc_study_point_values(const vc_study_opts *o, const int *perm, int np, int i, double *v)
{
    int rest = i;
    for (int j = 0; j < o->n_vars; j++) {
        const vc_study_var *x = &o->var[j];
        if (x->dist == VC_STUDY_GRID) { /* mixed radix, the first grid variable fastest */
            int k = rest % x->n;
            rest /= x->n;
            v[j] = x->n == 1 ? x->a : x->a + (x->b - x->a) * k / (x->n - 1);
            continue;
        }
        double u = vc_study_u01(o->seed, (uint64_t)i, (uint64_t)j);
        if (perm) /* stratum perm[i] of np, jittered inside it */
            u = (perm[(size_t)j * (size_t)np + (size_t)i] + u) / np;
        v[j] = quantile(x, u);
    }
}

/* ---- parsing the variables ---- */

static vc_status parse_num(const char *txt, const vc_key *k, double *v, const char *spec,
                           vc_error *err)
{
    while (*txt == ' ')
        txt++;
    vc_status st = vc_units_parse(txt, k->type == VC_KEY_QTY ? k->dim : VC_DIM_NONE, v, err);
    if (st != VC_OK)
        vc_error_prefix(err, "%s: ", spec);
    return st;
}

/* A spread (normal's SD) is a difference: for a key with an offset unit (a
 * temperature in degC) the unit's zero is taken off, so 0.1 degC is 0.1 K, not
 * 273.25 K. */
static vc_status parse_spread(const char *txt, const vc_key *k, double *v, const char *spec,
                              vc_error *err)
{
    vc_status st = parse_num(txt, k, v, spec, err);
    if (st != VC_OK || k->type != VC_KEY_QTY || k->dim != VC_DIM_TEMPERATURE)
        return st;
    char *unit = NULL, zero[160];
    (void)strtod(txt, &unit);
    while (unit && *unit == ' ')
        unit++;
    double z = 0;
    if (unit && *unit && snprintf(zero, sizeof zero, "0 %s", unit) < (int)sizeof zero &&
        (st = parse_num(zero, k, &z, spec, err)) != VC_OK)
        return st;
    *v -= z;
    return VC_OK;
}

vc_status vc_study_parse_var(const char *spec, int grid, vc_study_var *v, vc_error *err)
{
    memset(v, 0, sizeof *v);
    const char *eq = strchr(spec, '=');
    if (!eq || eq == spec || (size_t)(eq - spec) >= sizeof v->key)
        return vc_error_set(err, VC_ERR_USAGE, NULL, 0, "'%s': expected KEY=%s", spec,
                            grid ? "A:B:N" : "normal(MEAN,SD), uniform(A,B) or list(V,...)");
    memcpy(v->key, spec, (size_t)(eq - spec));
    char *sp = strchr(v->key, ' ');
    if (sp)
        *sp = '\0';
    char sec[128];
    snprintf(sec, sizeof sec, "%s", v->key);
    char *dot = strchr(sec, '.');
    if (dot)
        *dot = '\0';
    v->index = dot ? vc_design_find(sec, dot + 1) : -1;
    if (v->index < 0)
        return vc_error_set(err, VC_ERR_USAGE, NULL, 0, "'%s': unknown design key '%s'", spec, v->key);
    const vc_key *k = vc_design_key(v->index);
    if (k->type != VC_KEY_QTY && k->type != VC_KEY_INT)
        return vc_error_set(err, VC_ERR_USAGE, NULL, 0, "'%s': %s is not numeric", spec, v->key);
    const char *body = eq + 1;
    while (*body == ' ')
        body++;
    char buf[1024];
    snprintf(buf, sizeof buf, "%s", body);
    if (grid) {
        char *c1 = strchr(buf, ':'), *c2 = c1 ? strchr(c1 + 1, ':') : NULL;
        if (!c2)
            return vc_error_set(err, VC_ERR_USAGE, NULL, 0, "'%s': expected KEY=A:B:N", spec);
        *c1 = *c2 = '\0';
        char *end;
        long n = strtol(c2 + 1, &end, 10);
        if (*end != '\0' || n < 1 || n > 1000)
            return vc_error_set(err, VC_ERR_USAGE, NULL, 0, "'%s': N must be 1..1000", spec);
        v->dist = VC_STUDY_GRID;
        v->n = (int)n;
        vc_status st = parse_num(buf, k, &v->a, spec, err);
        return st == VC_OK ? parse_num(c1 + 1, k, &v->b, spec, err) : st;
    }
    char *open = strchr(buf, '('), *close = strrchr(buf, ')');
    if (!open || !close || close < open)
        return vc_error_set(err, VC_ERR_USAGE, NULL, 0,
                            "'%s': expected normal(MEAN,SD), uniform(A,B) or list(V,...)", spec);
    *open = *close = '\0';
    if (strcmp(buf, "normal") == 0)
        v->dist = VC_STUDY_NORMAL;
    else if (strcmp(buf, "uniform") == 0)
        v->dist = VC_STUDY_UNIFORM;
    else if (strcmp(buf, "list") == 0)
        v->dist = VC_STUDY_LIST;
    else
        return vc_error_set(err, VC_ERR_USAGE, NULL, 0, "'%s': unknown distribution '%s'", spec, buf);
    double val[VC_STUDY_MAX_LIST];
    int n = 0;
    for (char *tok = strtok(open + 1, ","); tok; tok = strtok(NULL, ",")) {
        if (n == VC_STUDY_MAX_LIST)
            return vc_error_set(err, VC_ERR_USAGE, NULL, 0, "'%s': at most %d values", spec,
                                VC_STUDY_MAX_LIST);
        vc_status st = v->dist == VC_STUDY_NORMAL && n == 1 ? parse_spread(tok, k, &val[n++], spec, err)
                                                            : parse_num(tok, k, &val[n++], spec, err);
        if (st != VC_OK)
            return st;
    }
    if (v->dist != VC_STUDY_LIST && n != 2)
        return vc_error_set(err, VC_ERR_USAGE, NULL, 0, "'%s': %s takes two values", spec, buf);
    if (v->dist == VC_STUDY_LIST && n < 1)
        return vc_error_set(err, VC_ERR_USAGE, NULL, 0, "'%s': an empty list", spec);
    if (v->dist == VC_STUDY_NORMAL && !(val[1] >= 0))
        return vc_error_set(err, VC_ERR_USAGE, NULL, 0, "'%s': SD must be >= 0", spec);
    if (v->dist == VC_STUDY_UNIFORM && !(val[1] >= val[0]))
        return vc_error_set(err, VC_ERR_USAGE, NULL, 0, "'%s': uniform(A,B) needs A <= B", spec);
    v->n = n;
    memcpy(v->list, val, (size_t)n * sizeof *val);
    v->a = val[0];
    v->b = n > 1 ? val[1] : val[0];
    return VC_OK;
}

/* One line of a tolerance file (s: the line, cut and trimmed here). */
static vc_status tolerance_line(const char *path, int ln, char *s, vc_study_var *vars, int *n,
                                int max, vc_error *err)
{
    char *hash = strchr(s, '#');
    if (hash)
        *hash = '\0';
    while (*s == ' ' || *s == '\t')
        s++;
    size_t L = strlen(s);
    while (L && (s[L - 1] == '\r' || s[L - 1] == ' ' || s[L - 1] == '\t'))
        s[--L] = '\0';
    if (!*s || *s == '[' || *s == ';')
        return VC_OK;
    if (*n == max)
        return vc_error_set(err, VC_ERR_INPUT, path, ln, "more than %d tolerances", max);
    if (vc_study_parse_var(s, 0, &vars[*n], err) != VC_OK) { /* a bad file, not a bad command line */
        err->status = VC_ERR_INPUT;
        snprintf(err->file, sizeof err->file, "%s", path);
        err->line = ln;
        return VC_ERR_INPUT;
    }
    (*n)++;
    return VC_OK;
}

vc_status vc_study_read_tolerances(const char *path, vc_study_var *vars, int *n, int max,
                                       vc_error *err)
{
    /* the one text reader: a regular file (no FIFO hang), size cap, UTF-8, no NUL,
     * recorded as an input; lines of any length, never split */
    char *text = NULL;
    vc_status st = vc_file_read_text(path, "tolerance file", &text, NULL, err);
    int ln = 0;
    for (char *p = text, *e; st == VC_OK && p && *p; p = e ? e + 1 : NULL) {
        e = strchr(p, '\n');
        if (e)
            *e = '\0';
        st = tolerance_line(path, ++ln, p, vars, n, max, err);
    }
    free(text);
    return st;
}

vc_status vc_study_tolerance_path(const vc_design *d, char *buf, size_t size, vc_error *err)
{
    /* a name under the data directory's studies/, a path against the design's folder */
    return vc_design_data_file(d, "studies", d->study.tolerances, ".ini", buf, size, err);
}

/* ---- evaluating points ---- */

/* A deep copy of a design file (the per-key provenance arrays too). */
static vc_status design_copy(const vc_design_file *src, vc_design_file **out, vc_error *err)
{
    return vc_design_copy(src, out, err);
}

static void design_reset(vc_design_file *d, const vc_design_file *src)
{
    size_t n = (size_t)vc_design_n_keys();
    d->d = src->d;
    memcpy(d->origin, src->origin, n * sizeof *d->origin);
    memcpy(d->line, src->line, n * sizeof *d->line);
    memcpy(d->text, src->text, n * sizeof *d->text);
    /* The grade has set br and mu_rec at load; a drawn Br outside the grade's 3 % band
     * (core/design.c apply_grade) is what a tolerance study asks about, not an input
     * error, so the points carry the values without the grade name. */
    d->d.magnet.grade[0] = '\0';
}

/* Same cross-section and mesher settings: the mesh, its CHOLMOD analysis and the
 * nominal solution can be reused (only materials and sources differ). */
static int same_mesh(const vc_fem_actuator_in *a, const vc_fem_actuator_in *b)
{
    const vc_mesh_geom *g = &a->geom, *h = &b->geom;
    return g->coil_thickness == h->coil_thickness && g->coil_height == h->coil_height &&
           g->coil_window == h->coil_window && g->coil_clearance == h->coil_clearance &&
           g->magnet_thickness == h->magnet_thickness && g->magnet_height == h->magnet_height &&
           g->magnet_gap == h->magnet_gap && g->iron_thickness == h->iron_thickness &&
           g->iron_height == h->iron_height && g->position == h->position &&
           g->symmetry == h->symmetry && g->outer_circle == h->outer_circle &&
           g->outer_radius == h->outer_radius && g->h_gap == h->h_gap && g->h_magnet == h->h_magnet &&
           g->h_iron == h->h_iron && g->h_air == h->h_air && g->h_far == h->h_far &&
           g->grading == h->grading && g->n_keys == h->n_keys &&
           a->mesh.min_angle_bound_deg == b->mesh.min_angle_bound_deg &&
           a->mesh.size_scale == b->mesh.size_scale && a->open_boundary == b->open_boundary &&
           strcmp(a->iron_path, b->iron_path) == 0;
}

/* A worker's nominal model: the nominal mesh with its solution. */
typedef struct {
    vc_fem_actuator_in in;
    char iron[600];
    vc_fem_actuator *act;
    double *A0;
    double kf;           /* its Kf along the key */
    double i_design_A;   /* the nominal design current */
    /* L (incremental, with the end turns) at the design current, as the device has it
     * (vc_device_quarter_incremental: the half model at the design current in the quarter
     * model), and the ratio of that incremental 2-D L to the 0 A one of this solve, by
     * which each point's 0 A L is scaled (the saturation at the design current, 4e-5 on
     * grand_key, varies between points to second order only) */
    double L, l_ratio;
} nominal_model;

typedef struct study_ctx study_ctx;

typedef struct {
    study_ctx *ctx;
    vc_design_file *df;
    nominal_model nm;    /* the design's symmetry, coil at rest, magnets only */
    vc_error err;
    int failed_point;    /* lowest failing point index, or -1 */
    int solves, reused;
} worker;

struct study_ctx {
    const vc_design_file *base;
    const vc_study_opts *o;
    int np, n_cols;
    const int *perm;
    double *rows;       /* np x n_cols */
    double kf_nominal;  /* the controller's single Kf: the nominal design's FEM Kf */
    double l_nominal;   /* and its L: the nominal design's FEM L (device.h's) */
    /* 1: each point through its device (device.h): a kind without the planar engine's
     * shared-mesh path below (round) */
    int device_points;
    int n_prof;
    vc_profile *prof[VC_STUDY_MAX_PROFILES];
    pthread_mutex_t lock;
    int next, done, stop;
    double t0;
};

/* A point's FEM figures. */
typedef struct {
    double B_gap, kf, kf_end, L;
    double kf_up;       /* Kf with the coil at -stroke (kf_end: at +stroke, the key down) */
    int reused;         /* solved on the nominal mesh */
} point_fem;

/* The FEM inputs of a point: the design's symmetry, coil at rest, magnets only (Kf as
 * l int J_unit Bx, which the coil's own field does not change in linear iron). */
static vc_status model_inputs(const vc_design *d, const vc_actuator *a, vc_fem_actuator_in *in,
                              char *iron, size_t iron_size, vc_error *err)
{
    vc_device_fem_inputs(d, a, in, iron, iron_size);
    in->current_A = 0;
    /* a row reads the gap field, Kf, L and the field for Kf at the stroke end: the rest
     * is not computed (the same bits, vc_fem_actuator_in.skip) */
    in->skip = VC_FEM_SKIP_IRON | VC_FEM_SKIP_STRESS | VC_FEM_SKIP_LINKAGE;
    return vc_device_mesh_geom(d, 0, -1, &in->geom, err);
}

/* The nominal inputs; the mesh and solution are made when a point first needs them
 * (a study of geometry alone never does), the same whichever point. */
static vc_status nominal_init(worker *w, vc_error *err)
{
    const vc_design *d = &w->ctx->base->d;
    vc_actuator_params p;
    vc_actuator a;
    double hb, lb;
    vc_actuator_params_from_design(d, &p, &hb, &lb);
    vc_status st = vc_actuator_eval(&p, hb, lb, &a, NULL, NULL, err);
    w->nm.i_design_A = a.i_design_A;
    return st == VC_OK ? model_inputs(d, &a, &w->nm.in, w->nm.iron, sizeof w->nm.iron, err) : st;
}

static vc_status nominal_solve(worker *w, vc_error *err)
{
    nominal_model *m = &w->nm;
    vc_fem_actuator_out out;
    w->solves++;
    vc_status st = vc_fem_actuator_solve(&m->in, &out, &m->act, NULL, NULL, err);
    if (st != VC_OK)
        return st;
    m->kf = vc_fem_kf_along_key(&out);
    /* L at the design current, once for the study: the device's rule */
    vc_fem_actuator_out li = out;
    vc_fem_actuator_in h = m->in;
    h.current_A = m->i_design_A;
    if ((st = vc_device_quarter_incremental(&w->ctx->base->d, &h, &li, err)) != VC_OK)
        return st;
    m->L = li.L_incremental_total_H;
    m->l_ratio = out.L_incremental_H != 0 ? li.L_incremental_H / out.L_incremental_H : 1.0;
    const vc_mesh *mesh = vc_fem_actuator_mesh(m->act);
    m->A0 = malloc((size_t)mesh->n_nodes * sizeof *m->A0);
    if (!m->A0)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    memcpy(m->A0, vc_fem_potential(vc_fem_actuator_engine(m->act)), (size_t)mesh->n_nodes * sizeof *m->A0);
    return VC_OK;
}

/* The point's solve. Only materials differ from the nominal: on the nominal mesh with
 * its analysis, from the nominal solution. Else on a mesh of its own, Newton starting
 * from the nominal solution interpolated at its nodes (3 steps instead of 8 for a
 * clearance one SD off).
 * Either way the start is the same whatever points this thread solved before. Then
 * Kf at the stroke end from the same field. */
static vc_status point_solve(worker *w, const vc_fem_actuator_in *in, point_fem *pf, vc_error *err)
{
    nominal_model *m = &w->nm;
    vc_status st = m->act ? VC_OK : nominal_solve(w, err);
    if (st != VC_OK)
        return st;
    vc_fem *nf = vc_fem_actuator_engine(m->act);
    vc_fem_actuator *own = NULL, *act = m->act;
    vc_fem_actuator_out out;
    pf->reused = same_mesh(in, &m->in);
    vc_fem_drop_factor(nf); /* no factorisation of an earlier point as a preconditioner */
    st = vc_fem_set_potential(nf, m->A0, err);
    if (st == VC_OK && pf->reused) {
        st = vc_fem_actuator_resolve(m->act, in, &out, NULL, NULL, err);
        w->reused++;
    } else if (st == VC_OK) {
        vc_fem_actuator_in from = *in;
        from.start = nf;
        st = vc_fem_actuator_solve(&from, &out, &own, NULL, NULL, err);
        act = own;
    }
    w->solves++;
    if (st == VC_OK) {
        pf->B_gap = out.B_gap_mean_T;
        /* the device's Kf and L (device.h): Kf along the key (the end effect, docs/fem.md),
         * dpsi/di with the end turns at the design current: this point's 0 A L scaled by
         * the nominal ratio (nominal_model), its own end turns */
        pf->kf = vc_fem_kf_along_key(&out);
        pf->L = out.L_incremental_H * m->l_ratio + out.L_end_H;
        /* both ends: with the coil resting off the field's centre (coil.rest_offset) Kf is
         * not even about rest */
        st = vc_study_kf_displaced(act, in, w->ctx->o->stroke_m, &pf->kf_end, err);
        if (st == VC_OK)
            st = vc_study_kf_displaced(act, in, -w->ctx->o->stroke_m, &pf->kf_up, err);
        if (st == VC_OK && isfinite(out.Kf_end_factor)) { /* the rest position's factor */
            pf->kf_end *= out.Kf_end_factor;
            pf->kf_up *= out.Kf_end_factor;
        }
    }
    vc_fem_actuator_free(&own);
    return st;
}

/* The worst relative margin (limit - value) / limit over the checks with a limit. */
static double worst_margin(const vc_tran_result *r, const vc_tran_limits *l, int *which)
{
    double v[] = {r->V_peak_V, r->i_peak_A, r->j_peak_A_per_m2, r->j_rms_A_per_m2,
                  r->T_rise_K, r->force_rms_error_N, r->force_peak_error_N, r->latency_s};
    double lim[] = {l->voltage_peak_V, l->current_peak_A, l->j_peak_A_per_m2, l->j_rms_A_per_m2,
                    l->temperature_rise_K, l->force_rms_error_N, l->force_peak_error_N, l->latency_s};
    double m = HUGE_VAL;
    for (size_t k = 0; k < sizeof v / sizeof v[0]; k++)
        if (lim[k] > 0 && (lim[k] - v[k]) / lim[k] < m) {
            m = (lim[k] - v[k]) / lim[k];
            *which = (int)k;
        }
    return m;
}

/* One profile's transient check on dev, as `vcoil transient` runs it
 * (vc_ctl_check_profile), the plant's Kf(x) the three points ky, kk: pass (0/1), the
 * worst margin and its check. */
static vc_status check_profile(const vc_device *dev, const vc_design *d, const vc_profile *prof,
                               const double ky[3], const double kk[3], int *pass, double *margin,
                               int *which, vc_error *err)
{
    vc_ctl_opts co;
    vc_ctl_opts_default(&co);
    vc_fw_params *fw = malloc(sizeof *fw);
    if (!fw)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    vc_tran_params pl;
    vc_tran_limits lim;
    vc_tran_result *r = NULL;
    vc_status st =
        vc_ctl_check_profile(dev, d, &co, 3, ky, kk, NULL, 1.0, 0, prof, fw, &pl, &lim, &r, err);
    if (st == VC_OK) {
        *pass = r->pass;
        *margin = worst_margin(r, &lim, which);
    }
    vc_tran_result_free(&r);
    free(fw);
    return st;
}

/* The transient check of every profile: the plant is this key (Kf(x) through the
 * centre and the two ends, equal by the y mirror of the magnets' field), the firmware
 * the nominal key's single Kf. out: pass (0/1), the worst margin and its check. */
static vc_status point_transient(const study_ctx *c, const vc_design *d, const point_fem *pf,
                                 double out[3], vc_error *err)
{
    vc_design dt = *d;
    dt.plant.kf_N_per_A = pf->kf;
    dt.control.kf_N_per_A = c->kf_nominal;
    /* the plant's L this key's FEM L, the controller's the nominal key's: given, so the
     * device needs no FEM of its own (the point solved it) */
    dt.plant.l_H = pf->L;
    dt.control.l_H = c->l_nominal;
    vc_device_opts dop;
    vc_device_opts_default(&dop);
    dop.fem = 0;
    vc_device *dev = NULL;
    /* the plant's table is along y = -x (transient.h): the key down (+stroke) at y = -s */
    double s = c->o->stroke_m, ky[3] = {-s, 0, s}, kk[3] = {pf->kf_end, pf->kf, pf->kf_up};
    int pass = 1, worst = -1;
    double margin = HUGE_VAL;
    vc_status st = vc_device_new(&dt, &dop, &dev, err);
    for (int k = 0; k < c->n_prof && st == VC_OK; k++) {
        int p_k = 0, w_k = -1;
        double m_k = HUGE_VAL;
        st = check_profile(dev, &dt, c->prof[k], ky, kk, &p_k, &m_k, &w_k, err);
        if (st == VC_OK) {
            pass = pass && p_k;
            if (m_k < margin) {
                margin = m_k;
                worst = w_k;
            }
        }
    }
    vc_device_free(&dev);
    out[0] = pass;
    out[1] = margin;
    out[2] = worst;
    return st;
}

/* A simulated bench record of the key (11 currents over +-the design current, force
 * noise 0.2 % of the peak force, drawn from (seed, point)) fitted as `vcoil fit kf`
 * does: the per-key calibration's Kf. */
static vc_status bench_kf(const study_ctx *c, int i, double kf, double i_max, double *kf_fit,
                          vc_error *err)
{
    enum { NB = 11 };
    double rec[NB * 2];
    for (int k = 0; k < NB; k++) {
        double cur = i_max * (2.0 * k / (NB - 1) - 1);
        double u = vc_study_u01(c->o->seed, (uint64_t)i, 5000 + (uint64_t)k);
        rec[2 * k] = cur;
        rec[2 * k + 1] = kf * cur + 0.002 * kf * i_max * gsl_cdf_ugaussian_Pinv(u);
    }
    vc_fit_data fd = {"bench", 1, NB, 2, {rec, rec + 1, NULL, NULL}, NULL, NULL};
    vc_fit_options fo;
    vc_fit_options_default(&fo);
    vc_fit_result *fr = NULL;
    vc_status st = vc_fit_run(VC_FIT_KF, &fd, &fo, &fr, err);
    const vc_fit_param *p = st == VC_OK ? vc_fit_param_get(fr, "Kf") : NULL;
    *kf_fit = p ? p->value : (double)NAN;
    vc_fit_result_free(&fr);
    return st;
}

/* Point i's variables into the worker's design copy and the row's first columns (the
 * values as the design holds them: integer keys rounded). */
static vc_status point_design(worker *w, int i, double *row, vc_error *err)
{
    const study_ctx *c = w->ctx;
    const vc_study_opts *o = c->o;
    double val[VC_STUDY_MAX_VARS];
    vc_study_point_values(o, c->perm, c->np, i, val);
    design_reset(w->df, c->base);
    row[0] = i;
    vc_status st = VC_OK;
    for (int j = 0; st == VC_OK && j < o->n_vars; j++) {
        st = vc_design_set_value(w->df, o->var[j].index, val[j], j + 1, err);
        const vc_key *k = vc_design_key(o->var[j].index);
        const char *at = (const char *)&w->df->d + k->offset;
        row[1 + j] = k->type == VC_KEY_INT ? (double)*(const int *)at : *(const double *)at;
    }
    return st;
}

/* A point through its device (device.h): the FEM at rest for Kf and L and at the
 * stroke end for Kf there, R and the mass of the kind's winding model. */
static vc_status eval_point_device(worker *w, int i, double *row, vc_error *err)
{
    study_ctx *c = w->ctx;
    const vc_design *d = &w->df->d;
    vc_device *dev = NULL;
    vc_status st = vc_device_new(d, NULL, &dev, err);
    point_fem pf = {0};
    vc_device_point rest, end;
    double tr[3], kf_fit = NAN;
    const vc_device_plant *m = st == VC_OK ? vc_device_model(dev) : NULL;
    if (st == VC_OK && (st = vc_device_solve(dev, 0, 0, 0, &rest, err)) == VC_OK &&
        (st = vc_device_solve(dev, c->o->stroke_m, 0, 0, &end, err)) == VC_OK) {
        w->solves += 3;
        /* above rest the table holds the rest value: the round coil cannot go --stroke up
         * (it meets the cup's bottom), and the profiles' travel is 0 .. +x, down */
        pf = (point_fem){rest.B_gap_T, m->kf_N_per_A.value, end.kf_N_per_A, m->l_H.value,
                         m->kf_N_per_A.value, 0};
        st = point_transient(c, d, &pf, tr, err);
    }
    if (st == VC_OK)
        st = bench_kf(c, i, pf.kf, m->i_design_A > 0 ? m->i_design_A : 1.0, &kf_fit, err);
    if (st == VC_OK) {
        double v[] = {pf.B_gap, pf.kf, pf.kf_end, pf.L, m->r_ohm.value, m->mass_kg.value, tr[0],
                      tr[1], tr[2], kf_fit, pf.kf / c->kf_nominal - 1, pf.kf / kf_fit - 1, 0};
        memcpy(row + 1 + c->o->n_vars, v, sizeof v);
    }
    vc_device_free(&dev);
    return st;
}

static vc_status eval_point(worker *w, int i, double *row, vc_error *err)
{
    study_ctx *c = w->ctx;
    vc_status st = point_design(w, i, row, err);
    if (st != VC_OK)
        return st;
    if (c->device_points)
        return eval_point_device(w, i, row, err);
    const vc_design *d = &w->df->d;
    vc_actuator_params p;
    vc_actuator a;
    double hb, lb;
    vc_actuator_params_from_design(d, &p, &hb, &lb);
    vc_fem_actuator_in in;
    char iron[600];
    point_fem pf;
    double tr[3], kf_fit = NAN;
    if ((st = vc_actuator_eval(&p, hb, lb, &a, NULL, NULL, err)) != VC_OK ||
        (st = model_inputs(d, &a, &in, iron, sizeof iron, err)) != VC_OK ||
        (st = point_solve(w, &in, &pf, err)) != VC_OK ||
        (st = point_transient(c, d, &pf, tr, err)) != VC_OK ||
        (st = bench_kf(c, i, pf.kf, a.i_design_A > 0 ? a.i_design_A : 1.0, &kf_fit, err)) != VC_OK)
        return st;
    double v[] = {pf.B_gap, pf.kf, pf.kf_end, pf.L, a.R_ohm, a.mass_kg, tr[0], tr[1], tr[2],
                  kf_fit, pf.kf / c->kf_nominal - 1, pf.kf / kf_fit - 1, pf.reused};
    memcpy(row + 1 + c->o->n_vars, v, sizeof v);
    return VC_OK;
}

/* The next point of the shard (i = k mod n) no one has taken, or np. */
static int take_point(study_ctx *c)
{
    pthread_mutex_lock(&c->lock);
    int i = c->stop ? c->np : c->next;
    while (i < c->np && i % c->o->shard_n != c->o->shard_k)
        i++;
    c->next = i + 1;
    pthread_mutex_unlock(&c->lock);
    return i;
}

static void *work(void *arg)
{
    worker *w = arg;
    study_ctx *c = w->ctx;
    const vc_study_opts *o = c->o;
    for (int i = take_point(c); i < c->np; i = take_point(c)) {
        vc_error e;
        vc_error_clear(&e);
        vc_status st = eval_point(w, i, c->rows + (size_t)i * (size_t)c->n_cols, &e);
        pthread_mutex_lock(&c->lock);
        if (st != VC_OK && (w->failed_point < 0 || i < w->failed_point)) {
            w->failed_point = i;
            w->err = e;
            c->stop = 1;
        }
        c->done++;
        if (o->progress)
            o->progress(c->done, (c->np - o->shard_k + o->shard_n - 1) / o->shard_n, vc_clock_s() - c->t0,
                        o->progress_user);
        pthread_mutex_unlock(&c->lock);
    }
    return NULL;
}

static const char *const OUT_NAMES[] = {
#define X(n) #n,
    VC_STUDY_OUTPUTS(X)
#undef X
};
enum { N_OUT = sizeof OUT_NAMES / sizeof OUT_NAMES[0] };

/* ---- the run's steps ---- */

static vc_status check_opts(const vc_study_opts *o, int *np, vc_error *err)
{
    if (o->n_vars < 1 || o->n_vars > VC_STUDY_MAX_VARS)
        return vc_error_set(err, VC_ERR_USAGE, NULL, 0, "a study needs 1..%d variables (--vary, --grid)",
                            VC_STUDY_MAX_VARS);
    if (o->jobs < 1 || o->jobs > 256)
        return vc_error_set(err, VC_ERR_USAGE, NULL, 0, "--jobs must be 1..256");
    if (o->shard_n < 1 || o->shard_k < 0 || o->shard_k >= o->shard_n)
        return vc_error_set(err, VC_ERR_USAGE, NULL, 0, "--shard K/N needs 0 <= K < N");
    *np = n_points(o);
    if (*np < 1 || *np > VC_STUDY_MAX_POINTS)
        return vc_error_set(err, VC_ERR_USAGE, NULL, 0, "a study has 1..%d points (%d asked)",
                            VC_STUDY_MAX_POINTS, *np);
    if (!o->out)
        return vc_error_set(err, VC_ERR_USAGE, NULL, 0, "a study needs an output folder (-o DIR)");
    return VC_OK;
}

/* FNV-1a, 64 bits (Fowler, Noll and Vo; IETF draft-eastlake-fnv): a fingerprint, not
 * a defence against a forger. */
static uint64_t fnv1a(uint64_t h, const void *data, size_t n)
{
    const unsigned char *p = data;
    for (size_t k = 0; k < n; k++)
        h = (h ^ p[k]) * 0x100000001b3ULL;
    return h;
}

/* The study's identity (docs/study.md, "Shards"): the effective design (its INI text,
 * overrides included), every variable with its distribution and the options that
 * change a point's row; shards of one study carry the same, merge refuses others. */
static uint64_t study_id(const vc_design_file *df, const vc_study_opts *o)
{
    uint64_t h = 0xcbf29ce484222325ULL;
    char *ini = vc_design_to_ini(df);
    if (ini)
        h = fnv1a(h, ini, strlen(ini));
    free(ini);
    for (int j = 0; j < o->n_vars; j++) {
        const vc_study_var *v = &o->var[j];
        int dist = (int)v->dist;
        h = fnv1a(h, v->key, strlen(v->key) + 1);
        h = fnv1a(h, &dist, sizeof dist);
        h = fnv1a(h, &v->a, sizeof v->a);
        h = fnv1a(h, &v->b, sizeof v->b);
        h = fnv1a(h, &v->n, sizeof v->n);
        if (v->dist == VC_STUDY_LIST)
            h = fnv1a(h, v->list, (size_t)v->n * sizeof v->list[0]);
    }
    int opt[2] = {o->samples, o->lhs};
    h = fnv1a(h, opt, sizeof opt);
    h = fnv1a(h, &o->seed, sizeof o->seed);
    return fnv1a(h, &o->stroke_m, sizeof o->stroke_m);
}

/* The result's shape: column names and the CSV's first line. */
static void result_header(const vc_design_file *df, const vc_study_opts *o, int np, int n_cols,
                          vc_study_result *r)
{
    r->n_points = np;
    r->n_vars = o->n_vars;
    r->n_cols = n_cols;
    snprintf(r->names[0], sizeof r->names[0], "point");
    for (int j = 0; j < o->n_vars; j++)
        snprintf(r->names[1 + j], sizeof r->names[0], "%s", o->var[j].key);
    for (int k = 0; k < N_OUT; k++)
        snprintf(r->names[1 + o->n_vars + k], sizeof r->names[0], "%s", OUT_NAMES[k]);
    snprintf(r->meta, sizeof r->meta, "vcoil study: points=%d seed=%llu%s id=%016llx", np, o->seed,
             o->lhs ? " lhs" : "", (unsigned long long)study_id(df, o));
}

/* The table and the profiles (read-only, shared by the workers). */
static vc_status ctx_init(study_ctx *c, const vc_design_file *df, int **perm, vc_error *err)
{
    const vc_study_opts *o = c->o;
    vc_status st = VC_OK;
    if (o->lhs && n_points(o) == o->samples)
        st = lhs_perms(o, c->np, perm, err);
    c->perm = *perm;
    c->rows = st == VC_OK ? calloc((size_t)c->np * (size_t)c->n_cols, sizeof *c->rows) : NULL;
    if (st == VC_OK && !c->rows)
        st = vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory (%d points)", c->np);
    char resolved[VC_STUDY_MAX_PROFILES][VC_PATH_MAX];
    int n_res = st == VC_OK ? vc_design_profiles(df, resolved, VC_STUDY_MAX_PROFILES, err) : 0;
    if (n_res < 0)
        st = err->status;
    for (int k = 0; st == VC_OK && k < n_res; k++)
        if ((st = vc_device_get_profile(resolved[k], df->d.files.action, &c->prof[k], err)) == VC_OK)
            c->n_prof = k + 1;
    return st;
}

static void free_workers(worker *w, int n)
{
    for (int t = 0; w && t < n; t++) {
        vc_fem_actuator_free(&w[t].nm.act);
        free(w[t].nm.A0);
        vc_design_free(&w[t].df);
    }
    free(w);
}

/* The workers, each with its design copy, and the nominal Kf (worker 0's solve). */
static vc_status workers_new(study_ctx *c, const vc_design_file *df, worker **out, vc_error *err)
{
    int nw = c->o->jobs;
    worker *w = calloc((size_t)nw, sizeof *w);
    *out = w;
    if (!w)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    vc_status st = VC_OK;
    /* the shared planar mesh where the kind has the planar FEM, else each point
     * through its device (device.h) */
    vc_device_engines eng;
    if ((st = vc_device_engines_of(df->d.actuator.kind, &eng, err)) != VC_OK)
        return st;
    c->device_points = eng.fem != VC_DEVICE_FEM_PLANAR;
    for (int t = 0; st == VC_OK && t < nw; t++) {
        w[t].ctx = c;
        w[t].failed_point = -1;
        if ((st = design_copy(df, &w[t].df, err)) == VC_OK && !c->device_points)
            st = nominal_init(&w[t], err);
    }
    if (st == VC_OK && c->device_points) { /* the nominal device's Kf and L */
        vc_device *dev = NULL;
        if ((st = vc_device_new(&df->d, NULL, &dev, err)) == VC_OK) {
            c->kf_nominal = vc_device_model(dev)->kf_N_per_A.value;
            c->l_nominal = vc_device_model(dev)->l_H.value;
        }
        vc_device_free(&dev);
    } else if (st == VC_OK && (st = nominal_solve(&w[0], err)) == VC_OK) {
        c->kf_nominal = w[0].nm.kf;
        c->l_nominal = w[0].nm.L;
    }
    return st;
}

/* Run the points on the workers (worker 0 on this thread); the lowest failing point's
 * error wins, so the message does not depend on the schedule. */
static vc_status run_workers(study_ctx *c, worker *w, vc_study_result *r, vc_error *err)
{
    int nw = c->o->jobs, started = 0;
    pthread_t *th = calloc((size_t)nw, sizeof *th);
    if (!th)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    pthread_mutex_init(&c->lock, NULL);
    c->t0 = vc_clock_s();
    for (int t = 1; t < nw; t++)
        if (pthread_create(&th[t], NULL, work, &w[t]) == 0)
            started = t;
        else
            break;
    work(&w[0]);
    for (int t = 1; t <= started; t++)
        pthread_join(th[t], NULL);
    free(th);
    pthread_mutex_destroy(&c->lock);
    r->elapsed_s = vc_clock_s() - c->t0;
    int worst = -1;
    for (int t = 0; t < nw; t++) {
        r->solves += w[t].solves;
        r->reused += w[t].reused;
        if (w[t].failed_point >= 0 && (worst < 0 || w[t].failed_point < w[worst].failed_point))
            worst = t;
    }
    if (worst < 0)
        return VC_OK;
    *err = w[worst].err;
    vc_error_prefix(err, "study point %d: ", w[worst].failed_point);
    return err->status ? err->status : VC_ERR_NUMERIC;
}

/* Keep the shard's rows only, in point order. */
static void keep_shard(study_ctx *c, vc_study_result *r)
{
    const vc_study_opts *o = c->o;
    int nr = 0;
    for (int i = 0; i < c->np; i++)
        if (i % o->shard_n == o->shard_k)
            memmove(c->rows + (size_t)nr++ * (size_t)c->n_cols, c->rows + (size_t)i * (size_t)c->n_cols,
                    (size_t)c->n_cols * sizeof *c->rows);
    r->rows = c->rows;
    c->rows = NULL;
    r->n_rows = nr;
    r->complete = o->shard_n == 1;
    if (o->shard_n > 1) {
        size_t L = strlen(r->meta);
        snprintf(r->meta + L, sizeof r->meta - L, " shard=%d/%d", o->shard_k, o->shard_n);
    }
}

vc_status vc_study_run(const vc_design_file *df, const vc_study_opts *o, vc_study_result *r,
                       vc_error *err)
{
    memset(r, 0, sizeof *r);
    study_ctx c;
    memset(&c, 0, sizeof c);
    vc_status st = check_opts(o, &c.np, err);
    if (st != VC_OK)
        return st;
    /* the folder first: a study that cannot write its files fails before it computes;
     * new, empty or a study's own, locked for the whole command (core/fileio.h) */
    vc_outdir od;
    if ((st = vc_outdir_begin(&od, o->out, NULL, err)) != VC_OK) {
        vc_outdir_free(&od);
        return st;
    }
    c.base = df;
    c.o = o;
    c.n_cols = 1 + o->n_vars + N_OUT;
    result_header(df, o, c.np, c.n_cols, r);
    int *perm = NULL;
    worker *w = NULL;
    /* the points' base: the design with coil.rest_offset = auto resolved, so the profiles
     * are read once, not at every point's mesh (device.h) */
    vc_design_file *base = NULL;
    if ((st = ctx_init(&c, df, &perm, err)) == VC_OK && (st = design_copy(df, &base, err)) == VC_OK &&
        (st = vc_device_resolve_rest_offset(&base->d, err)) == VC_OK) {
        c.base = base;
        if ((st = workers_new(&c, base, &w, err)) == VC_OK)
            st = run_workers(&c, w, r, err);
    }
    free_workers(w, o->jobs);
    vc_design_free(&base);
    for (int k = 0; k < c.n_prof; k++)
        vc_profile_free(&c.prof[k]);
    free(perm);
    if (st == VC_OK)
        keep_shard(&c, r);
    free(c.rows);
    if (st == VC_OK)
        st = vc_study_write(o->out, r, err);
    vc_error e2;
    vc_error_clear(&e2);
    vc_status se = vc_outdir_end(&od, st == VC_OK, st == VC_OK ? err : &e2);
    vc_outdir_free(&od);
    return st != VC_OK ? st : se;
}

void vc_study_free(vc_study_result *r)
{
    free(r->rows);
    cJSON_Delete(r->summary);
    memset(r, 0, sizeof *r);
}
