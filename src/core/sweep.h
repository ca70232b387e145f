/* sweep.h - a sweep of a numeric design key: `steps` values equally spaced from..to (SI;
 * integer keys rounded), and the key's display unit. The CLI parses it (KEY=FROM:TO:N);
 * the sweeps of `fem`, `size` and `transient` (src/size, src/app) walk it, setting each
 * value in memory with vc_design_set_value (core/design.h). */
#ifndef VC_SWEEP_H
#define VC_SWEEP_H

typedef struct {
    char key[128];       /* "section.name" */
    const char *name;    /* the part after the dot, inside key */
    int index;           /* schema index */
    int is_int;
    double from, to;     /* SI */
    int steps;           /* 1..1000 */
    const char *unit;    /* display unit of the key ("" for pure numbers) */
    double unit_scale, unit_offset;
} vc_sweep;

/* The i-th value, SI. */
double vc_sweep_value(const vc_sweep *sw, int i);
/* An SI value in the key's display unit. */
double vc_sweep_display(const vc_sweep *sw, double v_si);
/* The CSV column of the swept key: "section_name_UNIT" (the SI unit, '.', '/' and ' '
 * as '_'), into buf. */
void vc_sweep_column(const vc_sweep *sw, char *buf, int size);

#endif
