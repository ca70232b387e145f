/* test_fem_endeffect.c - Kf along the key (fem/fem_endeffect.c, docs/fem.md "Kf along
 * the key"): against a 3-D field computed in closed form, and against the independent
 * 3-D model of grand_key (issue 24). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <gsl/gsl_errno.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fem/fem.h"

static const double PI = 3.14159265358979323846;

/* grand_key with the 20 mm magnets (and 43 mm iron) the references were made for: the
 * closed form below and issue 24's 3-D model (grand_key.ini has 22 mm since issue 22,
 * docs/fem.md "Rest position"), then the test's own settings. */
static const char *const REF[2] = {"magnet.height=20mm", "iron.height=43mm"};

static void solve(const char *const *sets, int n, vc_fem_actuator_out *o)
{
    vc_design_file *df = NULL;
    vc_error err;
    vc_error_clear(&err);
    vc_fem_design_opts fo;
    vc_fem_design_opts_default(&fo);
    vc_fem_actuator_in in;
    char iron[512];
    const char *all[8] = {REF[0], REF[1]};
    assert_true(n <= 6);
    for (int k = 0; k < n; k++)
        all[2 + k] = sets[k];
    if (vc_design_load("data/designs/grand_key.ini", all, n + 2, &df, &err) != VC_OK ||
        vc_fem_actuator_in_from_design(&df->d, &fo, &in, iron, sizeof iron, &err) != VC_OK ||
        vc_fem_actuator_solve(&in, o, NULL, NULL, NULL, &err) != VC_OK)
        fail_msg("grand_key: %s", err.msg);
    vc_design_free(&df);
}

/* Bx at p of a rectangle of magnetic charge in the plane x = x0 over y in [y0, y1], z in
 * [z0, z1], surface density s (tesla: s = Br on a face the magnetisation leaves):
 * B = (s / 4 pi) int r / r^3 dA, whose normal component is s / 4 pi times the solid
 * angle, sum (-1)^(i+j) atan(Y Z / (X R)) over the corners (Furlani, "Permanent Magnet
 * and Electromechanical Devices", 2001, 4.4; the field of a uniformly magnetised
 * block with mu_rec = 1 is that of its face charges, exactly). */
static double rect_Bx(double s, double x0, double y0, double y1, double z0, double z1,
                      const double p[3])
{
    double X = p[0] - x0, Ys[2] = {y0 - p[1], y1 - p[1]}, Zs[2] = {z0 - p[2], z1 - p[2]}, w = 0;
    for (int i = 0; i < 2; i++)
        for (int j = 0; j < 2; j++) {
            double R = sqrt(X * X + Ys[i] * Ys[i] + Zs[j] * Zs[j]);
            w += ((i + j) % 2 ? -1 : 1) * atan(Ys[i] * Zs[j] / (X * R));
        }
    return s / (4 * PI) * w;
}

/* The four magnets of grand_key without iron (mu_rec = 1): blocks D wide from
 * x = -+(e/2) outwards, y from g/2 to g/2 + h_m (upper, along +x) and mirrored below
 * (along -x), z over -+L/2; L = 1e3 m for the 2-D limit. */
static double magnets_Bx(const double p[3], double L)
{
    const double Br = 1.3, e = 4.1e-3, D = 4.95e-3, g = 3e-3, hm = 20e-3;
    double b = 0;
    for (int up = 0; up < 2; up++) {
        double sgn = up ? 1 : -1, ya = up ? g / 2 : -g / 2 - hm, yb = ya + hm;
        for (int side = -1; side <= 1; side += 2) {
            /* the block spans [e/2, e/2 + D] (side +1) or [-e/2 - D, -e/2]: magnetised
             * along sgn x, +s on its +x face */
            double xl = side > 0 ? e / 2 : -e / 2 - D, xr = xl + D;
            b += rect_Bx(sgn * Br, xr, ya, yb, -L / 2, L / 2, p) -
                 rect_Bx(sgn * Br, xl, ya, yb, -L / 2, L / 2, p);
        }
    }
    return b;
}

/* The separable end model against the exact 3-D field: grand_key's four magnets with
 * no iron and mu_rec = 1 (iron.mu_r = 1.000001, magnet.mu_rec = 1), where the face
 * charges give the 3-D field in closed form. 3-D: sum over the nested turns (straight
 * parts l - h_b + 2u) of int Bx dz across the bundle, over the same with infinitely
 * long magnets times l. Model: vc_fem_end_effect's factor from the planar FEM. They
 * agree within 2 % (measured +1.4 %: the separable B2D(y) b(z) misses the corner where
 * the magnets' top and their end along the key meet), where the planar value (factor
 * 1) misses by more than 2.5 %. */
