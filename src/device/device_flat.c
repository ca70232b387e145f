/* device_flat.c - the flat (planar) kind (paper 2.5): the analytic model (actuator.h)
 * for N, R and the mass, the design-to-mesh mapping and one planar FEM solve at rest
 * for Kf and the incremental L with the end turns (docs/fem.md, "Inductance"). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/consts.h"
#include "device/device_int.h"

_Static_assert(VC_MESH_MAX_KEYS_DESIGN == VC_MESH_MAX_KEYS, "fem.keys range != mesh limit");

vc_status vc_device_travel(const vc_design *d, double *lo, double *hi, vc_error *err)
{
    char list[VC_DESIGN_STR];
    snprintf(list, sizeof list, "%s", d->optim.profiles);
    size_t max = 1;
    for (const char *c = list; *c; c++)
        max += *c == ',';
    vc_profile **p = calloc(max, sizeof *p);
    if (!p)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    int n = 0;
    vc_status st = VC_OK;
    for (char *save = NULL, *tok = strtok_r(list, ",", &save); tok && st == VC_OK;
         tok = strtok_r(NULL, ",", &save)) {
        while (*tok == ' ')
            tok++;
        char path[VC_PATH_MAX];
        const char *spec = tok;
        if (strchr(tok, '/') || strstr(tok, ".csv")) {
            if ((st = vc_design_path(d, tok, path, sizeof path, err)) != VC_OK)
                break;
            spec = path;
        }
        if ((st = vc_device_get_profile(spec, d->files.action, &p[n], err)) == VC_OK)
            n++;
    }
    if (st == VC_OK)
        vc_profile_travel((const vc_profile *const *)p, n, lo, hi);
    for (int k = 0; k < n; k++)
        vc_profile_free(&p[k]);
    free(p);
    return st;
}

double vc_device_rest_offset_of(const vc_design *d, double lo_m, double hi_m)
{
    if (!isnan(d->coil.rest_offset_m))
        return d->coil.rest_offset_m;
    /* auto: the travel's middle at the field's centre, so both ends lose alike
     * (paper Fig. 16: "about 6 %" at the maximal and the minimal key positions); the
     * round kind alike, its coil's travel centred in the gap's field (docs/round.md) */
    return -(lo_m + hi_m) / 2;
}

/* Whether the offset needs the profiles' travel (auto). */
static int offset_reads_travel(const vc_design *d)
{
    return isnan(d->coil.rest_offset_m);
}

vc_status vc_device_rest_offset(const vc_design *d, double *offset_m, vc_error *err)
{
    double lo = 0, hi = 0;
    vc_status st = offset_reads_travel(d) ? vc_device_travel(d, &lo, &hi, err) : VC_OK;
    *offset_m = st == VC_OK ? vc_device_rest_offset_of(d, lo, hi) : 0.0;
    if (st != VC_OK) /* say why a profile is read where none is asked for */
        vc_error_prefix(err, "coil.rest_offset = auto (the middle of optim.profiles' travel; "
                        "give it to do without): ");
    return st;
}

vc_status vc_device_resolve_rest_offset(vc_design *d, vc_error *err)
{
    double off;
    vc_status st = vc_device_rest_offset(d, &off, err);
    if (st == VC_OK)
        d->coil.rest_offset_m = off;
    return st;
}

/* The sizing's stroke for magnet.height = auto: the coil's largest distance from the
 * field's centre over the profiles' travel, the rest offset added (optim.h); one read of
 * the profiles for both. */
static vc_status design_stroke(const vc_design *d, double *stroke, vc_error *err)
{
    double lo, hi;
    vc_status st = vc_device_travel(d, &lo, &hi, err);
    if (st == VC_OK) {
        double off = vc_device_rest_offset_of(d, lo, hi);
        *stroke = fmax(fabs(lo + off), fabs(hi + off));
    }
    return st;
}

