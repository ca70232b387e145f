/* cgal_mesher.cpp - vc_mesh_generate: CGAL 5.5 constrained Delaunay refinement of a tagged PSLG. */
extern "C" {
#include "core/consts.h"
#include "mesh/mesh.h"
}

/* mk/build.mk always compiles this file with -frounding-math, which is what
 * CGAL's start-up check verifies; valgrind does not emulate rounding modes, so
 * the check would abort every program linking the mesher under `make valgrind`. */
#define CGAL_DISABLE_ROUNDING_MATH_CHECK 1

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Delaunay_mesh_criteria_2.h>
#include <CGAL/Delaunay_mesh_face_base_2.h>
#include <CGAL/Delaunay_mesher_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <CGAL/exceptions.h>

#include <algorithm>
#include <cstdint>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <exception>
#include <new>
#include <utility>
#include <vector>

/*
 * Method.
 * 1. Insert the PSLG points and segments into a constrained Delaunay
 *    triangulation (CDT). The domain is everything enclosed by constraints:
 *    faces reachable from the infinite face without crossing a constraint are
 *    outside, all others inside (so the outer boundary need not be convex).
 * 2. Tag the initial faces with regions (flood fill from each label point
 *    across non-constrained edges) and turn them into a size field: the edge
 *    bound at a point is the smallest h_max of the region(s) there, further
 *    limited by h0 + grading * distance to each grading source, all times
 *    size_scale. A bucket grid over the initial triangles makes the region
 *    lookup a few comparisons; cells that only one h value touches answer at once.
 * 3. refine_Delaunay_mesh_2 with a criteria class: a face is imperatively bad
 *    when its longest edge exceeds the size field at its centroid (a triangle
 *    never crosses a constraint, so the centroid's region is the face's), bad
 *    when sin^2 of its smallest angle is below B = sin^2(min_angle_bound).
 * 4. Refinement replaces faces, so tag regions again on the final mesh the
 *    same way; an in-domain face left untagged or reached from two labels is
 *    an error. Constraint sub-edges carry no data: each is matched to the
 *    tagged input segment it lies on (collinear and within).
 * Every CGAL call is inside one try block: exceptions become a vc_status.
 */

namespace {

typedef CGAL::Exact_predicates_inexact_constructions_kernel K;
typedef CGAL::Triangulation_vertex_base_with_info_2<int, K> Vb;
typedef CGAL::Triangulation_face_base_with_info_2<int, K> Fbi;
typedef CGAL::Constrained_triangulation_face_base_2<K, Fbi> Cfb;
typedef CGAL::Delaunay_mesh_face_base_2<K, Cfb> Fb;
typedef CGAL::Triangulation_data_structure_2<Vb, Fb> Tds;
typedef CGAL::Constrained_Delaunay_triangulation_2<K, Tds> CDT;
typedef CDT::Point Point;
typedef CDT::Face_handle Face_handle;
typedef CDT::Vertex_handle Vertex_handle;

struct Too_many_triangles {};

double now_s()
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Position-dependent edge bound (see Method, step 2). Read-only during
 * refinement; `cdt` is only asked for its face count (the runaway guard). */
struct Size_field {
    /* initial triangles: 6 coordinates and the region's h each */
    std::vector<double> txy;
    std::vector<double> th;
    /* N x N bucket grid over the domain's bounding box */
    int n = 0;
    double x0 = 0, y0 = 0, cw = 1, ch = 1;
    std::vector<double> cell_h;   /* the only h touching the cell, or < 0: mixed */
    std::vector<int> cell_start;  /* CSR lists of triangles for mixed cells */
    std::vector<int> cell_tri;
    double h_min = 0;             /* fallback: smallest region h */
    double grading = 0;
    std::vector<double> grade;    /* 5 per source */
    double scale = 1;
    double eps = 0;
    const CDT *cdt = nullptr;
    std::size_t max_faces = 0;

    /* outside: what a point in no initial triangle gets */
    double region_h(double x, double y, double outside) const
    {
        int i = (int)((x - x0) / cw), j = (int)((y - y0) / ch);
        i = std::min(std::max(i, 0), n - 1);
        j = std::min(std::max(j, 0), n - 1);
        int c = j * n + i;
        if (cell_h[c] >= 0)
            return cell_h[c];
        if (cell_h[c] == -2.0) /* no triangle touches the cell */
            return outside;
        double h = -1;
        for (int k = cell_start[c]; k < cell_start[c + 1]; k++) {
            int t = cell_tri[k];
            const double *p = &txy[6 * t];
            /* CCW triangle: inside when all edge functions are >= -eps */
            double e0 = (p[2] - p[0]) * (y - p[1]) - (p[3] - p[1]) * (x - p[0]);
            double e1 = (p[4] - p[2]) * (y - p[3]) - (p[5] - p[3]) * (x - p[2]);
            double e2 = (p[0] - p[4]) * (y - p[5]) - (p[1] - p[5]) * (x - p[4]);
            if (e0 >= -eps && e1 >= -eps && e2 >= -eps && (h < 0 || th[t] < h))
                h = th[t];
        }
        return h < 0 ? outside : h;
    }

    /* the bound h (unscaled) at (x, y) limited by the grading sources, scaled */
    double limited(double x, double y, double h) const
    {
        if (grading > 0) {
            std::size_t ng = grade.size() / 5;
            for (std::size_t s = 0; s < ng; s++) {
                const double *q = &grade[5 * s];
                if (q[4] >= h)
                    continue;
                double dx = std::max(std::max(q[0] - x, x - q[2]), 0.0);
                double dy = std::max(std::max(q[1] - y, y - q[3]), 0.0);
                double d2 = dx * dx + dy * dy, room = (h - q[4]) / grading;
                if (d2 < room * room)
                    h = q[4] + grading * std::sqrt(d2);
            }
        }
        return h * scale;
    }

