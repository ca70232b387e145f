/* bench_stroke.c - `vcoil fem --stroke -5mm:5mm:41` on the default design at the default
 * mesh and at about 72k triangles: the sliding mesh (docs/fem.md "Stroke sweeps")
 * against the previous method (every position meshed and solved cold with every
 * figure) in the same run: CPU (user + sys, every thread) and wall time, their ratio,
 * the largest Kf difference and the third and fifth differences of Kf(x). Then one
 * solve at about 71k triangles with its meshing: nested (the default), cold, and with
 * the figures a sweep skips, each beside the old mesher's (refinement from the bare
 * PSLG, vc_mesh_opts.seed = 0). Prints, never asserts; the machine is shared, so each
 * figure is the best of REPEAT runs. Then the round design's sweep the same way. Argument:
 * a size_scale to run that sweep alone, "round" for the round sweep alone, or "solve" for
 * the single solves alone. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <gsl/gsl_errno.h>

#include "app/app.h"

enum { REPEAT = 2, STEPS = 41 };

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static double cpu_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* The largest |k-th difference| of y over n points, relative to ref. */
static double max_diff(const double *y, int n, int k, double ref)
{
    double d[VC_DEVICE_STROKE_MAX], m = 0.0;
    memcpy(d, y, (size_t)n * sizeof *d);
    for (int q = 0; q < k; q++)
        for (int i = 0; i + 1 < n - q; i++)
            d[i] = d[i + 1] - d[i];
    for (int i = 0; i < n - k; i++)
        m = fmax(m, fabs(d[i]));
    return m / ref;
}

static int sweep(const vc_design *d, int remesh, vc_device_stroke_result *r, double *cpu, double *wall)
{
    vc_app_stroke_opts o;
    memset(&o, 0, sizeof o);
    vc_app_fem_opts_default(&o.fem);
    o.x_from_m = -5e-3;
    o.x_to_m = 5e-3;
    o.steps = STEPS;
    o.jobs = 2;
    o.remesh = remesh;
    *cpu = *wall = HUGE_VAL;
    for (int k = 0; k < REPEAT; k++) {
        vc_error err;
        vc_error_clear(&err);
        double t0 = now_s(), c0 = cpu_now();
        if (vc_app_stroke(d, &o, r, &err) != VC_OK) {
            fprintf(stderr, "bench_stroke: %s\n", err.msg);
            return 1;
        }
        *wall = fmin(*wall, now_s() - t0);
        *cpu = fmin(*cpu, cpu_now() - c0);
    }
    return 0;
}

static int one_size(vc_design *d, double scale)
{
    d->fem.size_scale = scale;
    vc_device_stroke_result *old = malloc(sizeof *old), *sl = malloc(sizeof *sl);
    double oc, ow, sc, sw;
    int rc = !old || !sl || sweep(d, 1, old, &oc, &ow) || sweep(d, 0, sl, &sc, &sw);
    if (!rc) {
        double c = old->Kf_N_per_A[STEPS / 2], dk = 0.0, df = 0.0;
        for (int i = 0; i < STEPS; i++) {
            dk = fmax(dk, fabs(sl->Kf_N_per_A[i] / old->Kf_N_per_A[i] - 1));
            df = fmax(df, fabs(sl->F_N[i] / old->F_N[i] - 1));
        }
        printf("size_scale %.3g, %d positions -5..5 mm, half model, design current\n", scale,
               STEPS);
        printf("  %-34s cpu %7.3f s  wall %7.3f s\n", "re-mesh every position, cold", oc, ow);
        printf("  %-34s cpu %7.3f s  wall %7.3f s  (2 jobs)\n", "sliding mesh", sc, sw);
        printf("  ratio (old / sliding)             cpu %7.2f    wall %7.2f\n", oc / sc, ow / sw);
        printf("  Kf largest difference %.4f %%, force %.4f %%\n", 100 * dk, 100 * df);
        printf("  Kf third difference %.2e (re-meshed %.2e), fifth %.2e (%.2e) of Kf(0)\n",
               max_diff(sl->Kf_N_per_A, STEPS, 3, c), max_diff(old->Kf_N_per_A, STEPS, 3, c),
               max_diff(sl->Kf_N_per_A, STEPS, 5, c), max_diff(old->Kf_N_per_A, STEPS, 5, c));
    }
    free(old);
    free(sl);
    return rc;
}