/* Refuse a runaway mesh before meshing: a lower bound of the triangle count from the
 * solid regions alone, area / (sqrt(3)/4 h^2) each (equilateral triangles of the
 * region's edge length h times fem.size_scale), against the mesher's cap; the message
 * names the key of the largest share. */
static vc_status mesh_size_check(const vc_design *d, const vc_mesh_geom *g, vc_error *err)
{
    vc_mesh_opts mo;
    vc_device_mesh_opts(d, &mo);
    double part = g->symmetry == VC_SYM_QUARTER ? 0.25 : g->symmetry == VC_SYM_HALF ? 0.5 : 1.0;
    double keys = g->n_keys > 1 ? g->n_keys : 1, sc = mo.size_scale;
    struct { const char *key; double area, h; } cls[3] = {
        {"fem.h_gap", 2 * g->coil_height * g->coil_thickness * keys, g->h_gap},
        {"fem.h_magnet", 4 * g->magnet_thickness * g->magnet_height * (keys + 1) / 2, g->h_magnet},
        {"fem.h_iron", 2 * g->iron_thickness * g->iron_height, g->h_iron}};
    double total = 0, worst = 0;
    int wi = 0;
    for (int k = 0; k < 3; k++) {
        double n = part * cls[k].area / (0.4330127 * cls[k].h * sc * cls[k].h * sc);
        total += n;
        if (n > worst) {
            worst = n;
            wi = k;
        }
    }
    /* with grading, every triangle inside the device's bounding box has edges of at most
     * h_air (the grade source, mesh/geometry.c), so the box's area bounds the count too
     * (issue 27: fem.h_air = 0.01 mm meshed to the cap before it was refused) */
    vc_mesh_layout *lay = g->grading > 0 ? malloc(sizeof *lay) : NULL;
    vc_error le;
    vc_error_clear(&le);
    vc_status ls = lay ? vc_mesh_layout_build(g, lay, &le) : VC_ERR_NOMEM;
    if (g->grading > 0 && ls == VC_ERR_NOMEM) { /* never a check skipped for want of memory */
        free(lay);
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    }
    if (lay && ls == VC_OK) {
        const double *e = lay->extent_m, ha = g->h_air * sc;
        double n_box = part * (e[2] - e[0]) * (e[3] - e[1]) / (0.4330127 * ha * ha);
        if (n_box > total) {
            total = n_box;
            wi = 0; /* named in the message below */
            cls[0].key = "fem.h_air";
            cls[0].h = g->h_air;
        }
    }
    free(lay);
    /* without grading the air region is meshed at h_air throughout: the model's domain (a
     * circle or a box of half-size outer_radius) bounds the count */
    if (!(g->grading > 0)) {
        double R = g->outer_radius, ha = g->h_air * sc;
        double n_dom = part * (g->outer_circle ? 3.14159265 * R * R : 4 * R * R) / (0.4330127 * ha * ha);
        if (n_dom > total) {
            total = n_dom;
            wi = 0;
            cls[0].key = "fem.h_air";
            cls[0].h = g->h_air;
        }
    }
    if (total > mo.max_triangles)
        return vc_error_set(err, VC_ERR_INPUT, cls[wi].key, 0,
                            "the mesh would need at least %.3g triangles (the mesher stops at %d): "
                            "%s = %g mm is too fine for this geometry (or raise fem.size_scale)",
                            total, mo.max_triangles, cls[wi].key, cls[wi].h * 1e3);
    return VC_OK;
}

/* The cross-section with the coil at position_m from the field's centre (the mesh's
 * convention, mesh.h); the quarter model only there. */
