/* fem_stroke.c - a stroke sweep at the cost of a few solves (docs/fem.md "Stroke
 * sweeps"), and independent solves on threads (vc_fem_actuator_solve_many).
 *
 * Method. One mesh for the whole sweep: generated at rest with a cut at mid-clearance
 * and a gap strip tall enough for the stroke (vc_mesh_geom.gap_half_height_m,
 * cut_half_height_m), cut open and slid per position (mesh/mesh_slide.c: the coil's
 * column translates, the air above and below it stretches, a thin band along the cut
 * is zipped again). The nodes and, outside the band, the triangles never change, so
 * per chain of positions
 *  - one sparsity pattern (the mesh's plus every band pair of a window of positions)
 *    and one CHOLMOD analysis serve the window;
 *  - Newton starts from the extrapolation of the last two positions' fields on the same
 *    nodes, and its linear solves are conjugate gradients preconditioned by the last
 *    factorisation, whichever position it came from; the sweep's refactor criterion
 *    (sweep_geom) makes the next step factorise when a CG needed more than 2
 *    iterations or missed its forcing term within 15;
 *  - the figures no caller of the sweep prints are left out (vc_fem_actuator_in.skip).
 * One cold solve (the seed, at the position nearest rest; from a coarse mesh above 20k
 * triangles) starts every chain. Positions are split into a fixed number of chains
 * (contiguous blocks, each walked outwards from its position nearest rest); the chains
 * run on `jobs` threads. A chain's arithmetic does not depend on the thread it runs on
 * or on the other chains, so the results are the same bits for any number of jobs.
 * Without the sliding mesh (a row of keys, the quarter model, a stroke whose cut would
 * reach beyond half the outer radius) or with opts.remesh, every position is meshed
 * and solved cold (the previous method). */
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fem/fem_int.h"

void vc_fem_stroke_opts_default(vc_fem_stroke_opts *o)
{
    memset(o, 0, sizeof *o);
    o->jobs = 1;
    o->chains = 2;
    o->remesh = 0;
    o->window = 4;
}

typedef struct {
    const vc_fem_actuator_in *in; /* the sweep's inputs, geometry at rest with the cut */
    const vc_mesh *base;
    const vc_mesh_slide_opts *so;
    const double *x;
    int i0, i1;                   /* the block [i0, i1) */
    vc_fem_actuator_out *out;
    const double *seed;           /* the field at x_seed on the same nodes */
    int window;                   /* positions per pattern (and analysis) */
    double x_seed;
    vc_status st;
    vc_error err;
    double min_angle_deg;
    long count[VC_FEM_COUNTS];    /* the chain's engine's, at its end */
} chain;

/* A cold first position: the engine's initial guess from a coarse mesh's solution
 * (nested iteration, as vc_fem_actuator_solve) above 20k triangles. */
static vc_status cold_start(const vc_fem_actuator_in *in, vc_fem_actuator *act, double x,
                            vc_error *err)
{
    if (!in->nested || vc_fem_actuator_mesh(act)->n_tri <= 20000)
        return VC_OK;
    vc_fem_actuator_in cin = *in;
    cin.geom.position = x;
    cin.geom.gap_half_height_m = cin.geom.cut_half_height_m = 0.0;
    cin.mesh.size_scale = 4.0 * (in->mesh.size_scale > 0 ? in->mesh.size_scale : 1.0);
    cin.nested = 0;
    cin.skip = VC_FEM_SKIP_IRON | VC_FEM_SKIP_L | VC_FEM_SKIP_STRESS | VC_FEM_SKIP_INCREMENTAL |
               VC_FEM_SKIP_LINKAGE;
    vc_fem_actuator_out cout;
    vc_fem_actuator *coarse = NULL;
    vc_status st = vc_fem_actuator_solve(&cin, &cout, &coarse, NULL, NULL, err);
    if (st == VC_OK)
        st = vc_fem_interpolate_from(vc_fem_actuator_engine(act), vc_fem_actuator_engine(coarse),
                                     err);
    vc_fem_actuator_free(&coarse);
    return st;
}

