/* fuzz_update.c - libFuzzer harness: the --update edit of a design's text (fit
 * write-back: vc_fit_update_ini, the plant.kfx string key, vc_fit_ini_lookup) on
 * arbitrary text. When the input loads as a design, the edited text must load too
 * and give back every value written (6 significant digits), and the lookup must find
 * each key: otherwise the harness traps. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "core/design.h"
#include "fit/fit.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static int loads(const char *text, vc_design_file **out)
{
    vc_error err;
    if (vc_design_new(out, &err) != VC_OK)
        return 0;
    if (vc_design_parse_string(*out, text, "fuzz.ini", &err) == VC_OK &&
        vc_design_check(*out, &err) == VC_OK)
        return 1;
    vc_design_free(out);
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *text = malloc(size + 1);
    if (!text)
        return 0;
    memcpy(text, data, size);
    text[size] = '\0';
    vc_design_file *df = NULL;
    int ok = loads(text, &df);
    vc_design_free(&df);
    static const char *const keys[5] = {"plant.kf", "control.r", "plant.l", "sensors.hall_k",
                                        "sensors.hall_x0"};
    static const double vals[5] = {35.7121, 12.5968, 10.6525e-3, 1.07475e-3, -1.52661e-6};
    char *t = strdup(text);
    for (int k = 0; k < 5 && t; k++) {
        char *next = vc_fit_update_ini(t, 1, &keys[k], &vals[k], "vcoil fit x r.csv 2026-01-01");
        free(t);
        t = next;
    }
    if (t) {
        const char *kk = "plant.kfx", *kv = "s.kfx.csv";
        char *next = vc_design_edit_ini(t, 1, &kk, &kv, "vcoil fit kfx");
        free(t);
        t = next;
    }
    if (t && ok) {
        if (!loads(t, &df))
            __builtin_trap();
        const vc_design *d = &df->d;
        double got[5] = {d->plant.kf_N_per_A, d->control.r_ohm, d->plant.l_H,
                         d->sensors.hall_k_m_per_V2, d->sensors.hall_x0_m};
        for (int k = 0; k < 5; k++) {
            if (!(fabs(got[k] - vals[k]) <= 1e-5 * fabs(vals[k])))
                __builtin_trap();
            char v[64], n[64];
            if (!vc_fit_ini_lookup(t, keys[k], v, sizeof v, n, sizeof n))
                __builtin_trap();
        }
        if (strcmp(d->plant.kfx, "s.kfx.csv") != 0)
            __builtin_trap();
        vc_design_free(&df);
    }
    free(t);
    free(text);
    return 0;
}
