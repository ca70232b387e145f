/* fem_axi_stroke.c - a round design's stroke sweep with its positions on threads
 * (docs/round.md "Bl(x), Le(x)"; docs/fem.md "Stroke sweeps").
 *
 * Each position is vc_fem_round_solve's own: meshed and solved from rest with every
 * figure the round sweep prints (Bl, Le, the force by Lorentz and by Maxwell stress).
 * The positions are independent, so worker w takes positions w, w + jobs, ...: the
 * results are the same bits for any number of jobs, and the first failing position
 * (lowest index) reports. The sliding mesh of the planar sweep (mesh/mesh_slide.c) is
 * not used here yet. */
#include <pthread.h>
#include <stdlib.h>
#include <string.h>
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