/* dA/dy at the nodes (area-weighted over their elements; Bx = dA/dy, Jin 4.2) on the
 * engine's current mesh, and the nodes' heights there. */
static void node_dAdy(vc_fem *f, double *g, double *w, double *y0)
{
    const vc_mesh *m = f->mesh;
    memset(g, 0, (size_t)m->n_nodes * sizeof *g);
    memset(w, 0, (size_t)m->n_nodes * sizeof *w);
    for (int e = 0; e < m->n_tri; e++) {
        double B[2];
        vc_fem_elem_B(f, f->A, e, B);
        for (int a = 0; a < 3; a++) {
            g[m->tri[3 * e + a]] += f->area[e] * B[0];
            w[m->tri[3 * e + a]] += f->area[e];
        }
    }
    for (int i = 0; i < m->n_nodes; i++) {
        g[i] = w[i] > 0 ? g[i] / w[i] : 0.0;
        y0[i] = m->xy[2 * i + 1];
    }
}

/* One position of a chain: slide the mesh there and solve from a prediction of its
 * field on the same nodes: with two solved positions before it (A1 at x1, A2 at x2)
 * their linear extrapolation (the nodes move smoothly with the displacement and,
 * outside the band, keep their triangles, so A at a node is a smooth function of it);
 * with one, that field moved to the nodes' new heights to first order,
 * A(y + dy) = A + dy dA/dy (the field stays where it is while the column's nodes
 * move through it). buf holds 3 n_nodes scratch values. */
static vc_status chain_step(chain *c, vc_mesh_slide *sl, vc_fem_actuator *act, int i,
                            const double *A1, const double *A2, double x1, double x2,
                            double *buf, vc_error *err)
{
    vc_fem *f = vc_fem_actuator_engine(act);
    const vc_mesh *m = vc_fem_actuator_mesh(act);
    size_t nn = (size_t)m->n_nodes;
    double *g = buf, *y0 = buf + nn, *pred = buf + 2 * nn;
    if (A1 && !A2)
        node_dAdy(f, g, pred, y0);
    vc_status st = vc_mesh_slide_move(sl, c->x[i], err);
    if (st == VC_OK)
        st = vc_fem_mesh_moved(f, err);
    if (st == VC_OK && A1) {
        double r = A2 ? (c->x[i] - x1) / (x1 - x2) : 0.0;
        for (size_t k = 0; k < nn; k++)
            pred[k] = A2 ? A1[k] + r * (A1[k] - A2[k]) : A1[k] + (m->xy[2 * k + 1] - y0[k]) * g[k];
        st = vc_fem_set_potential(f, pred, err);
    }
    if (st == VC_OK)
        st = vc_fem_actuator_run_at(act, c->in, c->x[i], &c->out[i], err);
    c->min_angle_deg = fmin(c->min_angle_deg, vc_mesh_slide_min_angle(sl));
    if (st != VC_OK)
        vc_error_prefix(err, "coil at %.4g mm: ", c->x[i] * 1e3);
    return st;
}

vc_status vc_fem_walk_window(const vc_fem_walk *w, int i, int i_end, int dir, vc_error *err)
{
    double dy[64];
    int m = 0, *pairs = NULL, np = 0;
    for (int j = i; j != i_end && m < w->window && m < 64; j += dir)
        dy[m++] = w->x[j] - w->x_ref;
    vc_status st = vc_mesh_slide_pairs(w->sl, dy, m, &pairs, &np, err);
    if (st == VC_OK)
        st = vc_fem_set_extra_pairs(w->f, pairs, np, err);
    free(pairs);
    return st;
}