static void test_against_3d_charges(void **state)
{
    (void)state;
    const char *sets[] = {"iron.mu_r=1.000001", "magnet.grade=", "magnet.mu_rec=1"};
    vc_fem_actuator_out o;
    solve(sets, 3, &o);
    const double t = 2.1e-3, w = 3e-3, hb = 19.8e-3, l = 0.1;
    enum { NU = 24, NXS = 5, NZ = 240 };
    double num = 0, den = 0;
    for (int k = 0; k < NU; k++) {
        double u = (k + 0.5) * hb / NU, y = w / 2 + u, s = l - hb + 2 * u;
        for (int q = 0; q < NXS; q++) {
            double x = (q + 0.5) * (t / 2) / NXS, p[3] = {x, y, 0};
            double b2 = magnets_Bx(p, 1e3);
            den += b2 * l;
            double acc = 0;
            for (int m = 0; m < NZ; m++) { /* midpoint rule over the half straight part */
                p[2] = (m + 0.5) * (s / 2) / NZ;
                acc += magnets_Bx(p, l);
            }
            num += 2 * acc * (s / 2) / NZ;
        }
    }
    double exact = num / den;
    printf("# no iron, mu_rec 1: 3-D factor %.5f, model %.5f (%+.2f %%), Kf planar %.4f, "
           "end %.4f N/A\n",
           exact, o.Kf_end_factor, 100 * (o.Kf_end_factor / exact - 1), o.Kf_N_per_A,
           o.Kf_end_N_per_A);
    assert_true(fabs(o.Kf_end_factor / exact - 1) < 0.02);
    assert_true(1 - exact > 0.025);
}

/* Bx at p of grand_key's four magnets' gap faces between two iron half-spaces of infinite
 * permeability at |x| >= w = e/2 + D (the magnets' backs), infinite along y and z: the
 * iron's surface is an equipotential of the magnetic scalar potential, so each charge has
 * images of alternating sign at (-1)^k x0 + 2 k w (Jackson, Classical Electrodynamics,
 * 2.1, the grounded-plane images, repeated between two planes); the charges on the
 * magnets' backs, on the iron, cancel with their own images. The series alternates: its
 * sum is the mean of the partial sums to K and K - 1 (the tail of an alternating series). */
static double magnets_iron_Bx(const double p[3], double L, int K)
{
    const double Br = 1.3, e = 4.1e-3, D = 4.95e-3, g = 3e-3, hm = 20e-3, w = e / 2 + D;
    double S = 0.0, prev = 0.0;
    for (int k = 0; k <= K; k++) {
        prev = S;
        for (int sk = (k ? -1 : 1); sk <= 1; sk += 2) {
            int kk = sk * k, par = kk % 2 ? -1 : 1;
            for (int up = 0; up < 2; up++) {
                double sgn = up ? 1 : -1, ya = up ? g / 2 : -g / 2 - hm, yb = ya + hm;
                /* the gap faces: -sgn Br at x = +e/2, +sgn Br at x = -e/2 */
                for (int side = -1; side <= 1; side += 2) {
                    double x0 = side * e / 2, xk = par * x0 + 2 * kk * w;
                    S += par * rect_Bx(-side * sgn * Br, xk, ya, yb, -L / 2, L / 2, p);
                }
            }
        }
    }
    return 0.5 * (S + prev);
}

/* Iron running past the magnets (iron.length > magnet.length): the model takes the key's
 * end from the cross-section's top, where the iron must run past the magnets as far
 * (iron.height 123 mm: 40 mm past the magnets' top; iron.length 180 mm: 40 mm past their
 * ends). Reference: the same magnets (mu_rec = 1) between iron half-spaces of infinite
 * permeability, infinite along y and z, in closed form by images; the FEM's iron is linear,
 * mu_r 1e5 (12 mm thick: it carries the flux at a negligible H). 3-D: the nested turns' int
 * Bx dz over the straight parts, over the same with infinitely long magnets times l, as in
 * test_against_3d_charges. The model is within 2 % of the images' factor; the planar value
 * (factor 1) misses by more than 2.5 %. The images' sum is converged (K 150 against 300
 * within 1e-5). */
