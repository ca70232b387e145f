/* test_fem_multikey.c - a row of actuators sharing their magnets (fem.keys,
 * vc_mesh_geom.n_keys): symmetry models against each other, the shared
 * magnets against 1-D magnetic circuits, the single actuator unchanged, the
 * design key. Coarse meshes (size_scale >= 1.5): the file runs in a few
 * seconds. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <gsl/gsl_errno.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <unistd.h>

#include "core/design.h"
#include "fem/fem.h"
#include "tests/support/testutil.h"

static void row_in(vc_fem_actuator_in *in, int n, vc_symmetry sym, double scale)
{
    vc_fem_actuator_in_default(in);
    in->geom.n_keys = n;
    in->geom.symmetry = sym;
    in->mesh.size_scale = scale;
}

static void solve(const vc_fem_actuator_in *in, vc_fem_actuator_out *out)
{
    vc_error err;
    vc_error_clear(&err);
    if (vc_fem_actuator_solve(in, out, NULL, NULL, NULL, &err) != VC_OK)
        fail_msg("%d keys, %s: %s", in->geom.n_keys, vc_symmetry_str(in->geom.symmetry),
                 err.msg);
}

static void print_row(const char *what, const vc_fem_actuator_out *o)
{
    printf("# %s: %d keys, %d tri, wall %.4f T, row Kf %.4f N/A (stress %.4f)\n", what,
           o->n_keys, o->triangles, o->B_wall_mid_T, o->Kf_lorentz_N_per_A,
           o->Kf_stress_N_per_A);
    for (int k = 0; k < o->n_keys; k++)
        printf("#   key %2d at %7.2f mm: <Bx> %.5f T, centre %.5f T, Kf %.4f N/A\n", k,
               1e3 * o->key[k].x_center_m, o->key[k].B_gap_mean_T, o->key[k].B_gap_center_T,
               o->key[k].Kf_N_per_A);
}

static double rel(double a, double b)
{
    return fabs(a / b - 1.0);
}

/* (a) The row is mirror-symmetric about x = 0 with the single key's parity
 * (every upper magnet along +x, every upper bundle carrying +z: Bx even, By
 * odd in x, and the lower half the y-mirror with Br and J reversed), so
 * Neumann on x = 0 and the quarter model's y = 0 conditions hold for any N;
 * x = 0 is the middle gap's centre for odd N and the middle magnet's for even
 * N. Quarter, half and full models of the default design at N = 3 and 4 give
 * the same per-key fields and Kf within the difference of their CGAL meshes
 * (0.3 %, as test_half_coupled allows one key; measured <= 0.03 %); in the
 * full model keys k and N-1-k agree as well (nothing forces it there). The
 * per-key Kf add up to the row's Lorentz Kf (every coil in series) to
 * rounding, which checks the symmetry factors (1, 2, 4) of the per-key
 * integrals, and in the quarter model Kf_k = 2 N l <Bx>_k (lower bundle the
 * mirror of the upper, 1e-9); the row's Maxwell-stress Kf agrees within
 * 0.5 %. Every gap's Bx is positive: the gaps' fluxes add along the row. */
