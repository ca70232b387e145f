/* materials_io.c - B-H tables and magnet grades from data/materials CSV files. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/csv.h"
#include "fem/fem.h"

vc_status vc_fem_bh_check(const double *H, const double *B, int n, const char *name,
                          const int *line, vc_error *err);
vc_status vc_fem_bh_check_measured(const double *H, const double *B, int n, const char *name,
                                   const int *line, vc_error *err);

vc_status vc_fem_bh_read(const char *path, vc_fem_bh **out, vc_error *err)
{
    *out = NULL;
    vc_csv *t = NULL;
    double *H = NULL, *B = NULL;
    static const char *const cols[2] = {"H_A_per_m", "B_T"};
    int idx[2];
    vc_status st = vc_csv_read(path, &t, err);
    if (st != VC_OK)
        goto done;
    if ((st = vc_csv_require(t, cols, 2, idx, err)) != VC_OK)
        goto done;
    H = vc_csv_column(t, idx[0]);
    B = vc_csv_column(t, idx[1]);
    if (!H || !B) {
        st = vc_error_set(err, VC_ERR_NOMEM, path, 0, "out of memory");
        goto done;
    }
    if ((st = vc_fem_bh_check(H, B, t->n_rows, path, t->line, err)) != VC_OK ||
        (st = vc_fem_bh_check_measured(H, B, t->n_rows, path, t->line, err)) != VC_OK)
        goto done;
    st = vc_fem_bh_new(H, B, t->n_rows, path, out, err);
done:
    free(B);
    free(H);
    vc_csv_free(&t);
    return st;
}

vc_status vc_fem_magnet_lookup(const char *path, const char *grade, vc_fem_magnet_grade *out,
                               vc_error *err)
{
    vc_csv *t = NULL;
    static const char *const cols[3] = {"grade", "Br_T", "mu_rec"};
    int idx[3];
    const char *g = grade;
    if (g[0] == 'N' || g[0] == 'n')
        g++;
    char *end = NULL;
    long want = strtol(g, &end, 10);
    if (end == g || *end != '\0')
        return vc_error_set(err, VC_ERR_INPUT, path, 0,
                            "magnet grade '%s' is not of the form N42", grade);
    vc_status st = vc_csv_read(path, &t, err);
    if (st != VC_OK)
        return st;
    if ((st = vc_csv_require(t, cols, 3, idx, err)) != VC_OK)
        goto done;
    st = vc_error_set(err, VC_ERR_INPUT, path, 0, "magnet grade '%s' is not in the table",
                      grade);
    for (int r = 0; r < t->n_rows; r++) {
        if ((long)vc_csv_at(t, r, idx[0]) != want)
            continue;
        double Br = vc_csv_at(t, r, idx[1]), mu = vc_csv_at(t, r, idx[2]);
        if (!(Br > 0.0 && Br < 2.0) || !(mu >= 1.0 && mu < 2.0)) {
            st = vc_error_set(err, VC_ERR_INPUT, path, t->line[r],
                              "grade N%ld: Br %g T or mu_rec %g out of range (0..2 T, 1..2)",
                              want, Br, mu);
            goto done;
        }
        out->grade = (int)want;
        out->Br_T = Br;
        out->mu_rec = mu;
        vc_error_clear(err);
        st = VC_OK;
        break;
    }
done:
    vc_csv_free(&t);
    return st;
}