static void test_iron_beyond_images(void **state)
{
    (void)state;
    const char *sets[] = {"iron.mu_r=1e5", "magnet.grade=", "magnet.mu_rec=1",
                          "iron.height=123mm", "iron.length=180mm"};
    vc_fem_actuator_out o;
    solve(sets, 5, &o);
    const double t = 2.1e-3, w = 3e-3, hb = 19.8e-3, l = 0.1;
    enum { NU = 24, NXS = 5, NZ = 240, K = 150 };
    double num = 0, den = 0;
    for (int k = 0; k < NU; k++) {
        double u = (k + 0.5) * hb / NU, y = w / 2 + u, s = l - hb + 2 * u;
        for (int q = 0; q < NXS; q++) {
            double x = (q + 0.5) * (t / 2) / NXS, p[3] = {x, y, 0};
            den += magnets_iron_Bx(p, 1e3, K) * l;
            double acc = 0;
            for (int m = 0; m < NZ; m++) {
                p[2] = (m + 0.5) * (s / 2) / NZ;
                acc += magnets_iron_Bx(p, l, K);
            }
            num += 2 * acc * (s / 2) / NZ;
        }
    }
    double exact = num / den;
    double pc[3] = {0.5e-3, 12e-3, 45e-3};
    double b1 = magnets_iron_Bx(pc, l, K), b2 = magnets_iron_Bx(pc, l, 2 * K);
    printf("# iron past the magnets (images): 3-D factor %.5f, model %.5f (%+.2f %%); images "
           "K %d / %d at z 45 mm: %.6f / %.6f T; Kf planar %.4f, end %.4f N/A\n",
           exact, o.Kf_end_factor, 100 * (o.Kf_end_factor / exact - 1), K, 2 * K, b1, b2,
           o.Kf_N_per_A, o.Kf_end_N_per_A);
    assert_true(fabs(b1 / b2 - 1) < 1e-5);
    assert_true(fabs(o.Kf_end_factor / exact - 1) < 0.02);
    assert_true(1 - exact > 0.025);
}

/* grand_key as shipped: the independent 3-D model (magnets and iron 100 mm long, the
 * straight parts 80.2 to 119.8 mm, end turns in air) gives Kf 33.6-33.7 N/A; the
 * corrected Kf is within 1.5 % of 33.65 N/A, the planar 35.19 N/A is not (a test the
 * removed correction fails). With magnets longer than the winding (140 mm) every
 * straight part lies inside, and the factor is the turns' mean length weighted by
 * their field over l: just above 1, since the longer outer turns sit higher in the
 * bundle where Bx is higher (0.52 against 0.38 T at the lower end). */
static void test_grand_key(void **state)
{
    (void)state;
    vc_fem_actuator_out o, longm;
    solve(NULL, 0, &o);
    const char *sets[] = {"magnet.length=140mm"};
    solve(sets, 1, &longm);
    printf("# grand_key: Kf planar %.4f N/A, along the key %.4f N/A (factor %.5f, %+.2f %% of "
           "33.65; b at the magnets' end %.3f); 140 mm magnets: factor %.6f\n",
           o.Kf_N_per_A, o.Kf_end_N_per_A, o.Kf_end_factor, 100 * (o.Kf_end_N_per_A / 33.65 - 1),
           o.end_b_end, longm.Kf_end_factor);
    assert_true(fabs(o.Kf_end_N_per_A / 33.65 - 1) < 0.015);
    assert_true(fabs(o.Kf_N_per_A / 33.65 - 1) > 0.03);
    assert_true(longm.Kf_end_factor > 1.0 && longm.Kf_end_factor < 1.01);
}

/* Iron running past the magnets' ends further than the cross-section's runs past their
 * top is not modelled: refused (VC_ERR_INPUT naming the lengths and the iron.height that
 * would match), never a silently planar answer; a matching one (iron.height 53 mm: 5 mm
 * past the top, iron.length 110 mm: 5 mm past the ends) runs, with the cross-section's
 * end, so its numbers are those of the same cross-section with iron.length auto; equal
 * lengths given explicitly are the default's numbers. */
