/* test_mesh.c - geometry, CGAL meshing, mesh I/O and point location, against known answers. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>
#include <gsl/gsl_errno.h>

#include "mesh/mesh.h"

static const double PI = 3.14159265358979323846;

/* ---- helpers ------------------------------------------------------------ */

static vc_mesh *mesh_of(const vc_mesh_geom *g, double size_scale)
{
    vc_pslg *p = NULL;
    vc_error err;
    vc_error_clear(&err);
    vc_status st = vc_geom_build(g, &p, &err);
    if (st != VC_OK)
        fail_msg("vc_geom_build: %s", err.msg);
    vc_mesh_opts o;
    vc_mesh_opts_default(&o);
    o.size_scale = size_scale;
    vc_mesh *m = NULL;
    st = vc_mesh_generate(p, &o, &m, &err);
    vc_pslg_free(&p);
    if (st != VC_OK)
        fail_msg("vc_mesh_generate: %s", err.msg);
    return m;
}

static double tri_area(const vc_mesh *m, int t)
{
    const double *a = m->xy + 2 * m->tri[3 * t], *b = m->xy + 2 * m->tri[3 * t + 1],
                 *c = m->xy + 2 * m->tri[3 * t + 2];
    return 0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]));
}

static double region_area(const vc_mesh *m, const char *name)
{
    int r = vc_mesh_region_find(m, name);
    if (r < 0)
        return -1.0;
    double s = 0.0;
    for (int t = 0; t < m->n_tri; t++) {
        if (m->tri_region[t] == r)
            s += tri_area(m, t);
    }
    return s;
}

static double total_area(const vc_mesh *m)
{
    double s = 0.0;
    for (int t = 0; t < m->n_tri; t++)
        s += tri_area(m, t);
    return s;
}

/* The same chord count as geometry.c: a quarter arc in ceil(pi R / (2 h_far)) >= 4 chords. */
static int quarter_chords(const vc_mesh_geom *g)
{
    int nq = (int)ceil(0.5 * PI * g->outer_radius / g->h_far);
    return nq < 4 ? 4 : nq;
}

/* Area inside the outer boundary for the model's symmetry. */
static double domain_area(const vc_mesh_geom *g)
{
    double R = g->outer_radius;
    double quarter;
    if (g->outer_circle) {
        int nq = quarter_chords(g);
        quarter = nq * 0.5 * R * R * sin(0.5 * PI / nq); /* polyline, exactly */
    } else {
        quarter = R * R;
    }
    return quarter * (g->symmetry == VC_SYM_QUARTER ? 1 : g->symmetry == VC_SYM_HALF ? 2 : 4);
}

static void expect_rel(double got, double want, double rel, const char *what)
{
    if (!(fabs(got - want) <= rel * fabs(want)))
        fail_msg("%s: got %.17g, want %.17g (rel err %.3g > %.3g)", what, got, want,
                 fabs(got - want) / fabs(want), rel);
}

/* ---- areas -------------------------------------------------------------- */

typedef struct {
    vc_symmetry sym;
    int circle;
} model_case;

static const model_case models[] = {
    {VC_SYM_QUARTER, 1}, {VC_SYM_QUARTER, 0}, {VC_SYM_HALF, 1},
    {VC_SYM_HALF, 0},    {VC_SYM_FULL, 1},    {VC_SYM_FULL, 0},
};

/* Region areas against the analytic rectangles (1e-12 relative: only rounding
 * in the sum of ~10^4 exact-vertex triangles), air against the domain minus
 * the pieces. Also: every triangle CCW and tagged. */
static void test_region_areas(void **state)
{
    (void)state;
    for (size_t c = 0; c < sizeof models / sizeof models[0]; c++) {
        vc_mesh_geom g;
        vc_mesh_geom_default(&g);
        g.symmetry = models[c].sym;
        g.outer_circle = models[c].circle;
        vc_mesh *m = mesh_of(&g, 1.5);
        /* fraction of each piece kept: x >= 0 halves the strip and the bundles */
        double fx = g.symmetry == VC_SYM_FULL ? 1.0 : 0.5;
        double fy = g.symmetry == VC_SYM_QUARTER ? 0.5 : 1.0;
        int nb = g.symmetry == VC_SYM_QUARTER ? 1 : 2;     /* bundles kept */
        int nm = g.symmetry == VC_SYM_FULL ? 4 : nb;       /* magnets kept */
        double t = g.coil_thickness, face = 0.5 * t + g.coil_clearance;
        double ym1 = 0.5 * g.magnet_gap + g.magnet_height;
        double coil = fx * t * g.coil_height;
        double gap = fx * fy * 2 * face * 2 * ym1 - nb * coil;
        double mag = g.magnet_thickness * g.magnet_height;
        double iron = fy * g.iron_thickness * g.iron_height;
        double pocket = fy * g.magnet_thickness * g.magnet_gap;
        int ni = g.symmetry == VC_SYM_FULL ? 2 : 1;
        double air = domain_area(&g) - gap - nb * coil - nm * mag - ni * (iron + pocket);

        expect_rel(region_area(m, "coil_upper"), coil, 1e-12, "coil_upper");
        expect_rel(region_area(m, "gap"), gap, 1e-12, "gap");
        expect_rel(region_area(m, "magnet_upper_right"), mag, 1e-12, "magnet_upper_right");
        expect_rel(region_area(m, "iron_right"), iron, 1e-12, "iron_right");
        expect_rel(region_area(m, "air_pocket_right"), pocket, 1e-12, "air_pocket_right");
        expect_rel(region_area(m, "air"), air, 1e-12, "air");
        expect_rel(total_area(m), domain_area(&g), 1e-12, "domain");
        if (nb == 2)
            expect_rel(region_area(m, "coil_lower"), coil, 1e-12, "coil_lower");
        else
            assert_int_equal(vc_mesh_region_find(m, "coil_lower"), -1);
        if (nm == 4) {
            expect_rel(region_area(m, "magnet_lower_left"), mag, 1e-12, "magnet_lower_left");
            expect_rel(region_area(m, "magnet_upper_left"), mag, 1e-12, "magnet_upper_left");
            expect_rel(region_area(m, "iron_left"), iron, 1e-12, "iron_left");
        } else {
            assert_int_equal(vc_mesh_region_find(m, "iron_left"), -1);
        }
        for (int k = 0; k < m->n_tri; k++) {
            if (!(tri_area(m, k) > 0.0))
                fail_msg("triangle %d is not counter-clockwise", k);
            if (m->tri_region[k] < 0 || m->tri_region[k] >= m->n_regions)
                fail_msg("triangle %d has region %d", k, m->tri_region[k]);
            for (int j = 0; j < 3; j++)
                assert_true(m->tri[3 * k + j] >= 0 && m->tri[3 * k + j] < m->n_nodes);
        }
        vc_mesh_free(&m);
        assert_null(m);
    }
}

/* Region attributes: kinds, magnetisation, current sign. */
static void test_region_attributes(void **state)
{
    (void)state;
    vc_mesh_geom g;
    vc_mesh_geom_default(&g);
    g.symmetry = VC_SYM_FULL;
    vc_pslg *p = NULL;
    vc_error err;
    assert_int_equal(vc_geom_build(&g, &p, &err), VC_OK);
    static const struct {
        const char *name;
        vc_region_kind kind;
        double mx;
        int sign;
    } want[] = {
        {"air", VC_REGION_AIR, 0, 0},
        {"gap", VC_REGION_AIR, 0, 0},
        {"coil_upper", VC_REGION_COIL, 0, 1},
        {"coil_lower", VC_REGION_COIL, 0, -1},
        {"magnet_upper_right", VC_REGION_MAGNET, 1, 0},
        {"magnet_lower_right", VC_REGION_MAGNET, -1, 0},
        {"magnet_upper_left", VC_REGION_MAGNET, 1, 0},
        {"magnet_lower_left", VC_REGION_MAGNET, -1, 0},
        {"iron_right", VC_REGION_IRON, 0, 0},
        {"iron_left", VC_REGION_IRON, 0, 0},
        {"air_pocket_right", VC_REGION_AIR, 0, 0},
        {"air_pocket_left", VC_REGION_AIR, 0, 0},
    };
    assert_int_equal(p->n_regions, (int)(sizeof want / sizeof want[0]));
    for (int r = 0; r < p->n_regions; r++) {
        assert_string_equal(p->region[r].name, want[r].name);
        assert_int_equal(p->region[r].kind, want[r].kind);
        assert_true(p->region[r].mag_dir[0] == want[r].mx);
        assert_true(p->region[r].mag_dir[1] == 0.0);
        assert_int_equal(p->region[r].current_sign, want[r].sign);
    }
    vc_pslg_free(&p);
    vc_pslg_free(&p); /* NULL is fine */
}

