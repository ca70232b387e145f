/* fem_newton.c - assembly through the scatter map and the Newton-Raphson solve.
 *
 * Weak form (Jin, FEM in Electromagnetics, 3rd ed., eqs. 4.12-4.20, with the
 * magnet term of Binns, Lawrenson & Trowbridge, ch. 4): find A with A = 0 on the
 * Dirichlet nodes such that for every test function v
 *     r(A; v) = int nu(|B|^2) B(A).B(v) dS + b_open(A, v)
 *               - int J v dS - int nu_m Br.B(v) dS = 0,      B(v) = (dv/dy, -dv/dx).
 * Newton (exact Jacobian, FEMM's scheme): element Jacobian
 *     K_ab = area [nu B_a.B_b + 2 nu'(b) (B.B_a)(B.B_b)],
 * SPD because the curve's energy is convex (bh.c). Each step solves
 * K d = -r, then backtracks d until |r| decreases by the Armijo factor
 * (1 - 1e-4 alpha) (Dennis & Schnabel, Numerical Methods for Unconstrained
 * Optimization, 1983, sec. 6.3), at most max_backtrack halvings. The linear
 * solve is a Cholesky factorisation of K, or (VC_FEM_LIN_PCG) conjugate
 * gradients on K preconditioned by the last factorisation, with the forcing
 * term of Eisenstat & Walker's choice 2, eta = 0.9 (res_k / res_k-1)^2 capped at
 * 0.1 and kept above 0.5 rtol / res (SIAM J. Sci. Comput. 17 (1996) 16:
 * superlinear while never over-solving the last step). A CG that has not reached
 * eta after max_cg iterations is abandoned for a new factorisation, and one that
 * needed more than cg_refresh iterations makes the next step refactor (a CG
 * iteration costs about 1/25 of a factorisation at 35k unknowns).
 *
 * Measured on the default design (70k triangles, 35k nodes, 1010 steel, one
 * core): 8 Newton steps from A = 0; a factorisation costs 51 ms, a CG iteration
 * 2 ms, a residual 1.2 ms. Refactoring every step costs 8 factorisations
 * (0.42 s); the PCG policy 3 factorisations and about 45 CG iterations; from
 * a coarse mesh's solution (nested iteration, fem_actuator.c) 4 Newton steps
 * with 1 factorisation and about 20 CG iterations. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fem/fem_int.h"

void vc_fem_solve_opts_default(vc_fem_solve_opts *o)
{
    o->rtol = 1e-10;
    o->max_newton = 40;
    o->max_backtrack = 20;
    o->linear = VC_FEM_LIN_PCG;
    o->max_cg = 40;
    o->cg_refresh = 12;
    /* soft iron in a magnet circuit works around 1.5 T: the secant there is a
     * better first operator (and preconditioner) than the initial permeability
     * (measured: 39 instead of 49 CG iterations on the default design) */
    o->init_B_T = 1.5;
    o->warm_start = 0;
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static double cpu_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Source vector: currents (int J N_a = J area / 3) and magnets
 * (int nu_m Br.B(N_a) = area nu_m (Brx gy_a - Bry gx_a)). */
static void assemble_sources(vc_fem *f)
{
    const vc_mesh *m = f->mesh;
    memset(f->f_src, 0, (size_t)m->n_nodes * sizeof *f->f_src);
    for (int e = 0; e < m->n_tri; e++) {
        const vc_fem_region_props *p = &f->props[m->tri_region[e]];
        const int *t = m->tri + 3 * e;
        double ar = f->area[e];
        double jt = p->J_A_per_m2 * ar / 3.0;
        double brx = 0.0, bry = 0.0;
        if (p->material == VC_FEM_MAT_MAGNET) {
            double num = 1.0 / (VC_FEM_MU0 * p->mu_r);
            brx = num * p->Br_T[0] * ar;
            bry = num * p->Br_T[1] * ar;
        }
        for (int a = 0; a < 3; a++)
            f->f_src[t[a]] += jt + brx * f->gy[3 * e + a] - bry * f->gx[3 * e + a];
    }
    for (int i = 0; i < m->n_nodes; i++)
        if (f->fixed[i])
            f->f_src[i] = 0.0;
}

