/* cmd_fem.c - `vcoil fem DESIGN`: one magnetostatic solve of the actuator (paper
 * 2.5.2) with its figures: SPEC.md keys, the |B| map with flux lines, VTK. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"
#include "core/units.h"

static const char USAGE[] =
    "usage: vcoil fem DESIGN [--symmetry quarter|half|full] [--current A|design] [--position X]\n"
    "                 [--vtk F.vtu] [--plot F.png] [--sweep S.K=A:B:N | --stroke A:B:N|travel[:N]]\n"
    "                 [--csv F.csv]\n"
    "                 [--set S.K=V]... [--json]\n"
    "One nonlinear magnetostatic solve (A_z, first-order triangles, Newton with CHOLMOD):\n"
    "gap field, iron saturation, force on the coil and its Maxwell-stress cross-check, Kf, L.\n"
    "--current A    current through coil.turns turns (design: the one at coil.j_design)\n"
    "--position X   the coil's displacement from rest, + as the key goes down (the profiles'\n"
    "               x_m); it sits at X + coil.rest_offset from the field's centre, which the\n"
    "               output gives too (the quarter model only at the centre)\n"
    "--plot F.png   filled |B| map with flux lines over the geometry (with --sweep: the\n"
    "               gap field, iron loading and Kf against the swept key)\n"
    "--sweep K=A:B:N  one solve per value of a design key, e.g. iron.thickness=4mm:20mm:9\n"
    "               (the mesh-independent iron figures show where the iron saturates; the\n"
    "               values on --jobs N threads, the same bytes for any N)\n"
    "--stroke A:B:N  Kf(x): N solves with the coil from A to B from rest (travel[:N]: over\n"
    "               the profiles' travel, optim.profiles' least to largest x_m; half model, the\n"
    "               design current unless --current): force, Kf, the loss at the ends and\n"
    "               the 82 % stroke limit (paper Fig. 16), x_c the position from the field's\n"
    "               centre; --csv writes x_m,i_A,F_N (x_m from rest) for\n"
    "               `vcoil fit kfx`; one sliding mesh for every position (docs/fem.md\n"
    "               \"Stroke sweeps\"), --jobs N threads (default every core, the same\n"
    "               bytes for any N), --remesh the previous method (a mesh per position)\n"
    "--csv F.csv    the sweep or stroke table, SI\n"
    "A round design (actuator.kind = round) is solved axisymmetric in (r, z): --position\n"
    "moves the coil along z, --vtk and --plot write the (r, z) field map, --stroke gives\n"
    "Bl(x), Le(x), the reluctance force and X_Bl (82 %), X_L (10 %), --current-sweep A:B:N\n"
    "the force F(i) at --position (docs/round.md).\n";

typedef struct {
    vc_app_fem_opts fem;
    const char *sweep, *csv, *stroke, *isweep;
    int have_current; /* --current given (0 A then means 0 A) */
    int jobs, remesh; /* --jobs N (0: every core), --remesh (the stroke's previous method) */
} fem_opts;

static int on_opt(const char *name, const char *value, void *user)
{
    fem_opts *o = user;
    if (strcmp(name, "--symmetry") == 0) {
        return vc_cli_symmetry(value, &o->fem.symmetry);
    } else if (strcmp(name, "--current") == 0) {
        o->have_current = 1;
        if (strcmp(value, "design") == 0)
            o->fem.current_design = 1;
        else
            return vc_cli_quantity(name, value, VC_DIM_CURRENT, &o->fem.current_A);
    } else if (strcmp(name, "--position") == 0) {
        return vc_cli_quantity(name, value, VC_DIM_LENGTH, &o->fem.position_m);
    } else if (strcmp(name, "--vtk") == 0) {
        o->fem.vtk = value;
    } else if (strcmp(name, "--plot") == 0) {
        o->fem.plot = value;
    } else if (strcmp(name, "--sweep") == 0) {
        o->sweep = value;
    } else if (strcmp(name, "--csv") == 0) {
        o->csv = value;
    } else if (strcmp(name, "--remesh") == 0) {
        o->remesh = 1;
    } else if (strcmp(name, "--jobs") == 0) {
        char *end = NULL;
        long j = value ? strtol(value, &end, 10) : 0;
        if (!value || *end || j < 1 || j > 64)
            return vc_cli_usage("--jobs: '%s' is not a number of threads 1..64", value ? value : "");
        o->jobs = (int)j;
    } else if (strcmp(name, "--stroke") == 0) {
        o->stroke = value;
    } else if (strcmp(name, "--current-sweep") == 0) {
        o->isweep = value;
    }
    return 0;
}

