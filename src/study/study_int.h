/* study_int.h - what study.c and study_out.c share (docs/study.md). */
#ifndef VC_STUDY_INT_H
#define VC_STUDY_INT_H

#include <stdint.h>

#include "fem/fem.h"
#include "study/study.h"

/* u in (0, 1) from (seed, point, stream) alone. */
double vc_study_u01(uint64_t seed, uint64_t point, uint64_t stream);
/* Point i's variable values (SI); perm: the Latin hypercube's strata (NULL: none). */
void vc_study_point_values(const vc_study_opts *o, const int *perm, int np, int i, double *v);
/* Kf (N/A) of the middle key's coil (key n_keys / 2, whose Kf the solve reports)
 * displaced by s along +y, on act's magnets-only field (solved without current): the
 * bundles' rectangles moved by s, Bx integrated over them exactly (study_kf.c).
 * in: the inputs act was solved with. */
vc_status vc_study_kf_displaced(vc_fem_actuator *act, const vc_fem_actuator_in *in, double s, double *kf,
                                vc_error *err);
/* Write out/study.csv and, for a complete result, the summary (r->summary),
 * out/study.json and the plots. */
vc_status vc_study_write(const char *out, vc_study_result *r, vc_error *err);

#endif