    /* the scaled bound h_scaled limited by the grading sources, scaled */
    double graded(double x, double y, double h_scaled) const
    {
        return limited(x, y, h_scaled / scale);
    }

    /* the bound at (x, y); outside the domain the smallest region's, or HUGE_VAL with
     * inf_outside (the seed's quadtree: no cells outside) */
    double at(double x, double y, bool inf_outside = false) const
    {
        double h = region_h(x, y, inf_outside ? HUGE_VAL : h_min);
        if (h == HUGE_VAL)
            return h;
        return limited(x, y, h);
    }
};

/* Criteria for Delaunay_mesher_2: the shape test of Delaunay_mesh_criteria_2
 * plus the size field; Quality orders big faces first, then by sine. */
class Graded_criteria : public CGAL::Delaunay_mesh_criteria_2<CDT>
{
    const Size_field *sf_;

public:
    typedef CGAL::Delaunay_mesh_criteria_2<CDT> Base;

    Graded_criteria(double B, const Size_field *sf) : Base(B), sf_(sf) {}

    /* first: squared sine of the smallest angle; second: (edge / bound)^2 */
    struct Quality : public std::pair<double, double> {
        Quality() : std::pair<double, double>(0, 0) {}
        Quality(double sine, double size) : std::pair<double, double>(sine, size) {}
        double sine() const { return first; }
        double size() const { return second; }
        bool operator<(const Quality &q) const
        {
            if (size() > 1)
                return q.size() > 1 ? size() > q.size() : true;
            if (q.size() > 1)
                return false;
            return sine() < q.sine();
        }
    };

    class Is_bad
    {
        double B_;
        const Size_field *sf_;

    public:
        Is_bad(double B, const Size_field *sf) : B_(B), sf_(sf) {}

        CGAL::Mesh_2::Face_badness operator()(const Quality &q) const
        {
            if (q.size() > 1)
                return CGAL::Mesh_2::IMPERATIVELY_BAD;
            return q.sine() < B_ ? CGAL::Mesh_2::BAD : CGAL::Mesh_2::NOT_BAD;
        }

        CGAL::Mesh_2::Face_badness operator()(const Face_handle &fh, Quality &q) const
        {
            if (sf_->cdt->tds().number_of_faces() > sf_->max_faces)
                throw Too_many_triangles();
            const Point &pa = fh->vertex(0)->point();
            const Point &pb = fh->vertex(1)->point();
            const Point &pc = fh->vertex(2)->point();
            double ax = pa.x(), ay = pa.y(), bx = pb.x(), by = pb.y(), cx = pc.x(),
                   cy = pc.y();
            double a = (bx - cx) * (bx - cx) + (by - cy) * (by - cy);
            double b = (cx - ax) * (cx - ax) + (cy - ay) * (cy - ay);
            double c = (ax - bx) * (ax - bx) + (ay - by) * (ay - by);
            double mx = std::max(a, std::max(b, c));
            double h = sf_->at((ax + bx + cx) / 3.0, (ay + by + cy) / 3.0);
            q.second = mx / (h * h);
            if (q.size() > 1) {
                q.first = 1;
                return CGAL::Mesh_2::IMPERATIVELY_BAD;
            }
            /* second-longest edge: sum minus max minus min */
            double mn = std::min(a, std::min(b, c));
            double mid = a + b + c - mx - mn;
            double area2 = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
            q.first = area2 * area2 / (mx * mid);
            return q.sine() < B_ ? CGAL::Mesh_2::BAD : CGAL::Mesh_2::NOT_BAD;
        }
    };