/* r = K(A) A + K_open A - f (zero on fixed nodes); with want_J the Jacobian's
 * values are written into the CHOLMOD matrix. */
static void assemble(vc_fem *f, const double *A, double *r, int want_J)
{
    const vc_mesh *m = f->mesh;
    int n = m->n_nodes;
    double *v = want_J ? vc_fem_sparse_values(f->sp) : NULL;
    if (v)
        memset(v, 0, (size_t)f->colptr[n] * sizeof *v);
    for (int i = 0; i < n; i++)
        r[i] = -f->f_src[i];
    for (int e = 0; e < m->n_tri; e++) {
        const int *t = m->tri + 3 * e;
        const double *gx = f->gx + 3 * e, *gy = f->gy + 3 * e;
        double B[2];
        vc_fem_elem_B(f, A, e, B);
        double c2;
        double nu = vc_fem_elem_nu(f, e, B[0] * B[0] + B[1] * B[1], &c2);
        double ar = f->area[e];
        double bb[3];
        for (int a = 0; a < 3; a++) {
            bb[a] = B[0] * gy[a] - B[1] * gx[a]; /* B . B(N_a) */
            r[t[a]] += ar * nu * bb[a];
        }
        if (!v)
            continue;
        const int *sc = f->scatter + 9 * e;
        for (int a = 0; a < 3; a++) {
            if (f->fixed[t[a]])
                continue;
            for (int b = a; b < 3; b++) {
                if (f->fixed[t[b]])
                    continue;
                double kab = ar * (nu * (gx[a] * gx[b] + gy[a] * gy[b]) + c2 * bb[a] * bb[b]);
                /* an edge shared by a and b appears once per element: (a, b) and (b, a)
                 * are the same upper entry; the diagonal once */
                v[sc[3 * a + b]] += kab;
            }
        }
    }
    if (f->n_open) {
        size_t no = (size_t)f->n_open;
        for (size_t a = 0; a < no; a++) {
            int na = f->open_node[a];
            const double *row = f->open_K + a * no;
            double acc = 0.0;
            for (size_t b = 0; b < no; b++)
                acc += row[b] * A[f->open_node[b]];
            r[na] += acc;
            if (!v || f->fixed[na])
                continue;
            for (size_t b = 0; b < no; b++) {
                int pos = f->open_pos[a * no + b];
                if (pos >= 0 && !f->fixed[f->open_node[b]])
                    v[pos] += row[b];
            }
        }
    }
    for (int i = 0; i < n; i++) {
        if (!f->fixed[i])
            continue;
        r[i] = 0.0;
        if (v)
            v[f->colptr[i + 1] - 1] = 1.0 / VC_FEM_MU0; /* diagonal: last in its column */
    }
}

vc_status vc_fem_prepare(vc_fem *f, int *analyses, vc_error *err)
{
    int n = f->mesh->n_nodes;
    vc_status st;
    int want_open = f->bc[VC_BND_FAR] == VC_FEM_BC_OPEN;
    if (analyses)
        *analyses = 0;
    if (!f->sp || f->pattern_open != want_open) {
        if ((st = vc_fem_pattern_build(f, err)) != VC_OK)
            return st;
        if (analyses)
            *analyses = 1;
    } else if (f->n_open && f->open_sig != vc_fem_open_sig(f)) {
        int old = f->n_open;
        if ((st = vc_fem_open_build(f, err)) != VC_OK)
            return st;
        if (f->n_open != old)
            return vc_error_set(err, VC_ERR_INTERNAL, NULL, 0, "open boundary changed size");
    }
    if (!f->A)
        f->A = calloc((size_t)n, sizeof *f->A);
    if (!f->f_src)
        f->f_src = malloc((size_t)n * sizeof *f->f_src);
    if (!f->r)
        f->r = malloc((size_t)n * sizeof *f->r);
    if (!f->work)
        f->work = malloc(6 * (size_t)n * sizeof *f->work);
    if (!f->A || !f->f_src || !f->r || !f->work)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory (solve, %d nodes)", n);
    vc_fem_mark_fixed(f);
    assemble_sources(f);
    return VC_OK;
}

