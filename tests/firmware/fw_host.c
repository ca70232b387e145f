/* fw_host.c - host build of the firmware loop with only the generated actuator_params.h:
 * replays a `vcoil transient --trace` record (sensor samples and F_mod per update) and
 * checks that every PWM command equals the simulator's, bit for bit (or within
 * --tolerance when built with another VC_FW_REAL). `--dump` prints the parameters as
 * hex floats for the header round-trip test.
 *
 * Build: cc -std=c11 -I DIR_WITH_HEADER -I src/firmware tests/firmware/fw_host.c
 *        src/firmware/vc_fw.c -o fw_host      (no -lm: the loop needs no libm) */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "actuator_params.h"
#include "vc_fw.h"

static const vc_fw_params P = VC_FW_PARAMS_INIT;

static void dump(void)
{
    printf("kf %a\nr %a\nl %a\nmass %a\ng %a\nsupply %a\nimax %a\ndead %a\n", (double)P.kf_N_per_A,
           (double)P.r_ohm, (double)P.l_H, (double)P.mass_kg, (double)P.g_m_per_s2,
           (double)P.supply_V, (double)P.current_max_A, (double)P.dead_comp);
    printf("ts %a\ntu %a\nlsb %a\nhk %a\nhx0 %a\nhg %a\n", (double)P.sample_period_s,
           (double)P.update_period_s, (double)P.adc_lsb_V, (double)P.hall_k_per_V,
           (double)P.hall_x0_m, (double)P.hall_gain_m_per_V);
    printf("filter %d\nwindow %d\nlaw %d\nE %a\nkr %a\n", P.filter, P.window, P.law, (double)P.zoh_E,
           (double)P.kal_r_m2);
    for (int j = 0; j < P.window; j++)
        printf("w %d %a %a %a\n", j, (double)P.lr_wx[j], (double)P.lr_wv[j], (double)P.lr_wa[j]);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            printf("k %d %d %a %a\n", i, j, (double)P.kal_F[i][j], (double)P.kal_Q[i][j]);
    printf("kfx %d %a %a\n", P.kfx_n, (double)P.kfx_y0_m, (double)P.kfx_dy_m);
    for (int j = 0; j < P.kfx_n; j++)
        printf("kx %d %a\n", j, (double)P.kfx_N_per_A[j]);
}

static vc_fw_real replay_fmod(vc_fw_real t, vc_fw_real x, vc_fw_real v, vc_fw_real a, void *user)
{
    (void)t;
    (void)x;
    (void)v;
    (void)a;
    return (vc_fw_real)*(const double *)user;
}

int main(int argc, char **argv)
{
    if (argc >= 2 && strcmp(argv[1], "--dump") == 0) {
        dump();
        return 0;
    }
    if (argc < 2) {
        fprintf(stderr, "usage: fw_host --dump | fw_host TRACE [--tolerance U]\n");
        return 2;
    }
    double tol = argc >= 4 && strcmp(argv[2], "--tolerance") == 0 ? strtod(argv[3], NULL) : 0.0;
    FILE *fp = fopen(argv[1], "r");
    if (!fp) {
        perror(argv[1]);
        return 2;
    }
    static vc_fw s;
    vc_fw_init(&s, &P);
    char line[512];
    long updates = 0, mismatches = 0, lines = 0;
    double max_diff = 0;
    while (fgets(line, sizeof line, fp) && lines < 100000000L) {
        lines++;
        if (line[0] == 'S') {
            int a, b;
            if (sscanf(line + 1, "%d %d", &a, &b) != 2)
                goto bad;
            vc_fw_sample(&s, a, b);
        } else if (line[0] == 'P') {
            double x = strtod(line + 1, NULL);
            vc_fw_sample_position(&s, (vc_fw_real)x);
        } else if (line[0] == 'U') {
            char *p = line + 1, *e;
            double t = strtod(p, &e), F, u_sim;
            F = strtod(e, &p);
            u_sim = strtod(p, &e);
            if (e == p)
                goto bad;
            double u = (double)vc_fw_update(&s, (vc_fw_real)t, replay_fmod, &F, NULL);
            double d = u > u_sim ? u - u_sim : u_sim - u;
            if (d > max_diff)
                max_diff = d;
            if (tol == 0.0 ? u != u_sim : d > tol)
                mismatches++;
            updates++;
        }
    }
    fclose(fp);
    printf("updates %ld mismatches %ld max_diff %.3g\n", updates, mismatches, max_diff);
    return updates > 0 && mismatches == 0 ? 0 : 1;
bad:
    fclose(fp);
    fprintf(stderr, "%s:%ld: malformed line\n", argv[1], lines);
    return 2;
}