static vc_status mesh_geom_centre(const vc_design *d, double position_m, int symmetry,
                                  vc_mesh_geom *g, vc_error *err)
{
    /* the coil moves inside the iron: a displacement beyond the iron's height (or
     * not finite) has no model, and would reach the mesher as raw coordinates */
    double reach = d->iron.height_m > 0 ? d->iron.height_m : 1.0;
    if (!isfinite(position_m) || fabs(position_m) >= reach)
        return vc_error_set(err, VC_ERR_INPUT, "--position", 0,
                            "%g m moves the coil out of the model (|x| must be below iron.height, "
                            "%.4g mm)", position_m, reach * 1e3);
    if (symmetry < 0) /* the design's model, the half one where the quarter cannot hold the coil */
        symmetry = vc_device_fem_symmetry(d, -1, position_m, 0);
    else if (symmetry == (int)VC_SYM_QUARTER && position_m != 0)
        return vc_error_set(err, VC_ERR_USAGE, "--symmetry", 0,
                            "the quarter model has the coil at the field's centre, and it is "
                            "%+.4g mm from it (coil.rest_offset and --position): --symmetry half "
                            "or full", position_m * 1e3);
    vc_status st;
    if (d->magnet.height_m > 0) {
        st = vc_mesh_geom_from_design(d, position_m, symmetry, g, err); /* mesh/mesh_design.c */
    } else {
        /* magnet.height = auto: the layout the sizing gives it (docs/sizing.md) - magnets
         * h_b + 2 (stroke + overhang) with the profiles' stroke, the bundles centred on
         * them, the iron covering both */
        double stroke;
        if ((st = design_stroke(d, &stroke, err)) != VC_OK)
            return st;
        vc_design *d2 = malloc(sizeof *d2);
        if (!d2)
            return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
        *d2 = *d;
        d2->magnet.height_m =
            vc_actuator_layout_magnet_height(d->coil.height_m, stroke, d->magnet.overhang_m);
        d2->coil.window_m =
            vc_actuator_layout_window(d->magnet.gap_m, d2->magnet.height_m, d->coil.height_m);
        d2->iron.height_m = fmax(d->iron.height_m, vc_actuator_layout_iron_height(
                                                       d->magnet.gap_m, d2->magnet.height_m));
        st = vc_mesh_geom_from_design(d2, position_m, symmetry, g, err);
        free(d2);
    }
    return st == VC_OK ? mesh_size_check(d, g, err) : st;
}

/* A position from rest as the mesh takes it, from the field's centre; within a
 * picometre of the centre it is the centre (a position given as -offset in mm text
 * lands there only to rounding), where the quarter model holds the coil. */
static double from_centre(double position_m, double offset_m)
{
    double x = position_m + offset_m;
    return fabs(x) < 1e-12 ? 0.0 : x;
}

vc_status vc_device_field_position(const vc_design *d, double position_m, double *centre_m,
                                   vc_error *err)
{
    double off;
    vc_status st = vc_device_rest_offset(d, &off, err);
    *centre_m = st == VC_OK ? from_centre(position_m, off) : position_m;
    return st;
}

vc_status vc_device_mesh_geom(const vc_design *d, double position_m, int symmetry,
                              vc_mesh_geom *g, vc_error *err)
{
    /* the one place the rest offset is added: position_m is from rest (docs/fem.md,
     * "Rest position") */
    double off;
    vc_status st = vc_device_rest_offset(d, &off, err);
    return st == VC_OK ? mesh_geom_centre(d, from_centre(position_m, off), symmetry, g, err) : st;
}

void vc_device_mesh_opts(const vc_design *d, vc_mesh_opts *mo)
{
    vc_mesh_opts_default(mo);
    mo->min_angle_bound_deg = d->fem.min_angle_rad * 180 / VC_PI;
    mo->size_scale = d->fem.size_scale;
}