/* Area of [x0,x1] x [y0,y1] inside the kept half-planes. */
static double kept_area(vc_symmetry s, double x0, double y0, double x1, double y1)
{
    if (s != VC_SYM_FULL)
        x0 = fmax(x0, 0.0);
    if (s == VC_SYM_QUARTER)
        y0 = fmax(y0, 0.0);
    return x1 > x0 && y1 > y0 ? (x1 - x0) * (y1 - y0) : 0.0;
}

/* Corner cases of the layout, each meshed and checked region by region
 * against rectangle areas computed here independently (1e-12 relative):
 * touching bundles and magnets (window 0, gap 0), a bundle taller than the
 * magnets, a coil pushed beyond the magnets, a short and a tall iron wall,
 * edges that coincide (coil top = magnet top). */
static void test_geometry_variants(void **state)
{
    (void)state;
    static const struct {
        const char *what;
        vc_symmetry sym;
        double window, mgap, coil_h, mag_h, iron_h, pos;
    } cases[] = {
        {"window 0, gap 0", VC_SYM_QUARTER, 0, 0, 19.8e-3, 20e-3, 43e-3, 0},
        {"window 0, gap 0, half", VC_SYM_HALF, 0, 0, 19.8e-3, 20e-3, 43e-3, 3e-3},
        {"tall bundle", VC_SYM_QUARTER, 3e-3, 3e-3, 25e-3, 20e-3, 43e-3, 0},
        {"coil beyond magnets", VC_SYM_HALF, 3e-3, 3e-3, 19.8e-3, 20e-3, 43e-3, 7e-3},
        {"coil down, full", VC_SYM_FULL, 3e-3, 3e-3, 19.8e-3, 20e-3, 43e-3, -7e-3},
        {"short iron", VC_SYM_HALF, 3e-3, 3e-3, 19.8e-3, 20e-3, 10e-3, 0},
        {"tall iron", VC_SYM_QUARTER, 3e-3, 3e-3, 19.8e-3, 20e-3, 60e-3, 0},
        {"coil top on magnet top", VC_SYM_QUARTER, 3e-3, 3e-3, 20e-3, 20e-3, 43e-3, 0},
        {"bundle across y = 0", VC_SYM_HALF, 3e-3, 3e-3, 19.8e-3, 20e-3, 43e-3, 2e-3},
    };
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        vc_mesh_geom g;
        vc_mesh_geom_default(&g);
        g.symmetry = cases[c].sym;
        g.coil_window = cases[c].window;
        g.magnet_gap = cases[c].mgap;
        g.coil_height = cases[c].coil_h;
        g.magnet_height = cases[c].mag_h;
        g.iron_height = cases[c].iron_h;
        g.position = cases[c].pos;
        vc_mesh *m = mesh_of(&g, 2.0);
        vc_symmetry s = g.symmetry;
        double t = g.coil_thickness, face = 0.5 * t + g.coil_clearance;
        double xi0 = face + g.magnet_thickness, xi1 = xi0 + g.iron_thickness;
        double ym0 = 0.5 * g.magnet_gap, ym1 = ym0 + g.magnet_height;
        double yc0 = 0.5 * g.coil_window + g.position, yc1 = yc0 + g.coil_height;
        double yl0 = -0.5 * g.coil_window - g.coil_height + g.position,
               yl1 = -0.5 * g.coil_window + g.position;
        double gt = fmax(ym1, yc1), gb = fmin(-ym1, yl0), yi = 0.5 * g.iron_height;
        double cu = kept_area(s, -0.5 * t, yc0, 0.5 * t, yc1);
        double cl = s == VC_SYM_QUARTER ? 0.0 : kept_area(s, -0.5 * t, yl0, 0.5 * t, yl1);
        double gap = kept_area(s, -face, gb, face, gt) - cu - cl;
        double mag = kept_area(s, face, ym0, xi0, ym1);
        double iron = kept_area(s, xi0, -yi, xi1, yi);
        double pocket = kept_area(s, face, -ym0, xi0, ym0);
        char what[128];
        snprintf(what, sizeof what, "%s: coil_upper", cases[c].what);
        expect_rel(region_area(m, "coil_upper"), cu, 1e-12, what);
        if (cl > 0) {
            snprintf(what, sizeof what, "%s: coil_lower", cases[c].what);
            expect_rel(region_area(m, "coil_lower"), cl, 1e-12, what);
        }
        snprintf(what, sizeof what, "%s: gap", cases[c].what);
        expect_rel(region_area(m, "gap"), gap, 1e-12, what);
        snprintf(what, sizeof what, "%s: magnet", cases[c].what);
        expect_rel(region_area(m, "magnet_upper_right"), mag, 1e-12, what);
        snprintf(what, sizeof what, "%s: iron", cases[c].what);
        expect_rel(region_area(m, "iron_right"), iron, 1e-12, what);
        if (pocket > 0) {
            snprintf(what, sizeof what, "%s: pocket", cases[c].what);
            expect_rel(region_area(m, "air_pocket_right"), pocket, 1e-12, what);
        } else {
            assert_int_equal(vc_mesh_region_find(m, "air_pocket_right"), -1);
        }
        snprintf(what, sizeof what, "%s: domain", cases[c].what);
        expect_rel(total_area(m), domain_area(&g), 1e-12, what);
        assert_true(m->min_angle_deg >= 20.6);
        vc_mesh_free(&m);
    }
}

/* Several actuators in a row sharing magnets: every region present exactly
 * when its rectangle meets the kept half-planes, with the rectangle's kept area
 * (1e-12 relative), magnetisation by row, current sign by bundle. */
