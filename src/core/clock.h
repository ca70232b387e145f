/* clock.h - the one wall clock: seconds on CLOCK_MONOTONIC (POSIX clock_gettime), for
 * the timings commands report (mesh_s, solve_s, loop times). Not a result: no test
 * asserts it. */
#ifndef VC_CORE_CLOCK_H
#define VC_CORE_CLOCK_H

/* Seconds since an unspecified start, monotonic (unaffected by setting the date). */
double vc_clock_s(void);

#endif
