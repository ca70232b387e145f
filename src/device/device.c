/* device.c - the device of a design (device.h): the kind's ops, the plant the stages
 * share with each value's provenance, and the one table of what a kind supports
 * (docs/architecture.md, "Device layer"). */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "core/consts.h"
#include "core/fileio.h"
#include "device/device_int.h"
#include "fit/fit.h"
#include "profiles/action.h"

const char *vc_device_source_str(vc_device_source s)
{
    static const char *const N[] = {[VC_DEVICE_ANALYTIC] = "analytic", [VC_DEVICE_FEM] = "fem",
                                    [VC_DEVICE_MEASURED] = "measured", [VC_DEVICE_GIVEN] = "design"};
    return (int)s >= 0 && (int)s < (int)(sizeof N / sizeof N[0]) ? N[s] : "?";
}

void vc_device_opts_default(vc_device_opts *o)
{
    memset(o, 0, sizeof *o);
    o->fem = 1;
}

void vc_device_value_set(vc_device_value *v, double value, vc_device_source s, const char *fmt, ...)
{
    v->value = value;
    v->source = s;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(v->note, sizeof v->note, fmt, ap);
    va_end(ap);
}

/* The kinds, indexed by actuator.kind (core/choices.h VC_ACTUATOR_KIND_LIST). */
static const vc_device_ops *ops_of(int kind)
{
    switch (kind) {
    case VC_KIND_FLAT: return &vc_device_flat_ops;
    case VC_KIND_ROUND: return &vc_device_round_ops;
    default: return NULL;
    }
}

/* ---- the refusal table ---- */

/* What a kind does not run, and why: one row per (kind, command). A command not listed
 * runs for every kind. */
static const struct {
    int kind;
    const char *command, *why;
} UNSUPPORTED[] = {
    {VC_KIND_ROUND, "haptic",
     "the haptic loop's key, action and sensors are modelled for the flat actuator only "
     "(docs/round.md, \"Not done yet\")"},
    {VC_KIND_ROUND, "size --sweep",
     "the sweep re-sizes the flat problem (paper 2.5.1) point by point"},
    {VC_KIND_ROUND, "size --pareto", "the Pareto front re-solves the flat problem"},
    {VC_KIND_ROUND, "size --plot", "the E_j(h_b, l_b) map is the flat problem's"},
    {VC_KIND_ROUND, "size --history", "the optimiser history plot is the flat problem's"},
    {VC_KIND_ROUND, "transient --l-analytic", "the round kind has no analytic inductance"},
    {VC_KIND_ROUND, "mesh",
     "mesh writes the flat cross-section; a round design's (r, z) mesh is built by fem, not "
     "written"},
    {VC_KIND_ROUND, "fem --sweep",
     "--sweep solves the flat model at each value (use --stroke or --current-sweep)"},
};

/* The features a stage may ask for by name: each an engine of the kind's ops
 * (vc_device_engines), the table above's word for a kind without it. */
static const struct {
    const char *feature;
    int fem, circuit; /* the engine it needs (-1: any) */
    const char *why;
} FEATURES[] = {
    {"analytic model", -1, VC_DEVICE_CIRCUIT_FLAT,
     "the circuit model is the flat actuator's; the round FEM gives Bl, Le and the force"},
    {"flat presizing", -1, VC_DEVICE_CIRCUIT_FLAT,
     "the presizing problem (paper 2.5.1) is the flat actuator's"},
    {"planar FEM", VC_DEVICE_FEM_PLANAR, -1, "the planar cross-section is the flat actuator's"},
    {"round presizing", -1, VC_DEVICE_CIRCUIT_DISC,
     "the winding and the disc circuit are the round actuator's"},
    {"axisymmetric FEM", VC_DEVICE_FEM_AXISYMMETRIC, -1,
     "the axisymmetric model is the round actuator's"},
};

vc_status vc_device_supports(int kind, const char *command, vc_error *err)
{
    const vc_device_ops *ops = ops_of(kind);
    if (!ops)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "actuator.kind: %d is no kind vcoil models",
                            kind);
    for (size_t k = 0; k < sizeof UNSUPPORTED / sizeof UNSUPPORTED[0]; k++)
        if (UNSUPPORTED[k].kind == kind && strcmp(UNSUPPORTED[k].command, command) == 0)
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                                "actuator.kind = %s: %s is not supported: %s", ops->name, command,
                                UNSUPPORTED[k].why);
    const vc_device_engines *e = &ops->engines;
    for (size_t k = 0; k < sizeof FEATURES / sizeof FEATURES[0]; k++)
        if (strcmp(FEATURES[k].feature, command) == 0 &&
            ((FEATURES[k].fem >= 0 && FEATURES[k].fem != (int)e->fem) ||
             (FEATURES[k].circuit >= 0 && FEATURES[k].circuit != (int)e->circuit)))
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                                "actuator.kind = %s: %s is not supported: %s", ops->name, command,
                                FEATURES[k].why);
    return VC_OK;
}