    Is_bad is_bad_object() const { return Is_bad(bound(), sf_); }
};

/* Inside = not reachable from the infinite face without crossing a constraint. */
void mark_domain(CDT &cdt)
{
    for (CDT::All_faces_iterator f = cdt.all_faces_begin(); f != cdt.all_faces_end(); ++f)
        f->set_in_domain(true);
    std::vector<Face_handle> stack;
    Face_handle inf = cdt.infinite_face();
    inf->set_in_domain(false);
    stack.push_back(inf);
    while (!stack.empty()) { /* each face is pushed at most once */
        Face_handle f = stack.back();
        stack.pop_back();
        for (int i = 0; i < 3; i++) {
            Face_handle nb = f->neighbor(i);
            if (!f->is_constrained(i) && nb->is_in_domain()) {
                nb->set_in_domain(false);
                stack.push_back(nb);
            }
        }
    }
}

/* Flood-fill region ids into face info from each label point. */
vc_status tag_regions(CDT &cdt, const vc_pslg *p, vc_error *err)
{
    for (CDT::All_faces_iterator f = cdt.all_faces_begin(); f != cdt.all_faces_end(); ++f)
        f->info() = -1;
    std::vector<Face_handle> stack;
    /* the regions' labels, then the extra ones of regions in several pieces */
    for (int q = 0; q < p->n_regions + p->n_extra_labels; q++) {
        const double *xy = q < p->n_regions ? p->region[q].label_xy
                                            : p->extra_label + 3 * (q - p->n_regions);
        int r = q < p->n_regions ? q : (int)xy[2];
        if (r < 0 || r >= p->n_regions)
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "mesh: extra label %d has region %d",
                                q - p->n_regions, r);
        const vc_region *reg = &p->region[r];
        Point lp(xy[0], xy[1]);
        CDT::Locate_type lt;
        int li;
        Face_handle f = cdt.locate(lp, lt, li);
        /* a refinement (Steiner) vertex may land exactly on a label point: the
         * circumcentre of a rectangle's half is its centre, where the gap
         * strips' labels sit when coil.window equals magnet.gap. Off every
         * constraint, any face around it is inside the region. */
        int steiner = lt == CDT::VERTEX && f != Face_handle() &&
                      !cdt.are_there_incident_constraints(f->vertex(li));
        if ((lt == CDT::VERTEX && !steiner) || (lt == CDT::EDGE && f->is_constrained(li)))
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                                "mesh: label point (%g, %g) of region '%s' lies on a boundary",
                                xy[0], xy[1], reg->name);
        if (f == Face_handle() || cdt.is_infinite(f) || !f->is_in_domain())
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                                "mesh: label point (%g, %g) of region '%s' is outside the domain",
                                xy[0], xy[1], reg->name);
        if (f->info() >= 0)
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                                "mesh: label point of region '%s' is inside region '%s' (not "
                                "separated by segments)",
                                reg->name, p->region[f->info()].name);
        f->info() = r;
        stack.clear();
        stack.push_back(f);
        while (!stack.empty()) { /* each face is pushed at most once */
            Face_handle g = stack.back();
            stack.pop_back();
            for (int i = 0; i < 3; i++) {
                if (g->is_constrained(i))
                    continue;
                Face_handle nb = g->neighbor(i);
                if (cdt.is_infinite(nb) || !nb->is_in_domain())
                    continue;
                if (nb->info() == r)
                    continue;
                if (nb->info() >= 0)
                    return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                                        "mesh: regions '%s' and '%s' are not separated by "
                                        "segments",
                                        reg->name, p->region[nb->info()].name);
                nb->info() = r;
                stack.push_back(nb);
            }
        }
    }
    for (CDT::Finite_faces_iterator f = cdt.finite_faces_begin(); f != cdt.finite_faces_end();
         ++f) {
        if (f->is_in_domain() && f->info() < 0) {
            Point c = CGAL::centroid(f->vertex(0)->point(), f->vertex(1)->point(),
                                     f->vertex(2)->point());
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                                "mesh: the domain near (%g, %g) belongs to no region (missing "
                                "label point)",
                                c.x(), c.y());
        }
    }
    return VC_OK;
}

/* Does triangle t (CCW, 6 coords) overlap the box? Separating axes: the box's
 * (bounding boxes) and the triangle's three edge normals. */
bool tri_box_overlap(const double *t, double bx0, double by0, double bx1, double by1)
{
    for (int e = 0; e < 3; e++) {
        double ax = t[2 * e], ay = t[2 * e + 1];
        double ex = t[2 * ((e + 1) % 3)] - ax, ey = t[2 * ((e + 1) % 3) + 1] - ay;
        /* outside when every box corner is strictly right of the edge */
        double cx[4] = {bx0, bx1, bx1, bx0}, cy[4] = {by0, by0, by1, by1};
        bool all_out = true;
        for (int k = 0; k < 4 && all_out; k++)
            all_out = ex * (cy[k] - ay) - ey * (cx[k] - ax) < 0;
        if (all_out)
            return false;
    }
    return true;
}

void build_size_field(const CDT &cdt, const vc_pslg *p, const vc_mesh_opts *o, Size_field &sf)
{
    double xmin = HUGE_VAL, ymin = HUGE_VAL, xmax = -HUGE_VAL, ymax = -HUGE_VAL;
    for (int i = 0; i < p->n_points; i++) {
        xmin = std::min(xmin, p->xy[2 * i]);
        xmax = std::max(xmax, p->xy[2 * i]);
        ymin = std::min(ymin, p->xy[2 * i + 1]);
        ymax = std::max(ymax, p->xy[2 * i + 1]);
    }
    double L = std::max(xmax - xmin, ymax - ymin);
    sf.h_min = HUGE_VAL;
    for (int r = 0; r < p->n_regions; r++)
        sf.h_min = std::min(sf.h_min, p->region[r].h_max_m);
    for (CDT::Finite_faces_iterator f = cdt.finite_faces_begin(); f != cdt.finite_faces_end();
         ++f) {
        if (!f->is_in_domain())
            continue;
        for (int k = 0; k < 3; k++) {
            sf.txy.push_back(f->vertex(k)->point().x());
            sf.txy.push_back(f->vertex(k)->point().y());
        }
        sf.th.push_back(p->region[f->info()].h_max_m);
    }
    sf.n = 256;
    sf.x0 = xmin;
    sf.y0 = ymin;
    sf.cw = std::max(xmax - xmin, 1e-30) / sf.n;
    sf.ch = std::max(ymax - ymin, 1e-30) / sf.n;
    sf.eps = 1e-12 * L * L;
    int nc = sf.n * sf.n;
    sf.cell_h.assign(nc, -2.0); /* -2: untouched, -1: mixed */
    std::vector<int> count(nc, 0);
    int nt = (int)sf.th.size();
    /* two passes over the cells each triangle overlaps: classify, then list */
    for (int pass = 0; pass < 2; pass++) {
        for (int t = 0; t < nt; t++) {
            const double *q = &sf.txy[6 * t];
            double tx0 = std::min(q[0], std::min(q[2], q[4])), tx1 = std::max(q[0], std::max(q[2], q[4]));
            double ty0 = std::min(q[1], std::min(q[3], q[5])), ty1 = std::max(q[1], std::max(q[3], q[5]));
            int i0 = std::max(0, (int)((tx0 - sf.x0) / sf.cw) - 1);
            int i1 = std::min(sf.n - 1, (int)((tx1 - sf.x0) / sf.cw) + 1);
            int j0 = std::max(0, (int)((ty0 - sf.y0) / sf.ch) - 1);
            int j1 = std::min(sf.n - 1, (int)((ty1 - sf.y0) / sf.ch) + 1);
            for (int j = j0; j <= j1; j++) {
                for (int i = i0; i <= i1; i++) {
                    /* cells slightly enlarged so points on a cell edge see both sides */
                    double bx0 = sf.x0 + i * sf.cw, by0 = sf.y0 + j * sf.ch;
                    double mx = 1e-6 * sf.cw, my = 1e-6 * sf.ch;
                    if (!tri_box_overlap(q, bx0 - mx, by0 - my, bx0 + sf.cw + mx, by0 + sf.ch + my))
                        continue;
                    int c = j * sf.n + i;
                    if (pass == 0) {
                        if (sf.cell_h[c] == -2.0)
                            sf.cell_h[c] = sf.th[t];
                        else if (sf.cell_h[c] != sf.th[t])
                            sf.cell_h[c] = -1.0;
                        count[c]++;
                    } else if (sf.cell_h[c] == -1.0) {
                        sf.cell_tri[sf.cell_start[c] + --count[c]] = t;
                    }
                }
            }
        }
        if (pass == 0) {
            sf.cell_start.assign(nc + 1, 0);
            for (int c = 0; c < nc; c++) {
                int k = sf.cell_h[c] == -1.0 ? count[c] : 0;
                count[c] = k;
                sf.cell_start[c + 1] = sf.cell_start[c] + k;
            }
            sf.cell_tri.assign(sf.cell_start[nc], 0);
        }
    }
    sf.grading = p->grade && p->n_grade > 0 ? p->grading : 0.0;
    if (sf.grading > 0)
        sf.grade.assign(p->grade, p->grade + 5 * p->n_grade);
    sf.scale = o->size_scale;
    sf.cdt = &cdt;
    sf.max_faces = (std::size_t)o->max_triangles;
}