static void test_iron_length(void **state)
{
    (void)state;
    vc_design_file *df = NULL;
    vc_error err;
    vc_error_clear(&err);
    const char *sets[] = {REF[0], REF[1], "iron.length=120mm"};
    vc_fem_design_opts fo;
    vc_fem_design_opts_default(&fo);
    vc_fem_actuator_in in;
    vc_fem_actuator_out o;
    char iron[512];
    if (vc_design_load("data/designs/grand_key.ini", sets, 3, &df, &err) != VC_OK ||
        vc_fem_actuator_in_from_design(&df->d, &fo, &in, iron, sizeof iron, &err) != VC_OK)
        fail_msg("grand_key: %s", err.msg);
    assert_int_equal(vc_fem_actuator_solve(&in, &o, NULL, NULL, NULL, &err), VC_ERR_INPUT);
    assert_non_null(strstr(err.msg, "iron.length 120 mm"));
    /* the iron.height that matches: the cross-section's iron past the magnets' top
     * (iron.height - gap - 2 magnet.height) / 2 equal to the key's past their ends
     * (iron.length - magnet length) / 2 (43 mm + 2 x 10 mm here) */
    const vc_design *d = &df->d;
    double lm = d->magnet.length_m > 0 ? d->magnet.length_m : d->coil.length_m;
    double h_match = d->magnet.gap_m + 2 * d->magnet.height_m + (d->iron.length_m - lm);
    char want[64];
    snprintf(want, sizeof want, "iron.height %g mm", h_match * 1e3);
    assert_true(h_match > d->iron.height_m + 1e-3); /* the refusal asks for more iron */
    assert_non_null(strstr(err.msg, want));
    vc_design_free(&df);
    vc_fem_actuator_out m, h;
    const char *match[] = {"iron.height=53mm", "iron.length=110mm"};
    solve(match, 2, &m);
    solve(match, 1, &h);
    assert_true(m.Kf_end_N_per_A == h.Kf_end_N_per_A);
    vc_fem_actuator_out a, b;
    const char *same[] = {"iron.length=100mm", "magnet.length=100mm"};
    solve(same, 2, &a);
    solve(NULL, 0, &b);
    assert_true(a.Kf_end_N_per_A == b.Kf_end_N_per_A);
}

/* A displaced coil: both bundles' turns are summed (the lower one sits in the lower
 * magnets' field), so Kf along the key stays even in x as the planar one does (the
 * design is even in y): within 0.2 % at -+6 mm, half model; and it is the quarter
 * model's factor at rest within 0.1 % (another mesh, the lower bundle mirrored). */
static void test_displaced_even(void **state)
{
    (void)state;
    vc_design_file *df = NULL;
    vc_error err;
    vc_error_clear(&err);
    if (vc_design_load("data/designs/grand_key.ini", REF, 2, &df, &err) != VC_OK)
        fail_msg("grand_key: %s", err.msg);
    double kf[3], fac[3];
    const double xs[3] = {-6e-3, 6e-3, 0.0};
    for (int k = 0; k < 3; k++) {
        vc_fem_design_opts fo;
        vc_fem_design_opts_default(&fo);
        fo.symmetry = VC_SYM_HALF;
        fo.position_m = xs[k];
        fo.current_A = 1.0;
        vc_fem_actuator_in in;
        vc_fem_actuator_out o;
        char iron[512];
        if (vc_fem_actuator_in_from_design(&df->d, &fo, &in, iron, sizeof iron, &err) != VC_OK ||
            vc_fem_actuator_solve(&in, &o, NULL, NULL, NULL, &err) != VC_OK)
            fail_msg("solve: %s", err.msg);
        kf[k] = o.Kf_end_N_per_A;
        fac[k] = o.Kf_end_factor;
    }
    vc_fem_actuator_out q;
    solve(NULL, 0, &q);
    printf("# Kf along the key at -6 / +6 mm: %.4f / %.4f N/A (factors %.5f / %.5f); at rest "
           "half %.5f, quarter %.5f\n", kf[0], kf[1], fac[0], fac[1], fac[2], q.Kf_end_factor);
    assert_true(fabs(kf[0] / kf[1] - 1) < 2e-3);
    assert_true(fabs(fac[2] / q.Kf_end_factor - 1) < 1e-3);
    vc_design_free(&df);
}

int main(void)
{
    gsl_set_error_handler_off();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_against_3d_charges),
        cmocka_unit_test(test_grand_key),
        cmocka_unit_test(test_iron_beyond_images),
        cmocka_unit_test(test_iron_length),
        cmocka_unit_test(test_displaced_even),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
