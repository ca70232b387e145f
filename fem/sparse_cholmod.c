/* sparse_cholmod.c - the one adapter to CHOLMOD: fixed SPD pattern, analyse once,
 * factorise per Newton step, solve with reused workspace.
 *
 * The matrix is a CHOLMOD sparse with stype = 1 (upper triangle stored, the
 * lower implied), packed and sorted, whose pattern the caller gives once; its
 * value array is handed out for direct writes through the caller's scatter map.
 * Ordering: AMD (about 25 ms at 35k unknowns, against 170 ms for nested
 * dissection, docs/architecture.md "FEM"); simplicial LDL' (faster than
 * supernodal with the reference BLAS installed here). */
#include <stdlib.h>
#include <string.h>
#include <suitesparse/cholmod.h>
#include <time.h>

#include "fem/fem_int.h"

struct vc_fem_sparse {
    cholmod_common c;
    cholmod_sparse *A;
    cholmod_factor *L;
    cholmod_dense *b, *x, *Y, *E; /* solve workspace */
    int n;
    int factorized;
    double analyse_s;
};

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

vc_status vc_fem_sparse_new(int n, const int *colptr, const int *rowind, vc_fem_sparse **out,
                            vc_error *err)
{
    *out = NULL;
    vc_fem_sparse *s = calloc(1, sizeof *s);
    if (!s)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory (sparse matrix)");
    cholmod_start(&s->c);
    s->c.print = 0;
    s->c.error_handler = NULL;
    s->c.nmethods = 1;
    s->c.method[0].ordering = CHOLMOD_AMD;
    s->c.postorder = 1;
    s->c.supernodal = CHOLMOD_SIMPLICIAL;
    s->n = n;
    size_t nnz = (size_t)colptr[n];
    s->A = cholmod_allocate_sparse((size_t)n, (size_t)n, nnz, 1, 1, 1, CHOLMOD_REAL, &s->c);
    s->b = cholmod_zeros((size_t)n, 1, CHOLMOD_REAL, &s->c);
    if (!s->A || !s->b) {
        vc_fem_sparse_free(&s);
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory (CHOLMOD, n = %d)", n);
    }
    memcpy(s->A->p, colptr, (size_t)(n + 1) * sizeof(int));
    memcpy(s->A->i, rowind, nnz * sizeof(int));
    memset(s->A->x, 0, nnz * sizeof(double));
    double t0 = now_s();
    s->L = cholmod_analyze(s->A, &s->c);
    s->analyse_s = now_s() - t0;
    if (!s->L || s->c.status < CHOLMOD_OK) {
        int stc = s->c.status;
        vc_fem_sparse_free(&s);
        return vc_error_set(err, VC_ERR_INTERNAL, NULL, 0,
                            "CHOLMOD analysis failed (status %d, n = %d)", stc, n);
    }
    *out = s;
    return VC_OK;
}

void vc_fem_sparse_free(vc_fem_sparse **sp)
{
    if (!sp || !*sp)
        return;
    vc_fem_sparse *s = *sp;
    cholmod_free_factor(&s->L, &s->c);
    cholmod_free_sparse(&s->A, &s->c);
    cholmod_free_dense(&s->b, &s->c);
    cholmod_free_dense(&s->x, &s->c);
    cholmod_free_dense(&s->Y, &s->c);
    cholmod_free_dense(&s->E, &s->c);
    cholmod_finish(&s->c);
    free(s);
    *sp = NULL;
}

double *vc_fem_sparse_values(vc_fem_sparse *s)
{
    return (double *)s->A->x;
}

double vc_fem_sparse_analyse_s(const vc_fem_sparse *s)
{
    return s->analyse_s;
}

vc_status vc_fem_sparse_factorize(vc_fem_sparse *s, vc_error *err)
{
    s->factorized = 0;
    if (!cholmod_factorize(s->A, s->L, &s->c) || s->c.status < CHOLMOD_OK)
        return vc_error_set(err, VC_ERR_INTERNAL, NULL, 0, "CHOLMOD factorisation failed (status %d)",
                            s->c.status);
    if (s->c.status == CHOLMOD_NOT_POSDEF)
        return vc_error_set(err, VC_ERR_NUMERIC, NULL, 0,
                            "the system matrix is not positive definite (pivot %d of %d): "
                            "a floating potential or a non-monotone material",
                            (int)s->L->minor, s->n);
    s->factorized = 1;
    return VC_OK;
}

vc_status vc_fem_sparse_solve(vc_fem_sparse *s, const double *b, double *x, vc_error *err)
{
    if (!s->factorized)
        return vc_error_set(err, VC_ERR_INTERNAL, NULL, 0, "solve before a factorisation");
    memcpy(s->b->x, b, (size_t)s->n * sizeof(double));
    if (!cholmod_solve2(CHOLMOD_A, s->L, s->b, NULL, &s->x, NULL, &s->Y, &s->E, &s->c) ||
        s->c.status < CHOLMOD_OK)
        return vc_error_set(err, VC_ERR_INTERNAL, NULL, 0, "CHOLMOD solve failed (status %d)",
                            s->c.status);
    memcpy(x, s->x->x, (size_t)s->n * sizeof(double));
    return VC_OK;
}

void vc_fem_sparse_matvec(const vc_fem_sparse *s, const double *x, double *y)
{
    const int *p = s->A->p, *ri = s->A->i;
    const double *v = s->A->x;
    int n = s->n;
    memset(y, 0, (size_t)n * sizeof *y);
    for (int j = 0; j < n; j++) {
        double xj = x[j], acc = 0.0;
        for (int k = p[j]; k < p[j + 1]; k++) {
            int i = ri[k];
            if (i == j) {
                acc += v[k] * xj;
            } else {
                y[i] += v[k] * xj; /* upper entry (i, j) */
                acc += v[k] * x[i]; /* its mirror (j, i) */
            }
        }
        y[j] += acc;
    }
}