static void test_multi_key(void **state)
{
    (void)state;
    static const struct {
        int n;
        vc_symmetry sym;
    } cases[] = {{3, VC_SYM_FULL}, {2, VC_SYM_HALF}, {4, VC_SYM_QUARTER}, {3, VC_SYM_HALF}};
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        vc_mesh_geom g;
        vc_mesh_geom_default(&g);
        g.n_keys = cases[c].n;
        g.symmetry = cases[c].sym;
        if (g.symmetry != VC_SYM_QUARTER)
            g.position = 1.5e-3;
        vc_mesh *m = mesh_of(&g, 2.0);
        vc_symmetry s = g.symmetry;
        int n = g.n_keys, nreg = 1; /* air */
        double t = g.coil_thickness, face = 0.5 * t + g.coil_clearance, D = g.magnet_thickness;
        double pitch = 2 * face + D, x0 = -0.5 * (n - 1) * pitch; /* first gap centre */
        double ym0 = 0.5 * g.magnet_gap, ym1 = ym0 + g.magnet_height;
        double yc0 = 0.5 * g.coil_window + g.position, yc1 = yc0 + g.coil_height;
        double yl0 = -0.5 * g.coil_window - g.coil_height + g.position,
               yl1 = -0.5 * g.coil_window + g.position;
        double gt = fmax(ym1, yc1), gb = fmin(-ym1, yl0), yi = 0.5 * g.iron_height;
        char name[32];
        for (int k = 0; k < n; k++) {
            double xc = x0 + k * pitch;
            double cu = kept_area(s, xc - 0.5 * t, yc0, xc + 0.5 * t, yc1);
            double cl = s == VC_SYM_QUARTER ? 0 : kept_area(s, xc - 0.5 * t, yl0, xc + 0.5 * t, yl1);
            double gap = kept_area(s, xc - face, gb, xc + face, gt);
            snprintf(name, sizeof name, "gap_%d", k);
            if (gap > 0) {
                expect_rel(region_area(m, name), gap - cu - cl, 1e-12, name);
                nreg++;
            } else {
                assert_int_equal(vc_mesh_region_find(m, name), -1);
            }
            for (int lower = 0; lower < 2; lower++) {
                double a = lower ? cl : cu;
                snprintf(name, sizeof name, "coil_%s_%d", lower ? "lower" : "upper", k);
                int r = vc_mesh_region_find(m, name);
                if (a > 0) {
                    assert_true(r >= 0);
                    expect_rel(region_area(m, name), a, 1e-12, name);
                    assert_int_equal(m->region[r].current_sign, lower ? -1 : 1);
                    nreg++;
                } else {
                    assert_int_equal(r, -1);
                }
            }
        }
        for (int j = 0; j <= n; j++) {
            double xa = x0 - face - D + j * pitch, xb = xa + D;
            for (int lower = 0; lower < 2; lower++) {
                double a = kept_area(s, xa, lower ? -ym1 : ym0, xb, lower ? -ym0 : ym1);
                snprintf(name, sizeof name, "magnet_%s_%d", lower ? "lower" : "upper", j);
                int r = vc_mesh_region_find(m, name);
                if (a > 0) {
                    assert_true(r >= 0);
                    expect_rel(region_area(m, name), a, 1e-9, name); /* pitch sums round */
                    assert_true(m->region[r].mag_dir[0] == (lower ? -1.0 : 1.0));
                    nreg++;
                } else {
                    assert_int_equal(r, -1);
                }
            }
            double pa = kept_area(s, xa, -ym0, xb, ym0);
            snprintf(name, sizeof name, "air_pocket_%d", j);
            if (pa > 0) {
                expect_rel(region_area(m, name), pa, 1e-9, name);
                nreg++;
            }
        }
        double iron = kept_area(s, 0, -yi, g.iron_thickness, yi);
        expect_rel(region_area(m, "iron_right"), iron, 1e-9, "iron_right");
        nreg += 1 + (s == VC_SYM_FULL);
        assert_int_equal(m->n_regions, nreg);
        expect_rel(total_area(m), domain_area(&g), 1e-12, "domain");
        assert_true(m->min_angle_deg >= 20.6);
        vc_mesh_free(&m);
    }
    vc_mesh_geom g;
    vc_mesh_geom_default(&g);
    g.n_keys = VC_MESH_MAX_KEYS + 1;
    vc_pslg *p = NULL;
    vc_error err;
    assert_int_equal(vc_geom_build(&g, &p, &err), VC_ERR_INPUT);
    g.n_keys = VC_MESH_MAX_KEYS;
    g.outer_radius = 0.08; /* 16 keys reach x = 87 mm */
    assert_int_equal(vc_geom_build(&g, &p, &err), VC_ERR_INPUT);
    g.outer_radius = 0.5;
    assert_int_equal(vc_geom_build(&g, &p, &err), VC_OK);
    vc_pslg_free(&p);
}

/* The layout names every region the mesh has: for rows of 1 to 4 keys in each
 * symmetry, piece by piece, the region it points at has the name the builder
 * gives that piece (the historical names, an independent key), the right kind,
 * and the meshed area of the piece's rectangle cut by the symmetry (the gap
 * strip less its bundles; 1e-9 relative); a piece the symmetry removes points
 * nowhere and has no area kept. The gap centres and the device's extent match
 * the pitch formula (1e-15 m). A mesh of another geometry is refused. */
static void test_layout(void **state)
{
    (void)state;
    static const struct {
        int n;
        vc_symmetry sym;
    } cases[] = {{1, VC_SYM_QUARTER}, {1, VC_SYM_FULL}, {3, VC_SYM_HALF}, {4, VC_SYM_QUARTER},
                 {2, VC_SYM_FULL}};
    vc_error err;
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        vc_mesh_geom g;
        vc_mesh_geom_default(&g);
        g.n_keys = cases[c].n;
        g.symmetry = cases[c].sym;
        if (g.symmetry != VC_SYM_QUARTER)
            g.position = -1.0e-3;
        vc_mesh_layout l;
        assert_int_equal(vc_mesh_layout_build(&g, &l, &err), VC_OK);
        vc_mesh *m = mesh_of(&g, 2.0);
        assert_int_equal(vc_mesh_layout_check(&l, m, &err), VC_OK);
        assert_int_equal(l.n_regions, m->n_regions);
        int n = g.n_keys;
        double face = 0.5 * g.coil_thickness + g.coil_clearance, D = g.magnet_thickness;
        double pitch = 2 * face + D;
        for (int k = 0; k < n; k++)
            assert_true(fabs(l.key_x_m[k] - (k - 0.5 * (n - 1)) * pitch) < 1e-15);
        double xi1 = 0.5 * (n - 1) * pitch + face + D + g.iron_thickness;
        assert_true(fabs(l.extent_m[2] - xi1) < 1e-15 && fabs(l.extent_m[0] + xi1) < 1e-15);
        for (int i = 0; i < l.n_pieces; i++) {
            const vc_layout_piece *p = &l.piece[i];
            const double *q = p->rect_m;
            double a = kept_area(g.symmetry, q[0], q[1], q[2], q[3]);
            char name[32] = "";
            int multi = n > 1, lower = p->role == VC_ROLE_COIL_LOWER ||
                                       p->role == VC_ROLE_MAGNET_LOWER;
            const char *ul = lower ? "lower" : "upper", *side = p->key ? "right" : "left";
            switch (p->role) {
            case VC_ROLE_AIR: snprintf(name, sizeof name, "air"); break;
            case VC_ROLE_GAP:
                snprintf(name, sizeof name, multi ? "gap_%d" : "gap", p->key);
                /* less the bundles inside it */
                for (int b = 0; b < 2; b++) {
                    const vc_layout_piece *cb = vc_mesh_layout_find(
                        &l, b ? VC_ROLE_COIL_LOWER : VC_ROLE_COIL_UPPER, p->key);
                    a -= kept_area(g.symmetry, cb->rect_m[0], cb->rect_m[1], cb->rect_m[2],
                                   cb->rect_m[3]);
                }
                break;
            case VC_ROLE_COIL_UPPER:
            case VC_ROLE_COIL_LOWER:
                if (multi)
                    snprintf(name, sizeof name, "coil_%s_%d", ul, p->key);
                else
                    snprintf(name, sizeof name, "coil_%s", ul);
                break;
            case VC_ROLE_MAGNET_UPPER:
            case VC_ROLE_MAGNET_LOWER:
                if (multi)
                    snprintf(name, sizeof name, "magnet_%s_%d", ul, p->key);
                else
                    snprintf(name, sizeof name, "magnet_%s_%s", ul, side);
                break;
            case VC_ROLE_IRON_RIGHT: snprintf(name, sizeof name, "iron_right"); break;
            case VC_ROLE_IRON_LEFT: snprintf(name, sizeof name, "iron_left"); break;
            case VC_ROLE_AIR_POCKET:
                if (multi)
                    snprintf(name, sizeof name, "air_pocket_%d", p->key);
                else
                    snprintf(name, sizeof name, "air_pocket_%s", side);
                break;
            }
            assert_int_equal(p->region, vc_mesh_region_find(m, name));
            assert_true(vc_mesh_layout_region(&l, p->role, p->key) == p->region);
            if (p->role == VC_ROLE_AIR)
                continue;
            if (p->region < 0) {
                assert_true(kept_area(g.symmetry, q[0], q[1], q[2], q[3]) == 0.0);
                continue;
            }
            expect_rel(region_area(m, name), a, 1e-9, name);
        }
        assert_null(vc_mesh_layout_find(&l, VC_ROLE_COIL_UPPER, n));
        assert_int_equal(vc_mesh_layout_region(&l, VC_ROLE_GAP, -1), -1);
        /* another geometry's layout does not fit this mesh */
        g.n_keys = n + 1;
        assert_int_equal(vc_mesh_layout_build(&g, &l, &err), VC_OK);
        assert_int_equal(vc_mesh_layout_check(&l, m, &err), VC_ERR_INPUT);
        vc_mesh_free(&m);
    }
    vc_mesh_geom g;
    vc_mesh_geom_default(&g);
    vc_mesh_layout l;
    g.coil_height = -1;
    assert_int_equal(vc_mesh_layout_build(&g, &l, &err), VC_ERR_INPUT);
}