/* The round design's sweep (data/designs/round_vca.ini, -5..5 mm, STEPS positions, the
 * design current, 2 jobs): sliding meshes (vc_fem_round_stroke_solve) against every
 * position meshed and solved on its own (vc_fem_round_stroke, what --remesh runs). */
static int round_sweep(const vc_design *d, int remesh, const double *x, vc_fem_round_out *out,
                       double *cpu, double *wall, int *meshes)
{
    vc_fem_stroke_opts o;
    vc_fem_stroke_opts_default(&o);
    o.jobs = 2;
    o.remesh = remesh;
    *cpu = *wall = HUGE_VAL;
    for (int k = 0; k < REPEAT; k++) {
        vc_error err;
        vc_error_clear(&err);
        vc_fem_stroke_info info;
        double t0 = now_s(), c0 = cpu_now();
        if (vc_fem_round_stroke_solve(d, x, STEPS, 1, 0.0, &o, out, &info, &err) != VC_OK) {
            fprintf(stderr, "bench_stroke: round: %s\n", err.msg);
            return 1;
        }
        *wall = fmin(*wall, now_s() - t0);
        *cpu = fmin(*cpu, cpu_now() - c0);
        *meshes = info.sliding ? info.chains : STEPS;
    }
    return 0;
}

static int round_size(void)
{
    vc_design_file *df = NULL;
    vc_error err;
    vc_error_clear(&err);
    if (vc_design_load("data/designs/round_vca.ini", NULL, 0, &df, &err) != VC_OK) {
        fprintf(stderr, "bench_stroke: %s\n", err.msg);
        return 1;
    }
    double x[STEPS], oc, ow, sc, sw, bo[STEPS], bs[STEPS];
    for (int i = 0; i < STEPS; i++)
        x[i] = -5e-3 + 10e-3 * i / (STEPS - 1);
    vc_fem_round_out *old = malloc(2 * STEPS * sizeof *old), *sl = old ? old + STEPS : NULL;
    int mo = 0, ms = 0;
    int rc = !old || round_sweep(&df->d, 1, x, old, &oc, &ow, &mo) ||
             round_sweep(&df->d, 0, x, sl, &sc, &sw, &ms);
    if (!rc) {
        double db = 0.0, dl = 0.0, dfo = 0.0;
        for (int i = 0; i < STEPS; i++) {
            db = fmax(db, fabs(sl[i].Kf_N_per_A / old[i].Kf_N_per_A - 1));
            dl = fmax(dl, fabs(sl[i].L_H / old[i].L_H - 1));
            dfo = fmax(dfo, fabs(sl[i].force_N / old[i].force_N - 1));
            bo[i] = old[i].Kf_N_per_A;
            bs[i] = sl[i].Kf_N_per_A;
        }
        double c = bo[STEPS / 2];
        printf("round_vca, %d positions -5..5 mm, axisymmetric, design current, %d triangles\n",
               STEPS, old[STEPS / 2].triangles);
        printf("  %-34s cpu %7.3f s  wall %7.3f s  (2 jobs)\n", "re-mesh every position, cold",
               oc, ow);
        printf("  %-34s cpu %7.3f s  wall %7.3f s  (2 jobs, %d chains)\n", "sliding meshes", sc,
               sw, ms);
        printf("  ratio (old / sliding)             cpu %7.2f    wall %7.2f\n", oc / sc, ow / sw);
        printf("  Bl largest difference %.4f %%, Le %.4f %%, force %.4f %%\n", 100 * db, 100 * dl,
               100 * dfo);
        printf("  Bl third difference %.2e (re-meshed %.2e), fifth %.2e (%.2e) of Bl(0)\n",
               max_diff(bs, STEPS, 3, c), max_diff(bo, STEPS, 3, c), max_diff(bs, STEPS, 5, c),
               max_diff(bo, STEPS, 5, c));
    }
    free(old);
    vc_design_free(&df);
    return rc;
}