static void test_row_symmetry_models(void **state)
{
    (void)state;
    const int ns[2] = {3, 4};
    for (int c = 0; c < 2; c++) {
        vc_fem_actuator_out o[3];
        const vc_symmetry sym[3] = {VC_SYM_QUARTER, VC_SYM_HALF, VC_SYM_FULL};
        vc_fem_actuator_in in;
        for (int s = 0; s < 3; s++) {
            row_in(&in, ns[c], sym[s], 2.0);
            solve(&in, &o[s]);
            print_row(vc_symmetry_str(sym[s]), &o[s]);
            assert_int_equal(o[s].n_keys, ns[c]);
            double sum = 0.0;
            for (int k = 0; k < ns[c]; k++) {
                assert_true(o[s].key[k].B_gap_mean_T > 0.5 && o[s].key[k].B_gap_center_T > 0.5);
                sum += o[s].key[k].Kf_N_per_A;
            }
            assert_true(rel(sum, o[s].Kf_lorentz_N_per_A) < 1e-12);
            assert_true(rel(o[s].Kf_stress_N_per_A, o[s].Kf_lorentz_N_per_A) < 0.005);
        }
        for (int k = 0; k < ns[c]; k++) {
            assert_true(rel(o[0].key[k].Kf_N_per_A,
                            2 * in.turns * in.length_m * o[0].key[k].B_gap_mean_T) < 1e-9);
            for (int s = 1; s < 3; s++) {
                assert_true(rel(o[s].key[k].B_gap_mean_T, o[0].key[k].B_gap_mean_T) < 0.003);
                assert_true(rel(o[s].key[k].B_gap_center_T, o[0].key[k].B_gap_center_T) < 0.003);
                assert_true(rel(o[s].key[k].Kf_N_per_A, o[0].key[k].Kf_N_per_A) < 0.003);
            }
            const int km = ns[c] - 1 - k;
            assert_true(fabs(o[0].key[k].x_center_m + o[0].key[km].x_center_m) < 1e-15);
            assert_true(rel(o[2].key[k].B_gap_mean_T, o[2].key[km].B_gap_mean_T) < 0.003);
            assert_true(rel(o[2].key[k].Kf_N_per_A, o[2].key[km].Kf_N_per_A) < 0.003);
        }
        /* the single-key figures are the middle key's */
        assert_true(o[1].B_gap_mean_T == o[1].key[ns[c] / 2].B_gap_mean_T);
        assert_true(o[1].Kf_N_per_A == o[1].key[ns[c] / 2].Kf_N_per_A);
    }
}

/* Iron that stays linear (mu_r 1e4 up to 10 T): the 1-D circuits assume ideal iron. */
static vc_fem_bh *ideal_iron(void)
{
    double H[11], B[11];
    for (int i = 0; i < 11; i++) {
        B[i] = i;
        H[i] = B[i] / (VC_FEM_MU0 * 1e4);
    }
    vc_fem_bh *c = NULL;
    vc_error err;
    assert_int_equal(vc_fem_bh_new(H, B, 11, "ideal", &c, &err), VC_OK);
    return c;
}

/* (b) The shared magnets against 1-D circuits. Along the upper row the flux
 * per metre of depth passes magnet, gap, magnet, ... in series, so B is the
 * same in a magnet (B = mu0 mu_rec Hm + Br, linear recoil) and in the gap
 * after it (B = mu0 Hg), and the line integral of H around any closed path
 * vanishes (no current). One key, two magnets of thickness D around a gap e,
 * ideal iron walls: 2 D Hm + e Hg = 0 gives
 *     B1 = Br / (1 + mu_rec e / (2 D)).
 * An infinite periodic row, one magnet per pitch (the shared ones): the
 * scalar potential is periodic, so over one period D Hm + e Hg = 0 and
 *     Binf = Br / (1 + mu_rec e / D),
 * the gap seeing half the magnet depth of the single key. A finite row of N
 * gaps closes through the end walls with N + 1 magnets; if all the flux
 * stayed in the row, (N + 1) D Hm + N e Hg = 0 would give every gap
 *     BN = Br / (1 + mu_rec (N / (N + 1)) e / D)
 * (B1 at N = 1, Binf as N grows). It does not stay: the upper and lower rows
 * face each other across the magnet gap, and the surplus magnet's potential
 * drives flux between them near the ends, so the interior follows the
 * periodic circuit and the outer keys get more than the middle ones.
 * Tall magnets (36 mm, 1 mm apart, bundles as tall) keep the fringing at the
 * gaps' ends small, e = 4.1 mm, D = 4.95 mm, quarter model. Checked:
 * N = 1: B at the bundle centre within 0.5 % below B1 (fringing; measured
 * 0.10 %); N = 9 and 15: the middle key lies above Binf by less than 3 % and
 * 1 % (measured 2.05 % and 0.58 %: the end effect decays over about two
 * pitches), the excess shrinks by more than 2x from 9 to 15, and the middle
 * key is closer to Binf than to BN (measured 2.7 % and 2.3 % off BN,
 * which ignores the leakage); from each end inwards the field decreases
 * monotonically (outer key 6 % above the middle at N = 9). */