/* The geometry of the shipped design: the bundle, window and clearance as the
 * file gives them, D = (14 - 2.1 - 2) / 2 = 4.95 mm from the key width, and the
 * auto outer radius 5 times the larger half-extent (iron.height / 2, 23.5 mm: the
 * iron's half height beats the 19 mm half-width); with fem.keys = 3 the half-width,
 * 19 + 9.05 mm, wins. An explicit radius is kept; a key too narrow for the
 * coil is refused. */
static void test_geom_from_design(void **state)
{
    (void)state;
    vc_design_file *df = NULL;
    vc_error err;
    assert_int_equal(vc_design_load("data/designs/grand_key.ini", NULL, 0, &df, &err), VC_OK);
    vc_mesh_geom g;
    assert_int_equal(vc_mesh_geom_from_design(&df->d, 0.0, -1, &g, &err), VC_OK);
    assert_true(fabs(g.coil_height - 19.8e-3) < 1e-15 && fabs(g.coil_thickness - 2.1e-3) < 1e-15);
    assert_true(fabs(g.magnet_thickness - 4.95e-3) < 1e-12);
    assert_true(fabs(g.iron_thickness - 12e-3) < 1e-15 && g.symmetry == VC_SYM_QUARTER);
    assert_true(df->d.iron.height_m / 2 > 19e-3);
    assert_true(fabs(g.outer_radius - 5 * df->d.iron.height_m / 2) < 1e-12);
    assert_int_equal(g.outer_circle, 1); /* fem.outer = open */
    df->d.fem.outer = VC_OUTER_BOX;
    assert_int_equal(vc_mesh_geom_from_design(&df->d, 0.0, -1, &g, &err), VC_OK);
    assert_int_equal(g.outer_circle, 0);
    df->d.fem.outer = VC_OUTER_OPEN;
    assert_int_equal(vc_mesh_geom_from_design(&df->d, 1e-3, VC_SYM_HALF, &g, &err), VC_OK);
    assert_true(g.symmetry == VC_SYM_HALF && g.position == 1e-3);
    df->d.fem.keys = 3;
    assert_int_equal(vc_mesh_geom_from_design(&df->d, 0.0, -1, &g, &err), VC_OK);
    assert_true(fabs(g.outer_radius - 5 * (19e-3 + 9.05e-3)) < 1e-12);
    df->d.fem.outer_radius_m = 0.2;
    assert_int_equal(vc_mesh_geom_from_design(&df->d, 0.0, -1, &g, &err), VC_OK);
    assert_true(g.outer_radius == 0.2);
    df->d.key.width_m = 4e-3;
    assert_int_equal(vc_mesh_geom_from_design(&df->d, 0.0, -1, &g, &err), VC_ERR_INPUT);
    vc_design_free(&df);
}

/* The quarter model is a quarter of the full one, region by region. */
static void test_quarter_is_quarter(void **state)
{
    (void)state;
    vc_mesh_geom g;
    vc_mesh_geom_default(&g);
    vc_mesh *q = mesh_of(&g, 1.5);
    g.symmetry = VC_SYM_FULL;
    vc_mesh *f = mesh_of(&g, 1.5);
    expect_rel(4 * total_area(q), total_area(f), 1e-12, "domain");
    expect_rel(4 * region_area(q, "gap"), region_area(f, "gap"), 1e-12, "gap");
    expect_rel(4 * region_area(q, "coil_upper"),
               region_area(f, "coil_upper") + region_area(f, "coil_lower"), 1e-12,
               "coil");
    expect_rel(4 * region_area(q, "iron_right"),
               region_area(f, "iron_right") + region_area(f, "iron_left"), 1e-12, "iron");
    expect_rel(4 * region_area(q, "air"), region_area(f, "air"), 1e-12, "air");
    vc_mesh_free(&q);
    vc_mesh_free(&f);
}

/* ---- quality and sizes -------------------------------------------------- */

static double max_edge(const vc_mesh *m, int t)
{
    double h = 0.0;
    for (int k = 0; k < 3; k++) {
        const double *a = m->xy + 2 * m->tri[3 * t + k], *b = m->xy + 2 * m->tri[3 * t + (k + 1) % 3];
        h = fmax(h, hypot(b[0] - a[0], b[1] - a[1]));
    }
    return h;
}

/* Every input angle of the actuator PSLG is 90 degrees or more (rectangles,
 * T-junctions, circle chords meeting at ~175 degrees and the axes at > 90), so
 * CGAL's bound B = 0.125 (20.70 degrees) must hold on every triangle: assert
 * >= 20.6 (the reported min_angle_deg and a recomputation). Sizes: the longest
 * edge of every triangle respects its region's h_max times size_scale. */
static void test_quality_and_size(void **state)
{
    (void)state;
    vc_mesh_geom g;
    vc_mesh_geom_default(&g);
    g.symmetry = VC_SYM_HALF;
    const double s = 0.8;
    vc_mesh *m = mesh_of(&g, s);
    assert_true(m->min_angle_deg >= 20.6);
    double amin = 180.0, air_max = 0.0;
    for (int t = 0; t < m->n_tri; t++) {
        for (int k = 0; k < 3; k++) {
            const double *u = m->xy + 2 * m->tri[3 * t + k],
                         *v = m->xy + 2 * m->tri[3 * t + (k + 1) % 3],
                         *w = m->xy + 2 * m->tri[3 * t + (k + 2) % 3];
            double ex = v[0] - u[0], ey = v[1] - u[1], fx = w[0] - u[0], fy = w[1] - u[1];
            amin = fmin(amin, atan2(fabs(ex * fy - ey * fx), ex * fx + ey * fy) * 180.0 / PI);
        }
        const vc_region *r = &m->region[m->tri_region[t]];
        double h = max_edge(m, t);
        if (h > r->h_max_m * s * (1 + 1e-9))
            fail_msg("triangle %d in %s: edge %g > %g", t, r->name, h, r->h_max_m * s);
        if (strcmp(r->name, "air") == 0)
            air_max = fmax(air_max, h);
    }
    assert_true(fabs(amin - m->min_angle_deg) < 1e-9);
    /* grading: the far air is much coarser than h_air near the device */
    assert_true(air_max > 2.0 * g.h_air * s);
    assert_true(air_max <= g.h_far * s * (1 + 1e-9));
    vc_mesh_free(&m);
}

/* The size criterion exactly: every triangle's longest edge is within the
 * edge bound at its centroid, min(region h_max, h0 + grading * distance to
 * each grading source) * size_scale, recomputed here from the PSLG; and the
 * bound is not loose: the mean ratio edge / bound is above 0.5. */
static void test_size_field(void **state)
{
    (void)state;
    vc_mesh_geom g;
    vc_mesh_geom_default(&g);
    g.symmetry = VC_SYM_HALF;
    g.position = 1e-3;
    vc_pslg *p = NULL;
    vc_error err;
    assert_int_equal(vc_geom_build(&g, &p, &err), VC_OK);
    assert_true(p->n_grade > 10 && p->grading == g.grading);
    vc_mesh_opts o;
    vc_mesh_opts_default(&o);
    o.size_scale = 0.9;
    vc_mesh *m = NULL;
    assert_int_equal(vc_mesh_generate(p, &o, &m, &err), VC_OK);
    double ratio_sum = 0.0;
    for (int t = 0; t < m->n_tri; t++) {
        double cx = 0, cy = 0;
        for (int k = 0; k < 3; k++) {
            cx += m->xy[2 * m->tri[3 * t + k]] / 3.0;
            cy += m->xy[2 * m->tri[3 * t + k] + 1] / 3.0;
        }
        double h = m->region[m->tri_region[t]].h_max_m;
        for (int k = 0; k < p->n_grade; k++) {
            const double *q = p->grade + 5 * k;
            double dx = fmax(fmax(q[0] - cx, cx - q[2]), 0.0);
            double dy = fmax(fmax(q[1] - cy, cy - q[3]), 0.0);
            h = fmin(h, q[4] + p->grading * hypot(dx, dy));
        }
        h *= o.size_scale;
        double e = max_edge(m, t);
        if (e > h * (1 + 1e-9))
            fail_msg("triangle %d at (%g, %g): edge %g > bound %g", t, cx, cy, e, h);
        ratio_sum += e / h;
    }
    double mean = ratio_sum / m->n_tri;
    if (!(mean > 0.5))
        fail_msg("mean edge / bound %g: the mesh is much finer than asked", mean);
    vc_mesh_free(&m);
    vc_pslg_free(&p);
}

