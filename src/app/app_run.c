/* app_run.c - `vcoil run`: the whole pipeline as one table of app calls into a folder,
 * for every actuator kind: the effective design, the analytic model, the force
 * profiles, the presizing, the FEM at the design and over the stroke, the transient
 * check of every profile, the firmware header and the haptic loop; then results.json
 * (each stage's document) and report.html. Each stage reads the results of the ones
 * before it as structs. A stage names the feature of the device layer's table
 * (vc_device_supports) it needs, and a kind without it skips the stage with the table's
 * reason; the presizing and FEM stages, whose physics differs by engine, run the part
 * (app_run.h vc_app_run_part) of the kind's circuit and FEM engines (vc_device_engines):
 * the flat circuit's and the planar FEM's in app_run_flat.c, the disc circuit's and the
 * axisymmetric FEM's in app_run_round.c (docs/architecture.md, "Device layer"). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "app/app.h"
#include "haptic/haptic.h"
#include "core/fileio.h"

#define TEXT(o, ...) ((o)->text ? fprintf((o)->text, __VA_ARGS__) : 0)

typedef vc_status (*stage_fn)(const vc_design_file *df, const vc_app_run_opts *o,
                              vc_app_run_result *r, vc_error *err);

const char *vc_app_run_ran_on(const vc_design_file *df, const vc_app_run_opts *o)
{
    return df->path[0] ? df->path : o->design;
}

static vc_status st_model(const vc_design_file *df, const vc_app_run_opts *o, vc_app_run_result *r,
                          vc_error *err)
{
    vc_status st = vc_app_model(&df->d, NULL, &r->model, err);
    if (st != VC_OK) {
        snprintf(err->file, sizeof err->file, "%s", o->design);
        return st;
    }
    if (o->text)
        vc_app_model_render_text(o->text, o->design, &r->model);
    r->have_model = 1;
    return VC_OK;
}

/* A file name no earlier profile of this run has (two profiles called soft.csv in
 * different folders): name, else name_2, name_3, ... */
static void unique_name(char *name, size_t size, const vc_app_run_result *r, int k, int tran)
{
    char base[1280];
    snprintf(base, sizeof base, "%s", name);
    for (int n = 2; n < 100; n++) {
        int clash = 0;
        for (int j = 0; j < k && !clash; j++)
            clash = strcmp(tran ? r->prof[j].tran_name : r->prof[j].plot, name) == 0;
        if (!clash)
            return;
        if (tran)
            snprintf(name, size, "%.*s_%d", (int)size - 8, base, n);
        else {
            const char *dot = strrchr(base, '.');
            int stem = dot ? (int)(dot - base) : (int)strlen(base);
            snprintf(name, size, "%.*s_%d%s", stem, base, n, dot ? dot : "");
        }
    }
}

/* A built-in kind is generated into the folder (so the run is reproducible from its
 * own files); a CSV is checked where it is. */
static vc_status gen_profile(const vc_design *d, const vc_app_run_opts *o, vc_app_run_profile *p,
                             vc_error *err)
{
    vc_proftool_gen_opts go = {.out = p->src, .data_dir = d->files.data};
    char name[sizeof p->name];
    memcpy(name, p->name, sizeof name);
    snprintf(p->src, sizeof p->src, "%s/profile_%s.csv", o->out, name);
    vc_error e;
    vc_error_clear(&e);
    if (vc_profile_kind_parse(name, &go.kind, &e) != VC_OK)
        return vc_error_set(err, VC_ERR_USAGE, NULL, 0, "%s", e.msg);
    vc_gen_opts_default(&go.go);
    vc_proftool_gen_result g;
    vc_status st = vc_proftool_gen(&go, &g, err);
    if (st == VC_OK && o->text)
        vc_app_profile_gen_render_text(o->text, &g);
    vc_proftool_gen_free(&g);
    return st;
}

