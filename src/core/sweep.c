/* sweep.c - the values of a sweep of a design key (core/sweep.h). */
#include "core/sweep.h"

#include <math.h>
#include <stdio.h>

#include "core/design.h"
#include "core/units.h"

double vc_sweep_value(const vc_sweep *sw, int i)
{
    double v = sw->steps == 1 ? sw->from : sw->from + (sw->to - sw->from) * i / (sw->steps - 1);
    return sw->is_int ? floor(v + 0.5) : v;
}

double vc_sweep_display(const vc_sweep *sw, double v_si)
{
    return (v_si - sw->unit_offset) / sw->unit_scale;
}

void vc_sweep_column(const vc_sweep *sw, char *buf, int size)
{
    snprintf(buf, (size_t)size, "%s_%s", sw->key, vc_dim_si_unit(vc_design_key(sw->index)->dim));
    for (char *q = buf; *q; q++)
        if (*q == '.' || *q == '/' || *q == ' ')
            *q = '_';
}