void vc_device_fem_inputs(const vc_design *d, const vc_actuator *a, vc_fem_actuator_in *in,
                          char *iron, size_t iron_size)
{
    vc_fem_actuator_in_default(in);
    snprintf(iron, iron_size, "%s", d->files.iron); /* resolved at load */
    vc_device_mesh_opts(d, &in->mesh);
    in->iron_path = iron;
    in->iron_mu_r = d->iron.mu_r;
    in->magnet_length_m = d->magnet.length_m;
    in->iron_length_m = d->iron.length_m;
    in->Br_T = vc_design_magnet_br(d); /* at magnet.temperature */
    in->mu_rec = d->magnet.mu_rec;
    in->turns = a->N;
    in->length_m = d->coil.length_m;
    in->open_boundary = d->fem.outer == 1;
    in->corner_exclude_m = d->fem.corner_distance_m;
    in->solve.rtol = d->fem.newton_tol;
    in->solve.max_newton = d->fem.newton_max_iter;
}

vc_status vc_device_quarter_incremental(const vc_design *d, const vc_fem_actuator_in *in,
                                        vc_fem_actuator_out *out, vc_error *err)
{
    if (in->geom.symmetry != VC_SYM_QUARTER || in->current_A == 0.0)
        return VC_OK;
    vc_fem_actuator_in h = *in;
    /* the quarter model is at the field's centre: the half model there */
    vc_status st = mesh_geom_centre(d, 0.0, (int)VC_SYM_HALF, &h.geom, err);
    h.skip = VC_FEM_SKIP_IRON | VC_FEM_SKIP_L | VC_FEM_SKIP_STRESS | VC_FEM_SKIP_LINKAGE;
    vc_fem_actuator_out *o = malloc(sizeof *o);
    if (st == VC_OK && !o)
        st = vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    if (st == VC_OK && (st = vc_fem_actuator_solve(&h, o, NULL, NULL, NULL, err)) == VC_OK) {
        out->L_incremental_H = o->L_incremental_H;
        out->L_incremental_total_H = o->L_incremental_H + out->L_end_H;
    }
    free(o);
    if (st != VC_OK)
        vc_error_prefix(err, "fem, the incremental L at %.4g A (half model): ", in->current_A);
    return st;
}

int vc_device_fem_symmetry(const vc_design *d, int symmetry, double position_m, double current_A)
{
    int s = symmetry >= 0 ? symmetry : d->fem.symmetry;
    /* the quarter model has the coil at rest, and freezes the iron's permeability at the
     * magnets' field for the coil's: valid near the drive's current, not far above it,
     * where the half model solves magnets and coil together (docs/architecture.md, "FEM") */
    double i_drive = d->drive.current_max_A;
    if (s == (int)VC_SYM_QUARTER &&
        (position_m != 0 || (i_drive > 0 && fabs(current_A) > i_drive)))
        s = (int)VC_SYM_HALF;
    return s;
}

typedef struct {
    vc_actuator a;
    vc_fem_actuator_in in; /* the rest position's inputs */
    char iron[VC_PATH_MAX];
    vc_fem_actuator *act;  /* its mesh and engines */
    double rest_offset_m;  /* the rest position from the field's centre (vc_device_rest_offset) */
    int have_offset;       /* rest_offset_m resolved (at build with the FEM, else at the
                              first solve: a device without the FEM reads no profile) */
} flat_state;

/* The rest offset, read from the profiles once per device (issue 21: it was read again
 * for every mesh). */
static vc_status flat_offset(vc_device *dev, double *offset_m, vc_error *err)
{
    flat_state *s = dev->state;
    vc_status st = VC_OK;
    if (!s->have_offset && (st = vc_device_rest_offset(&dev->d, &s->rest_offset_m, err)) == VC_OK)
        s->have_offset = 1;
    *offset_m = s->rest_offset_m;
    return st;
}

/* One FEM solve at (x, i): on the rest mesh when the geometry is the rest one (the
 * CHOLMOD analysis re-used), else on a new mesh. */