/* grading = 0: no grading sources, the air is meshed at h_air throughout (so
 * far more triangles than graded), every edge within its region's h_max. */
static void test_no_grading(void **state)
{
    (void)state;
    vc_mesh_geom g;
    vc_mesh_geom_default(&g);
    g.h_air = 5e-3; /* keep the ungraded far field affordable */
    vc_mesh *graded = mesh_of(&g, 1.0);
    g.grading = 0.0;
    vc_pslg *p = NULL;
    vc_error err;
    assert_int_equal(vc_geom_build(&g, &p, &err), VC_OK);
    assert_int_equal(p->n_grade, 0);
    assert_true(p->grading == 0.0);
    assert_true(p->region[0].h_max_m == g.h_air);
    vc_pslg_free(&p);
    vc_mesh *m = mesh_of(&g, 1.0);
    double air_max = 0.0;
    for (int t = 0; t < m->n_tri; t++) {
        const vc_region *r = &m->region[m->tri_region[t]];
        double h = max_edge(m, t);
        assert_true(h <= r->h_max_m * (1 + 1e-9));
        if (strcmp(r->name, "air") == 0)
            air_max = fmax(air_max, h);
    }
    assert_true(air_max > 0.5 * g.h_air);
    if (!(m->n_tri > graded->n_tri))
        fail_msg("ungraded %d triangles, graded %d", m->n_tri, graded->n_tri);
    vc_mesh_free(&m);
    vc_mesh_free(&graded);
}

/* Triangle count ~ 1 / size_scale^2: halving the scale gives 3.3x to 4.7x the
 * triangles (boundary layers and fixed input vertices keep it off exactly 4). */
static void test_refinement_count(void **state)
{
    (void)state;
    vc_mesh_geom g;
    vc_mesh_geom_default(&g);
    vc_mesh *a = mesh_of(&g, 1.0);
    vc_mesh *b = mesh_of(&g, 0.5);
    double ratio = (double)b->n_tri / (double)a->n_tri;
    if (!(ratio > 3.3 && ratio < 4.7))
        fail_msg("triangles %d -> %d: ratio %g, want about 4", a->n_tri, b->n_tri, ratio);
    vc_mesh_free(&a);
    vc_mesh_free(&b);
}

/* Triangles and nodes come in space-filling-curve order: across triangle edges
 * the node numbers differ by a small fraction of the node count on average
 * (CGAL's own order is the refinement order, about n / 3 apart). */
static void test_ordering(void **state)
{
    (void)state;
    vc_mesh_geom g;
    vc_mesh_geom_default(&g);
    vc_mesh *m = mesh_of(&g, 0.7);
    double sum = 0.0;
    for (int t = 0; t < m->n_tri; t++) {
        for (int k = 0; k < 3; k++)
            sum += abs(m->tri[3 * t + k] - m->tri[3 * t + (k + 1) % 3]);
    }
    double mean = sum / (3.0 * m->n_tri);
    if (!(mean < 0.01 * m->n_nodes))
        fail_msg("mean node-index gap %g for %d nodes", mean, m->n_nodes);
    vc_mesh_free(&m);
}

/* ---- boundary edges ----------------------------------------------------- */

static int cmp_ll(const void *a, const void *b)
{
    long long x = *(const long long *)a, y = *(const long long *)b;
    return (x > y) - (x < y);
}

static double edge_len(const vc_mesh *m, int e)
{
    const double *a = m->xy + 2 * m->edge[2 * e], *b = m->xy + 2 * m->edge[2 * e + 1];
    return hypot(b[0] - a[0], b[1] - a[1]);
}

/* SYM_X on x = 0, SYM_Y on y = 0, FAR on the outer boundary; tagged lengths add
 * up to the axis and perimeter lengths (1e-12 relative); every edge is a
 * directed edge of a triangle (domain on its left); every hull edge is tagged. */
static void test_boundary_edges(void **state)
{
    (void)state;
    for (size_t c = 0; c < sizeof models / sizeof models[0]; c++) {
        vc_mesh_geom g;
        vc_mesh_geom_default(&g);
        g.symmetry = models[c].sym;
        g.outer_circle = models[c].circle;
        vc_mesh *m = mesh_of(&g, 1.5);
        double R = g.outer_radius;
        int nq = quarter_chords(&g);
        double half_chord = 0.5 * PI / nq / 2;
        double len[4] = {0, 0, 0, 0};
        for (int e = 0; e < m->n_edges; e++) {
            const double *a = m->xy + 2 * m->edge[2 * e], *b = m->xy + 2 * m->edge[2 * e + 1];
            int tag = m->edge_tag[e];
            assert_true(tag >= VC_BND_SYM_X && tag <= VC_BND_FAR);
            len[tag] += edge_len(m, e);
            for (int k = 0; k < 2; k++) {
                const double *q = k ? b : a;
                if (tag == VC_BND_SYM_X)
                    assert_true(q[0] == 0.0);
                else if (tag == VC_BND_SYM_Y)
                    assert_true(q[1] == 0.0);
                else if (g.outer_circle) {
                    double r = hypot(q[0], q[1]);
                    assert_true(r <= R * (1 + 1e-12) && r >= R * cos(half_chord) * (1 - 1e-12));
                } else {
                    assert_true(fabs(fmax(fabs(q[0]), fabs(q[1])) - R) <= 1e-12 * R);
                }
            }
        }
        int nquarters = g.symmetry == VC_SYM_QUARTER ? 1 : g.symmetry == VC_SYM_HALF ? 2 : 4;
        double far = g.outer_circle ? nquarters * nq * 2 * R * sin(half_chord)
                                    : (g.symmetry == VC_SYM_QUARTER ? 2 * R
                                       : g.symmetry == VC_SYM_HALF ? 4 * R : 8 * R);
        expect_rel(len[VC_BND_FAR], far, 1e-12, "far boundary length");
        if (g.symmetry == VC_SYM_FULL)
            assert_true(len[VC_BND_SYM_X] == 0.0);
        else
            expect_rel(len[VC_BND_SYM_X], g.symmetry == VC_SYM_QUARTER ? R : 2 * R, 1e-12,
                       "x = 0 length");
        if (g.symmetry == VC_SYM_QUARTER)
            expect_rel(len[VC_BND_SYM_Y], R, 1e-12, "y = 0 length");
        else
            assert_true(len[VC_BND_SYM_Y] == 0.0);

        /* hull edges (undirected edges of exactly one triangle): all tagged here */
        long long *key = malloc(sizeof(long long) * 3 * (size_t)m->n_tri);
        assert_non_null(key);
        for (int t = 0; t < m->n_tri; t++) {
            for (int k = 0; k < 3; k++) {
                long long u = m->tri[3 * t + k], v = m->tri[3 * t + (k + 1) % 3];
                key[3 * t + k] = u < v ? u * m->n_nodes + v : v * m->n_nodes + u;
            }
        }
        qsort(key, 3 * (size_t)m->n_tri, sizeof *key, cmp_ll);
        int nhull = 0;
        for (int i = 0; i < 3 * m->n_tri;) {
            int j = i;
            while (j < 3 * m->n_tri && key[j] == key[i])
                j++;
            nhull += j - i == 1;
            i = j;
        }
        free(key);
        assert_int_equal(nhull, m->n_edges);
        /* each tagged edge must be (a, b) in some triangle, and no triangle may
         * hold (b, a): brute force over triangles, edges are few */
        for (int e = 0; e < m->n_edges; e++) {
            int a = m->edge[2 * e], b = m->edge[2 * e + 1], fwd = 0, rev = 0;
            for (int t = 0; t < m->n_tri; t++) {
                for (int k = 0; k < 3; k++) {
                    int u = m->tri[3 * t + k], v = m->tri[3 * t + (k + 1) % 3];
                    fwd += u == a && v == b;
                    rev += u == b && v == a;
                }
            }
            if (fwd != 1 || rev != 0)
                fail_msg("edge %d (%d, %d): in %d triangles forward, %d reversed", e, a, b, fwd,
                         rev);
        }
        vc_mesh_free(&m);
    }
}