vc_status vc_fem_eval(vc_fem *f, const double *A, double *r, int want_J, vc_error *err)
{
    vc_status st = vc_fem_prepare(f, NULL, err);
    if (st == VC_OK)
        assemble(f, A, r, want_J);
    return st;
}

static double norm2(const double *x, int n)
{
    double s = 0.0;
    for (int i = 0; i < n; i++)
        s += x[i] * x[i];
    return sqrt(s);
}

static double dot(const double *x, const double *y, int n)
{
    double s = 0.0;
    for (int i = 0; i < n; i++)
        s += x[i] * y[i];
    return s;
}

/* Preconditioned CG on the matrix in the value array, preconditioner the last
 * factorisation. Returns 1 when |b - K x| <= eta |b| within max_cg, else 0. */
static int pcg(vc_fem *f, const double *b, double *x, double eta, int max_cg, int *iters,
               vc_error *err)
{
    int n = f->mesh->n_nodes;
    double *r = f->work + n, *z = f->work + 2 * n, *p = f->work + 3 * n, *q = f->work + 4 * n;
    double bn = norm2(b, n);
    memset(x, 0, (size_t)n * sizeof *x);
    if (bn == 0.0)
        return 1;
    memcpy(r, b, (size_t)n * sizeof *r);
    if (vc_fem_sparse_solve(f->sp, r, z, err) != VC_OK)
        return 0;
    memcpy(p, z, (size_t)n * sizeof *p);
    double rz = dot(r, z, n);
    for (int it = 1; it <= max_cg; it++) {
        vc_fem_sparse_matvec(f->sp, p, q);
        double pq = dot(p, q, n);
        if (!(pq > 0.0))
            return 0;
        double al = rz / pq;
        for (int i = 0; i < n; i++) {
            x[i] += al * p[i];
            r[i] -= al * q[i];
        }
        (*iters)++;
        if (norm2(r, n) <= eta * bn)
            return 1;
        if (vc_fem_sparse_solve(f->sp, r, z, err) != VC_OK)
            return 0;
        double rz1 = dot(r, z, n);
        double be = rz1 / rz;
        rz = rz1;
        for (int i = 0; i < n; i++)
            p[i] = z[i] + be * p[i];
    }
    return 0;
}

/* Line search on the energy E(A + al d), convex in al: find al with
 * |dE/dal| = |r(A + al d).d| <= 0.25 |r(A).d| (a strong Wolfe condition, Nocedal &
 * Wright, Numerical Optimization, 2nd ed., sec. 3.1) by doubling from al = 1
 * while the slope stays negative, then Illinois regula falsi on the slope.
 * Each trial costs one residual (no Jacobian). Leaves A + al d in Atry.
 * Returns 0 when d is not a descent direction. */
static int line_search(vc_fem *f, const double *A, const double *d, const double *r, double *Atry,
                       double *rtry, int max_eval, double *al_out, int *evals)
{
    int n = f->mesh->n_nodes;
    double g0 = dot(r, d, n);
    if (!(g0 < 0.0))
        return 0;
    double tol = 0.25 * fabs(g0);
    double lo = 0.0, glo = g0, hi = 0.0, ghi = 0.0, al = 1.0, g = 0.0;
    int side = 0;
    for (int it = 0; it < max_eval; it++) {
        for (int i = 0; i < n; i++)
            Atry[i] = A[i] + al * d[i];
        assemble(f, Atry, rtry, 0);
        (*evals)++;
        g = dot(rtry, d, n);
        if (fabs(g) <= tol)
            break;
        if (g < 0.0) {
            lo = al;
            glo = g;
            if (hi == 0.0) { /* not bracketed yet: expand */
                if (al >= 8.0)
                    break;
                al *= 2.0;
                continue;
            }
            if (side == -1)
                ghi *= 0.5;
            side = -1;
        } else {
            hi = al;
            ghi = g;
            if (side == 1)
                glo *= 0.5;
            side = 1;
        }
        al = hi - ghi * (hi - lo) / (ghi - glo);
    }
    if (al != al) /* NaN guard */
        return 0;
    if (fabs(g) > tol && g > 0.0 && lo > 0.0) {
        al = lo; /* keep the last point below the minimum */
        for (int i = 0; i < n; i++)
            Atry[i] = A[i] + al * d[i];
    }
    *al_out = al;
    return 1;
}

