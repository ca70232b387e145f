/* size_testutil.h - the FEM sizing's fixture the sizing tests share (test_size_fem,
 * test_size_wire). */
#ifndef VC_SIZE_TESTUTIL_H
#define VC_SIZE_TESTUTIL_H

#include "core/design.h"
#include "profiles/profiles.h"
#include "size/size.h"

/* The profiles' names, in the fixture's order: data/profiles/soft.csv and double-blow.csv. */
extern const char *const vc_test_size_names[2];

typedef struct {
    vc_design_file *df;
    vc_profile *prof[2];
    vc_size_fem *sf;
    vc_size_fem_result r;
} vc_test_size_fixture;

/* Load grand_key.ini with the overrides and the two profiles, and size it by the FEM
 * with the options o (vc_size_fem_run); fails the test on an error. */
void vc_test_size_run(vc_test_size_fixture *fx, const char *const *sets, int n_sets,
                      const vc_size_fem_opts *o);
void vc_test_size_done(vc_test_size_fixture *fx);
/* A fresh sizing engine (size_scale 2) on design d with the fixture's profiles, e.g. the
 * written design (vc_size_fem_apply) re-solved apart from the run; the caller frees it. */
vc_size_fem *vc_test_size_engine(const vc_test_size_fixture *fx, const vc_design *d);

#endif