static vc_status flat_solve(vc_device *dev, double x_m, int use_design_current, double i_A,
                            vc_device_point *p, vc_error *err)
{
    flat_state *s = dev->state;
    double i = use_design_current ? s->a.i_design_A : i_A;
    vc_fem_actuator_in in = s->in;
    in.iron_path = s->iron;
    in.current_A = i;
    vc_fem_actuator_out out;
    double off;
    vc_status st = flat_offset(dev, &off, err);
    if (st != VC_OK)
        return st;
    double xc = from_centre(x_m, off);
    int sym = vc_device_fem_symmetry(&dev->d, -1, xc, i);
    if (s->act && x_m == 0 && sym == (int)s->in.geom.symmetry) {
        st = vc_fem_actuator_resolve(s->act, &in, &out, NULL, NULL, err);
    } else {
        vc_fem_actuator *own = NULL;
        st = mesh_geom_centre(&dev->d, xc, sym, &in.geom, err);
        if (st == VC_OK)
            st = vc_fem_actuator_solve(&in, &out, &own, NULL, NULL, err);
        vc_fem_actuator_free(&own);
    }
    if (st == VC_OK)
        st = vc_device_quarter_incremental(&dev->d, &in, &out, err);
    if (st != VC_OK)
        return st;
    /* Kf_N_per_A is F / i at a current, the magnets' per ampere at 0 A (fem.h): along the
     * key it is the plant's Kf(x, i) as it is */
    *p = (vc_device_point){x_m, i, vc_fem_kf_along_key(&out), out.L_incremental_total_H,
                           out.force_N, out.B_gap_mean_T, vc_fem_kf_along_key(&out)};
    return VC_OK;
}

/* The half model (the coil's current solved with the magnets) on a mesh of its own: the
 * inputs `vcoil fem --symmetry half --current I --position X` solves. */
static vc_status flat_coupled(vc_device *dev, double x_m, double i_A, vc_device_coupled *c,
                              vc_error *err)
{
    flat_state *s = dev->state;
    vc_fem_actuator_in in = s->in;
    in.iron_path = s->iron;
    in.current_A = i_A;
    vc_fem_actuator_out *out = malloc(sizeof *out);
    if (!out)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    double off;
    vc_status st = flat_offset(dev, &off, err);
    if (st == VC_OK) /* vc_device_mesh_geom with the device's offset */
        st = mesh_geom_centre(&dev->d, from_centre(x_m, off), (int)VC_SYM_HALF, &in.geom, err);
    if (st == VC_OK)
        st = vc_fem_actuator_solve(&in, out, NULL, NULL, NULL, err);
    if (st == VC_OK)
        *c = (vc_device_coupled){
            out->force_N, out->force_stress_N, out->L_incremental_H,
            i_A == 0.0 ? out->Kf_N_per_A : (double)NAN, /* 2 N l <Bx> of the magnets alone */
            {out->H_magnet_far_reverse_A_per_m,
             {out->H_magnet_far_reverse_xy_m[0], out->H_magnet_far_reverse_xy_m[1]},
             out->H_magnet_reverse_A_per_m},
            vc_fem_kf_along_key(out)};
    free(out);
    return st;
}