/* The state of one Newton solve, shared by its steps. */
typedef struct {
    vc_fem *f;
    const vc_fem_solve_opts *o;
    vc_fem_solve_info *info;
    double *A, *r, *d, *Atry, *rtry;
    int n, last_cg;
    double fn, rn, res, res_prev;
} newton;

/* 1. pattern, sources and the start: A = 0, or the last solution shifted so a
 * pinned node is 0; fixed nodes 0. Returns 1 when there are no sources (A = 0). */
static vc_status newton_start(newton *nw, int *zero, vc_error *err)
{
    vc_fem *f = nw->f;
    const vc_fem_solve_opts *o = nw->o;
    const int n = f->mesh->n_nodes;
    *zero = 0;
    if (!(o->rtol > 0.0) || o->max_newton < 1 || o->max_backtrack < 0 || o->max_cg < 1)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "bad solver options");
    vc_status st = vc_fem_prepare(f, &nw->info->analyses, err);
    if (st != VC_OK)
        return st;
    nw->n = n;
    nw->A = f->A;
    nw->r = f->r;
    nw->d = f->work;
    nw->Atry = f->work + 5 * n;
    double *A = nw->A;
    if (!o->warm_start)
        memset(A, 0, (size_t)n * sizeof *A);
    if (o->warm_start && f->pinned >= 0) {
        /* only the constant is free: shift the guess so the pinned node is 0 */
        double c = A[f->pinned];
        for (int i = 0; i < n; i++)
            A[i] -= c;
    }
    for (int i = 0; i < n; i++)
        if (f->fixed[i])
            A[i] = 0.0;
    nw->fn = norm2(f->f_src, n);
    if (nw->fn == 0.0) {
        memset(A, 0, (size_t)n * sizeof *A);
        nw->info->end = VC_FEM_END_ZERO;
        *zero = 1;
    }
    return VC_OK;
}

/* 2. the Newton direction d = -J^-1 r (r holds -r on entry): inexact PCG on the
 * last factor while it keeps up, else a fresh Cholesky factorisation; the first
 * step from A = 0 may use the curves' secant at init_B_T instead of J. */
static vc_status newton_direction(newton *nw, int k, vc_error *err)
{
    vc_fem *f = nw->f;
    const vc_fem_solve_opts *o = nw->o;
    vc_fem_solve_info *info = nw->info;
    const double ew_gamma = 0.9, eta0 = 0.1, eta_max = 0.1;
    int done = 0;
    if (o->linear == VC_FEM_LIN_PCG && f->have_factor && nw->last_cg <= o->cg_refresh) {
        /* forcing term: Eisenstat-Walker choice 2, never below what the last
         * step needs (0.5 rtol / res) */
        double q = nw->res / nw->res_prev;
        double eta = k > 0 ? ew_gamma * q * q : eta0;
        eta = fmin(eta, eta_max);
        eta = fmax(eta, 0.5 * o->rtol / nw->res);
        eta = fmin(eta, 0.5);
        int before = info->cg_iterations;
        done = pcg(f, nw->r, nw->d, eta, o->max_cg, &info->cg_iterations, err);
        nw->last_cg = info->cg_iterations - before;
    }
    if (!done)
        nw->last_cg = 0;
    if (k == 0 && !o->warm_start && o->init_B_T > 0.0) {
        /* first step from A = 0: the secant operator at init_B_T instead of
         * the initial-permeability Jacobian */
        f->b_override = o->init_B_T * o->init_B_T;
        assemble(f, nw->A, nw->rtry, 1);
        f->b_override = 0.0;
    }
    if (done)
        return VC_OK;
    vc_status st = vc_fem_sparse_factorize(f->sp, err);
    if (st != VC_OK)
        return st;
    f->have_factor = 1;
    info->factorizations++;
    return vc_fem_sparse_solve(f->sp, nw->r, nw->d, err);
}

