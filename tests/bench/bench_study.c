/* bench_study.c - the study's rate on threads (docs/study.md): the same 100-point
 * tolerance study (Br and the clearance varying, so every point re-meshes) with
 * --jobs 1 and --jobs 2, wall and CPU time each, and the speed-up (the issue asks
 * >= 1.7x on two cores; read it with the load average printed: on a machine whose
 * cores are taken there is nothing to gain); the files must be the same bytes. Then Br
 * and mu_rec alone (material changes: every point on the nominal mesh) with --jobs 1.
 * One FEM solve per point. Run from the source tree (make bench). */
#define _DEFAULT_SOURCE
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include <gsl/gsl_errno.h>

#include "app/app.h"

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

enum { NP = 100 };

static double g_cpu; /* process CPU seconds of the last run */

static int run(vc_design_file *df, int jobs, int reuse, const char *dir, double *wall, int *solves)
{
    vc_study_opts o;
    vc_study_opts_default(&o);
    vc_error err;
    vc_error_clear(&err);
    const char *v[] = {"magnet.br=normal(1.3 T, 0.0065 T)",
                       reuse ? "magnet.mu_rec=normal(1.05, 0.0067)" : "coil.clearance=normal(1 mm, 0.033 mm)"};
    for (int k = 0; k < 2; k++)
        if (vc_study_parse_var(v[k], 0, &o.var[o.n_vars++], &err) != VC_OK)
            return 1;
    o.samples = NP;
    o.jobs = jobs;
    o.out = dir;
    vc_study_result r;
    double t0 = now_s();
    clock_t c0 = clock();
    vc_status st = vc_study_run(df, &o, &r, &err);
    *wall = now_s() - t0;
    g_cpu = (double)(clock() - c0) / CLOCKS_PER_SEC;
    *solves = r.solves;
    vc_study_free(&r);
    if (st != VC_OK)
        fprintf(stderr, "bench_study: %s\n", err.msg);
    return st != VC_OK;
}

int main(void)
{
    gsl_set_error_handler_off();
    vc_design_file *df = NULL;
    vc_error err;
    vc_error_clear(&err);
    if (vc_design_load("data/designs/grand_key.ini", NULL, 0, &df, &err) != VC_OK) {
        fprintf(stderr, "bench_study: %s\n", err.msg);
        return 1;
    }
    double w1, w2;
    int s1, s2;
    double w3;
    int s3;
    double c1, c2, load[3] = {0, 0, 0};
    if (run(df, 1, 0, "build/bench/study_j1", &w1, &s1))
        return 1;
    c1 = g_cpu;
    if (run(df, 2, 0, "build/bench/study_j2", &w2, &s2))
        return 1;
    c2 = g_cpu;
    if (run(df, 1, 1, "build/bench/study_reuse", &w3, &s3))
        return 1;
    if (getloadavg(load, 3) < 0)
        load[0] = -1;
    printf("study, %d points of the default design (default mesh, every point re-meshed; "
           "load average %.1f on %ld cores):\n", NP, load[0], sysconf(_SC_NPROCESSORS_ONLN));
    printf("  --jobs 1  %6.2f s wall, %6.2f s CPU (%.3f s per point)  %5.1f FEM solves/s\n", w1, c1,
           c1 / NP, s1 / w1);
    printf("  --jobs 2  %6.2f s wall, %6.2f s CPU  %5.1f FEM solves/s  speed-up %.2fx (wall), "
           "CPU per point %.2fx the serial's\n", w2, c2, s2 / w2, w1 / w2, c2 / c1);
    int same = system("cmp -s build/bench/study_j1/study.csv build/bench/study_j2/study.csv && "
                      "cmp -s build/bench/study_j1/study.json build/bench/study_j2/study.json") == 0;
    printf("  files identical: %s\n", same ? "yes" : "NO");
    printf("  Br and mu_rec only (the nominal mesh, analysis and solution reused), --jobs 1: %.2f s wall, "
           "%.2f s CPU (%.3f s per point), %.1f FEM solves/s\n", w3, g_cpu, g_cpu / NP, s3 / w3);
    vc_design_free(&df);
    return same ? 0 : 1;
}
