/* profile_io.c - profile CSV reading and writing through core/csv. */
#include "profiles/profiles.h"

#include <stdlib.h>

#include "core/csv.h"

static vc_status from_csv(const vc_csv *c, const vc_profile_opts *opts, vc_profile **out,
                          vc_error *err)
{
    static const char *const req[3] = {"t_s", "x_m", "F_N"};
    int idx[3];
    vc_status st = vc_csv_require(c, req, 3, idx, err);
    if (st != VC_OK)
        return st;
    st = vc_csv_check_rows(c, VC_PROFILE_MIN_SAMPLES, err);
    if (st != VC_OK)
        return st;
    st = vc_csv_check_increasing(c, idx[0], err);
    if (st != VC_OK)
        return st;
    int iv = vc_csv_col(c, "v_m_per_s"), ia = vc_csv_col(c, "a_m_per_s2");
    double *t = vc_csv_column(c, idx[0]);
    double *x = vc_csv_column(c, idx[1]);
    double *F = vc_csv_column(c, idx[2]);
    double *v = iv >= 0 ? vc_csv_column(c, iv) : NULL;
    double *a = ia >= 0 ? vc_csv_column(c, ia) : NULL;
    if (!t || !x || !F || (iv >= 0 && !v) || (ia >= 0 && !a)) {
        st = vc_error_set(err, VC_ERR_NOMEM, c->path, 0, "out of memory");
        goto cleanup;
    }
    st = vc_profile_from_samples(t, x, v, a, F, c->n_rows, opts, c->path, c->line, out, err);
cleanup:
    free(a);
    free(v);
    free(F);
    free(x);
    free(t);
    return st;
}

vc_status vc_profile_load(const char *path, const vc_profile_opts *opts, vc_profile **out,
                          vc_error *err)
{
    *out = NULL;
    vc_csv *c = NULL;
    vc_status st = vc_csv_read(path, &c, err);
    if (st == VC_OK)
        st = from_csv(c, opts, out, err);
    vc_csv_free(&c);
    return st;
}

vc_status vc_profile_parse(const char *text, const char *name, const vc_profile_opts *opts,
                           vc_profile **out, vc_error *err)
{
    *out = NULL;
    vc_csv *c = NULL;
    vc_status st = vc_csv_parse(text, name, &c, err);
    if (st == VC_OK)
        st = from_csv(c, opts, out, err);
    vc_csv_free(&c);
    return st;
}

vc_status vc_profile_write(const vc_profile *p, const char *path, const char *comment,
                           vc_error *err)
{
    static const char *const names[5] = {"t_s", "x_m", "v_m_per_s", "a_m_per_s2", "F_N"};
    size_t n = (size_t)p->n;
    double *d = malloc(n * 5 * sizeof(double));
    if (!d)
        return vc_error_set(err, VC_ERR_NOMEM, path, 0, "out of memory");
    for (size_t i = 0; i < n; i++) {
        d[i * 5 + 0] = p->t_s[i];
        d[i * 5 + 1] = p->x_m[i];
        d[i * 5 + 2] = p->v_m_per_s[i];
        d[i * 5 + 3] = p->a_m_per_s2[i];
        d[i * 5 + 4] = p->F_N[i];
    }
    vc_status st = vc_csv_write(path, comment, names, 5, d, p->n, err);
    free(d);
    return st;
}
