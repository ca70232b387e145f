/* app_run_flat.c - the flat circuit's and the planar FEM's parts of `vcoil run`
 * (app_run.h vc_app_run_part; the one stage table is app_run.c's): the presizing stage
 * sizes with Ipopt and NLopt and the FEM in the loop (paper 2.5.1) and writes
 * DIR/design.sized.ini; the FEM stage verifies the design by the planar FEM (paper
 * 2.5.2) and Kf over the stroke (paper Fig. 16), and builds the device the later stages
 * share; and their results.json keys (their report sections are app_report.c's). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "app/app.h"

#define TEXT(o, ...) ((o)->text ? fprintf((o)->text, __VA_ARGS__) : 0)

/* The sizing reads the profiles just written (as optim.profiles would name them). */
static vc_status st_size(const vc_design_file *df, const vc_app_run_opts *o, vc_app_run_result *r,
                         vc_error *err)
{
    char map[1200], hist[1200];
    snprintf(map, sizeof map, "%s/size_map.png", o->out);
    snprintf(hist, sizeof hist, "%s/size_history.png", o->out);
    vc_app_size_opts so = {.n_profiles = r->n_profiles, .optimizer = 2, .plot = map, .history = hist};
    for (int k = 0; k < r->n_profiles; k++)
        so.profiles[k] = r->prof[k].src;
    if (!o->as_is) { /* issue 11: verify what was sized, with the FEM in the loop */
        so.field_set = 1;
        so.field = VC_FIELD_FEM;
        snprintf(r->sized_path, sizeof r->sized_path, "%s/design.sized.ini", o->out);
        so.write = r->sized_path;
        so.log = o->log;
        so.log_user = o->log_user;
    }
    if (!(r->size = malloc(sizeof *r->size)))
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    vc_status st = vc_app_size(df, &so, r->size, err);
    if ((st == VC_OK || r->size->n_runs > 0) && o->text)
        vc_app_size_render_text(o->text, o->text, r->size);
    if (st == VC_OK && r->size->infeasible)
        st = vc_error_set(err, VC_ERR_CHECK, o->design, 0, "the limits cannot all be met: %s",
                          r->size->why);
    if (st != VC_OK || o->as_is)
        return st;
    /* the later stages read the file back, as any other tool would */
    st = vc_design_load_data(r->sized_path, NULL, 0, df->d.files.data, &r->sized, err);
    /* coil.rest_offset = auto reads optim.profiles, which name files from the input's
     * folder (or the working directory for --set), not from DIR: the input's offset */
    if (st == VC_OK && isnan(r->sized->d.coil.rest_offset_m))
        st = vc_device_rest_offset(&df->d, &r->sized->d.coil.rest_offset_m, err);
    if (st == VC_OK)
        TEXT(o, "  the FEM, stroke, transient and firmware stages run on %s\n", r->sized_path);
    return st;
}

/* The transient check and the firmware header use the FEM's Kf where the design leaves
 * plant.kf / control.kf at auto: the FEM sees the iron's saturation and the fringing
 * that the circuit formula ignores (paper 2.5.2 verifies the presizing the same way); the
 * plant also gets its L (the 2-D incremental L plus the end turns; docs/fem.md compares
 * it with paper Table 2's 10.6 mH). */
static void use_fem_kf(const vc_design *d, const vc_app_run_opts *o, vc_app_run_result *r)
{
    r->dt = *d;
    /* design.sized.ini lives in DIR: its plant.kfx, written as the user wrote it, is
     * the table the input design named, found from the input's folder */
    if (strcmp(d->plant.kfx, r->input.plant.kfx) == 0)
        memcpy(r->dt.files.kfx, r->input.files.kfx, sizeof r->dt.files.kfx);
    double kf_fem = vc_fem_kf_along_key(&r->fem.out); /* with the end effect along the key */
    if (!(isfinite(kf_fem) && kf_fem > 0))
        return;
    r->have_kf_fem = 1;
    if (d->plant.kf_N_per_A == 0)
        r->dt.plant.kf_N_per_A = kf_fem;
    if (d->control.kf_N_per_A == 0)
        r->dt.control.kf_N_per_A = kf_fem;
    TEXT(o, "  transient and firmware use the FEM's Kf %.4g N/A where the design says auto\n", kf_fem);
    /* L di/dt: the FEM's incremental dpsi/di with the end turns (docs/fem.md,
     * "Inductance") where plant.l / control.l are auto, for the plant and the controller
     * alike: the device's (device.h), as `vcoil transient` and `vcoil firmware` have it */
    double l_fem = r->fem.out.L_incremental_total_H;
    if (isfinite(l_fem) && l_fem > 0) {
        if (d->plant.l_H == 0)
            r->dt.plant.l_H = l_fem;
        if (d->control.l_H == 0)
            r->dt.control.l_H = l_fem;
        TEXT(o, "  the plant's and the controller's L is the FEM's incremental L with the end "
                "turns, %.4g mH\n", l_fem * 1e3);
    }
    vc_app_run_kf_source(d, r);
}