vc_status check_input(const vc_pslg *p, const vc_mesh_opts *o, vc_error *err)
{
    if (!p || p->n_points < 3 || p->n_segments < 3 || p->n_regions < 1 || !p->xy || !p->seg ||
        !p->region)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "mesh: the PSLG needs at least 3 points, 3 segments and 1 region");
    for (int i = 0; i < 2 * p->n_points; i++) {
        if (!std::isfinite(p->xy[i]))
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "mesh: point %d is not finite", i / 2);
    }
    for (int s = 0; s < p->n_segments; s++) {
        int a = p->seg[2 * s], b = p->seg[2 * s + 1];
        if (a < 0 || b < 0 || a >= p->n_points || b >= p->n_points || a == b)
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                                "mesh: segment %d joins points %d and %d (need two distinct "
                                "points in 0..%d)",
                                s, a, b, p->n_points - 1);
    }
    for (int r = 0; r < p->n_regions; r++) {
        double h = p->region[r].h_max_m;
        if (!std::isfinite(h) || h <= 0)
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                                "mesh: region '%s' has edge length %g (must be > 0)",
                                p->region[r].name, h);
    }
    if (p->n_grade < 0 || (p->n_grade > 0 && !p->grade) || !std::isfinite(p->grading) ||
        p->grading < 0)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "mesh: bad grading sources");
    for (int i = 0; i < 5 * p->n_grade; i++) {
        if (!std::isfinite(p->grade[i]) || (i % 5 == 4 && p->grade[i] <= 0))
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                                "mesh: grading source %d is not finite or has h0 <= 0", i / 5);
    }
    if (!o || !std::isfinite(o->min_angle_bound_deg) || o->min_angle_bound_deg <= 0 ||
        o->min_angle_bound_deg > 30)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "mesh: minimum angle bound must be in (0, 30] degrees (20.7 is "
                            "the largest with guaranteed termination)");
    if (!std::isfinite(o->size_scale) || o->size_scale <= 0)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "mesh: size_scale must be > 0 (got %g)",
                            o->size_scale);
    if (o->max_triangles <= 0)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "mesh: max_triangles must be > 0");
    return VC_OK;
}

struct Out_arrays {
    double *xy = nullptr;
    int *tri = nullptr, *tri_region = nullptr, *edge = nullptr, *edge_tag = nullptr;
    vc_region *region = nullptr;
    void release()
    {
        std::free(xy);
        std::free(tri);
        std::free(tri_region);
        std::free(edge);
        std::free(edge_tag);
        std::free(region);
        *this = Out_arrays();
    }
};

/* Tag of the tagged input segment containing edge (a, b), or VC_BND_NONE. */
int edge_tag_of(const vc_pslg *p, const std::vector<int> &tagged, double tol, double ax,
                double ay, double bx, double by)
{
    for (int s : tagged) {
        const double *u = &p->xy[2 * p->seg[2 * s]], *v = &p->xy[2 * p->seg[2 * s + 1]];
        double dx = v[0] - u[0], dy = v[1] - u[1], len2 = dx * dx + dy * dy;
        double len = std::sqrt(len2);
        bool ok = true;
        for (int k = 0; k < 2 && ok; k++) {
            double px = (k ? bx : ax) - u[0], py = (k ? by : ay) - u[1];
            double cross = dx * py - dy * px, t = (px * dx + py * dy) / len2;
            ok = std::fabs(cross) <= tol * len && t * len >= -tol && (1 - t) * len >= -tol;
        }
        if (ok)
            return p->seg_tag[s];
    }
    return VC_BND_NONE;
}

/* Index of cell (x, y) along a Hilbert curve over a 2^16 x 2^16 grid: the
 * quadrant order at each level, with the sub-square rotated / reflected so
 * consecutive cells stay adjacent. */