vc_status vc_device_engines_of(int kind, vc_device_engines *out, vc_error *err)
{
    const vc_device_ops *ops = ops_of(kind);
    if (!ops)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "actuator.kind: %d is no kind vcoil models",
                            kind);
    *out = ops->engines;
    return VC_OK;
}

/* ---- the plant ---- */

/* A [plant] or [control] value given in the design: measured when its comment in the
 * design file names a `vcoil fit` record (fit --update writes "vcoil fit KIND CSV DATE:
 * ..."), else given. */
static void given(vc_device_value *v, double value, const char *key, const char *text)
{
    char val[200], note[300];
    if (text && vc_fit_ini_lookup(text, key, val, sizeof val, note, sizeof note) &&
        strncmp(note, "vcoil fit ", 10) == 0) {
        vc_device_value_set(v, value, VC_DEVICE_MEASURED, "%s: %s", key, note);
        return;
    }
    vc_device_value_set(v, value, VC_DEVICE_GIVEN, "%s in the design", key);
}

/* plant = model with [plant], control = model with [control] (their schema: auto = the
 * model's); plant.r is at 20 degC. */
static void apply_keys(vc_device *dev, const char *text)
{
    const vc_design *d = &dev->d;
    dev->plant = dev->model;
    if (d->plant.kf_N_per_A > 0)
        given(&dev->plant.kf_N_per_A, d->plant.kf_N_per_A, "plant.kf", text);
    if (d->plant.l_H > 0)
        given(&dev->plant.l_H, d->plant.l_H, "plant.l", text);
    if (d->plant.mass_kg > 0)
        given(&dev->plant.mass_kg, d->plant.mass_kg, "plant.mass", text);
    if (d->plant.r_ohm > 0) {
        given(&dev->plant.r_ohm, d->plant.r_ohm, "plant.r", text);
        dev->plant.t_ref_K = VC_T20_K;
    }
    char val[200], note[300];
    dev->kfx_measured = d->plant.kfx[0] && text &&
                        vc_fit_ini_lookup(text, "plant.kfx", val, sizeof val, note, sizeof note) &&
                        strncmp(note, "vcoil fit ", 10) == 0;
    dev->control = dev->model;
    if (d->control.kf_N_per_A > 0)
        given(&dev->control.kf_N_per_A, d->control.kf_N_per_A, "control.kf", text);
    if (d->control.l_H > 0)
        given(&dev->control.l_H, d->control.l_H, "control.l", text);
    if (d->control.r_ohm > 0) /* control.r is the controller's R at the coil's temperature */
        given(&dev->control.r_ohm, d->control.r_ohm, "control.r", text);
}

vc_status vc_device_new(const vc_design *d, const vc_device_opts *o, vc_device **out,
                        vc_error *err)
{
    *out = NULL;
    const vc_device_ops *ops = ops_of(d->actuator.kind);
    if (!ops)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "actuator.kind: %d is no kind vcoil models",
                            d->actuator.kind);
    vc_device *dev = calloc(1, sizeof *dev);
    if (!dev)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    dev->ops = ops;
    dev->d = *d;
    if (o)
        dev->o = *o;
    else
        vc_device_opts_default(&dev->o);
    dev->kf_analytic = dev->l_analytic = NAN;
    vc_status st = ops->build(dev, err);
    dev->o.fem_out = NULL; /* the caller's solve: taken over or not needed, not kept */
    dev->o.fem_act = NULL;
    dev->o.fem_round_out = NULL;
    char *text = NULL;
    if (st == VC_OK && dev->o.design_path && dev->o.design_path[0])
        st = vc_file_read_all(dev->o.design_path, &text, NULL, err);
    if (st == VC_OK) {
        apply_keys(dev, text);
        dev->o.design_path = NULL; /* not kept: the caller's string */
    }
    free(text);
    if (st != VC_OK) {
        vc_device_free(&dev);
        return st;
    }
    *out = dev;
    return VC_OK;
}

void vc_device_free(vc_device **dev)
{
    if (!dev || !*dev)
        return;
    if ((*dev)->ops && (*dev)->ops->release)
        (*dev)->ops->release(*dev);
    free(*dev);
    *dev = NULL;
}