/* ---- displacement ------------------------------------------------------- */

static void region_centroid(const vc_mesh *m, const char *name, double c[2])
{
    int r = vc_mesh_region_find(m, name);
    assert_true(r >= 0);
    double s = 0, sx = 0, sy = 0;
    for (int t = 0; t < m->n_tri; t++) {
        if (m->tri_region[t] != r)
            continue;
        double a = tri_area(m, t);
        double cx = 0, cy = 0;
        for (int k = 0; k < 3; k++) {
            cx += m->xy[2 * m->tri[3 * t + k]] / 3.0;
            cy += m->xy[2 * m->tri[3 * t + k] + 1] / 3.0;
        }
        s += a;
        sx += a * cx;
        sy += a * cy;
    }
    c[0] = sx / s;
    c[1] = sy / s;
}

/* A displaced coil (half model) moves each bundle's centroid by exactly the
 * position (1e-12 m: rounding only), keeps its area and leaves the magnets. */
static void test_displaced_coil(void **state)
{
    (void)state;
    vc_mesh_geom g;
    vc_mesh_geom_default(&g);
    g.symmetry = VC_SYM_HALF;
    vc_mesh *m0 = mesh_of(&g, 1.5);
    g.position = 2.5e-3;
    vc_mesh *m1 = mesh_of(&g, 1.5);
    static const char *names[] = {"coil_upper", "coil_lower", "magnet_upper_right"};
    for (int k = 0; k < 3; k++) {
        double c0[2], c1[2];
        region_centroid(m0, names[k], c0);
        region_centroid(m1, names[k], c1);
        double shift = k < 2 ? g.position : 0.0;
        if (fabs(c1[1] - c0[1] - shift) > 1e-12 || fabs(c1[0] - c0[0]) > 1e-12)
            fail_msg("%s centroid moved by (%g, %g), want (0, %g)", names[k], c1[0] - c0[0],
                     c1[1] - c0[1], shift);
        expect_rel(region_area(m1, names[k]), region_area(m0, names[k]), 1e-12, names[k]);
    }
    vc_mesh_free(&m0);
    vc_mesh_free(&m1);
}

/* ---- bad input ---------------------------------------------------------- */

typedef struct {
    const char *what;
    size_t off; /* offset of a double field, or (size_t)-1 for special cases */
    double value;
} bad_case;

#define FIELD(f) offsetof(vc_mesh_geom, f)

static void test_bad_geometry(void **state)
{
    (void)state;
    static const bad_case cases[] = {
        {"negative coil thickness", FIELD(coil_thickness), -1e-3},
        {"zero coil height", FIELD(coil_height), 0.0},
        {"NaN magnet height", FIELD(magnet_height), NAN},
        {"zero clearance (coil touches the magnets)", FIELD(coil_clearance), 0.0},
        {"negative window", FIELD(coil_window), -1e-3},
        {"negative magnet gap", FIELD(magnet_gap), -1e-3},
        {"infinite iron", FIELD(iron_thickness), INFINITY},
        {"iron shorter than the magnet gap", FIELD(iron_height), 2e-3},
        {"outer radius inside the device", FIELD(outer_radius), 0.025},
        {"zero h_gap", FIELD(h_gap), 0.0},
        {"negative grading", FIELD(grading), -0.1},
        {"displaced coil in the quarter model", FIELD(position), 1e-3},
    };
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        vc_mesh_geom g;
        vc_mesh_geom_default(&g);
        memcpy((char *)&g + cases[c].off, &cases[c].value, sizeof(double));
        vc_pslg *p = (vc_pslg *)&g; /* must be reset to NULL */
        vc_error err;
        vc_error_clear(&err);
        vc_status st = vc_geom_build(&g, &p, &err);
        if (st != VC_ERR_INPUT || p != NULL || err.msg[0] == '\0')
            fail_msg("%s: status %d, message '%s'", cases[c].what, (int)st, err.msg);
    }
    /* the box is smaller than the circle's corner test: 0.025 box passes x but not y */
    vc_mesh_geom g;
    vc_mesh_geom_default(&g);
    g.outer_circle = 0;
    g.outer_radius = 0.02;
    vc_pslg *p = NULL;
    vc_error err;
    assert_int_equal(vc_geom_build(&g, &p, &err), VC_ERR_INPUT);
    g.symmetry = (vc_symmetry)7;
    g.outer_radius = 0.1;
    assert_int_equal(vc_geom_build(&g, &p, &err), VC_ERR_INPUT);
    /* the same displacement is fine in the half model */
    vc_mesh_geom_default(&g);
    g.symmetry = VC_SYM_HALF;
    g.position = 1e-3;
    assert_int_equal(vc_geom_build(&g, &p, &err), VC_OK);
    vc_pslg_free(&p);
}

static void test_bad_mesh_input(void **state)
{
    (void)state;
    vc_mesh_geom g;
    vc_mesh_geom_default(&g);
    vc_pslg *p = NULL;
    vc_error err;
    assert_int_equal(vc_geom_build(&g, &p, &err), VC_OK);
    vc_mesh_opts o;
    vc_mesh *m = NULL;

    vc_mesh_opts_default(&o);
    o.size_scale = 0.0;
    assert_int_equal(vc_mesh_generate(p, &o, &m, &err), VC_ERR_INPUT);
    vc_mesh_opts_default(&o);
    o.min_angle_bound_deg = 45.0;
    assert_int_equal(vc_mesh_generate(p, &o, &m, &err), VC_ERR_INPUT);
    vc_mesh_opts_default(&o);
    o.max_triangles = 1000; /* the default quarter model needs ~8k */
    assert_int_equal(vc_mesh_generate(p, &o, &m, &err), VC_ERR_INPUT);
    assert_null(m);
    assert_non_null(strstr(err.msg, "max_triangles"));

    vc_mesh_opts_default(&o);
    int saved = p->seg[1];
    p->seg[1] = p->n_points; /* out of range */
    assert_int_equal(vc_mesh_generate(p, &o, &m, &err), VC_ERR_INPUT);
    p->seg[1] = saved;
    /* a label point moved into another region: two labels, one component */
    double lx = p->region[1].label_xy[0], ly = p->region[1].label_xy[1];
    p->region[1].label_xy[0] = p->region[0].label_xy[0];
    p->region[1].label_xy[1] = p->region[0].label_xy[1];
    assert_int_equal(vc_mesh_generate(p, &o, &m, &err), VC_ERR_INPUT);
    /* a label outside the domain */
    p->region[1].label_xy[0] = -1.0;
    assert_int_equal(vc_mesh_generate(p, &o, &m, &err), VC_ERR_INPUT);
    /* one region fewer: its area has no label */
    p->region[1].label_xy[0] = lx;
    p->region[1].label_xy[1] = ly;
    p->n_regions--;
    assert_int_equal(vc_mesh_generate(p, &o, &m, &err), VC_ERR_INPUT);
    assert_non_null(strstr(err.msg, "no region"));
    p->n_regions++;
    assert_int_equal(vc_mesh_generate(p, &o, &m, &err), VC_OK);
    vc_mesh_free(&m);
    vc_mesh_free(&m);
    vc_pslg_free(&p);
}

/* ---- Gmsh and VTK files ------------------------------------------------- */

static char *tmp_path(char *dir, size_t size, const char *name)
{
    static const char tmpl[] = "/tmp/vc_test_mesh_XXXXXX";
    char d[sizeof tmpl];
    memcpy(d, tmpl, sizeof tmpl);
    assert_non_null(mkdtemp(d));
    snprintf(dir, size, "%s/%s", d, name);
    return dir;
}

static void remove_tmp(const char *path)
{
    char d[512];
    snprintf(d, sizeof d, "%s", path);
    unlink(path);
    char *slash = strrchr(d, '/');
    if (slash) {
        *slash = '\0';
        rmdir(d);
    }
}