std::uint64_t hilbert_index(std::uint32_t x, std::uint32_t y)
{
    std::uint64_t d = 0;
    for (std::uint32_t s = 1u << 15; s > 0; s >>= 1) {
        std::uint32_t rx = (x & s) ? 1 : 0, ry = (y & s) ? 1 : 0;
        d += (std::uint64_t)s * s * ((3 * rx) ^ ry);
        if (ry == 0) { /* rotate the quadrant */
            if (rx == 1) {
                x = s - 1 - (x & (s - 1));
                y = s - 1 - (y & (s - 1));
            }
            std::uint32_t tmp = x;
            x = y;
            y = tmp;
        }
    }
    return d;
}

/* Sort faces along a Hilbert curve through their centroids, so that the
 * triangles (and the nodes, numbered by first use) that are close in space are
 * close in memory: cache-friendly assembly and smaller fill in factorisations.
 * Ties keep the iteration order (stable sort): the result is deterministic. */
void hilbert_order(std::vector<Face_handle> &faces)
{
    std::size_t n = faces.size();
    if (n < 2)
        return;
    std::vector<double> cx(n), cy(n);
    double xa = HUGE_VAL, xb = -HUGE_VAL, ya = HUGE_VAL, yb = -HUGE_VAL;
    for (std::size_t i = 0; i < n; i++) {
        const Point &a = faces[i]->vertex(0)->point(), &b = faces[i]->vertex(1)->point(),
                    &c = faces[i]->vertex(2)->point();
        cx[i] = (a.x() + b.x() + c.x()) / 3.0;
        cy[i] = (a.y() + b.y() + c.y()) / 3.0;
        xa = std::min(xa, cx[i]);
        xb = std::max(xb, cx[i]);
        ya = std::min(ya, cy[i]);
        yb = std::max(yb, cy[i]);
    }
    double span = std::max(std::max(xb - xa, yb - ya), 1e-300);
    std::vector<std::pair<std::uint64_t, std::size_t>> key(n);
    for (std::size_t i = 0; i < n; i++) {
        std::uint32_t ix = (std::uint32_t)std::min(65535.0, (cx[i] - xa) / span * 65536.0);
        std::uint32_t iy = (std::uint32_t)std::min(65535.0, (cy[i] - ya) / span * 65536.0);
        key[i] = std::make_pair(hilbert_index(ix, iy), i);
    }
    std::sort(key.begin(), key.end());
    std::vector<Face_handle> sorted(n);
    for (std::size_t i = 0; i < n; i++)
        sorted[i] = faces[key[i].second];
    faces.swap(sorted);
}

/* 1. the constrained triangulation of the PSLG, its domain and regions. */
vc_status build_cdt(const vc_pslg *p, CDT &cdt, vc_error *err)
{
    std::vector<Vertex_handle> vh(p->n_points);
    for (int i = 0; i < p->n_points; i++) {
        vh[i] = cdt.insert(Point(p->xy[2 * i], p->xy[2 * i + 1]));
        vh[i]->info() = i;
    }
    if ((int)cdt.number_of_vertices() != p->n_points)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "mesh: the PSLG has coincident points");
    for (int s = 0; s < p->n_segments; s++)
        cdt.insert_constraint(vh[p->seg[2 * s]], vh[p->seg[2 * s + 1]]);
    if ((int)cdt.number_of_vertices() != p->n_points)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "mesh: PSLG segments cross (each crossing adds a point)");
    mark_domain(cdt);
    return tag_regions(cdt, p, err);
}

/* Squared distance from (x, y) to segment s of the PSLG. */
double seg_dist2(const vc_pslg *p, int s, double x, double y)
{
    const double *u = &p->xy[2 * p->seg[2 * s]], *v = &p->xy[2 * p->seg[2 * s + 1]];
    double dx = v[0] - u[0], dy = v[1] - u[1], px = x - u[0], py = y - u[1];
    double t = (px * dx + py * dy) / (dx * dx + dy * dy);
    t = std::min(std::max(t, 0.0), 1.0);
    double ex = px - t * dx, ey = py - t * dy;
    return ex * ex + ey * ey;
}

/* The graded seed, region by region: a triangular lattice of spacing t = SEED_T h (h the
 * edge bound), whose equilateral triangles are what Delaunay refinement tends to where the
 * bound is uniform, in steps of 2 where the grading lowers h. A quadtree over the region's
 * bounding box (roots aligned to the origin), its root side SEED_T h_r times a power of 2 (h_r the region's scaled
 * bound), splits a cell while its side s exceeds the smallest graded bound at its centre,
 * corners and edge midpoints; a leaf of side s emits the points of the lattice of spacing
 * t = s (rows t sqrt(3) / 2 apart, odd rows shifted by t/2, from the origin) that
 * lie in it: one per row. The lattice of spacing 2t is part of that of t, so neighbouring
 * leaves of different sizes agree. A point is kept when it lies in the region (located in
 * the initial CDT) and at least SEED_BETA t from every segment, so it encroaches no
 * segment split to about its spacing (split_segment). Inserted in one go (CGAL's spatial
 * sort), the points leave the Delaunay refinement only the bands along the segments and
 * the level changes: its bad-face queue, most of the mesher's time from the bare PSLG,
 * stays short (docs/fem.md "Speed"). */
const double SEED_T = 0.7;
struct Seeder {
    const vc_pslg *p;
    const Size_field *sf;
    const CDT *cdt; /* the initial CDT: faces tagged with regions */
    int region;
    double h_r;     /* the region's bound, scaled */
    double ox, oy;  /* the lattice's and the quadtree's origin */
    Face_handle hint;
    std::vector<Point> *pts;
    std::vector<double> txy; /* the region's initial triangles, 6 coordinates each */
    static constexpr double SEED_BETA = 0.75;
    static constexpr int MAX_DEPTH = 24; /* 2^-24 of the domain: below any h */