static vc_status flat_build(vc_device *dev, vc_error *err)
{
    const vc_design *d = &dev->d;
    flat_state *s = calloc(1, sizeof *s);
    if (!s)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    dev->state = s;
    vc_actuator_params ap;
    double hb, lb;
    vc_actuator_params_from_design(d, &ap, &hb, &lb);
    vc_status st = vc_actuator_eval(&ap, hb, lb, &s->a, NULL, NULL, err);
    if (st != VC_OK)
        return st;
    const vc_actuator *a = &s->a;
    vc_device_plant *m = &dev->model;
    dev->kf_analytic = a->Kf_N_per_A;
    dev->l_analytic = a->L_H;
    dev->i_design_A = a->i_design_A;
    vc_device_value_set(&m->r_ohm, a->R_ohm, VC_DEVICE_ANALYTIC,
                        "the winding: rho(T) N l_turn / A_wire at coil.temperature");
    vc_device_value_set(&m->mass_kg, a->mass_kg, VC_DEVICE_ANALYTIC,
                        "copper + former + support (actuator.h)");
    m->t_ref_K = d->coil.temperature_K;
    m->alpha_per_K = d->wire.temp_coeff_per_K;
    m->turns = a->N;
    m->bundle_area_m2 = a->A_bundle_m2;
    m->i_design_A = a->i_design_A;
    vc_device_value_set(&m->kf_N_per_A, a->Kf_N_per_A, VC_DEVICE_ANALYTIC,
                        "eq. 7, 2 N l B (no FEM ran)");
    vc_device_value_set(&m->l_H, a->L_H, VC_DEVICE_ANALYTIC,
                        "ideal-iron estimate mu0 N^2 l (window + 2 h_b / 3) / g_eff%s",
                        dev->o.fem ? " (--l-analytic)" : " (no FEM ran)");
    vc_device_fem_inputs(d, a, &s->in, s->iron, sizeof s->iron);
    s->in.current_A = a->i_design_A;
    if (!dev->o.fem)
        return VC_OK;
    double off;
    if ((st = flat_offset(dev, &off, err)) != VC_OK)
        return st;
    /* the FEM at rest with the design current (what `vcoil run`'s FEM stage solves) */
    double x0 = from_centre(0, off);
    int sym = vc_device_fem_symmetry(d, -1, x0, a->i_design_A);
    if ((st = mesh_geom_centre(d, x0, sym, &s->in.geom, err)) != VC_OK)
        return st;
    vc_fem_actuator_out out;
    if (dev->o.fem_out && dev->o.fem_act && *dev->o.fem_act) {
        /* the caller's solve of these inputs (vc_device_opts) */
        out = *dev->o.fem_out;
        s->act = *dev->o.fem_act;
        *dev->o.fem_act = NULL;
    } else if ((st = vc_fem_actuator_solve(&s->in, &out, &s->act, NULL, NULL, err)) != VC_OK ||
               (st = vc_device_quarter_incremental(d, &s->in, &out, err)) != VC_OK) {
        return st;
    }
    if (!(isfinite(out.Kf_N_per_A) && out.Kf_N_per_A > 0 && isfinite(out.L_incremental_total_H) &&
          out.L_incremental_total_H > 0))
        return vc_error_set(err, VC_ERR_NUMERIC, NULL, 0,
                            "the FEM gives Kf %g N/A and L %g H (not positive numbers)",
                            out.Kf_N_per_A, out.L_incremental_total_H);
    vc_device_value_set(&m->kf_N_per_A, vc_fem_kf_along_key(&out), VC_DEVICE_FEM,
                        "the %s-model FEM at rest (%+.4g mm from the field's centre), %.4g A, "
                        "with the end effect along the key (vcoil fem's Kf_N_per_A; the planar "
                        "one is Kf_planar_N_per_A)",
                        vc_symmetry_str(s->in.geom.symmetry), s->rest_offset_m * 1e3,
                        a->i_design_A);
    if (!dev->o.l_analytic)
        vc_device_value_set(&m->l_H, out.L_incremental_total_H, VC_DEVICE_FEM,
                            "the FEM's incremental dpsi/di with the end turns, %.4g A "
                            "(vcoil fem's L_incremental_total_H)",
                            a->i_design_A);
    return VC_OK;
}

static void flat_release(vc_device *dev)
{
    flat_state *s = dev->state;
    if (s)
        vc_fem_actuator_free(&s->act);
    free(s);
    dev->state = NULL;
}

const vc_device_ops vc_device_flat_ops = {"flat", flat_build, flat_solve, flat_coupled,
                                           flat_release, 1,
                                           {VC_DEVICE_FEM_PLANAR, VC_DEVICE_CIRCUIT_FLAT}};
