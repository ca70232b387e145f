/* fem_axi_stroke.c - a round design's stroke sweep with its positions on threads
 * (docs/round.md "Bl(x), Le(x)"; docs/fem.md "Stroke sweeps").
 *
 * Each position is vc_fem_round_solve's own: meshed and solved from rest with every
 * figure the round sweep prints (Bl, Le, the force by Lorentz and by Maxwell stress).
 * The positions are independent, so worker w takes positions w, w + jobs, ...: the
 * results are the same bits for any number of jobs, and the first failing position
 * (lowest index) reports: the previous method, what --remesh runs. The sliding sweep
 * (vc_fem_round_stroke_solve) follows below. */
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "fem/fem_int.h"

int vc_fem_jobs_auto(int jobs)
{
    if (jobs > 0)
        return jobs > 64 ? 64 : jobs;
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n < 1 ? 1 : n > 64 ? 64 : (int)n;
}

typedef struct {
    const vc_design *d;
    const double *x;
    int n, design_i, worker, jobs;
    double current_A;
    vc_fem_round_out *out;
    vc_status *st;
    vc_error *err;
} round_work;

static void *round_worker(void *p)
{
    round_work *w = p;
    for (int i = w->worker; i < w->n; i += w->jobs)
        w->st[i] = vc_fem_round_solve(w->d, w->x[i], w->design_i, w->current_A, &w->out[i],
                                      &w->err[i]);
    return NULL;
}

vc_status vc_fem_round_stroke(const vc_design *d, const double *x_m, int n, int use_design_current,
                              double current_A, int jobs, vc_fem_round_out *out, vc_error *err)
{
    if (n < 1 || jobs < 0)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "round stroke: %d positions, %d jobs", n,
                            jobs);
    jobs = vc_fem_jobs_auto(jobs);
    if (jobs > n)
        jobs = n;
    vc_status *st = calloc((size_t)n, sizeof *st);
    vc_error *e = calloc((size_t)n, sizeof *e);
    round_work *w = calloc((size_t)jobs, sizeof *w);
    pthread_t *th = calloc((size_t)jobs, sizeof *th);
    int *started = calloc((size_t)jobs, sizeof *started);
    vc_status res = VC_OK;
    if (!st || !e || !w || !th || !started) {
        res = vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
        goto done;
    }
    for (int k = 0; k < jobs; k++)
        w[k] = (round_work){d, x_m, n, use_design_current, k, jobs, current_A, out, st, e};
    for (int k = 1; k < jobs; k++)
        started[k] = pthread_create(&th[k], NULL, round_worker, &w[k]) == 0;
    round_worker(&w[0]);
    for (int k = 1; k < jobs; k++) {
        if (started[k])
            pthread_join(th[k], NULL);
        else
            round_worker(&w[k]); /* a thread that could not start: its positions here */
    }
    for (int i = 0; i < n && res == VC_OK; i++)
        if ((res = st[i]) != VC_OK && err) {
            *err = e[i];
            vc_error_prefix(err, "coil at %.4g mm: ", x_m[i] * 1e3);
        }
done:
    free(st);
    free(e);
    free(w);
    free(th);
    free(started);
    return res;
}

/* ------------------------------------------------ the sliding round sweep
 *
 * Method (docs/fem.md "Stroke sweeps", round). The positions are split into groups, each
 * meshed once with the coil at the group's centre xm and two cuts at mid-clearance,
 * r = a between the pole and the coil and r = b between the coil and the outer face,
 * from the iron below the gap (the cup bottom) up into the air above the coil. Between
 * the cuts the column (the coil, its former's air) translates axially by x - xm, the air
 * below and above it stretches linearly, and the bands along the cuts are zipped again
 * (mesh/mesh_slide.c with span = 1). The quality bound: neither stretched zone changes
 * its height by more than ROUND_STRETCH of its height at xm; a position beyond it starts
 * a new group, i.e. a new mesh. The zone under the coil ends at the cup bottom, so groups
 * are short where the coil nears it. Within a group the nodes never change: windows of
 * positions share a pattern and its analysis, the magnets-alone Newton starts from the
 * extrapolation of the last two positions' fields, and the coupled Newton from the
 * magnets' field (vc_fem_round_run_on). A group of two windows or more runs as two
 * chains on its mesh; the chains run on `jobs` threads, each on its own, so the results
 * are the same bits for any jobs. */