vc_status vc_fem_walk_chain(const vc_fem_walk *w, int k0, int i_end, int dir, const double *A0,
                            double *buf, vc_error *err)
{
    size_t nn = (size_t)vc_fem_mesh(w->f)->n_nodes;
    double *A1 = buf, *A2 = buf + nn, *next = buf + 2 * nn;
    memcpy(A1, A0, nn * sizeof *A1);
    vc_status st = VC_OK;
    for (int i = k0 + dir, n = 0; i != i_end && st == VC_OK; i += dir, n++) {
        if (n % w->window == 0) /* a new window: its positions' band pairs, one analysis */
            st = vc_fem_walk_window(w, i, i_end, dir, err);
        if (st == VC_OK)
            st = w->step(w->kind, i, dir, A1, n > 0 ? A2 : NULL, next, err);
        if (st == VC_OK) {
            memcpy(A2, A1, nn * sizeof *A2);
            memcpy(A1, next, nn * sizeof *A1);
        }
    }
    return st;
}

/* The planar kind's step (vc_fem_walk.step): chain_step from the last two positions,
 * the coupled field carried on. */
typedef struct {
    chain *c;
    vc_mesh_slide *sl;
    vc_fem_actuator *act;
    double *buf; /* 3 n_nodes scratch for chain_step */
} planar_kind;

static vc_status planar_step(void *kind, int i, int dir, const double *A1, const double *A2,
                             double *next, vc_error *err)
{
    planar_kind *p = kind;
    chain *c = p->c;
    vc_status st = chain_step(c, p->sl, p->act, i, A1, A2, c->x[i - dir],
                              A2 ? c->x[i - 2 * dir] : 0.0, p->buf, err);
    if (st == VC_OK)
        memcpy(next, vc_fem_potential(vc_fem_actuator_engine(p->act)),
               (size_t)vc_fem_actuator_mesh(p->act)->n_nodes * sizeof *next);
    return st;
}

/* A sliding mesh of the base, an actuator on it, and the engine's pattern widened by
 * the band's pairs at the n positions x. */
static vc_status slide_setup(const vc_fem_actuator_in *in, const vc_mesh *base,
                             const vc_mesh_slide_opts *so, const double *x, int n,
                             vc_mesh_slide **sl, vc_fem_actuator **act, vc_error *err)
{
    int *pairs = NULL, np = 0;
    vc_status st = vc_mesh_slide_new(base, so, sl, err);
    if (st == VC_OK)
        st = vc_mesh_slide_pairs(*sl, x, n, &pairs, &np, err);
    if (st == VC_OK)
        st = vc_fem_actuator_on_mesh(in, vc_mesh_slide_mesh(*sl), act, err);
    if (st == VC_OK)
        st = vc_fem_set_extra_pairs(vc_fem_actuator_engine(*act), pairs, np, err);
    free(pairs);
    return st;
}

/* The seed: one cold solve at x on the sliding mesh (every chain starts from it, so
 * the sweep pays one cold start); its field into *A (malloc'd, n_nodes). */
static vc_status seed_solve(const vc_fem_actuator_in *in, const vc_mesh *base,
                            const vc_mesh_slide_opts *so, double x, double **A, vc_error *err)
{
    vc_mesh_slide *sl = NULL;
    vc_fem_actuator *act = NULL;
    vc_fem_actuator_out out;
    *A = NULL;
    vc_status st = slide_setup(in, base, so, &x, 1, &sl, &act, err);
    if (st == VC_OK && (st = vc_mesh_slide_move(sl, x, err)) == VC_OK &&
        (st = vc_fem_mesh_moved(vc_fem_actuator_engine(act), err)) == VC_OK &&
        (st = cold_start(in, act, x, err)) == VC_OK)
        st = vc_fem_actuator_run_at(act, in, x, &out, err);
    size_t nn = st == VC_OK ? (size_t)vc_fem_actuator_mesh(act)->n_nodes : 0;
    if (st == VC_OK && !(*A = malloc(nn * sizeof **A)))
        st = vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    if (st == VC_OK)
        memcpy(*A, vc_fem_potential(vc_fem_actuator_engine(act)), nn * sizeof **A);
    if (st != VC_OK)
        vc_error_prefix(err, "coil at %.4g mm (the sweep's first solve): ", x * 1e3);
    vc_fem_actuator_free(&act);
    vc_mesh_slide_free(&sl);
    return st;
}