    double cell_h(double cx, double cy, double s) const
    {
        double h = HUGE_VAL, r = 0.5 * s;
        for (int j = -1; j <= 1; j++)
            for (int i = -1; i <= 1; i++)
                h = std::min(h, sf->graded(cx + i * r, cy + j * r, h_r));
        return h;
    }

    void point(double x, double y, double t, const std::vector<int> &segs)
    {
        double lim = SEED_BETA * t;
        for (int k : segs)
            if (seg_dist2(p, k, x, y) < lim * lim)
                return;
        Point q(x, y);
        CDT::Locate_type lt;
        int li;
        Face_handle f = cdt->locate(q, lt, li, hint);
        if (f == Face_handle() || lt != CDT::FACE || cdt->is_infinite(f) || !f->is_in_domain() ||
            f->info() != region)
            return;
        hint = f;
        pts->push_back(q);
    }

    /* the lattice points of spacing s in the leaf [ix, ix + 1) x [iy, iy + 1) s */
    void leaf(double cx, double cy, double s, const std::vector<int> &segs)
    {
        const double dy = 0.5 * std::sqrt(3.0);
        double ix = std::floor((cx - ox) / s), iy = std::floor((cy - oy) / s);
        for (long j = (long)std::ceil(iy / dy); j * dy < iy + 1; j++)
            point(ox + (ix + 0.5 * (double)(j & 1)) * s, oy + (double)j * dy * s, s, segs);
    }

    /* each call splits its cell or emits its leaf; depth is capped. tris: the region's
     * initial triangles that overlap the cell (none: nothing to seed there) */
    void cell(double cx, double cy, double s, const std::vector<int> &segs,
              const std::vector<int> &tris, int depth)
    {
        std::vector<int> in;
        double m = 1e-9 * s;
        for (int t : tris)
            if (tri_box_overlap(&txy[6 * t], cx - 0.5 * s - m, cy - 0.5 * s - m, cx + 0.5 * s + m,
                                cy + 0.5 * s + m))
                in.push_back(t);
        if (in.empty())
            return;
        if (s <= cell_h(cx, cy, s) * (1 + 1e-9) || depth >= MAX_DEPTH) {
            leaf(cx, cy, s, segs);
            return;
        }
        double q = 0.25 * s;
        for (int k = 0; k < 4; k++) {
            double x = cx + (k & 1 ? q : -q), y = cy + (k & 2 ? q : -q);
            /* the segments that can be near a point of this child */
            double reach = (0.5 * std::sqrt(2.0) + SEED_BETA) * 0.5 * s;
            std::vector<int> near;
            for (int g : segs)
                if (seg_dist2(p, g, x, y) < reach * reach)
                    near.push_back(g);
            cell(x, y, 0.5 * s, near, in, depth + 1);
        }
    }
};

/* Split segment (u, v) in halves while a piece is longer than SEED_SPLIT times the size
 * field at its ends and middle (the seed's spacing); appends the inner points from u
 * towards v. */
const double SEED_SPLIT = 0.98;
void split_segment(const Size_field &sf, double ux, double uy, double vx, double vy, int depth,
                   std::vector<double> &xy)
{
    double mx = 0.5 * (ux + vx), my = 0.5 * (uy + vy);
    double len = std::hypot(vx - ux, vy - uy);
    double h = std::min(sf.at(mx, my), std::min(sf.at(ux, uy), sf.at(vx, vy)));
    if (len <= SEED_SPLIT * h || depth >= Seeder::MAX_DEPTH)
        return;
    split_segment(sf, ux, uy, mx, my, depth + 1, xy);
    xy.push_back(mx);
    xy.push_back(my);
    split_segment(sf, mx, my, vx, vy, depth + 1, xy);
}

/* The PSLG into c2 with its segments split to the size field (split_segment). */
void insert_split_pslg(const vc_pslg *p, const Size_field &sf, CDT &c2)
{
    std::vector<Vertex_handle> vh(p->n_points);
    for (int i = 0; i < p->n_points; i++)
        vh[i] = c2.insert(Point(p->xy[2 * i], p->xy[2 * i + 1]));
    std::vector<double> xy;
    for (int k = 0; k < p->n_segments; k++) {
        const double *u = &p->xy[2 * p->seg[2 * k]], *v = &p->xy[2 * p->seg[2 * k + 1]];
        xy.clear();
        split_segment(sf, u[0], u[1], v[0], v[1], 0, xy);
        Vertex_handle a = vh[p->seg[2 * k]];
        for (std::size_t j = 0; j < xy.size(); j += 2) {
            Vertex_handle b = c2.insert(Point(xy[j], xy[j + 1]), a->face());
            c2.insert_constraint(a, b);
            a = b;
        }
        c2.insert_constraint(a, vh[p->seg[2 * k + 1]]);
    }
    mark_domain(c2);
}

/* The PSLG's segments split to the size field and each region's lattice (Seeder) in a
 * new CDT, which replaces cdt (the PSLG's, regions tagged). */
