/* size_testutil.c - the sizing tests' fixture (size_testutil.h). */
#include "size_testutil.h"

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

const char *const vc_test_size_names[2] = {"soft", "double-blow"};

void vc_test_size_run(vc_test_size_fixture *fx, const char *const *sets, int n_sets,
                      const vc_size_fem_opts *o)
{
    vc_error err;
    memset(fx, 0, sizeof *fx);
    assert_int_equal(vc_design_load("data/designs/grand_key.ini", sets, n_sets, &fx->df, &err), VC_OK);
    assert_int_equal(vc_profile_load("data/profiles/soft.csv", NULL, &fx->prof[0], &err), VC_OK);
    assert_int_equal(vc_profile_load("data/profiles/double-blow.csv", NULL, &fx->prof[1], &err), VC_OK);
    assert_int_equal(vc_size_fem_new(&fx->df->d, (const vc_profile *const *)fx->prof,
                                     vc_test_size_names, 2, o, &fx->sf, &err),
                     VC_OK);
    if (vc_size_fem_run(fx->sf, &fx->r, &err) != VC_OK)
        fail_msg("FEM sizing: %s", err.msg);
}

void vc_test_size_done(vc_test_size_fixture *fx)
{
    vc_size_fem_free(&fx->sf);
    vc_profile_free(&fx->prof[0]);
    vc_profile_free(&fx->prof[1]);
    vc_design_free(&fx->df);
}

vc_size_fem *vc_test_size_engine(const vc_test_size_fixture *fx, const vc_design *d)
{
    vc_size_fem_opts o;
    vc_size_fem_opts_default(&o);
    o.size_scale = 2;
    vc_size_fem *sf = NULL;
    vc_error err;
    assert_int_equal(vc_size_fem_new(d, (const vc_profile *const *)fx->prof, vc_test_size_names, 2,
                                     &o, &sf, &err),
                     VC_OK);
    return sf;
}