/* A chain's sliding mesh, actuator and pattern, its start, then both directions. */
static vc_status chain_run(chain *c, vc_error *err)
{
    vc_mesh_slide *sl = NULL;
    vc_fem_actuator *act = NULL;
    int k0 = c->i0, n = c->i1 - c->i0;
    double *A = NULL;
    c->min_angle_deg = 180.0;
    for (int i = c->i0; i < c->i1; i++) /* start nearest rest: the least stretched mesh */
        if (fabs(c->x[i]) < fabs(c->x[k0]))
            k0 = i;
    vc_status st = slide_setup(c->in, c->base, c->so, c->x + c->i0, n, &sl, &act, err);
    size_t nn = st == VC_OK ? (size_t)vc_fem_actuator_mesh(act)->n_nodes : 0;
    if (st == VC_OK && !(A = malloc(7 * nn * sizeof *A)))
        st = vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    /* the start: the seed's field, where the seed was solved, carried to k0 */
    if (st == VC_OK && (st = vc_mesh_slide_move(sl, c->x_seed, err)) == VC_OK &&
        (st = vc_fem_mesh_moved(vc_fem_actuator_engine(act), err)) == VC_OK)
        st = vc_fem_set_potential(vc_fem_actuator_engine(act), c->seed, err);
    /* A: k0's field, the walk's 3 n_nodes, chain_step's 3 */
    planar_kind pk = {c, sl, act, A ? A + 4 * nn : NULL};
    vc_fem_walk w = {c->x, 0.0, c->window, sl, act ? vc_fem_actuator_engine(act) : NULL,
                     planar_step, &pk};
    if (st == VC_OK)
        st = chain_step(c, sl, act, k0, c->seed, NULL, c->x_seed, 0.0, pk.buf, err);
    if (st == VC_OK)
        memcpy(A, vc_fem_potential(vc_fem_actuator_engine(act)), nn * sizeof *A);
    if (st == VC_OK)
        st = vc_fem_walk_chain(&w, k0, c->i1, +1, A, A + nn, err);
    if (st == VC_OK) /* back to the start, then the other way */
        st = vc_fem_walk_chain(&w, k0, c->i0 - 1, -1, A, A + nn, err);
    free(A);
    if (act)
        vc_fem_solve_counts(vc_fem_actuator_engine(act), c->count);
    vc_fem_actuator_free(&act);
    vc_mesh_slide_free(&sl);
    return st;
}

typedef struct {
    chain *c;
    int n_chains, worker, jobs;
} worker_arg;

static void *worker(void *p)
{
    worker_arg *w = p;
    for (int k = w->worker; k < w->n_chains; k += w->jobs)
        w->c[k].st = chain_run(&w->c[k], &w->c[k].err);
    return NULL;
}

/* Run the chains on up to jobs threads (the calling one included). */
static void run_chains(chain *c, int n_chains, int jobs)
{
    if (jobs > n_chains)
        jobs = n_chains;
    worker_arg w[64];
    pthread_t th[64];
    int started[64] = {0};
    if (jobs > 64)
        jobs = 64;
    for (int k = 0; k < jobs; k++)
        w[k] = (worker_arg){c, n_chains, k, jobs};
    for (int k = 1; k < jobs; k++)
        started[k] = pthread_create(&th[k], NULL, worker, &w[k]) == 0;
    /* a thread that could not start: its chains run here, after the own ones */
    worker(&w[0]);
    for (int k = 1; k < jobs; k++) {
        if (started[k])
            pthread_join(th[k], NULL);
        else
            worker(&w[k]);
    }
}