static vc_status st_fem(const vc_design_file *df, const vc_app_run_opts *o, vc_app_run_result *r,
                        vc_error *err)
{
    char plot[1200], vtk[1200], splot[1200];
    snprintf(plot, sizeof plot, "%s/fem_field.png", o->out);
    snprintf(vtk, sizeof vtk, "%s/fem.vtu", o->out);
    vc_app_fem_opts fo;
    vc_app_fem_opts_default(&fo);
    fo.current_design = 1;
    fo.plot = plot;
    fo.vtk = vtk;
    fo.log = o->log;
    fo.log_user = o->log_user;
    fo.keep_act = 1;
    vc_status st = vc_app_fem(&df->d, &fo, &r->fem, err);
    if (st != VC_OK)
        return st;
    if (o->text)
        vc_app_fem_render_text(o->text, vc_app_run_ran_on(df, o), &r->fem);
    use_fem_kf(&df->d, o, r);
    /* the device the later stages share: its FEM is this stage's solve (the same inputs,
     * taken over rather than solved again) */
    vc_device_opts dop;
    vc_device_opts_default(&dop);
    dop.design_path = df->path[0] ? df->path : NULL;
    dop.fem_out = &r->fem.out;
    dop.fem_act = &r->fem.act;
    st = vc_device_new(&df->d, &dop, &r->dev, err);
    vc_fem_actuator_free(&r->fem.act); /* NULL when the device took it */
    if (st != VC_OK)
        return st;
    /* Kf over the stroke (paper Fig. 16): where Kf is the FEM's, the plant gets the
     * whole Kf(x) and the firmware compensates it */
    snprintf(r->kfx_csv, sizeof r->kfx_csv, "%s/fem_stroke.csv", o->out);
    snprintf(splot, sizeof splot, "%s/fem_stroke.png", o->out);
    vc_app_stroke_opts so = {.x_from_m = -8e-3, .x_to_m = 8e-3, .steps = 17, .csv = r->kfx_csv, .plot = splot};
    vc_app_fem_opts_default(&so.fem);
    if (!(r->stroke = malloc(sizeof *r->stroke)))
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    if ((st = vc_app_stroke(&df->d, &so, r->stroke, err)) != VC_OK)
        return st;
    if (o->text)
        vc_app_stroke_render_text(o->text, vc_app_run_ran_on(df, o), r->stroke);
    /* a measured plant.kfx outranks the FEM's table: transient and firmware read it
     * from the design themselves, for the plant and the controller alike */
    r->plant_kfx = df->d.plant.kf_N_per_A == 0 && !df->d.plant.kfx[0];
    r->ctl_kfx = df->d.control.kf_N_per_A == 0 && !df->d.plant.kfx[0];
    /* Kf along the key (the end effect, docs/fem.md) where it is modelled: the plant's */
    st = vc_app_run_set_kfx(r, r->stroke->n, r->stroke->x_m,
                            isfinite(r->stroke->Kf_end_N_per_A[0]) ? r->stroke->Kf_end_N_per_A
                                                                   : r->stroke->Kf_N_per_A,
                            err);
    r->have_fem = st == VC_OK;
    return st;
}

/* The flat parts' results.json keys: the sizing's document; the FEM's and the stroke's. */
static void size_json(cJSON *root, const vc_app_run_opts *o, const vc_app_run_result *r)
{
    if (r->size)
        cJSON_AddItemToObject(root, "size", vc_app_size_render_json(o->design, r->size));
}

static void fem_json(cJSON *root, const vc_app_run_opts *o, const vc_app_run_result *r)
{
    (void)o;
    if (!r->have_fem)
        return;
    cJSON_AddItemToObject(root, "fem", vc_app_fem_render_json(&r->fem));
    cJSON_AddItemToObject(root, "fem_stroke", vc_app_stroke_render_json(r->stroke));
}

const vc_app_run_part vc_app_run_flat_presizing = {
    .title = "presizing (Ipopt and NLopt)",
    .details = "the presizing",
    .run = st_size,
    .report = vc_app_run_report_size,
    .json = size_json,
};

const vc_app_run_part vc_app_run_planar_fem = {
    .title = "FEM verification at the design (magnets and coil current)",
    .details = "the FEM",
    .run = st_fem,
    .report = vc_app_run_report_fem,
    .verdict = vc_app_run_verdict_stroke,
    .json = fem_json,
};