/* One solve at the design current with its meshing, the half model at rest; seed 0:
 * the mesher refines from the bare PSLG (before issue 25's seeded mesher). */
static int one_solve(const vc_design *d, double scale, int nested, unsigned skip, int seed,
                     double *cpu, double *wall, int *tri)
{
    vc_fem_design_opts o;
    vc_fem_design_opts_default(&o);
    o.symmetry = VC_SYM_HALF;
    o.current_design = 1;
    vc_fem_actuator_in in;
    char iron[600];
    vc_error err;
    vc_error_clear(&err);
    if (vc_fem_actuator_in_from_design(d, &o, &in, iron, sizeof iron, &err) != VC_OK) {
        fprintf(stderr, "bench_stroke: %s\n", err.msg);
        return 1;
    }
    in.mesh.size_scale = scale;
    in.mesh.seed = seed;
    in.nested = nested;
    in.skip = skip;
    *cpu = *wall = HUGE_VAL;
    for (int k = 0; k < REPEAT + 1; k++) {
        vc_fem_actuator_out out;
        double t0 = now_s(), c0 = cpu_now();
        if (vc_fem_actuator_solve(&in, &out, NULL, NULL, NULL, &err) != VC_OK) {
            fprintf(stderr, "bench_stroke: %s\n", err.msg);
            return 1;
        }
        *wall = fmin(*wall, now_s() - t0);
        *cpu = fmin(*cpu, cpu_now() - c0);
        *tri = out.triangles;
    }
    return 0;
}

int main(int argc, char **argv)
{
    gsl_set_error_handler_off();
    vc_design_file *df = NULL;
    vc_error err;
    vc_error_clear(&err);
    if (vc_design_load("data/designs/grand_key.ini", NULL, 0, &df, &err) != VC_OK) {
        fprintf(stderr, "bench_stroke: %s\n", err.msg);
        return 1;
    }
    /* about 17k and 72k triangles in the half model */
    double scales[2] = {1.0, 0.48};
    int ns = 2, rc = 0, solves = 1;
    if (argc > 1 && strcmp(argv[1], "round") == 0) {
        vc_design_free(&df);
        return round_size();
    }
    if (argc > 1 && strcmp(argv[1], "solve") == 0) {
        ns = 0;
    } else if (argc > 1) {
        scales[0] = atof(argv[1]);
        ns = 1;
        solves = 0;
    }
    for (int k = 0; k < ns && !rc; k++)
        rc = one_size(&df->d, scales[k]);
    if (!rc && ns == 2)
        rc = round_size();
    const unsigned sweep_skip = VC_FEM_SKIP_IRON | VC_FEM_SKIP_L | VC_FEM_SKIP_INCREMENTAL |
                                VC_FEM_SKIP_LINKAGE | VC_FEM_SKIP_CENTER;
    /* size_scale 0.5: about 71k triangles (the single solve) */
    struct {
        const char *what;
        int nested, seed;
        unsigned skip;
    } s[5] = {{"nested (default), every figure", 1, 1, 0},
              {"old mesher, every figure", 1, 0, 0},
              {"cold, every figure", 0, 1, 0},
              {"nested, the sweep's figures", 1, 1, sweep_skip},
              {"old mesher, the sweep's figures", 1, 0, sweep_skip}};
    double c[5], w[5];
    for (int k = 0; k < 5 && !rc && solves; k++) {
        int tri;
        rc = one_solve(&df->d, 0.5, s[k].nested, s[k].skip, s[k].seed, &c[k], &w[k], &tri);
        if (!rc)
            printf("one solve with meshing, %d triangles, %-31s cpu %.3f s  wall %.3f s\n", tri,
                   s[k].what, c[k], w[k]);
    }
    if (!rc && solves)
        printf("  ratio old mesher / seeded: every figure cpu %.2f wall %.2f, the sweep's "
               "figures cpu %.2f wall %.2f\n", c[1] / c[0], w[1] / w[0], c[4] / c[3], w[4] / w[3]);
    vc_design_free(&df);
    return rc;
}
