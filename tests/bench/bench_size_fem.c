/* bench_size_fem.c - the FEM-in-the-loop sizing (src/size/size.h) on a design,
 * default mesh: the analytic and the FEM optimum, E_j with the centre Kf and with
 * Kf(x), the KKT residual, FEM solves and times, the iron and wire choice. The
 * figures of docs/sizing.md come from it. Prints, never asserts.
 *   bench_size_fem [DESIGN [section.key=value ...]]   (default data/designs/grand_key.ini) */
#include <stdio.h>
#include <string.h>

#include "size/size.h"

enum { MAXP = 8 };

static void log_line(int level, const char *msg, void *user)
{
    (void)level;
    (void)user;
    printf("  %s\n", msg);
}

/* The design's optim.profiles as data/profiles/NAME.csv. */
static int load_profiles(const vc_design *d, vc_profile **prof, char names[][64], vc_error *err)
{
    char list[VC_DESIGN_STR];
    snprintf(list, sizeof list, "%s", d->optim.profiles);
    int n = 0;
    for (char *tok = strtok(list, ","); tok && n < MAXP; tok = strtok(NULL, ","), n++) {
        char path[300];
        snprintf(path, sizeof path, "data/profiles/%s.csv", tok);
        snprintf(names[n], 64, "%s", tok);
        if (vc_profile_load(path, NULL, &prof[n], err) != VC_OK)
            return -1;
    }
    return n;
}

static void report(const vc_size_fem_result *r, char names[][64], int n)
{
    printf("analytic optimum  h_b %.4f mm  l_b %.4f mm  E_j %.6g J; the FEM's E_j there %.6g J (Kf %.1f %% off eq. 7)\n",
           r->analytic.h_b_m * 1e3, r->analytic.l_b_m * 1e3, r->analytic.E_total_J,
           r->E_fem_at_analytic_J, 100 * (r->kf_ratio_analytic - 1));
    printf("FEM optimum       h_b %.4f mm  l_b %.4f mm  E_j %.6g J with Kf(x), continuous turns (Kf %.1f %% off "
           "eq. 7); moved %+.1f %% / %+.1f %%\n",
           r->fem.h_b_m * 1e3, r->fem.l_b_m * 1e3, r->fem.pt.E_total_J, 100 * (r->fem.kf_ratio - 1),
           100 * r->moved_h_b_rel, 100 * r->moved_l_b_rel);
    printf("written design    h_b %.4f mm  l_b %.4f mm  %.3f mm x %d turns: E_j %.6g J with Kf(x), %.6g J "
           "centre Kf\n",
           r->written.h_b_m * 1e3, r->written.l_b_m * 1e3, r->wire.d_m * 1e3, r->wire.N,
           r->E_stroke_total_J, r->E_centre_total_J);
    for (int k = 0; k < n; k++)
        printf("  %-20s E_j %.6g J Kf(x), %.6g J centre Kf\n", names[k], r->E_j_stroke_J[k],
               r->E_centre_J[k]);
    printf("  KKT residual (FEM gradients) %.2g, %s; %d iterations (%d accepted)\n", r->kkt_residual,
           r->status, r->iterations, r->accepted);
    printf("  %ld FEM solves, FEM %.2f s wall, run %.2f s wall, %.2f s CPU\n", r->fem_solves, r->fem_s,
           r->time_s, r->cpu_s);
    printf("  D %.3f mm, magnets %.3f mm (%.1f g), window %.3f mm, iron %.3f x %.2f mm (%.1f g per key%s)\n",
           r->D_m * 1e3, r->magnet_height_m * 1e3, r->magnet_mass_kg * 1e3, r->window_m * 1e3,
           r->iron_thickness_m * 1e3, r->iron_height_m * 1e3, r->iron_mass_kg * 1e3,
           r->iron_chosen ? ", chosen" : "");
    if (r->iron_chosen)
        printf("  iron field %.3f %% of ideal iron's\n", 100 * r->iron_field_ratio);
    printf("  stroke %.2f mm: Kf(x)/Kf(0) down to %.4f, min/max %.4f, X_Bl %.3g mm (nan: beyond the travel)\n",
           r->stroke_m * 1e3, r->kf_stroke_min_ratio, r->kf_stroke_rel_min, r->x_bl_m * 1e3);
    printf("  wire %.3f mm x %d turns%s: R %.4g ohm, Kf %.4g N/A, V_peak %.4g V, I_peak %.4g A\n",
           r->wire.d_m * 1e3, r->wire.N, r->wire_ok ? "" : " (outside the drive)", r->wire.R_ohm,
           r->wire.Kf_N_per_A, r->wire.V_peak_V, r->wire.I_peak_A);
}

int main(int argc, char **argv)
{
    const char *path = argc > 1 ? argv[1] : "data/designs/grand_key.ini";
    vc_error err;
    vc_design_file *df = NULL;
    vc_profile *prof[MAXP] = {NULL};
    char names[MAXP][64];
    const char *np[MAXP];
    vc_size_fem *sf = NULL;
    int rc = 1, n = 0;
    if (vc_design_load(path, (const char *const *)(argv + 2), argc > 2 ? argc - 2 : 0, &df, &err) != VC_OK)
        goto done;
    n = load_profiles(&df->d, prof, names, &err);
    if (n < 1)
        goto done;
    for (int k = 0; k < n; k++)
        np[k] = names[k];
    vc_size_fem_opts o;
    vc_size_fem_opts_default(&o);
    o.log = log_line;
    if (vc_size_fem_new(&df->d, (const vc_profile *const *)prof, np, n, &o, &sf, &err) != VC_OK)
        goto done;
    printf("FEM sizing of %s\n", path);
    vc_size_fem_result r;
    if (vc_size_fem_run(sf, &r, &err) != VC_OK)
        goto done;
    report(&r, names, n);
    rc = 0;
done:
    if (rc)
        fprintf(stderr, "bench_size_fem: %s\n", err.msg);
    vc_size_fem_free(&sf);
    for (int k = 0; k < MAXP; k++)
        vc_profile_free(&prof[k]);
    vc_design_free(&df);
    return rc;
}