/* The design with coil.rest_offset = auto resolved once (device.h): the command meshes
 * it at several positions (a stroke, a sweep), each of which would read the profiles
 * again. */
static int load_fem_design(const char *design, const vc_cli_common *c, vc_design_file **df)
{
    int rc = vc_cli_load_design(design, c, df);
    if (rc)
        return rc;
    vc_error err;
    vc_error_clear(&err);
    if (vc_device_resolve_rest_offset(&(*df)->d, &err) != VC_OK) {
        vc_design_free(df);
        return vc_cli_fail_design(&err, design);
    }
    return 0;
}

static int do_sweep(const char *design, const vc_cli_common *c, const fem_opts *o)
{
    vc_sweep sw;
    int rc = vc_cli_sweep_parse(o->sweep, &sw);
    if (rc)
        return rc;
    if (o->fem.vtk)
        return vc_cli_usage("--vtk writes one solve's field: not with --sweep");
    vc_design_file *df = NULL;
    if ((rc = load_fem_design(design, c, &df)) != 0)
        return rc;
    vc_error err;
    vc_error_clear(&err);
    if (vc_device_supports(df->d.actuator.kind, "fem --sweep", &err) != VC_OK) {
        vc_design_free(&df);
        return vc_cli_fail_design(&err, design);
    }
    vc_app_fem_sweep_opts so = {o->fem, &sw, c->n_sets + 1, o->csv, o->fem.plot, o->jobs};
    so.fem.plot = NULL;
    vc_size_fem_sweep_result r;
    vc_status st = vc_app_fem_sweep(df, &so, &r, &err);
    vc_design_free(&df);
    vc_app_fem_sweep_render_text(vc_cli_text(c), design, &so, &r);
    rc = vc_cli_done(st, &err, st == VC_OK && c->json ? vc_app_fem_sweep_render_json(&so, &r) : NULL);
    vc_size_fem_sweep_free(&r);
    return rc;
}

static int parse_stroke(const char *spec, double *a, double *b, int *n)
{
    char buf[200];
    snprintf(buf, sizeof buf, "%s", spec);
    char *c1 = strchr(buf, ':'), *c2 = c1 ? strchr(c1 + 1, ':') : NULL, *end;
    if (!c1 || !c2)
        return -1;
    *c1 = *c2 = '\0';
    vc_error err;
    if (vc_units_parse(buf, VC_DIM_LENGTH, a, &err) != VC_OK ||
        vc_units_parse(c1 + 1, VC_DIM_LENGTH, b, &err) != VC_OK) {
        fprintf(stderr, "vcoil: error: --stroke: %s\n", err.msg);
        return -1;
    }
    long k = strtol(c2 + 1, &end, 10);
    if (*end || end == c2 + 1 || k < 2 || k > 200 || !(*b > *a))
        return -1;
    *n = (int)k;
    return 0;
}

