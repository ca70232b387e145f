/* fuzz_bh.c - libFuzzer harness: the B-H table reader (CSV text -> validation ->
 * curve) on arbitrary text; an accepted curve is evaluated across and beyond its
 * range and must give finite, monotone H(B) and B(H) (the Newton solver relies on
 * both, fem/bh.c). */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "core/csv.h"
#include "fem/fem.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

vc_status vc_fem_bh_check(const double *H, const double *B, int n, const char *name,
                          const int *line, vc_error *err);
vc_status vc_fem_bh_check_measured(const double *H, const double *B, int n, const char *name,
                                   const int *line, vc_error *err);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *text = malloc(size + 1);
    if (!text)
        return 0;
    memcpy(text, data, size);
    text[size] = '\0';
    vc_csv *t = NULL;
    vc_error err;
    static const char *const cols[2] = {"H_A_per_m", "B_T"};
    int idx[2];
    if (vc_csv_parse(text, "fuzz.csv", &t, &err) == VC_OK &&
        vc_csv_require(t, cols, 2, idx, &err) == VC_OK) {
        double *H = vc_csv_column(t, idx[0]), *B = vc_csv_column(t, idx[1]);
        vc_fem_bh *c = NULL;
        if (H && B && vc_fem_bh_check(H, B, t->n_rows, "fuzz.csv", t->line, &err) == VC_OK &&
            vc_fem_bh_check_measured(H, B, t->n_rows, "fuzz.csv", t->line, &err) == VC_OK &&
            vc_fem_bh_new(H, B, t->n_rows, "fuzz.csv", &c, &err) == VC_OK) {
            double prev_h = -INFINITY, prev_b = -INFINITY;
            for (int k = 0; k <= 40; k++) {
                double b = 4.0 * k / 40, d = 0;
                double h = vc_fem_bh_H(c, b, &d);
                double bb = vc_fem_bh_B(c, 1e5 * k);
                if (!isfinite(h) || !isfinite(d) || !isfinite(bb) || h < prev_h || bb < prev_b)
                    abort();
                prev_h = h;
                prev_b = bb;
                double nu = vc_fem_bh_nu(c, b * b, &d);
                if (!isfinite(nu) || !(nu > 0) || !isfinite(vc_fem_bh_energy(c, b)))
                    abort();
            }
        }
        vc_fem_bh_free(&c);
        free(H);
        free(B);
    }
    vc_csv_free(&t);
    free(text);
    return 0;
}