/* 0.6: round_vca's -5..+5 mm in 2 meshes, the smallest angle of a slid triangle 12 deg
 * (the mesher's bound is 20.7); the planar sweep's 1/3 takes 4 meshes, and each change
 * of mesh is a step in Bl(x) of the mesh's discretisation error (0.1-0.2 % at the default
 * round mesh): fifth difference of Bl(x) 8.1e-3 of Bl(0) at 1/3, 6.7e-4 at 0.6 (4.0e-3
 * re-meshed); at 0.9 the Newton iteration fails at -4.25 mm (flattened air) */
#define ROUND_STRETCH 0.6

typedef struct {
    const vc_design *d;
    const double *x;
    int i0, i1, design_i, window; /* the chain [i0, i1) */
    double current_A, xm, reach;  /* its mesh's centre and half-span (the group's) */
    vc_fem_round_out *out;
    vc_status st;
    vc_error err;
    double min_angle_deg;
    long count[VC_FEM_COUNTS];
} round_group;

/* The column's floor and ceiling (the iron right below and above the coil between the
 * cuts a < b; -/+HUGE_VAL for none) and whether a cut crosses a piece. */
static int column_limits(const vc_axi_geom *g, double a, double b, double lim[2])
{
    const double *c = g->piece[VC_AXI_COIL].rect_m;
    lim[0] = -HUGE_VAL;
    lim[1] = HUGE_VAL;
    for (int k = 0; k < g->n_pieces; k++) {
        const double *q = g->piece[k].rect_m;
        if (k == VC_AXI_COIL || g->piece[k].shape != VC_AXI_RECT || q[2] <= a || q[0] >= b)
            continue;
        if (q[3] <= c[1])
            lim[0] = fmax(lim[0], q[3]);
        else if (q[1] >= c[3])
            lim[1] = fmin(lim[1], q[1]);
        else
            return 0; /* beside the coil, between the cuts */
    }
    return 1;
}

/* The geometry of group c at xm, its cuts and the slide's options; 0 when the round
 * model has no room for them (then the sweep re-meshes every position). */
static int group_geom(const vc_design *d, double xm, double reach, vc_axi_geom *g,
                      vc_mesh_slide_opts *so, vc_error *err)
{
    double gz, gr[2];
    if (vc_mesh_axi_geom_from_design(d, xm, g, &gz, gr, err) != VC_OK)
        return 0;
    const double *c = g->piece[VC_AXI_COIL].rect_m;
    double a = 0.5 * (gr[0] + c[0]), b = 0.5 * (c[2] + gr[1]), lim[2];
    double h = d->fem.h_gap_m * (d->fem.size_scale > 0 ? d->fem.size_scale : 1.0);
    if (!(a > 0.0) || !column_limits(g, a, b, lim))
        return 0;
    double zone = 3.0 * fmax(reach, 2.0 * h); /* the free ends' stretch at 1/3 */
    memset(so, 0, sizeof *so);
    so->span = 1;
    so->n_cut = 2;
    so->x_cut_m = b;
    so->x_cut2_m = a;
    so->y_rigid_lo_m = c[1];
    so->y_rigid_m = c[3];
    so->y_cut_lo_m = fmax(lim[0], c[1] - zone);
    so->y_cut_m = fmin(lim[1], c[3] + zone);
    if (so->y_cut_m > 0.5 * g->r_far || so->y_cut_lo_m < -0.5 * g->r_far)
        return 0;
    g->n_cuts = 2;
    g->cut_r_m[0] = b;
    g->cut_r_m[1] = a;
    g->cut_z_m[0] = so->y_cut_lo_m;
    g->cut_z_m[1] = so->y_cut_m;
    g->cut_h_m = d->fem.h_gap_m;
    return 1;
}

/* Whether positions x[i0..i1] fit one mesh at their midpoint (the quality bound). */
static int group_fits(const vc_design *d, const double *x, int i0, int i1)
{
    vc_axi_geom g;
    vc_mesh_slide_opts so;
    vc_error e;
    vc_error_clear(&e);
    double xm = 0.5 * (x[i0] + x[i1]), reach = 0.5 * (x[i1] - x[i0]);
    if (!group_geom(d, xm, reach, &g, &so, &e))
        return 0;
    double lo = so.y_rigid_lo_m - so.y_cut_lo_m, hi = so.y_cut_m - so.y_rigid_m;
    return reach <= ROUND_STRETCH * fmin(lo, hi) * (1.0 + 1e-12);
}

