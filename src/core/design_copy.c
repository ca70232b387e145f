/* design_copy.c - in-memory designs for sweeps and studies: a whole copy (keys, their
 * origins, lines and texts) and one key set to an SI value through the same override
 * path as --set, then the cross-key checks (core/design.h). */
#include <stdio.h>
#include <string.h>

#include "core/design.h"

vc_status vc_design_copy(const vc_design_file *src, vc_design_file **out, vc_error *err)
{
    vc_status st = vc_design_new(out, err);
    if (st != VC_OK)
        return st;
    vc_design_file *d = *out;
    size_t n = (size_t)vc_design_n_keys();
    d->d = src->d;
    memcpy(d->path, src->path, sizeof d->path);
    memcpy(d->origin, src->origin, n * sizeof *d->origin);
    memcpy(d->line, src->line, n * sizeof *d->line);
    memcpy(d->text, src->text, n * sizeof *d->text);
    return VC_OK;
}

vc_status vc_design_set_value(vc_design_file *df, int index, double v_si, int set_index,
                              vc_error *err)
{
    const vc_key *k = vc_design_key(index);
    char buf[256];
    /* SI without a unit: a bare number is read in SI (units.h) */
    snprintf(buf, sizeof buf, "%s.%s=%.17g", k->section, k->name, v_si);
    vc_status st = vc_design_set(df, buf, set_index, err);
    return st == VC_OK ? vc_design_check(df, err) : st;
}