/* The previous method: every position meshed and solved on its own, cold. */
static vc_status remesh_all(const vc_fem_actuator_in *in, const double *x, int n,
                            vc_fem_actuator_out *out, vc_error *err)
{
    for (int i = 0; i < n; i++) {
        vc_fem_actuator_in p = *in;
        p.geom.position = x[i];
        vc_status st = vc_fem_actuator_solve(&p, &out[i], NULL, NULL, NULL, err);
        if (st != VC_OK) {
            vc_error_prefix(err, "coil at %.4g mm: ", x[i] * 1e3);
            return st;
        }
    }
    return VC_OK;
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* The sweep's geometry at rest: the strip and the cut tall enough for the stroke (the
 * air above the coil's column stretches at most by S / (3 S), so its triangles keep
 * their shape within a factor 1.5). */
static void sweep_geom(const vc_fem_actuator_in *in, double S, vc_fem_actuator_in *g,
                       vc_mesh_slide_opts *so)
{
    *g = *in;
    g->geom.position = 0.0;
    /* the refactor criterion of a sweep: the first Newton step at a new position runs
     * CG on the last position's factorisation; a CG that needs more than 2 iterations
     * (or misses its forcing term in 15) has the next step factorise afresh. At 8k
     * nodes a factorisation costs about 14 CG iterations on it, and a fresh one meets
     * the later steps' tight forcing terms in 1-3 (measured: 1.5 s against 2.2 s of CPU
     * for the solver's default 12 / 40 on grand_key's 41 positions) */
    g->solve.cg_refresh = 2;
    g->solve.max_cg = 15;
    double h = g->geom.h_gap * (in->mesh.size_scale > 0 ? in->mesh.size_scale : 1.0);
    double yc1 = 0.5 * g->geom.coil_window + g->geom.coil_height;
    S = fmax(S, 2.0 * h);
    memset(so, 0, sizeof *so); /* span 0: the cut symmetric about y = 0 */
    so->x_cut_m = vc_mesh_cut_x(&g->geom);
    so->y_rigid_m = yc1;
    so->y_cut_m = yc1 + 3.0 * S;
    so->n_cut = g->geom.symmetry == VC_SYM_FULL ? 2 : 1;
    g->geom.cut_half_height_m = so->y_cut_m;
    /* the fine strip as the re-meshed sweep's at its ends (the bundles' reach over the
     * stroke); the cut runs on into the graded air, where the column stretches */
    g->geom.gap_half_height_m = yc1 + S;
}