static vc_status group_mesh(const vc_design *d, const vc_axi_geom *g, vc_mesh **m, vc_error *err)
{
    vc_pslg *p = NULL;
    vc_status st = vc_geom_axi_build(g, &p, err);
    if (st != VC_OK)
        return st;
    vc_mesh_opts mo;
    vc_mesh_opts_default(&mo);
    mo.min_angle_bound_deg = d->fem.min_angle_rad * 180 / M_PI;
    mo.size_scale = d->fem.size_scale;
    st = vc_mesh_generate(p, &mo, m, err);
    vc_pslg_free(&p);
    return st;
}

/* Position i of group c on the slid mesh, the magnets' field started from A (updated). */
static vc_status group_step(round_group *c, vc_mesh_slide *sl, vc_fem *f, const vc_fem_bh *bh,
                            int i, double *A, int warm, vc_error *err)
{
    vc_axi_geom g;
    double gz;
    vc_status st = vc_mesh_axi_geom_from_design(c->d, c->x[i], &g, &gz, NULL, err);
    if (st == VC_OK && (st = vc_mesh_slide_move(sl, c->x[i] - c->xm, err)) == VC_OK &&
        (st = vc_fem_mesh_moved(f, err)) == VC_OK)
        st = vc_fem_round_run_on(f, c->d, bh, &g.piece[VC_AXI_COIL], c->design_i, c->current_A,
                                 A, warm, &c->out[i], err);
    c->min_angle_deg = fmin(c->min_angle_deg, vc_mesh_slide_min_angle(sl));
    if (st != VC_OK)
        vc_error_prefix(err, "coil at %.4g mm: ", c->x[i] * 1e3);
    return st;
}

/* The round kind's step (vc_fem_walk.step): the magnets' Newton from the last two
 * positions' fields extrapolated to x[i] (the nodes move smoothly with the
 * displacement), or the last one; their field carried on. */
typedef struct {
    round_group *c;
    vc_mesh_slide *sl;
    vc_fem *f;
    const vc_fem_bh *bh;
} round_kind;

static vc_status round_step(void *kind, int i, int dir, const double *A1, const double *A2,
                            double *next, vc_error *err)
{
    round_kind *k = kind;
    const double *x = k->c->x;
    size_t nn = (size_t)vc_fem_mesh(k->f)->n_nodes;
    double r = A2 ? (x[i] - x[i - dir]) / (x[i - dir] - x[i - 2 * dir]) : 0.0;
    for (size_t q = 0; q < nn; q++)
        next[q] = A2 ? A1[q] + r * (A1[q] - A2[q]) : A1[q];
    return group_step(k->c, k->sl, k->f, k->bh, i, next, 1, err);
}

/* A group's mesh, sliding mesh and engine; its position nearest xm solved from A = 0,
 * then outwards both ways. */
static vc_status group_run(round_group *c, vc_error *err)
{
    vc_axi_geom g;
    vc_mesh_slide_opts so;
    vc_mesh *base = NULL;
    vc_mesh_slide *sl = NULL;
    vc_fem *f = NULL;
    vc_fem_bh *bh = NULL;
    double *A = NULL;
    c->min_angle_deg = 180.0;
    if (!group_geom(c->d, c->xm, c->reach, &g, &so, err))
        return vc_error_set(err, VC_ERR_NUMERIC, NULL, 0, "round stroke: no room for the cut");
    int k0 = c->i0;
    for (int i = c->i0; i < c->i1; i++)
        if (fabs(c->x[i] - c->xm) < fabs(c->x[k0] - c->xm))
            k0 = i;
    vc_status st = group_mesh(c->d, &g, &base, err);
    if (st == VC_OK)
        st = vc_mesh_slide_new(base, &so, &sl, err);
    if (st == VC_OK)
        st = vc_fem_new(vc_mesh_slide_mesh(sl), &f, err);
    if (st == VC_OK && g.far_circle)
        st = vc_fem_set_bc(f, VC_BND_FAR, VC_FEM_BC_OPEN, err);
    if (st == VC_OK)
        st = vc_fem_round_bh_read(c->d, &bh, err);
    size_t nn = st == VC_OK ? (size_t)vc_mesh_slide_mesh(sl)->n_nodes : 0;
    if (st == VC_OK && !(A = calloc(4 * nn, sizeof *A)))
        st = vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    round_kind rk = {c, sl, f, bh};
    vc_fem_walk w = {c->x, c->xm, c->window, sl, f, round_step, &rk};
    if (st == VC_OK && (st = vc_fem_walk_window(&w, k0, c->i1, +1, err)) == VC_OK)
        st = group_step(c, sl, f, bh, k0, A + 3 * nn, 0, err); /* cold */
    if (st == VC_OK)
        st = vc_fem_walk_chain(&w, k0, c->i1, +1, A + 3 * nn, A, err);
    if (st == VC_OK)
        st = vc_fem_walk_chain(&w, k0, c->i0 - 1, -1, A + 3 * nn, A, err);
    if (f)
        vc_fem_solve_counts(f, c->count);
    free(A);
    vc_fem_bh_free(&bh);
    vc_fem_free(&f);
    vc_mesh_slide_free(&sl);
    vc_mesh_free(&base);
    return st;
}