static void test_row_circuit(void **state)
{
    (void)state;
    vc_fem_bh *iron = ideal_iron();
    const int ns[3] = {1, 9, 15};
    double excess[3] = {0};
    for (int c = 0; c < 3; c++) {
        vc_fem_actuator_in in;
        row_in(&in, ns[c], VC_SYM_QUARTER, 2.0);
        in.iron = iron;
        vc_mesh_geom *g = &in.geom;
        g->magnet_height = g->coil_height = 36e-3;
        g->magnet_gap = g->coil_window = 1e-3;
        g->iron_height = 2 * g->magnet_height + g->magnet_gap;
        g->outer_radius = 0.2;
        vc_fem_actuator_out o;
        solve(&in, &o);
        print_row("tall magnets, ideal iron", &o);
        double e = g->coil_thickness + 2 * g->coil_clearance, D = g->magnet_thickness;
        double Br = in.Br_T, mu = in.mu_rec, N = ns[c];
        double B1 = Br / (1 + mu * e / (2 * D)), Binf = Br / (1 + mu * e / D);
        double BN = Br / (1 + mu * (N / (N + 1)) * e / D);
        int mid = ns[c] / 2;
        double Bmid = o.key[mid].B_gap_center_T;
        printf("# N = %d: middle %.5f T, outer %.5f T; 1-D one key %.5f, uniform row %.5f, "
               "periodic %.5f T; middle above periodic by %.2f %%, off uniform by %.2f %%\n",
               ns[c], Bmid, o.key[0].B_gap_center_T, B1, BN, Binf, 100 * (Bmid / Binf - 1),
               100 * rel(Bmid, BN));
        if (ns[c] == 1) {
            assert_true(Bmid < B1 && Bmid > 0.995 * B1);
            continue;
        }
        excess[c] = Bmid / Binf - 1;
        assert_true(excess[c] > 0 && excess[c] < (ns[c] == 9 ? 0.03 : 0.01));
        assert_true(rel(Bmid, BN) > 1.2 * excess[c]);
        for (int k = 0; k < mid; k++) {
            assert_true(o.key[k].B_gap_center_T > o.key[k + 1].B_gap_center_T);
            assert_true(o.key[k].B_gap_mean_T > o.key[k + 1].B_gap_mean_T);
            assert_true(o.key[k].Kf_N_per_A > o.key[k + 1].Kf_N_per_A);
        }
    }
    assert_true(excess[2] < 0.5 * excess[1]);
    vc_fem_bh_free(&iron);
}

/* (c) One actuator: n_keys 0 and 1 are the same geometry, every figure the
 * same to the bit, and key[0] repeats the single-key figures; Kf of key 0 is
 * 2 N l <Bx> (quarter model, 1e-9). (The other tests of the single-key path
 * run unchanged in test_fem_actuator.c.) */
static void test_single_key_unchanged(void **state)
{
    (void)state;
    vc_fem_actuator_in in;
    vc_fem_actuator_out a, b;
    row_in(&in, 0, VC_SYM_QUARTER, 2.0);
    solve(&in, &a);
    in.geom.n_keys = 1;
    solve(&in, &b);
    assert_int_equal(a.n_keys, 1);
    assert_int_equal(b.n_keys, 1);
    assert_int_equal(a.triangles, b.triangles);
    assert_true(a.B_gap_mean_T == b.B_gap_mean_T && a.B_gap_center_T == b.B_gap_center_T);
    assert_true(a.B_wall_mid_T == b.B_wall_mid_T && a.B_iron_far_max_T == b.B_iron_far_max_T);
    assert_true(a.Kf_stress_N_per_A == b.Kf_stress_N_per_A && a.L_H == b.L_H);
    assert_true(b.key[0].x_center_m == 0.0);
    assert_true(b.key[0].B_gap_mean_T == b.B_gap_mean_T);
    assert_true(b.key[0].B_gap_center_T == b.B_gap_center_T);
    assert_true(b.key[0].Kf_N_per_A == b.Kf_lorentz_N_per_A);
    assert_true(rel(b.key[0].Kf_N_per_A, 2 * in.turns * in.length_m * b.B_gap_mean_T) < 1e-9);
}