const char *vc_device_kind(const vc_device *dev) { return dev->ops->name; }
const char *vc_device_kind_name(int kind)
{
    const vc_device_ops *ops = ops_of(kind);
    return ops ? ops->name : NULL;
}
const vc_design *vc_device_design(const vc_device *dev) { return &dev->d; }
const vc_device_plant *vc_device_model(const vc_device *dev) { return &dev->model; }
const vc_device_plant *vc_device_plant_of(const vc_device *dev) { return &dev->plant; }
const vc_device_plant *vc_device_control(const vc_device *dev) { return &dev->control; }

int vc_device_measured(const vc_device *dev, char (*keys)[16], int max)
{
    const struct {
        const char *key;
        const vc_device_value *v;
    } K[] = {{"plant.kf", &dev->plant.kf_N_per_A}, {"plant.r", &dev->plant.r_ohm},
             {"plant.l", &dev->plant.l_H},         {"plant.mass", &dev->plant.mass_kg},
             {"control.kf", &dev->control.kf_N_per_A}, {"control.r", &dev->control.r_ohm},
             {"control.l", &dev->control.l_H}};
    int n = 0;
    for (size_t k = 0; k < sizeof K / sizeof K[0]; k++)
        if (K[k].v->source == VC_DEVICE_MEASURED && n < max)
            snprintf(keys[n++], sizeof keys[0], "%s", K[k].key);
    if (dev->kfx_measured && n < max)
        snprintf(keys[n++], sizeof keys[0], "plant.kfx");
    return n;
}

void vc_device_analytic(const vc_device *dev, double *kf_N_per_A, double *l_H)
{
    if (kf_N_per_A)
        *kf_N_per_A = dev->kf_analytic;
    if (l_H)
        *l_H = dev->l_analytic;
}

vc_status vc_device_solve(vc_device *dev, double x_m, int use_design_current, double i_A,
                          vc_device_point *out, vc_error *err)
{
    memset(out, 0, sizeof *out);
    return dev->ops->solve(dev, x_m, use_design_current, i_A, out, err);
}

vc_status vc_device_solve_coupled(vc_device *dev, double x_m, double i_A, vc_device_coupled *out,
                                  vc_error *err)
{
    memset(out, 0, sizeof *out);
    return dev->ops->coupled(dev, x_m, i_A, out, err);
}

vc_status vc_device_magnet_reverse(vc_device *dev, double i_A, vc_device_magnets *out,
                                   vc_error *err)
{
    vc_device_coupled c;
    vc_status st = vc_device_solve_coupled(dev, 0.0, i_A, &c, err);
    *out = c.magnets;
    return st;
}

vc_status vc_device_reluctance(vc_device *dev, double x_m, double i_A, double dx_m, double *F_N,
                               vc_error *err)
{
    vc_device_point a, b;
    if (!(dx_m > 0))
        return vc_error_set(err, VC_ERR_USAGE, NULL, 0, "reluctance: dx must be > 0 (%g m)", dx_m);
    vc_status st = vc_device_solve(dev, x_m - dx_m, 0, i_A, &a, err);
    if (st == VC_OK)
        st = vc_device_solve(dev, x_m + dx_m, 0, i_A, &b, err);
    if (st == VC_OK)
        *F_N = 0.5 * i_A * i_A * (b.l_H - a.l_H) / (2 * dx_m);
    return st;
}

/* ---- profiles (for the layout's stroke) ---- */

vc_status vc_device_get_profile(const char *spec, const char *action, vc_profile **out,
                                vc_error *err)
{
    struct stat st;
    *out = NULL;
    if (stat(spec, &st) == 0 || strchr(spec, '/') || strstr(spec, ".csv"))
        return vc_profile_load(spec, NULL, out, err);
    vc_profile_kind kind;
    vc_error e2;
    vc_error_clear(&e2);
    if (vc_profile_kind_parse(spec, &kind, &e2) != VC_OK)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "profile '%s' is neither a file nor a built-in kind (%s)", spec, e2.msg);
    vc_action_params p;
    vc_action_params_default(&p);
    if (action && stat(action, &st) == 0) {
        vc_status s = vc_action_load(action, &p, err);
        if (s != VC_OK)
            return s;
    }
    vc_gen_opts o;
    vc_gen_opts_default(&o);
    vc_action_result *r = NULL;
    vc_status s = vc_profile_generate(kind, &p, &o, &r, err);
    if (s != VC_OK)
        return s;
    *out = r->profile;
    r->profile = NULL; /* keep the profile, drop the rest */
    vc_action_result_free(&r);
    return VC_OK;
}