void seed(const vc_pslg *p, const Size_field &sf, CDT &cdt)
{
    CDT c2;
    insert_split_pslg(p, sf, c2);
    /* each region's bounding box, from its initial triangles */
    int nr = p->n_regions;
    std::vector<double> box(4 * (std::size_t)nr);
    for (int r = 0; r < nr; r++) {
        box[4 * r] = box[4 * r + 1] = HUGE_VAL;
        box[4 * r + 2] = box[4 * r + 3] = -HUGE_VAL;
    }
    std::vector<std::vector<double>> rtri(nr);
    for (CDT::Finite_faces_iterator f = cdt.finite_faces_begin(); f != cdt.finite_faces_end();
         ++f) {
        if (!f->is_in_domain() || f->info() < 0)
            continue;
        double *b = &box[4 * f->info()];
        for (int k = 0; k < 3; k++) {
            double x = f->vertex(k)->point().x(), y = f->vertex(k)->point().y();
            rtri[f->info()].push_back(x);
            rtri[f->info()].push_back(y);
            b[0] = std::min(b[0], x);
            b[1] = std::min(b[1], y);
            b[2] = std::max(b[2], x);
            b[3] = std::max(b[3], y);
        }
    }
    std::vector<int> all(p->n_segments);
    for (int k = 0; k < p->n_segments; k++)
        all[k] = k;
    std::vector<Point> pts;
    for (int r = 0; r < nr; r++) {
        const double *b = &box[4 * r];
        if (!(b[2] > b[0]))
            continue;
        Seeder sd;
        sd.p = p;
        sd.sf = &sf;
        sd.cdt = &cdt;
        sd.region = r;
        sd.h_r = p->region[r].h_max_m * sf.scale;
        sd.pts = &pts;
        sd.txy.swap(rtri[r]);
        std::vector<int> tris(sd.txy.size() / 6);
        for (std::size_t t = 0; t < tris.size(); t++)
            tris[t] = (int)t;
        /* lattice and quadtree from the origin, not the region's box: a change elsewhere
         * in the geometry (the far boundary's radius, another piece's size) leaves the
         * region's points where they were, so nearby geometries mesh alike */
        double s = SEED_T * sd.h_r;
        sd.ox = sd.oy = 0.0;
        while (s < std::max(b[2] - b[0], b[3] - b[1]))
            s *= 2.0;
        for (double j = std::floor(b[1] / s); j * s < b[3]; j++) /* at most 2 x 2 roots */
            for (double i = std::floor(b[0] / s); i * s < b[2]; i++)
                sd.cell((i + 0.5) * s, (j + 0.5) * s, s, all, tris, 0);
    }
    c2.insert(pts.begin(), pts.end());
    mark_domain(c2); /* the new faces' in-domain flags */
    cdt.swap(c2);
}

/* 2. Delaunay refinement to the angle bound and the size field, regions again. */
vc_status refine(const vc_pslg *p, const vc_mesh_opts *o, CDT &cdt, vc_error *err)
{
    Size_field sf;
    build_size_field(cdt, p, o, sf);
    /* planar only: on round_vca the seeded mesh's Bl is further from a 178k-triangle
     * reference than the bare refinement's (-0.053 % against -0.044 %, 11.8k and 11.5k
     * triangles), where grand_key's half model gains in every figure (docs/fem.md "Speed") */
    if (o->seed && !p->axisymmetric)
        seed(p, sf, cdt);
    const double pi = VC_PI;
    double sB = std::sin(o->min_angle_bound_deg * pi / 180.0);
    Graded_criteria crit(sB * sB, &sf);
    CGAL::refine_Delaunay_mesh_2(cdt, crit, true);
    return tag_regions(cdt, p, err);
}

/* 3. the domain's faces along a Hilbert curve (vertices unnumbered). */
std::vector<Face_handle> domain_faces(CDT &cdt, const vc_mesh_opts *o)
{
    for (CDT::Finite_vertices_iterator v = cdt.finite_vertices_begin();
         v != cdt.finite_vertices_end(); ++v)
        v->info() = -1;
    std::vector<Face_handle> faces;
    for (CDT::Finite_faces_iterator f = cdt.finite_faces_begin(); f != cdt.finite_faces_end();
         ++f) {
        if (f->is_in_domain())
            faces.push_back(f);
    }
    hilbert_order(faces);
    if (faces.size() > (std::size_t)o->max_triangles)
        throw Too_many_triangles();
    return faces;
}

/* Smallest angle of triangle (a, b, c), degrees. */
double min_angle_of(const double *a, const double *b, const double *c)
{
    const double pi = 3.14159265358979323846;
    const double *P[3] = {a, b, c};
    double min_angle = 180.0;
    for (int k = 0; k < 3; k++) {
        const double *u = P[k], *v = P[(k + 1) % 3], *w = P[(k + 2) % 3];
        double e1x = v[0] - u[0], e1y = v[1] - u[1], e2x = w[0] - u[0], e2y = w[1] - u[1];
        double ang = std::atan2(std::fabs(e1x * e2y - e1y * e2x), e1x * e2x + e1y * e2y);
        min_angle = std::min(min_angle, ang * 180.0 / pi);
    }
    return min_angle;
}

/* 4. triangles and nodes numbered in face order (nodes by first use); each
 * face's info becomes its triangle index. */
vc_status number_mesh(std::vector<Face_handle> &faces, std::size_t n_vertices, vc_mesh *m,
                      Out_arrays &out, vc_error *err)
{
    int nt = (int)faces.size();
    out.tri = (int *)std::malloc(sizeof(int) * 3 * (std::size_t)nt);
    out.tri_region = (int *)std::malloc(sizeof(int) * (std::size_t)nt);
    std::vector<double> xy;
    xy.reserve(n_vertices * 2);
    if (!out.tri || !out.tri_region)
        throw std::bad_alloc();
    int nn = 0;
    double min_angle = 180.0;
    for (int t = 0; t < nt; t++) {
        Face_handle f = faces[t];
        for (int k = 0; k < 3; k++) {
            Vertex_handle v = f->vertex(k);
            if (v->info() < 0) {
                v->info() = nn++;
                xy.push_back(v->point().x());
                xy.push_back(v->point().y());
            }
            out.tri[3 * t + k] = v->info();
        }
        out.tri_region[t] = f->info();
        f->info() = t; /* from here on: the face's triangle index */
        const double *a = &xy[2 * out.tri[3 * t]], *b = &xy[2 * out.tri[3 * t + 1]],
                     *c = &xy[2 * out.tri[3 * t + 2]];
        double area2 = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
        if (!(area2 > 0))
            return vc_error_set(err, VC_ERR_INTERNAL, NULL, 0,
                                "mesh: triangle %d near (%g, %g) is not counter-clockwise", t,
                                a[0], a[1]);
        min_angle = std::min(min_angle, min_angle_of(a, b, c));
    }
    out.xy = (double *)std::malloc(sizeof(double) * xy.size());
    if (!out.xy)
        throw std::bad_alloc();
    std::memcpy(out.xy, xy.data(), sizeof(double) * xy.size());
    m->n_nodes = nn;
    m->n_tri = nt;
    m->min_angle_deg = min_angle;
    return VC_OK;
}