/* Write, read back: nodes (bit for bit, %.17g), triangles, regions (names and
 * kinds from $PhysicalNames), boundary edges and tags identical. */
static void test_msh_round_trip(void **state)
{
    (void)state;
    vc_mesh_geom g;
    vc_mesh_geom_default(&g);
    g.symmetry = VC_SYM_HALF;
    g.position = 1e-3;
    vc_mesh *m = mesh_of(&g, 1.5);
    char path[512];
    tmp_path(path, sizeof path, "rt.msh");
    vc_error err;
    vc_error_clear(&err);
    assert_int_equal(vc_mesh_write_msh(m, path, &err), VC_OK);
    vc_mesh *r = NULL;
    if (vc_mesh_read_msh(path, &r, &err) != VC_OK)
        fail_msg("read: %s", err.msg);
    remove_tmp(path);
    assert_int_equal(r->n_nodes, m->n_nodes);
    assert_int_equal(r->n_tri, m->n_tri);
    assert_int_equal(r->n_edges, m->n_edges);
    assert_int_equal(r->n_regions, m->n_regions);
    assert_memory_equal(r->xy, m->xy, sizeof(double) * 2 * (size_t)m->n_nodes);
    assert_memory_equal(r->tri, m->tri, sizeof(int) * 3 * (size_t)m->n_tri);
    assert_memory_equal(r->tri_region, m->tri_region, sizeof(int) * (size_t)m->n_tri);
    assert_memory_equal(r->edge, m->edge, sizeof(int) * 2 * (size_t)m->n_edges);
    assert_memory_equal(r->edge_tag, m->edge_tag, sizeof(int) * (size_t)m->n_edges);
    for (int k = 0; k < m->n_regions; k++) {
        assert_string_equal(r->region[k].name, m->region[k].name);
        assert_int_equal(r->region[k].kind, m->region[k].kind);
    }
    assert_true(fabs(r->min_angle_deg - m->min_angle_deg) < 1e-9);
    vc_mesh_free(&r);
    vc_mesh_free(&m);
}

static vc_status read_text(const char *text, vc_mesh **out, vc_error *err)
{
    char path[512];
    tmp_path(path, sizeof path, "in.msh");
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
    vc_status st = vc_mesh_read_msh(path, out, err);
    remove_tmp(path);
    return st;
}

/* A foreign file: sparse node ids, a clockwise triangle, a point element, no
 * names, an unknown section: read, made counter-clockwise, default names. */
static void test_msh_foreign(void **state)
{
    (void)state;
    const char *text = "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n"
                       "$Comments\nanything $here\n$EndComments\n"
                       "$Nodes\n4\n10 0 0 0\n20 1 0 0\n30 1 1 0\n40 0 1 0\n$EndNodes\n"
                       "$Elements\n4\n1 15 2 0 1 10\n2 2 2 1 1 10 30 20\n"
                       "3 2 2 2 7 10 30 40\n4 1 2 103 1 10 20\n$EndElements\n";
    vc_mesh *m = NULL;
    vc_error err;
    vc_error_clear(&err);
    if (read_text(text, &m, &err) != VC_OK)
        fail_msg("%s", err.msg);
    assert_int_equal(m->n_nodes, 4);
    assert_int_equal(m->n_tri, 2);
    assert_int_equal(m->n_regions, 2);
    assert_string_equal(m->region[0].name, "region_0");
    assert_int_equal(m->n_edges, 1);
    assert_int_equal(m->edge_tag[0], VC_BND_FAR);
    assert_int_equal(m->edge[0], 0);
    assert_int_equal(m->edge[1], 1);
    for (int t = 0; t < 2; t++)
        assert_true(tri_area(m, t) > 0);
    expect_rel(total_area(m), 1.0, 1e-15, "square");
    assert_true(fabs(m->min_angle_deg - 45.0) < 1e-9);
    vc_mesh_free(&m);
}

static void test_msh_bad_files(void **state)
{
    (void)state;
    static const struct {
        const char *what, *text;
        int line; /* expected error line, 0: any */
    } cases[] = {
        {"empty", "", 0},
        {"format 4", "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n", 2},
        {"binary", "$MeshFormat\n2.2 1 8\n$EndMeshFormat\n", 0},
        {"no elements", "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n0\n$EndNodes\n", 0},
        {"bad coordinate",
         "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n2\n1 0 0 0\n2 x 0 0\n$EndNodes\n", 7},
        {"truncated nodes", "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n3\n1 0 0 0\n", 0},
        {"unknown node",
         "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n3\n1 0 0 0\n2 1 0 0\n3 0 1 0\n"
         "$EndNodes\n$Elements\n1\n1 2 2 1 1 1 2 9\n$EndElements\n",
         0},
        {"degenerate triangle",
         "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n3\n1 0 0 0\n2 1 0 0\n3 2 0 0\n"
         "$EndNodes\n$Elements\n1\n1 2 2 1 1 1 2 3\n$EndElements\n",
         0},
        {"duplicate node id",
         "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n3\n1 0 0 0\n1 1 0 0\n3 0 1 0\n"
         "$EndNodes\n$Elements\n0\n$EndElements\n",
         0},
        {"untagged triangle",
         "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n3\n1 0 0 0\n2 1 0 0\n3 0 1 0\n"
         "$EndNodes\n$Elements\n1\n1 2 0 1 2 3\n$EndElements\n",
         0},
        {"unterminated section", "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Foo\n1 2 3\n", 0},
    };
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        vc_mesh *m = NULL;
        vc_error err;
        vc_error_clear(&err);
        vc_status st = read_text(cases[c].text, &m, &err);
        if (st != VC_ERR_INPUT || m != NULL || !err.msg[0])
            fail_msg("%s: status %d, '%s'", cases[c].what, (int)st, err.msg);
        if (cases[c].line && err.line != cases[c].line)
            fail_msg("%s: error on line %d, want %d (%s)", cases[c].what, err.line,
                     cases[c].line, err.msg);
    }
    vc_mesh *m = NULL;
    vc_error err;
    assert_int_equal(vc_mesh_read_msh("/nonexistent/dir/x.msh", &m, &err), VC_ERR_IO);
}

static int count_of(const char *text, const char *word)
{
    int n = 0;
    for (const char *p = strstr(text, word); p; p = strstr(p + 1, word))
        n++;
    return n;
}

/* The .vtu holds the counts, the region ids, both fields with their escaped
 * names, one type-5 cell per triangle; nothing is left behind on failure. */
static void test_vtu(void **state)
{
    (void)state;
    vc_mesh_geom g;
    vc_mesh_geom_default(&g);
    vc_mesh *m = mesh_of(&g, 2.0);
    double *nf = malloc(sizeof(double) * (size_t)m->n_nodes);
    double *cf = malloc(sizeof(double) * (size_t)m->n_tri);
    assert_non_null(nf);
    assert_non_null(cf);
    for (int i = 0; i < m->n_nodes; i++)
        nf[i] = m->xy[2 * i] * 1e3;
    for (int t = 0; t < m->n_tri; t++)
        cf[t] = 0.1 * t;
    char path[512];
    tmp_path(path, sizeof path, "m.vtu");
    vc_error err;
    vc_error_clear(&err);
    if (vc_mesh_write_vtu(m, path, "A_z", nf, "|B| <T>", cf, &err) != VC_OK)
        fail_msg("%s", err.msg);
    FILE *f = fopen(path, "rb");
    assert_non_null(f);
    fseek(f, 0, SEEK_END);
    long len = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *text = malloc((size_t)len + 1);
    assert_non_null(text);
    assert_int_equal(fread(text, 1, (size_t)len, f), (size_t)len);
    text[len] = '\0';
    fclose(f);
    remove_tmp(path);
    char want[128];
    snprintf(want, sizeof want, "NumberOfPoints=\"%d\" NumberOfCells=\"%d\"", m->n_nodes,
             m->n_tri);
    assert_non_null(strstr(text, want));
    assert_non_null(strstr(text, "Name=\"region\""));
    assert_non_null(strstr(text, "Name=\"A_z\""));
    assert_non_null(strstr(text, "Name=\"|B| &lt;T&gt;\""));
    const char *types = strstr(text, "Name=\"types\" format=\"ascii\">\n");
    assert_non_null(types);
    types = strchr(types, '\n') + 1;
    const char *end = strstr(types, "</DataArray>");
    assert_non_null(end);
    assert_int_equal((int)(end - types), 2 * m->n_tri); /* "5\n" per triangle */
    assert_int_equal(count_of(types, "5\n") - count_of(end, "5\n"), m->n_tri);
    assert_non_null(strstr(text, "</VTKFile>"));
    free(text);
    /* no fields at all is fine; a missing directory is an i/o error */
    tmp_path(path, sizeof path, "plain.vtu");
    assert_int_equal(vc_mesh_write_vtu(m, path, NULL, NULL, NULL, NULL, &err), VC_OK);
    remove_tmp(path);
    assert_int_equal(vc_mesh_write_vtu(m, "/nonexistent/dir/m.vtu", NULL, NULL, NULL, NULL, &err),
                     VC_ERR_IO);
    assert_int_equal(vc_mesh_write_msh(m, "/nonexistent/dir/m.msh", &err), VC_ERR_IO);
    free(nf);
    free(cf);
    vc_mesh_free(&m);
}