/* (d) fem.keys: 1..16, an integer; out of range or not an integer is
 * rejected naming the key. Through `vcoil mesh` (the geometry of a design,
 * src/cli/cli_geom.c) the key reaches the mesh (coil_upper_8 exists at 9 keys,
 * not at 1), and the automatic far boundary (the box's half-size: 5 times the
 * device's half-extent, the larger of half-width and half-height) grows with
 * the row's half-width by (N - 1) / 2 pitches of gap + magnet: 5 (19 + 4 x
 * 9.05) mm = 276 mm at 9 keys, against 5 x 21.5 mm (the half-height) at 1. */
static double mesh_half_size(const char *set)
{
    char *path = vc_test_tmpfile("", ".msh");
    char cmd[1024], *out = NULL, *errs = NULL;
    /* the coil at the field's centre: at its rest offset it reaches above the iron */
    snprintf(cmd, sizeof cmd, "mesh data/designs/grand_key.ini --set fem.size_scale=3 "
             "--set coil.rest_offset=0 %s -o %s", set, path);
    if (vc_test_vcoil_run(cmd, &out, &errs) != 0)
        fail_msg("vcoil %s: %s", cmd, errs);
    int want = strstr(set, "=9") != NULL;
    assert_int_equal(strstr(out, "coil_upper_8") != NULL, want);
    assert_int_equal(strstr(out, "coil_upper ") != NULL, !want);
    vc_mesh *m = NULL;
    vc_error err;
    assert_int_equal(vc_mesh_read_msh(path, &m, &err), VC_OK);
    double xmax = 0.0;
    for (int i = 0; i < m->n_nodes; i++)
        xmax = fmax(xmax, m->xy[2 * i]);
    vc_mesh_free(&m);
    unlink(path);
    free(path);
    free(out);
    free(errs);
    return xmax;
}

static void test_design_key(void **state)
{
    (void)state;
    static const char *const bad[] = {"fem.keys=0", "fem.keys=17", "fem.keys=2.5",
                                      "fem.keys=many"};
    vc_error err;
    for (int k = 0; k < 4; k++) {
        vc_design_file *df = NULL;
        vc_error_clear(&err);
        assert_int_equal(vc_design_load("data/designs/grand_key.ini", &bad[k], 1, &df, &err),
                         VC_ERR_INPUT);
        assert_null(df);
        if (!strstr(err.msg, "fem.keys"))
            fail_msg("%s: message does not name the key: %s", bad[k], err.msg);
    }
    vc_design_file *df = NULL;
    const char *set9 = "fem.keys=9";
    assert_int_equal(vc_design_load("data/designs/grand_key.ini", NULL, 0, &df, &err), VC_OK);
    assert_int_equal(df->d.fem.keys, 1);
    double half_h = df->d.iron.height_m / 2;
    vc_design_free(&df);
    assert_int_equal(vc_design_load("data/designs/grand_key.ini", &set9, 1, &df, &err), VC_OK);
    assert_int_equal(df->d.fem.keys, 9);
    vc_design_free(&df);
    double r1 = mesh_half_size("--set fem.keys=1"), r9 = mesh_half_size("--set fem.keys=9");
    printf("# far box half-size %.6g m at 1 key, %.6g m at 9\n", r1, r9);
    assert_true(half_h > 19e-3);
    assert_true(fabs(r1 - 5 * half_h) < 1e-9); /* one key: the height (iron.height / 2) dominates */
    assert_true(fabs(r9 - 5 * (19e-3 + 4 * 9.05e-3)) < 1e-9);
}

/* The default design as `vcoil fem DESIGN --set fem.keys=N` models it (quarter
 * model, A = 0 on a box of half-size 5 times the device's half-extent,
 * src/cli/cli_geom.c) at N = 1, 3, 5, 9: the figures of docs/fem.md "A row of
 * keys" (size_scale 1.5 here; the docs quote size_scale 1). Checked: the
 * middle key's field falls with N towards the periodic row's, the outer key
 * keeps more than the middle one, and the right wall's section (pure iron,
 * above 1.2 T, where the gap and magnet columns carry about 0.7 T) carries less at
 * N > 1 than for one key: the row's flux returns through the two end walls
 * only, and it is one gap's flux, not N. */