/* src: the entry as vc_design_profiles resolved it (a CSV against the design's folder). */
static vc_status run_profile(const vc_design *d, const vc_app_run_opts *o, const vc_app_run_result *r,
                             const char *src, vc_app_run_profile *p, vc_error *err)
{
    char tok[sizeof p->name];
    memcpy(tok, p->name, sizeof tok);
    snprintf(p->src, sizeof p->src, "%s", src);
    if (!strchr(tok, '/') && !strstr(tok, ".csv")) {
        vc_status st = gen_profile(d, o, p, err);
        if (st != VC_OK)
            return st;
    }
    if (!r->have_model) /* the E_j check needs the analytic model's R, Kf and mass */
        return VC_OK;
    const char *base = strrchr(tok, '/');
    snprintf(p->plot, sizeof p->plot, "%s/profile_%.200s.png", o->out, base ? base + 1 : tok);
    unique_name(p->plot, sizeof p->plot, r, (int)(p - r->prof), 0);
    /* E_j with the analytic model's R, Kf and coil mass, as `profile check --design` */
    vc_proftool_check_opts *co = &p->check_opts;
    vc_proftool_check_opts_default(co);
    co->files[0] = p->src;
    co->n = 1;
    co->R_ohm = r->model.a.R_ohm;
    co->Kf_N_per_A = r->model.a.Kf_N_per_A;
    co->m_coil_kg = r->model.a.mass_kg;
    co->have_ej = 1;
    co->ej_source = o->design;
    co->plot = p->plot;
    vc_status st = vc_proftool_check(co, &p->check, err);
    if (st == VC_OK && o->text)
        vc_app_profile_check_render_text(o->text, co, &p->check);
    return st;
}