/* 5. boundary edges: constrained sub-edges on a tagged input segment, oriented
 * with their domain face on the left. */
void boundary_edges(const vc_pslg *p, const CDT &cdt, const std::vector<Face_handle> &faces,
                    vc_mesh *m, Out_arrays &out)
{
    std::vector<int> tagged;
    for (int s = 0; s < p->n_segments; s++) {
        if (p->seg_tag && p->seg_tag[s] != VC_BND_NONE)
            tagged.push_back(s);
    }
    double L = 0;
    for (int i = 0; i < 2 * p->n_points; i++)
        L = std::max(L, std::fabs(p->xy[i]));
    double tol = 1e-9 * L;
    std::vector<int> edges, etags;
    int nt = (int)faces.size();
    for (int t = 0; t < nt && !tagged.empty(); t++) {
        Face_handle f = faces[t];
        for (int i = 0; i < 3; i++) {
            if (!f->is_constrained(i))
                continue;
            Face_handle nb = f->neighbor(i);
            bool nb_in = !cdt.is_infinite(nb) && nb->is_in_domain();
            if (nb_in && nb->info() < t) /* interior edge: emitted once, from the lower index */
                continue;
            Vertex_handle va = f->vertex(f->ccw(i)), vb = f->vertex(f->cw(i));
            int tag = edge_tag_of(p, tagged, tol, va->point().x(), va->point().y(),
                                  vb->point().x(), vb->point().y());
            if (tag == VC_BND_NONE)
                continue;
            edges.push_back(va->info());
            edges.push_back(vb->info());
            etags.push_back(tag);
        }
    }
    int ne = (int)etags.size();
    out.edge = (int *)std::malloc(sizeof(int) * (2 * (std::size_t)ne + 1));
    out.edge_tag = (int *)std::malloc(sizeof(int) * ((std::size_t)ne + 1));
    if (!out.edge || !out.edge_tag)
        throw std::bad_alloc();
    if (ne) {
        std::memcpy(out.edge, edges.data(), sizeof(int) * 2 * (std::size_t)ne);
        std::memcpy(out.edge_tag, etags.data(), sizeof(int) * (std::size_t)ne);
    }
    m->n_edges = ne;
}

vc_status generate(const vc_pslg *p, const vc_mesh_opts *o, vc_mesh *m, Out_arrays &out,
                   vc_error *err)
{
    CDT cdt;
    vc_status st = build_cdt(p, cdt, err);
    if (st == VC_OK)
        st = refine(p, o, cdt, err);
    if (st != VC_OK)
        return st;
    std::vector<Face_handle> faces = domain_faces(cdt, o);
    if ((st = number_mesh(faces, cdt.number_of_vertices(), m, out, err)) != VC_OK)
        return st;
    boundary_edges(p, cdt, faces, m, out);
    out.region = (vc_region *)std::malloc(sizeof(vc_region) * (std::size_t)p->n_regions);
    if (!out.region)
        throw std::bad_alloc();
    std::memcpy(out.region, p->region, sizeof(vc_region) * (std::size_t)p->n_regions);
    m->n_regions = p->n_regions;
    return VC_OK;
}

} /* namespace */

extern "C" vc_status vc_mesh_generate(const vc_pslg *p, const vc_mesh_opts *o, vc_mesh **out,
                                      vc_error *err)
{
    if (!out)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "mesh: no output pointer");
    *out = nullptr;
    vc_status st = check_input(p, o, err);
    if (st != VC_OK)
        return st;
    double t0 = now_s();
    vc_mesh *m = (vc_mesh *)std::calloc(1, sizeof *m);
    if (!m)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "mesh: out of memory");
    Out_arrays arr;
    try {
        st = generate(p, o, m, arr, err);
    } catch (const Too_many_triangles &) {
        st = vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                          "mesh: more than max_triangles = %d triangles (raise it or use a "
                          "larger size_scale)",
                          o->max_triangles);
    } catch (const CGAL::Failure_exception &e) {
        st = vc_error_set(err, VC_ERR_INTERNAL, NULL, 0, "mesh: CGAL failure: %s", e.what());
    } catch (const std::bad_alloc &) {
        st = vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "mesh: out of memory");
    } catch (const std::exception &e) {
        st = vc_error_set(err, VC_ERR_INTERNAL, NULL, 0, "mesh: %s", e.what());
    } catch (...) {
        st = vc_error_set(err, VC_ERR_INTERNAL, NULL, 0, "mesh: unknown exception");
    }
    if (st != VC_OK) {
        arr.release();
        std::free(m);
        return st;
    }
    m->xy = arr.xy;
    m->tri = arr.tri;
    m->tri_region = arr.tri_region;
    m->edge = arr.edge;
    m->edge_tag = arr.edge_tag;
    m->region = arr.region;
    m->axisymmetric = p->axisymmetric;
    m->mesh_s = now_s() - t0;
    *out = m;
    return VC_OK;
}