/* 3. a step length along d: the energy line search, or backtracking on |r| when
 * d is not a descent direction (an inexact step). Leaves A + al d in Atry and
 * its residual in rtry; returns 0 when nothing decreases |r|. */
static int newton_step(newton *nw, double *al_out, double *rt_out)
{
    vc_fem *f = nw->f;
    const vc_fem_solve_opts *o = nw->o;
    const int n = nw->n;
    double al = 1.0, rt = HUGE_VAL;
    int ok = line_search(f, nw->A, nw->d, nw->r, nw->Atry, nw->rtry, o->max_backtrack, &al,
                         &nw->info->evaluations);
    if (ok) {
        assemble(f, nw->Atry, nw->rtry, 1);
        rt = norm2(nw->rtry, n);
    } else {
        for (int bt = 0; bt <= o->max_backtrack; bt++) {
            for (int i = 0; i < n; i++)
                nw->Atry[i] = nw->A[i] + al * nw->d[i];
            assemble(f, nw->Atry, nw->rtry, 1);
            nw->info->evaluations++;
            rt = norm2(nw->rtry, n);
            if (rt <= (1.0 - 1e-4 * al) * nw->rn) {
                ok = 1;
                break;
            }
            al *= 0.5;
        }
    }
    if (!ok && rt < nw->rn)
        ok = 1; /* a decrease, if not Armijo's: accept and carry on */
    *al_out = al;
    *rt_out = rt;
    return ok;
}

static void log_step(const newton *nw, int k, double al, vc_log_fn log, void *user)
{
    if (!log)
        return;
    char msg[200];
    snprintf(msg, sizeof msg,
             "newton step %d: relative residual %.3e (step length %.3g; %d factorisations, "
             "%d CG iterations so far)", k + 1, nw->res, al, nw->info->factorizations,
             nw->info->cg_iterations);
    log(0, msg, user);
}

/* 4. Newton iterations to rtol, capped at max_newton steps. */
static vc_status newton_iterate(newton *nw, vc_log_fn log, void *user, vc_error *err)
{
    vc_fem *f = nw->f;
    const vc_fem_solve_opts *o = nw->o;
    vc_fem_solve_info *info = nw->info;
    const int n = nw->n;
    double *r = nw->r;
    vc_status st = VC_OK;
    assemble(f, nw->A, r, 1);
    nw->rn = norm2(r, n);
    nw->res = nw->res_prev = nw->rn / nw->fn;
    nw->last_cg = 0;
    for (int k = 0;; k++) {
        if (k < 64)
            info->residual_history[k] = nw->res;
        info->residual = nw->res;
        info->newton_iterations = k;
        if (nw->res <= o->rtol) {
            info->end = VC_FEM_END_CONVERGED;
            break;
        }
        if (k >= o->max_newton) {
            info->end = VC_FEM_END_MAX_ITER;
            st = vc_error_set(err, VC_ERR_NUMERIC, NULL, 0,
                              "Newton did not converge in %d steps: relative residual %.3g "
                              "(wanted %.3g)", k, nw->res, o->rtol);
            break;
        }
        for (int i = 0; i < n; i++)
            r[i] = -r[i];
        st = newton_direction(nw, k, err);
        if (st != VC_OK)
            break;
        for (int i = 0; i < n; i++)
            r[i] = -r[i];
        double al, rt;
        if (!newton_step(nw, &al, &rt)) {
            info->end = VC_FEM_END_LINE_SEARCH;
            st = vc_error_set(err, VC_ERR_NUMERIC, NULL, 0,
                              "Newton line search found no decrease at step %d: relative "
                              "residual %.3g (wanted %.3g)", k + 1, nw->res, o->rtol);
            assemble(f, nw->A, r, 1);
            break;
        }
        memcpy(nw->A, nw->Atry, (size_t)n * sizeof *nw->A);
        memcpy(r, nw->rtry, (size_t)n * sizeof *r);
        nw->rn = rt;
        nw->res_prev = nw->res;
        nw->res = nw->rn / nw->fn;
        log_step(nw, k, al, log, user);
    }
    return st;
}