/* ---- point location ----------------------------------------------------- */

/* Fixed-seed generator for the random points (no global state). */
static double rnd(uint64_t *s)
{
    *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(*s >> 11) / 9007199254740992.0;
}

/* The locator agrees with a brute-force search on 3000 random points over the
 * bounding box (inside: the brute force finds a triangle containing the point
 * within 1e-12 in barycentric terms and the locator returns one; outside: both
 * say so), at every node and edge midpoint; the barycentric coordinates
 * reproduce the point to 1e-12 of the domain size. */
static void test_locator(void **state)
{
    (void)state;
    for (int circle = 0; circle < 2; circle++) {
        vc_mesh_geom g;
        vc_mesh_geom_default(&g);
        g.symmetry = VC_SYM_HALF;
        g.outer_circle = circle;
        vc_mesh *m = mesh_of(&g, 1.5);
        vc_mesh_locator *loc = NULL;
        vc_error err;
        assert_int_equal(vc_mesh_locator_new(m, &loc, &err), VC_OK);
        double R = g.outer_radius;
        uint64_t seed = 12345;
        int n_in = 0;
        for (int k = 0; k < 3000 + m->n_tri; k++) {
            double x, y;
            if (k < 3000) {
                x = -0.05 * R + 1.1 * R * rnd(&seed);
                y = -1.05 * R + 2.1 * R * rnd(&seed);
            } else { /* a node, then an edge midpoint */
                int t = k - 3000, j = t % 3;
                const double *a = m->xy + 2 * m->tri[3 * t + j],
                             *b = m->xy + 2 * m->tri[3 * t + (j + 1) % 3];
                double w = (t % 2) ? 0.5 : 0.0;
                x = a[0] + w * (b[0] - a[0]);
                y = a[1] + w * (b[1] - a[1]);
            }
            int brute = -1;
            for (int t = 0; t < m->n_tri && brute < 0; t++) {
                const double *a = m->xy + 2 * m->tri[3 * t], *b = m->xy + 2 * m->tri[3 * t + 1],
                             *c = m->xy + 2 * m->tri[3 * t + 2];
                double d = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
                double l1 = ((x - a[0]) * (c[1] - a[1]) - (y - a[1]) * (c[0] - a[0])) / d;
                double l2 = ((b[0] - a[0]) * (y - a[1]) - (b[1] - a[1]) * (x - a[0])) / d;
                if (l1 >= -1e-12 && l2 >= -1e-12 && 1 - l1 - l2 >= -1e-12)
                    brute = t;
            }
            double bc[3];
            int t = vc_mesh_locate(loc, x, y, bc);
            if ((brute < 0) != (t < 0))
                fail_msg("point (%g, %g): brute force %d, locator %d", x, y, brute, t);
            if (t < 0)
                continue;
            n_in++;
            double px = 0, py = 0;
            for (int j = 0; j < 3; j++) {
                assert_true(bc[j] >= -1e-12);
                px += bc[j] * m->xy[2 * m->tri[3 * t + j]];
                py += bc[j] * m->xy[2 * m->tri[3 * t + j] + 1];
            }
            if (fabs(px - x) > 1e-12 * R || fabs(py - y) > 1e-12 * R)
                fail_msg("point (%g, %g): barycentric gives (%g, %g)", x, y, px, py);
        }
        assert_true(n_in > 1000); /* most random points are inside */
        assert_int_equal(vc_mesh_locate(loc, -R, 0.0, NULL), -1);
        assert_int_equal(vc_mesh_locate(loc, NAN, 0.0, NULL), -1);
        vc_mesh_locator_free(&loc);
        assert_null(loc);
        vc_mesh_locator_free(&loc);
        vc_mesh_free(&m);
    }
}

/* vc_mesh_build = vc_geom_build + vc_mesh_generate, errors passed through. */
static void test_mesh_build(void **state)
{
    (void)state;
    vc_mesh_geom g;
    vc_mesh_geom_default(&g);
    vc_mesh_opts o;
    vc_mesh_opts_default(&o);
    o.size_scale = 2.0;
    vc_mesh *m = NULL;
    vc_error err;
    assert_int_equal(vc_mesh_build(&g, &o, &m, &err), VC_OK);
    vc_mesh *ref = mesh_of(&g, 2.0);
    assert_int_equal(m->n_tri, ref->n_tri);
    assert_memory_equal(m->tri, ref->tri, sizeof(int) * 3 * (size_t)m->n_tri);
    assert_true(m->mesh_s > 0.0);
    vc_mesh_free(&m);
    vc_mesh_free(&ref);
    g.coil_height = -1.0;
    assert_int_equal(vc_mesh_build(&g, &o, &m, &err), VC_ERR_INPUT);
    assert_null(m);
    vc_mesh_geom_default(&g);
    o.max_triangles = 10;
    assert_int_equal(vc_mesh_build(&g, &o, &m, &err), VC_ERR_INPUT);
    assert_null(m);
}

/* ---- names -------------------------------------------------------------- */

static void test_names(void **state)
{
    (void)state;
    vc_symmetry s;
    for (int k = 0; k < 3; k++) {
        assert_int_equal(vc_symmetry_parse(vc_symmetry_str((vc_symmetry)k), &s), VC_OK);
        assert_int_equal(s, k);
    }
    assert_int_equal(vc_symmetry_parse("eighth", &s), VC_ERR_INPUT);
    assert_int_equal(vc_symmetry_parse(NULL, &s), VC_ERR_INPUT);
    assert_string_equal(vc_region_kind_str(VC_REGION_IRON), "iron");
    assert_string_equal(vc_boundary_tag_str(VC_BND_FAR), "far");
    assert_string_equal(vc_boundary_tag_str(VC_BND_SYM_Y), "sym_y");
}

int main(void)
{
    gsl_set_error_handler_off(); /* the library's precondition (docs/architecture.md) */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_region_areas),
        cmocka_unit_test(test_region_attributes),
        cmocka_unit_test(test_geometry_variants),
        cmocka_unit_test(test_multi_key),
        cmocka_unit_test(test_layout),
        cmocka_unit_test(test_geom_from_design),
        cmocka_unit_test(test_quarter_is_quarter),
        cmocka_unit_test(test_quality_and_size),
        cmocka_unit_test(test_size_field),
        cmocka_unit_test(test_no_grading),
        cmocka_unit_test(test_refinement_count),
        cmocka_unit_test(test_ordering),
        cmocka_unit_test(test_boundary_edges),
        cmocka_unit_test(test_displaced_coil),
        cmocka_unit_test(test_bad_geometry),
        cmocka_unit_test(test_bad_mesh_input),
        cmocka_unit_test(test_msh_round_trip),
        cmocka_unit_test(test_msh_foreign),
        cmocka_unit_test(test_msh_bad_files),
        cmocka_unit_test(test_vtu),
        cmocka_unit_test(test_locator),
        cmocka_unit_test(test_mesh_build),
        cmocka_unit_test(test_names),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