/* Round actuators (src/app/app_round.c): Bl(x), Le(x), X_Bl, X_L. */
static int round_stroke(const char *design, const vc_cli_common *c, const vc_app_stroke_opts *so,
                        const vc_design_file *df)
{
    vc_device_round_stroke_result *r = malloc(sizeof *r);
    vc_error err;
    vc_error_clear(&err);
    vc_status st = r ? vc_app_round_stroke(&df->d, so, r, &err)
                     : vc_error_set(&err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    if (st == VC_OK)
        vc_app_round_stroke_render_text(vc_cli_text(c), design, r);
    int rc = vc_cli_done(st, &err, st == VC_OK && c->json ? vc_app_round_stroke_render_json(r) : NULL);
    free(r);
    return rc;
}

static int parse_currents(const char *spec, double *a, double *b, int *n)
{
    char buf[200];
    snprintf(buf, sizeof buf, "%s", spec);
    char *c1 = strchr(buf, ':'), *c2 = c1 ? strchr(c1 + 1, ':') : NULL, *end;
    vc_error err;
    if (!c1 || !c2)
        return -1;
    *c1 = *c2 = '\0';
    long k = strtol(c2 + 1, &end, 10);
    if (vc_units_parse(buf, VC_DIM_CURRENT, a, &err) != VC_OK ||
        vc_units_parse(c1 + 1, VC_DIM_CURRENT, b, &err) != VC_OK || *end || k < 2 || k > 200 ||
        !(*b > *a))
        return -1;
    *n = (int)k;
    return 0;
}

/* --current-sweep A:B:N: F(i), F/i and Le(i) at one position (both kinds). */
static int do_current(const char *design, const vc_cli_common *c, const fem_opts *o)
{
    double a, b;
    int k;
    vc_error err;
    vc_error_clear(&err);
    if (o->fem.vtk || o->fem.plot)
        return vc_cli_usage("--vtk and --plot write one solve's field: not with --current-sweep");
    if (parse_currents(o->isweep, &a, &b, &k) != 0)
        return vc_cli_usage("--current-sweep: '%s' is not FROM:TO:STEPS (currents, FROM < TO, "
                            "2..200 steps)", o->isweep);
    vc_design_file *df = NULL;
    int rc = vc_cli_load_design(design, c, &df);
    if (rc)
        return rc;
    vc_device_current_result *r = malloc(sizeof *r); /* either kind (device.h) */
    vc_status st = !r ? vc_error_set(&err, VC_ERR_NOMEM, NULL, 0, "out of memory")
                   : vc_device_current_sweep(&df->d, o->fem.position_m, a, b, k, o->csv, r, &err);
    vc_design_free(&df);
    if (st == VC_OK)
        vc_app_round_current_render_text(vc_cli_text(c), design, r);
    rc = vc_cli_done(st, &err, st == VC_OK && c->json ? vc_app_round_current_render_json(r) : NULL);
    free(r);
    return rc;
}

/* --stroke travel[:N]: N steps (11 without) over the profiles' travel, read once the
 * design is loaded; 1 when spec is not of that form, -1 when N is bad. */
static int parse_travel(const char *spec, int *n)
{
    if (strncmp(spec, "travel", 6) != 0 || (spec[6] && spec[6] != ':'))
        return 1;
    *n = 11;
    if (!spec[6])
        return 0;
    char *end;
    long k = strtol(spec + 7, &end, 10);
    if (*end || end == spec + 7 || k < 2 || k > 200)
        return -1;
    *n = (int)k;
    return 0;
}

static int do_stroke(const char *design, const vc_cli_common *c, const fem_opts *o)
{
    vc_app_stroke_opts so = {o->fem, 0, 0, 0, o->csv, o->fem.plot, 0, 0, 0};
    so.fem.plot = NULL;
    so.zero_current = o->have_current && !o->fem.current_design && o->fem.current_A == 0;
    so.jobs = o->jobs;
    so.remesh = o->remesh;
    int travel = parse_travel(o->stroke, &so.steps);
    if (travel < 0 || (travel && parse_stroke(o->stroke, &so.x_from_m, &so.x_to_m, &so.steps) != 0))
        return vc_cli_usage("--stroke: '%s' is not FROM:TO:STEPS (lengths from rest, FROM < TO, "
                            "2..200 steps) nor travel[:STEPS]", o->stroke);
    if (o->fem.vtk)
        return vc_cli_usage("--vtk writes one solve's field: not with --stroke");
    if (o->fem.symmetry == (int)VC_SYM_QUARTER)
        return vc_cli_usage("--stroke moves the coil: it needs --symmetry half or full");
    vc_design_file *df = NULL;
    int rc = travel == 0 ? vc_cli_load_design(design, c, &df) : load_fem_design(design, c, &df);
    if (rc)
        return rc;
    if (travel == 0) { /* the profiles' own travel, from rest, and the offset from it */
        vc_error et;
        vc_error_clear(&et);
        vc_status ts = vc_device_travel(&df->d, &so.x_from_m, &so.x_to_m, &et);
        if (ts == VC_OK)
            df->d.coil.rest_offset_m = vc_device_rest_offset_of(&df->d, so.x_from_m, so.x_to_m);
        if (ts == VC_OK && !(so.x_to_m > so.x_from_m))
            ts = vc_error_set(&et, VC_ERR_INPUT, NULL, 0, "--stroke travel: optim.profiles do not move "
                              "the coil (%.4g..%.4g mm)", so.x_from_m * 1e3, so.x_to_m * 1e3);
        if (ts != VC_OK) {
            vc_design_free(&df);
            return vc_cli_fail_design(&et, design);
        }
    }
    vc_device_engines eng; /* the kind's FEM (device.h): the axisymmetric one's stroke */
    vc_error ek;
    vc_status es = vc_device_engines_of(df->d.actuator.kind, &eng, &ek);
    if (es != VC_OK || eng.fem == VC_DEVICE_FEM_AXISYMMETRIC) {
        rc = es != VC_OK ? vc_cli_fail_design(&ek, design) : round_stroke(design, c, &so, df);
        vc_design_free(&df);
        return rc;
    }
    vc_device_stroke_result *r = malloc(sizeof *r);
    vc_error err;
    vc_error_clear(&err);
    vc_status st = r ? vc_app_stroke(&df->d, &so, r, &err)
                     : vc_error_set(&err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    vc_design_free(&df);
    if (st == VC_OK)
        vc_app_stroke_render_text(vc_cli_text(c), design, r);
    rc = vc_cli_done(st, &err, st == VC_OK && c->json ? vc_app_stroke_render_json(r) : NULL);
    free(r);
    return rc;
}

/* --stroke with --current-sweep: Bl(x, i) and Le(x, i), one stroke per current, each
 * with its X_Bl, X_L and symmetry point (both kinds). */
static int stroke_map(const char *design, const vc_cli_common *c, const fem_opts *o)
{
    double a, b;
    int k;
    if (parse_currents(o->isweep, &a, &b, &k) != 0 || k > 20)
        return vc_cli_usage("--current-sweep: '%s' is not FROM:TO:STEPS (currents, FROM < TO, "
                            "2..20 steps with --stroke)", o->isweep);
    if (o->fem.vtk || o->fem.plot || o->csv)
        return vc_cli_usage("--stroke with --current-sweep prints the map: no --vtk, --plot, --csv");
    vc_app_stroke_opts so = {o->fem, 0, 0, 0, NULL, NULL, 0, 0, 0};
    so.jobs = o->jobs;
    if (parse_stroke(o->stroke, &so.x_from_m, &so.x_to_m, &so.steps) != 0)
        return vc_cli_usage("--stroke: '%s' is not FROM:TO:STEPS (lengths, FROM < TO, 2..200 steps)",
                            o->stroke);
    vc_design_file *df = NULL;
    int rc = load_fem_design(design, c, &df);
    if (rc)
        return rc;
    vc_device_engines eng; /* the kind's FEM (device.h) */
    vc_error ek;
    if (vc_device_engines_of(df->d.actuator.kind, &eng, &ek) != VC_OK) {
        vc_design_free(&df);
        return vc_cli_fail_design(&ek, design);
    }
    int round = eng.fem == VC_DEVICE_FEM_AXISYMMETRIC;
    vc_device_stroke_result *fr = malloc(sizeof *fr);
    vc_device_round_stroke_result *rr = malloc(sizeof *rr);
    vc_error err;
    vc_error_clear(&err);
    vc_status st = fr && rr ? VC_OK : vc_error_set(&err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    cJSON *j = cJSON_CreateObject(), *arr = cJSON_AddArrayToObject(j, "currents");
    for (int q = 0; q < k && st == VC_OK; q++) {
        so.fem.current_design = 0;
        so.fem.current_A = a + (b - a) * q / (k - 1);
        so.zero_current = so.fem.current_A == 0.0;
        st = round ? vc_app_round_stroke(&df->d, &so, rr, &err) : vc_app_stroke(&df->d, &so, fr, &err);
        if (st != VC_OK)
            break;
        FILE *t = vc_cli_text(c);
        if (round)
            vc_app_round_stroke_render_text(t, design, rr);
        else
            vc_app_stroke_render_text(t, design, fr);
        cJSON *p = round ? vc_app_round_stroke_render_json(rr) : vc_app_stroke_render_json(fr);
        vc_app_json_num(p, "current_A", so.fem.current_A);
        cJSON_AddItemToArray(arr, p);
    }
    vc_design_free(&df);
    free(fr);
    free(rr);
    if (st != VC_OK || !c->json)
        cJSON_Delete(j);
    return vc_cli_done(st, &err, st == VC_OK && c->json ? j : NULL);
}

int vc_cli_fem(int argc, char **argv)
{
    static const char *const own[] = {"--symmetry", "--current", "--position", "--vtk",
                                      "--plot", "--sweep", "--csv", "--stroke",
                                      "--current-sweep", "--jobs", NULL};
    static const char *const flags[] = {"--remesh", NULL};
    static const vc_cli_cmd cmd = {USAGE, own, flags, on_opt, 1, 1, NULL};
    vc_cli_common c;
    fem_opts o = {.sweep = NULL};
    vc_app_fem_opts_default(&o.fem);
    int rc = vc_cli_begin(argc, argv, &cmd, &o, &c, NULL);
    if (rc != VC_CLI_GO_ON)
        return rc;
    if (o.sweep && o.stroke)
        return vc_cli_usage("--sweep and --stroke: one at a time");
    const char *const out_names[] = {"--csv", "--vtk", "--plot"};
    const char *const outs[] = {o.csv, o.fem.vtk, o.fem.plot};
    if ((rc = vc_cli_distinct_outputs(out_names, outs, 3)) != 0)
        return rc;
    if (o.isweep && o.stroke)
        return stroke_map(c.pos[0], &c, &o);
    if (o.isweep)
        return do_current(c.pos[0], &c, &o);
    if (o.sweep)
        return do_sweep(c.pos[0], &c, &o);
    if (o.stroke)
        return do_stroke(c.pos[0], &c, &o);
    if (o.csv)
        return vc_cli_usage("--csv writes the table of a --sweep or --stroke");
    if (o.jobs || o.remesh)
        return vc_cli_usage("--jobs is for --stroke and --sweep, --remesh for --stroke");
    vc_design_file *df = NULL;
    rc = load_fem_design(c.pos[0], &c, &df);
    if (rc)
        return rc;
    vc_error err;
    vc_error_clear(&err);
    o.fem.log = vc_cli_log;
    vc_device_engines eng; /* the kind's FEM (device.h) */
    if (vc_device_engines_of(df->d.actuator.kind, &eng, &err) != VC_OK) {
        vc_design_free(&df);
        return vc_cli_fail_design(&err, c.pos[0]);
    }
    if (eng.fem == VC_DEVICE_FEM_AXISYMMETRIC) {
        vc_app_round_result rr;
        vc_status rst = vc_app_round_fem(&df->d, &o.fem, &rr, &err);
        vc_design_free(&df);
        if (rst != VC_OK)
            return vc_cli_fail(&err);
        vc_app_round_fem_render_text(vc_cli_text(&c), c.pos[0], &rr);
        return c.json ? vc_cli_print_json(vc_app_round_fem_render_json(&rr)) : VC_EXIT_OK;
    }
    vc_app_fem_result r;
    vc_status st = vc_app_fem(&df->d, &o.fem, &r, &err);
    vc_design_free(&df);
    if (st != VC_OK)
        return vc_cli_fail(&err);
    vc_app_fem_render_text(vc_cli_text(&c), c.pos[0], &r);
    return c.json ? vc_cli_print_json(vc_app_fem_render_json(&r)) : VC_EXIT_OK;
}