typedef struct {
    round_group *g;
    int n_groups, worker, jobs;
} group_work;

static void *group_worker(void *p)
{
    group_work *w = p;
    for (int k = w->worker; k < w->n_groups; k += w->jobs)
        w->g[k].st = group_run(&w->g[k], &w->g[k].err);
    return NULL;
}

static double round_now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* The groups: greedily the longest run of positions from the first ungrouped one that
 * fits one mesh (group_fits); a group of 2 windows or more runs as two chains on that
 * mesh (each meshes it: the same mesh), so two threads share the work. The chains into
 * g (n entries); their number, -1 when a position fits no mesh. */
static int make_groups(const vc_design *d, const double *x, int n, int window, round_group *g)
{
    int ng = 0;
    for (int i = 0; i < n;) {
        int j = i;
        while (j + 1 < n && group_fits(d, x, i, j + 1))
            j++;
        if (!group_fits(d, x, i, j))
            return -1;
        int m = j + 1 - i, parts = m >= 2 * window ? 2 : 1;
        for (int q = 0; q < parts; q++) {
            g[ng].xm = 0.5 * (x[i] + x[j]);
            g[ng].reach = 0.5 * (x[j] - x[i]);
            g[ng].i0 = i + m * q / parts;
            g[ng++].i1 = i + m * (q + 1) / parts;
        }
        i = j + 1;
    }
    return ng;
}

vc_status vc_fem_round_stroke_solve(const vc_design *d, const double *x_m, int n,
                                    int use_design_current, double current_A,
                                    const vc_fem_stroke_opts *o, vc_fem_round_out *out,
                                    vc_fem_stroke_info *info, vc_error *err)
{
    memset(info, 0, sizeof *info);
    if (n < 1 || o->jobs < 0 || o->window < 1)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "round stroke: %d positions, %d jobs, window %d", n, o->jobs,
                            o->window);
    for (int i = 0; i < n; i++)
        if (!isfinite(x_m[i]) || (i > 0 && !(x_m[i] > x_m[i - 1])))
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                                "round stroke: positions must be finite and increasing");
    double t0 = round_now_s();
    round_group *g = o->remesh ? NULL : calloc((size_t)n, sizeof *g);
    int ng = g ? make_groups(d, x_m, n, o->window, g) : -1;
    if (ng < 1) {
        /* --remesh, or no room for the cuts: every position meshed on its own */
        free(g);
        vc_status st = vc_fem_round_stroke(d, x_m, n, use_design_current, current_A, o->jobs,
                                           out, err);
        info->wall_s = round_now_s() - t0;
        return st;
    }
    for (int k = 0; k < ng; k++) {
        g[k].d = d;
        g[k].x = x_m;
        g[k].design_i = use_design_current;
        g[k].current_A = current_A;
        g[k].window = o->window;
        g[k].out = out;
    }
    int jobs = vc_fem_jobs_auto(o->jobs);
    if (jobs > ng)
        jobs = ng;
    group_work w[64];
    pthread_t th[64];
    int started[64] = {0};
    for (int k = 0; k < jobs; k++)
        w[k] = (group_work){g, ng, k, jobs};
    for (int k = 1; k < jobs; k++)
        started[k] = pthread_create(&th[k], NULL, group_worker, &w[k]) == 0;
    group_worker(&w[0]);
    for (int k = 1; k < jobs; k++) {
        if (started[k])
            pthread_join(th[k], NULL);
        else
            group_worker(&w[k]);
    }
    vc_status st = VC_OK;
    info->sliding = 1;
    info->chains = ng;
    info->min_angle_deg = 180.0;
    for (int k = 0; k < ng; k++) {
        if (st == VC_OK && (st = g[k].st) != VC_OK && err)
            *err = g[k].err;
        info->min_angle_deg = fmin(info->min_angle_deg, g[k].min_angle_deg);
        for (int q = 0; q < VC_FEM_COUNTS; q++)
            info->count[q] += g[k].count[q];
    }
    info->triangles = out[0].triangles;
    free(g);
    info->wall_s = round_now_s() - t0;
    return st;
}