static vc_status st_profiles(const vc_design_file *df, const vc_app_run_opts *o, vc_app_run_result *r,
                             vc_error *err)
{
    char list[VC_DESIGN_STR];
    snprintf(list, sizeof list, "%s", df->d.optim.profiles);
    char resolved[VC_SIZE_MAX_PROFILES][VC_PATH_MAX]; /* CSV entries against the design's folder */
    int n_res = vc_design_profiles(df, resolved, VC_SIZE_MAX_PROFILES, err);
    if (n_res < 0) {
        r->failed_stage = 0;
        return err->status;
    }
    for (char *save = NULL, *tok = strtok_r(list, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        while (*tok == ' ')
            tok++;
        if (r->n_profiles == VC_SIZE_MAX_PROFILES) {
            r->failed_stage = 0; /* a design error, not a stage's */
            return vc_error_set(err, VC_ERR_INPUT, o->design, 0, "optim.profiles: too many or too long names");
        }
        vc_app_run_profile *p = &r->prof[r->n_profiles++];
        snprintf(p->name, sizeof p->name, "%s", tok);
        vc_status st = run_profile(&df->d, o, r, r->n_profiles - 1 < n_res ? resolved[r->n_profiles - 1] : tok,
                                   p, err);
        if (st != VC_OK)
            return st;
    }
    return VC_OK;
}

vc_status vc_app_run_set_kfx(vc_app_run_result *r, int n, const double *x_m, const double *kf_N_per_A,
                             vc_error *err)
{
    if (n > VC_APP_RUN_KFX_MAX)
        return vc_error_set(err, VC_ERR_USAGE, NULL, 0, "the stroke table has %d points (at most %d)",
                            n, (int)VC_APP_RUN_KFX_MAX);
    r->kfx_n = n;
    r->kfx_x_m = x_m;
    r->kfx_N_per_A = kf_N_per_A;
    for (int j = 0; j < n; j++) {
        r->kfx_y_m[j] = -x_m[n - 1 - j] + 0.0; /* + 0.0: -0 reads 0 */
        r->kfx_y_N_per_A[j] = kf_N_per_A[n - 1 - j];
    }
    return VC_OK;
}

void vc_app_run_kf_source(const vc_design *d, vc_app_run_result *r)
{
    r->have_kf_fem = 1;
    snprintf(r->kf_source, sizeof r->kf_source, "%s, %s",
             d->plant.kf_N_per_A == 0 ? "plant: the FEM's Kf over the stroke (fem_stroke.csv)"
                                      : "plant: the design's plant.kf",
             d->control.kf_N_per_A == 0
                 ? "controller: the FEM's Kf at rest, compensating Kf(x) with the same table"
                 : "controller: the design's control.kf");
}

/* What to change for a failed transient check: the limit, the value, the remedy
 * (paper 2.6: N trades voltage against current; R/Kf^2 sets the heat). */
static void advise(const char *profile, const vc_tran_result *t, const vc_tran_limits *lim, char *buf,
                   size_t size)
{
    for (int k = 0; k < t->n_failed; k++) {
        const char *n = t->failed[k];
        char line[400];
        if (strcmp(n, "voltage_peak") == 0)
            snprintf(line, sizeof line, "%s: voltage_peak %.4g V > %.4g V (limits.voltage_peak_max, else drive.supply_voltage): fewer turns of a thicker "
                     "wire, or a higher drive.supply_voltage", profile, t->V_peak_V, lim->voltage_peak_V);
        else if (strcmp(n, "current_peak") == 0)
            snprintf(line, sizeof line, "%s: current_peak %.4g A > %.4g A (limits.current_peak_max, else drive.current_max): more turns of a thinner "
                     "wire (coil.turns, coil.wire_diameter), or a larger drive.current_max", profile,
                     t->i_peak_A, lim->current_peak_A);
        else if (strcmp(n, "j_peak") == 0 || strcmp(n, "j_rms") == 0)
            snprintf(line, sizeof line, "%s: %s %.3g A/mm2 > limits.%s_max %.3g A/mm2: a larger bundle (coil.height, "
                     "coil.thickness) or a higher limit", profile, n,
                     (n[2] == 'p' ? t->j_peak_A_per_m2 : t->j_rms_A_per_m2) * 1e-6, n,
                     (n[2] == 'p' ? lim->j_peak_A_per_m2 : lim->j_rms_A_per_m2) * 1e-6);
        else if (strcmp(n, "temperature_rise") == 0)
            snprintf(line, sizeof line, "%s: temperature_rise %.3g K > limits.temperature_rise_max %.3g K: a lower R/Kf^2 (more "
                     "copper or magnet) or a lower thermal.r_th", profile, t->T_rise_K,
                     lim->temperature_rise_K);
        else if (strcmp(n, "force_rms_error") == 0 || strcmp(n, "force_peak_error") == 0)
            snprintf(line, sizeof line, "%s: %s %.3g N > limits.%s_max %.3g N: more voltage headroom (fewer turns) or "
                     "a faster control.update_rate", profile, n,
                     n[6] == 'r' ? t->force_rms_error_N : t->force_peak_error_N, n,
                     n[6] == 'r' ? lim->force_rms_error_N : lim->force_peak_error_N);
        else
            snprintf(line, sizeof line, "%s: %s %.3g s > %.3g s: a shorter control.delay", profile, n,
                     t->latency_s, lim->latency_s);
        size_t len = strlen(buf);
        if (len + strlen(line) + 2 < size)
            snprintf(buf + len, size - len, "%s%s", len ? "; " : "", line);
    }
}

/* The plant's L_inc(x, i) for every profile's run (vc_ctl_lxi_for_profiles): one table over
 * the profiles' travel together, built on the shared device (docs/transient.md). */
static vc_status run_lxi(const vc_design_file *df, vc_app_run_result *r, vc_error *err)
{
    vc_profile *prof[VC_APP_SIZE_MAX_PROFILES] = {NULL};
    vc_status st = VC_OK;
    for (int k = 0; st == VC_OK && k < r->n_profiles; k++)
        st = vc_device_get_profile(r->prof[k].src, df->d.files.action, &prof[k], err);
    if (st == VC_OK) {
        vc_ctl_profiles_travel((const vc_profile *const *)prof, r->n_profiles, &r->travel_m[0],
                               &r->travel_m[1]);
        st = vc_ctl_lxi_for_profiles(r->dev, (const vc_profile *const *)prof, r->n_profiles, &r->lxi,
                                  err);
    }
    for (int k = 0; k < r->n_profiles; k++)
        vc_profile_free(&prof[k]);
    return st;
}

/* A failed check is a result, not a stop. */
static vc_status st_transient(const vc_design_file *df, const vc_app_run_opts *o, vc_app_run_result *r,
                              vc_error *err)
{
    /* a FEM stage that left the Kf's source unsaid: the device's plant says it */
    if (!r->have_kf_fem && r->dev && vc_device_plant_of(r->dev)->kf_N_per_A.source == VC_DEVICE_FEM)
        vc_app_run_kf_source(&df->d, r);
    vc_status sl = r->dev ? run_lxi(df, r, err) : VC_OK;
    if (sl != VC_OK)
        return sl;
    for (int k = 0; k < r->n_profiles; k++) {
        vc_app_run_profile *p = &r->prof[k];
        const char *base = strrchr(p->src, '/');
        snprintf(p->tran_name, sizeof p->tran_name, "%.*s", (int)sizeof p->tran_name - 1,
                 base ? base + 1 : p->src); /* the precision bounds it for -Wformat-truncation */
        char *dot = strstr(p->tran_name, ".csv");
        if (dot)
            *dot = '\0';
        if (strncmp(p->tran_name, "profile_", 8) == 0)
            memmove(p->tran_name, p->tran_name + 8, strlen(p->tran_name + 8) + 1);
        unique_name(p->tran_name, sizeof p->tran_name, r, k, 1);
        char name[sizeof p->tran_name]; /* a copy: GCC's -Wrestrict cannot tell the members apart */
        memcpy(name, p->tran_name, sizeof name);
        snprintf(p->tran_prefix, sizeof p->tran_prefix, "%s/transient_%s", o->out, name);
        vc_profile *prof = NULL;
        vc_status st = vc_device_get_profile(p->src, df->d.files.action, &prof, err);
        vc_app_transient_opts *to = &p->tran_opts;
        memset(to, 0, sizeof *to);
        vc_ctl_opts_default(&to->co);
        to->profile = prof;
        to->profile_name = p->src;
        to->timing = 1;
        to->plot = p->tran_prefix;
        if (r->plant_kfx) { /* the stroke's own table, the same numbers fem_stroke.csv holds */
            to->kfx_n = r->kfx_n;
            to->kfx_y = r->kfx_y_m;
            to->kfx_k = r->kfx_y_N_per_A;
            to->kfx_comp = r->ctl_kfx;
        }
        to->device = r->dev;
        to->lxi = r->lxi.ny > 0 ? &r->lxi : NULL;
        if (st == VC_OK)
            st = vc_app_transient(&r->dt, vc_app_run_ran_on(df, o), to, &p->tran, err);
        if (st == VC_OK && !to->lxi && r->dev) { /* why no table ran (flat, plant.l given) */
            snprintf(p->tran.l_table_skip, sizeof p->tran.l_table_skip, "%s", r->lxi.note);
            snprintf(p->tran.kf_table_skip, sizeof p->tran.kf_table_skip, "%s", r->lxi.kf_note);
        }
        p->have_tran = st == VC_OK;
        if (st != VC_OK && err->file[0] == '\0')
            snprintf(err->file, sizeof err->file, "%.255s", vc_app_run_ran_on(df, o));
        if (st == VC_OK && o->text)
            vc_app_transient_render_text(o->text, vc_app_run_ran_on(df, o), to, &p->tran);
        vc_profile_free(&prof);
        to->profile = NULL;
        if (st != VC_OK)
            return st;
        if (!p->tran.r->pass) {
            r->checks_failed = 1;
            advise(p->tran_name, p->tran.r, &p->tran.lim, r->advice, sizeof r->advice);
        }
    }
    return VC_OK;
}

static vc_status st_firmware(const vc_design_file *df, const vc_app_run_opts *o, vc_app_run_result *r,
                             vc_error *err)
{
    (void)df;
    snprintf(r->fw_path, sizeof r->fw_path, "%s/actuator_params.h", o->out);
    vc_app_firmware_opts *fo = &r->fw_opts;
    vc_ctl_opts_default(&fo->co);
    fo->out = r->fw_path;
    fo->kfx_source = r->kfx_csv;
    if (r->ctl_kfx) {
        fo->co.kfx_n = r->kfx_n;
        fo->co.kfx_y_m = r->kfx_y_m;
        fo->co.kfx_N_per_A = r->kfx_y_N_per_A;
    }
    fo->device = r->dev;
    vc_status st = vc_app_firmware(&r->dt, vc_app_run_ran_on(df, o), fo, &r->fw, err);
    if (st != VC_OK && err->file[0] == '\0')
        snprintf(err->file, sizeof err->file, "%.255s", vc_app_run_ran_on(df, o));
    if (st == VC_OK && o->text)
        vc_app_firmware_render_text(o->text, vc_app_run_ran_on(df, o), fo, &r->fw);
    return st;
}

/* The haptic loop on the design the firmware got (app_haptic.c): a result, not a stop,
 * when it is active. */
static vc_status st_haptic(const vc_design_file *df, const vc_app_run_opts *o, vc_app_run_result *r,
                           vc_error *err)
{
    (void)df;
    if (!(r->haptic = calloc(1, sizeof *r->haptic)))
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    vc_status st = vc_app_run_haptic_stage(&r->dt, vc_app_run_ran_on(df, o), o->out, o->text, r->haptic, err);
    if (st != VC_OK && err->file[0] == '\0')
        snprintf(err->file, sizeof err->file, "%.255s", vc_app_run_ran_on(df, o));
    return st;
}

/* A stage of the table: the feature of the device layer's table (vc_device_supports) it
 * needs (NULL: every kind has it), its title and function; or, for the stages whose
 * physics differs by engine, which engine's part (vc_app_run_part) it runs. */
enum { PART_NONE, PART_PRESIZING, PART_FEM };
typedef struct {
    const char *feature, *title;
    stage_fn run;
    int part;
} stage_def;

static const stage_def STAGES[VC_APP_RUN_STAGES] = {
    {"analytic model", "analytic model", st_model, PART_NONE},
    {"force profiles", "force profiles", st_profiles, PART_NONE},
    {NULL, NULL, NULL, PART_PRESIZING},
    {NULL, NULL, NULL, PART_FEM},
    {"transient", "transient check (drive, coil circuit, firmware loop)", st_transient, PART_NONE},
    {"firmware", "firmware parameter header", st_firmware, PART_NONE},
    {"haptic", "haptic loop (dip at 0.01 m/s, finger press, passivity)", st_haptic, PART_NONE},
};

/* The engines' parts (app_run.h), by the engine's enum (device.h; every value has its
 * part): a kind on these engines adds nothing here; a new engine adds its part. */
static const vc_app_run_part *const PRESIZING_OF[] = {
    [VC_DEVICE_CIRCUIT_FLAT] = &vc_app_run_flat_presizing,
    [VC_DEVICE_CIRCUIT_DISC] = &vc_app_run_disc_presizing,
};
static const vc_app_run_part *const FEM_OF[] = {
    [VC_DEVICE_FEM_PLANAR] = &vc_app_run_planar_fem,
    [VC_DEVICE_FEM_AXISYMMETRIC] = &vc_app_run_axisymmetric_fem,
};

/* The parts the kind's engines run (r->presizing, r->fem_part). */
static vc_status engine_parts(const vc_design *d, vc_app_run_result *r, vc_error *err)
{
    vc_device_engines eng;
    vc_status st = vc_device_engines_of(d->actuator.kind, &eng, err);
    if (st != VC_OK)
        return st;
    r->presizing = PRESIZING_OF[eng.circuit];
    r->fem_part = FEM_OF[eng.fem];
    return VC_OK;
}

/* Stage k as the design's kind runs it: its title and function in *title and the
 * return value, or NULL with the table's refusal recorded in r->skipped (a result, not
 * a failure). */
static stage_fn stage_of(int k, const vc_design *d, const vc_app_run_opts *o,
                         vc_app_run_result *r, const char **title)
{
    const stage_def *s = &STAGES[k];
    if (s->part != PART_NONE) {
        const vc_app_run_part *p = s->part == PART_PRESIZING ? r->presizing : r->fem_part;
        *title = p->title;
        return p->run;
    }
    *title = s->title;
    vc_error e;
    vc_error_clear(&e);
    if (vc_device_supports(d->actuator.kind, s->feature, &e) == VC_OK)
        return s->run;
    /* the table's message: "actuator.kind = K: FEATURE is not supported: WHY" */
    const char *why = strstr(e.msg, "supported: ");
    why = why ? why + 11 : e.msg;
    TEXT(o, "[%d/%d] %s: skipped for a %s design (%s)\n", k + 1, VC_APP_RUN_STAGES, s->title,
         vc_device_kind_name(d->actuator.kind), why);
    snprintf(r->skipped[r->n_skipped++], sizeof r->skipped[0], "%s: %.250s", s->title, why);
    return NULL;
}

/* The tolerance study a design names (study.tolerances; docs/study.md): not a
 * numbered stage, so a run of a design without one is unchanged. Its points into
 * DIR/study, its summary into the report and results.json. */
static vc_status st_study(const vc_design_file *df, const vc_app_run_opts *o, vc_app_run_result *r,
                          vc_error *err)
{
    char tol[VC_PATH_MAX + 64], dir[1200];
    vc_status st = vc_study_tolerance_path(&df->d, tol, sizeof tol, err);
    if (st != VC_OK)
        return st;
    TEXT(o, "[+] tolerance study (%s, %d points)\n", tol, df->d.study.samples);
    vc_study_opts so;
    vc_study_opts_default(&so);
    if ((st = vc_study_read_tolerances(tol, so.var, &so.n_vars, VC_STUDY_MAX_VARS, err)) != VC_OK)
        return st;
    so.samples = df->d.study.samples;
    so.jobs = 2; /* the files do not depend on it */
    snprintf(dir, sizeof dir, "%s/study", o->out);
    so.out = dir;
    if (!(r->study = calloc(1, sizeof *r->study)))
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    st = vc_study_run(df, &so, r->study, err);
    if (st == VC_OK && o->text)
        vc_app_study_render_text(o->text, o->design, r->study);
    return st;
}

/* DIR and DIR/design.ini, the effective design the run used. */
static vc_status write_design(const vc_design_file *df, const vc_app_run_opts *o, vc_error *err)
{
    vc_status st;
    char *ini = vc_design_to_ini(df), path[1200];
    if (!ini)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    snprintf(path, sizeof path, "%s/design.ini", o->out);
    if (vc_file_same(path, o->design))
        st = vc_error_set(err, VC_ERR_INPUT, path, 0, "refusing to overwrite the input design");
    else
        st = vc_file_write_all(path, ini, strlen(ini), err);
    free(ini);
    return st;
}

static vc_status write_results(const vc_app_run_opts *o, const vc_app_run_result *r, vc_error *err)
{
    char path[1200];
    snprintf(path, sizeof path, "%s/report.html", o->out);
    vc_status st = vc_app_run_report(path, o, r, err);
    if (st != VC_OK)
        return st;
    cJSON *root = vc_app_run_render_json(o, r);
    char *text = root ? cJSON_Print(root) : NULL;
    cJSON_Delete(root);
    if (!text)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    snprintf(path, sizeof path, "%s/results.json", o->out);
    st = vc_file_write_all(path, text, strlen(text), err);
    cJSON_free(text);
    return st;
}

/* Measured values belong to the coil that was measured (docs/architecture.md, "Device
 * layer"): a design carrying them (fit --update's records) is verified as built, without
 * re-sizing, unless --resize, which drops them from a copy (*dfc) of the design, so
 * design.sized.ini says `auto` where they were. oo: the options the stages run with. */
static vc_status measured_values(const vc_design_file *df, const vc_app_run_opts *o,
                                 vc_app_run_opts *oo, vc_design_file **dfc, vc_app_run_result *r,
                                 vc_error *err)
{
    *oo = *o;
    vc_device_opts dop;
    vc_device_opts_default(&dop);
    dop.fem = 0;
    dop.design_path = df->path[0] ? df->path : NULL;
    vc_device *dev = NULL;
    vc_status st = vc_device_new(&df->d, &dop, &dev, err);
    if (st != VC_OK)
        return st;
    r->n_measured = vc_device_measured(dev, r->measured, VC_DEVICE_MAX_MEASURED);
    vc_device_free(&dev);
    char list[VC_DEVICE_MAX_MEASURED * 18] = "";
    for (int k = 0; k < r->n_measured; k++)
        snprintf(list + strlen(list), sizeof list - strlen(list), "%s%s", k ? ", " : "",
                 r->measured[k]);
    if (r->n_measured == 0 || o->as_is)
        return VC_OK;
    if (!o->resize) {
        oo->as_is = r->as_built = 1;
        TEXT(o, "the design carries measured values (%s, from vcoil fit --update): verifying the "
                "coil as built, no re-sizing (--resize re-sizes and drops them)\n", list);
        return VC_OK;
    }
    if ((st = vc_design_copy(df, dfc, err)) != VC_OK)
        return st;
    int next = 1; /* after the command line's overrides */
    for (int i = 0; i < vc_design_n_keys(); i++)
        if ((*dfc)->origin[i] == VC_ORIGIN_SET && (*dfc)->line[i] >= next)
            next = (*dfc)->line[i] + 1;
    for (int k = 0; k < r->n_measured && st == VC_OK; k++) {
        char set[64];
        snprintf(set, sizeof set, "%s=%s", r->measured[k],
                 strcmp(r->measured[k], "plant.kfx") == 0 ? "" : "auto");
        st = vc_design_set(*dfc, set, next + k, err);
    }
    if (st == VC_OK)
        st = vc_design_check(*dfc, err);
    r->dropped = st == VC_OK;
    TEXT(o, "--resize: the measured values (%s) are the measured coil's: dropped, the re-sized "
            "coil runs on the model's\n", list);
    return st;
}

vc_status vc_app_run(const vc_design_file *df_in, const vc_app_run_opts *o_in,
                     vc_app_run_result *r, vc_error *err)
{
    memset(r, 0, sizeof *r);
    vc_app_run_opts oo;
    vc_design_file *dfc = NULL;
    vc_status sm = measured_values(df_in, o_in, &oo, &dfc, r, err);
    if (sm != VC_OK) {
        vc_design_free(&dfc);
        return sm;
    }
    const vc_design_file *df = dfc ? dfc : df_in;
    const vc_app_run_opts *o = &oo;
    /* DIR is new, empty or an earlier run's (core/fileio.h vc_outdir) */
    vc_outdir od;
    vc_status st = vc_outdir_begin(&od, o->out, NULL, err); /* the marker, not a results.json */
    if (st != VC_OK) {
        vc_outdir_free(&od);
        vc_design_free(&dfc);
        return st;
    }
    r->input = df_in->d;
    st = write_design(df, o, err);
    if (st == VC_OK)
        st = engine_parts(&df->d, r, err);
    for (int k = 0; st == VC_OK && k < VC_APP_RUN_STAGES; k++) {
        const char *title;
        stage_fn run = stage_of(k, &df->d, o, r, &title);
        if (!run) {
            r->stages_done = k + 1;
            continue;
        }
        if (run == st_profiles)
            TEXT(o, "[%d/%d] %s (%s)\n", k + 1, VC_APP_RUN_STAGES, title, df->d.optim.profiles);
        else
            TEXT(o, "[%d/%d] %s\n", k + 1, VC_APP_RUN_STAGES, title);
        r->failed_stage = k + 1;
        /* after the sizing, the stages verify the design it wrote (unless --as-is) */
        const vc_design_file *use = STAGES[k].part != PART_PRESIZING && r->sized ? r->sized : df;
        st = run(use, o, r, err);
        if (st == VC_OK)
            r->stages_done = k + 1;
    }
    if (st == VC_OK && df->d.study.tolerances[0])
        st = st_study(df, o, r, err);
    if (st == VC_OK)
        st = vc_app_run_demag(r->sized ? &r->sized->d : &df->d, o, r, err);
    if (st == VC_OK) {
        r->failed_stage = 0;
        st = write_results(o, r, err);
    }
    vc_error e2;
    vc_error_clear(&e2);
    vc_status se = vc_outdir_end(&od, st == VC_OK, st == VC_OK ? err : &e2);
    vc_outdir_free(&od);
    vc_design_free(&dfc);
    return st != VC_OK ? st : se;
}


static cJSON *profiles_json(const vc_app_run_opts *o, const vc_app_run_result *r)
{
    cJSON *jp = cJSON_CreateArray();
    for (int k = 0; k < r->n_profiles; k++) {
        const vc_app_run_profile *p = &r->prof[k];
        cJSON *jc = vc_app_profile_check_render_json(&p->check_opts, &p->check);
        cJSON_AddStringToObject(jc, "name", p->name);
        cJSON_AddStringToObject(jc, "plot", p->plot + strlen(o->out) + 1);
        cJSON_AddItemToArray(jp, jc);
    }
    return jp;
}

cJSON *vc_app_run_render_json(const vc_app_run_opts *o, const vc_app_run_result *r)
{
    cJSON *root = cJSON_CreateObject();
    cJSON_AddStringToObject(root, "design", o->design);
    if (r->dev)
        cJSON_AddStringToObject(root, "kind", vc_device_kind(r->dev));
    if (r->have_model) {
        cJSON_AddItemToObject(root, "model", vc_app_model_render_json(&r->model));
        cJSON_AddItemToObject(root, "profiles", profiles_json(o, r));
    }
    if (r->presizing)
        r->presizing->json(root, o, r);
    if (r->fem_part)
        r->fem_part->json(root, o, r);
    if (r->have_kf_fem)
        cJSON_AddStringToObject(root, "transient_kf_source", r->kf_source);
    if (r->sized)
        cJSON_AddStringToObject(root, "sized_design", "design.sized.ini");
    if (r->n_measured > 0) { /* the input's measured values: verified as built, or dropped */
        cJSON *jm = cJSON_AddObjectToObject(root, "measured");
        cJSON *jk = cJSON_AddArrayToObject(jm, "keys");
        for (int k = 0; k < r->n_measured; k++)
            cJSON_AddItemToArray(jk, cJSON_CreateString(r->measured[k]));
        cJSON_AddBoolToObject(jm, "as_built", r->as_built);
        cJSON_AddBoolToObject(jm, "dropped", r->dropped);
    }
    if (r->advice[0])
        cJSON_AddStringToObject(root, "failed_checks", r->advice);
    cJSON *jt = cJSON_AddArrayToObject(root, "transient");
    for (int k = 0; k < r->n_profiles; k++) {
        cJSON *j = vc_app_transient_render_json(&r->prof[k].tran);
        cJSON_AddStringToObject(j, "name", r->prof[k].tran_name);
        cJSON_AddItemToArray(jt, j);
    }
    cJSON_AddItemToObject(root, "firmware", vc_app_firmware_render_json(&r->fw));
    if (r->haptic)
        cJSON_AddItemToObject(root, "haptic", vc_app_run_haptic_render_json(r->haptic));
    if (r->study && r->study->summary)
        cJSON_AddItemToObject(root, "study", cJSON_Duplicate(r->study->summary, 1));
    if (r->n_skipped > 0) {
        cJSON *sk = cJSON_AddArrayToObject(root, "skipped");
        for (int k = 0; k < r->n_skipped; k++)
            cJSON_AddItemToArray(sk, cJSON_CreateString(r->skipped[k]));
    }
    if (r->have_demag)
        cJSON_AddItemToObject(root, "demag", vc_app_demag_render_json(&r->demag));
    return root;
}

void vc_app_run_free(vc_app_run_result *r)
{
    for (int k = 0; k < r->n_profiles; k++) {
        vc_proftool_check_free(&r->prof[k].check);
        vc_app_transient_free(&r->prof[k].tran);
    }
    if (r->size)
        vc_size_free(r->size);
    free(r->size);
    free(r->stroke);
    if (r->haptic)
        vc_app_run_haptic_free(r->haptic);
    free(r->haptic);
    r->haptic = NULL;
    vc_design_free(&r->sized);
    vc_device_lxi_free(&r->lxi);
    vc_device_free(&r->dev);
    free(r->round);
    r->round = NULL;
    if (r->study)
        vc_study_free(r->study);
    free(r->study);
    r->study = NULL;
    r->size = NULL;
    r->stroke = NULL;
    r->n_profiles = 0;
}