vc_status vc_fem_solve(vc_fem *f, const vc_fem_solve_opts *o, vc_fem_solve_info *info,
                       vc_log_fn log, void *user, vc_error *err)
{
    vc_fem_solve_opts od;
    vc_fem_solve_info loc;
    if (!o) {
        vc_fem_solve_opts_default(&od);
        o = &od;
    }
    if (!info)
        info = &loc;
    memset(info, 0, sizeof *info);
    double t0 = now_s(), c0 = cpu_s();
    newton nw;
    memset(&nw, 0, sizeof nw);
    nw.f = f;
    nw.o = o;
    nw.info = info;
    int zero = 0;
    vc_status st = newton_start(&nw, &zero, err);
    if (st != VC_OK)
        return st;
    if (!zero) {
        /* residual of the line search's trial points */
        nw.rtry = malloc((size_t)nw.n * sizeof *nw.rtry);
        if (!nw.rtry)
            return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory (solve)");
        st = newton_iterate(&nw, log, user, err);
        free(nw.rtry);
    }
    info->solve_s = now_s() - t0;
    info->solve_cpu_s = cpu_s() - c0;
    f->count[VC_FEM_COUNT_NEWTON] += info->newton_iterations;
    f->count[VC_FEM_COUNT_FACTOR] += info->factorizations;
    f->count[VC_FEM_COUNT_CG] += info->cg_iterations;
    f->count[VC_FEM_COUNT_ANALYSE] += info->analyses;
    return st;
}

void vc_fem_solve_counts(const vc_fem *f, long count[VC_FEM_COUNTS])
{
    memcpy(count, f->count, sizeof f->count);
}

vc_status vc_fem_jacobian_solve(vc_fem *f, const double *A_op, double *x, int warm, double rtol,
                                int max_cg, vc_error *err)
{
    int n = f->mesh->n_nodes;
    double *r = malloc(2 * (size_t)n * sizeof *r), *dx = r ? r + n : NULL;
    if (!r)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory (linear step)");
    vc_status st = vc_fem_eval(f, A_op, r, 1, err);
    int iters = 0, done = 0;
    if (st == VC_OK && f->have_factor) {
        /* the kept factorisation (the converged Newton's, at most one step from A_op) as
         * CG's preconditioner: a few iterations instead of a factorisation; from x when
         * warm, on the residual f - J x of that guess */
        double fn = norm2(f->f_src, n);
        if (warm) {
            for (int i = 0; i < n; i++)
                x[i] = f->fixed[i] ? 0.0 : x[i];
            vc_fem_sparse_matvec(f->sp, x, r);
            for (int i = 0; i < n; i++)
                r[i] = f->f_src[i] - r[i];
        } else {
            memcpy(r, f->f_src, (size_t)n * sizeof *r);
            memset(x, 0, (size_t)n * sizeof *x);
        }
        double rn = norm2(r, n);
        done = rn <= rtol * fn || pcg(f, r, dx, rtol * fn / rn, max_cg, &iters, err);
        if (done && rn > rtol * fn)
            for (int i = 0; i < n; i++)
                x[i] += dx[i];
    }
    free(r);
    f->count[VC_FEM_COUNT_CG] += iters;
    if (st != VC_OK || done)
        return st;
    if ((st = vc_fem_sparse_factorize(f->sp, err)) != VC_OK)
        return st;
    f->have_factor = 1;
    f->count[VC_FEM_COUNT_FACTOR]++;
    return vc_fem_sparse_solve(f->sp, f->f_src, x, err);
}