static void test_row_default_design(void **state)
{
    (void)state;
    const int ns[4] = {1, 3, 5, 9};
    double mid_prev = INFINITY, wall1 = 0.0;
    for (int c = 0; c < 4; c++) {
        vc_fem_actuator_in in;
        row_in(&in, ns[c], VC_SYM_QUARTER, 1.5);
        vc_mesh_geom *g = &in.geom;
        double face = 0.5 * g->coil_thickness + g->coil_clearance;
        double half_w = 0.5 * (ns[c] - 1) * (2 * face + g->magnet_thickness) + face +
                        g->magnet_thickness + g->iron_thickness;
        double half_h = fmax(0.5 * g->iron_height, 0.5 * g->magnet_gap + g->magnet_height);
        g->outer_circle = 0;
        g->outer_radius = 5 * fmax(half_w, half_h);
        in.open_boundary = 0;
        vc_fem_actuator_out o;
        solve(&in, &o);
        int mid = ns[c] / 2;
        printf("# default design, N = %d (%d tri): middle key <Bx> %.4f T (centre %.4f), Kf "
               "%.2f N/A; outer key <Bx> %.4f T, Kf %.2f N/A; wall %.3f T, far peak %.3f T\n",
               ns[c], o.triangles, o.key[mid].B_gap_mean_T, o.key[mid].B_gap_center_T,
               o.key[mid].Kf_N_per_A, o.key[0].B_gap_mean_T, o.key[0].Kf_N_per_A,
               o.B_wall_mid_T, o.B_iron_far_max_T);
        assert_true(o.key[mid].B_gap_mean_T < mid_prev);
        mid_prev = o.key[mid].B_gap_mean_T;
        if (ns[c] > 1)
            assert_true(o.key[0].B_gap_mean_T > 1.02 * o.key[mid].B_gap_mean_T);
        assert_true(o.B_wall_mid_T > 1.2);
        if (ns[c] == 1)
            wall1 = o.B_wall_mid_T;
        else
            assert_true(o.B_wall_mid_T < wall1);
    }
}

/* Meshing a row where coil.window equals magnet.gap: between a bundle's side
 * and the magnet face the gap strip holds a rectangle whose centre is the
 * strip's label point, and Delaunay refinement puts a vertex exactly there
 * (the circumcentre of the rectangle's half). That vertex touches no
 * constraint, so the region is still found (it failed with "label point
 * (0.0106, 0) of region 'gap_2' lies on a boundary" before): every gap strip
 * gets the area of its rectangle less the two bundles. */
static void test_label_on_refinement_vertex(void **state)
{
    (void)state;
    vc_mesh_geom g;
    vc_mesh_geom_default(&g);
    g.n_keys = 3;
    g.symmetry = VC_SYM_HALF;
    g.magnet_height = g.coil_height = 36e-3;
    g.magnet_gap = g.coil_window = 1e-3;
    g.iron_height = 73e-3;
    g.outer_radius = 0.2;
    vc_mesh_opts o;
    vc_mesh_opts_default(&o);
    o.size_scale = 2.0;
    vc_mesh *m = NULL;
    vc_error err;
    if (vc_mesh_build(&g, &o, &m, &err) != VC_OK)
        fail_msg("%s", err.msg);
    double face = 0.5 * g.coil_thickness + g.coil_clearance;
    double strip = 2 * face * 2 * (0.5 * g.magnet_gap + g.magnet_height);
    double coils = 2 * g.coil_thickness * g.coil_height;
    int r = vc_mesh_region_find(m, "gap_2");
    assert_true(r >= 0);
    double area = 0.0;
    for (int t = 0; t < m->n_tri; t++) {
        if (m->tri_region[t] != r)
            continue;
        const double *a = &m->xy[2 * m->tri[3 * t]], *b = &m->xy[2 * m->tri[3 * t + 1]],
                     *c = &m->xy[2 * m->tri[3 * t + 2]];
        area += 0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]));
    }
    assert_true(rel(area, strip - coils) < 1e-9);
    vc_mesh_free(&m);
}

int main(void)
{
    gsl_set_error_handler_off(); /* the library's precondition (docs/architecture.md) */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_row_symmetry_models),
        cmocka_unit_test(test_row_circuit),
        cmocka_unit_test(test_single_key_unchanged),
        cmocka_unit_test(test_design_key),
        cmocka_unit_test(test_row_default_design),
        cmocka_unit_test(test_label_on_refinement_vertex),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