vc_status vc_fem_stroke_solve(const vc_fem_actuator_in *in, const double *x_m, int n,
                              const vc_fem_stroke_opts *o, vc_fem_actuator_out *out,
                              vc_fem_stroke_info *info, vc_error *err)
{
    memset(info, 0, sizeof *info);
    if (n < 1 || o->jobs < 0 || o->chains < 1 || o->window < 1)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "stroke: %d positions, %d jobs, %d "
                            "chains (positions and chains >= 1, jobs >= 0)", n, o->jobs, o->chains);
    double S = 0.0;
    for (int i = 0; i < n; i++) {
        if (!isfinite(x_m[i]) || (i > 0 && !(x_m[i] > x_m[i - 1])))
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                                "stroke: positions must be finite and increasing");
        S = fmax(S, fabs(x_m[i]));
    }
    double t0 = now_s();
    if (o->remesh || in->geom.n_keys > 1 || in->geom.symmetry == VC_SYM_QUARTER) {
        info->sliding = 0;
        vc_status st = remesh_all(in, x_m, n, out, err);
        info->wall_s = now_s() - t0;
        return st;
    }
    vc_fem_actuator_in g;
    vc_mesh_slide_opts so;
    sweep_geom(in, S, &g, &so);
    vc_mesh *base = NULL;
    vc_status st = vc_mesh_build(&g.geom, &g.mesh, &base, err);
    if (st == VC_ERR_INPUT) {
        /* a stroke too long for the cut (its ends beyond half the outer radius): the
         * previous method, every position meshed on its own */
        st = remesh_all(in, x_m, n, out, err);
        info->wall_s = now_s() - t0;
        return st;
    }
    if (st != VC_OK)
        return st;
    info->sliding = 1;
    info->mesh_s = base->mesh_s;
    int nc = o->chains < n ? o->chains : n;
    chain *c = calloc((size_t)nc, sizeof *c);
    if (!c) {
        vc_mesh_free(&base);
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    }
    int is = 0;
    for (int i = 1; i < n; i++)
        if (fabs(x_m[i]) < fabs(x_m[is]))
            is = i;
    double *seed = NULL;
    st = seed_solve(&g, base, &so, x_m[is], &seed, err);
    for (int k = 0; k < nc && st == VC_OK; k++)
        c[k] = (chain){&g, base, &so, x_m, (int)((long)n * k / nc), (int)((long)n * (k + 1) / nc),
                       out, seed, o->window, x_m[is], VC_OK, {0}, 180.0, {0}};
    if (st == VC_OK)
        run_chains(c, nc, vc_fem_jobs_auto(o->jobs));
    info->min_angle_deg = 180.0;
    for (int k = 0; k < nc && st == VC_OK; k++) { /* the first failing chain's error */
        st = c[k].st;
        if (st != VC_OK && err)
            *err = c[k].err;
        info->min_angle_deg = fmin(info->min_angle_deg, c[k].min_angle_deg);
        for (int q = 0; q < VC_FEM_COUNTS; q++)
            info->count[q] += c[k].count[q];
    }
    info->chains = nc;
    info->triangles = base->n_tri;
    free(seed);
    free(c);
    vc_mesh_free(&base);
    info->wall_s = now_s() - t0;
    return st;
}

/* ------------------------------------------- independent solves on threads */

typedef struct {
    const vc_fem_actuator_in *in;
    vc_fem_actuator_out *out;
    vc_status *st;
    vc_error *err;
    int n, worker, jobs;
} many_work;

static void *many_worker(void *p)
{
    many_work *w = p;
    for (int i = w->worker; i < w->n; i += w->jobs)
        w->st[i] = vc_fem_actuator_solve(&w->in[i], &w->out[i], NULL, NULL, NULL, &w->err[i]);
    return NULL;
}

vc_status vc_fem_actuator_solve_many(const vc_fem_actuator_in *in, int n, int jobs,
                                     vc_fem_actuator_out *out, int *failed, vc_error *err)
{
    *failed = -1;
    if (n < 1 || jobs < 0)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "fem: %d solves on %d jobs", n, jobs);
    jobs = vc_fem_jobs_auto(jobs);
    if (jobs > n)
        jobs = n;
    vc_status *st = calloc((size_t)n, sizeof *st), res = VC_OK;
    vc_error *e = calloc((size_t)n, sizeof *e);
    many_work *w = calloc((size_t)jobs, sizeof *w);
    pthread_t *th = calloc((size_t)jobs, sizeof *th);
    int *started = calloc((size_t)jobs, sizeof *started);
    if (!st || !e || !w || !th || !started) {
        res = vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
        goto done;
    }
    for (int k = 0; k < jobs; k++)
        w[k] = (many_work){in, out, st, e, n, k, jobs};
    for (int k = 1; k < jobs; k++)
        started[k] = pthread_create(&th[k], NULL, many_worker, &w[k]) == 0;
    many_worker(&w[0]);
    for (int k = 1; k < jobs; k++) {
        if (started[k])
            pthread_join(th[k], NULL);
        else
            many_worker(&w[k]);
    }
    for (int i = 0; i < n && res == VC_OK; i++)
        if ((res = st[i]) != VC_OK) {
            *failed = i;
            if (err)
                *err = e[i];
        }
done:
    free(st);
    free(e);
    free(w);
    free(th);
    free(started);
    return res;
}

