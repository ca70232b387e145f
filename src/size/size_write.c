/* size_write.c - the design a sizing produced (every sized value explicit, lengths to
 * 1 nm) and --write: the input's file edited in place, each changed line naming why. */
#define _DEFAULT_SOURCE /* realpath */
#include "size/size.h"

#include <limits.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "actuator/actuator.h"
#include "core/fileio.h"

/* ---- size --write ---- */

enum { SIZED_KEYS = 9 };
static const char *const SIZED_KEY[SIZED_KEYS] = {
    "coil.height", "coil.thickness", "coil.window", "coil.wire_diameter", "coil.turns",
    "magnet.thickness", "magnet.height", "iron.thickness", "iron.height"};

/* Why key k has its written value. */
static const char *sized_origin(const vc_design *d, const vc_size_result *r, int k)
{
    int fem = r->fem != NULL;
    switch (k) {
    case 0: return fem ? "h_b, FEM optimum" : "h_b, analytic optimum";
    case 1: return fem ? "l_b, FEM optimum" : "l_b, analytic optimum";
    case 2: return "centres the bundles on the magnets: magnet.gap + magnet.height - h_b";
    case 3: return "wire choice at the optimum for the drive";
    case 4: return "turns of the wire choice";
    case 5: return "D = (key.width - l_b - 2 clearance) / 2";
    case 6: return d->magnet.overhang_m > 0 ? "h_b + 2 stroke + 2 magnet.overhang" : "sized";
    case 7: return fem && r->fem->iron_chosen ? "thinnest within limits.iron_field_loss_max" : "sized";
    default: return "covers both magnets: 2 magnet.height + magnet.gap";
    }
}

/* Value text of key `name` from design d (display unit, round-trip digits). */
static void sized_text(const vc_design *d, int k, char *buf, size_t size)
{
    double v[SIZED_KEYS] = {d->coil.height_m, d->coil.thickness_m, d->coil.window_m,
                            d->coil.wire_diameter_m, 0, d->magnet.thickness_m, d->magnet.height_m,
                            d->iron.thickness_m, d->iron.height_m};
    if (k == 4) {
        snprintf(buf, size, "%d", d->coil.turns);
        return;
    }
    /* 1 nm (round_sized), trailing zeros dropped */
    snprintf(buf, size, "%.6f", v[k] * 1e3);
    char *e = buf + strlen(buf);
    while (e > buf && e[-1] == '0')
        *--e = '\0';
    if (e > buf && e[-1] == '.')
        *--e = '\0';
    snprintf(e, size - (size_t)(e - buf), " mm");
}

/* Edit one key of text (freed), note "ORIGIN (was OLD)". */
static char *edit_one(char *text, const char *key, const char *value, const char *origin,
                      const char *old)
{
    char note[VC_DESIGN_STR + 400];
    snprintf(note, sizeof note, "vcoil size: %s (was %s)", origin, old);
    const char *keys[1] = {key}, *values[1] = {value};
    char *t = vc_design_edit_ini(text, 1, keys, values, note);
    free(text);
    return t;
}

/* The --set overrides edited into text (freed; NULL when out of memory), so the file is
 * the design that was sized; orig is the file's design without them. */
static char *edit_sets(const vc_design_file *df, const vc_design_file *orig, char *text)
{
    for (int i = 0; i < vc_design_n_keys() && text; i++) {
        if (df->origin[i] != VC_ORIGIN_SET)
            continue;
        const vc_key *k = vc_design_key(i);
        char key[128], origin[64], old[VC_DESIGN_STR];
        snprintf(key, sizeof key, "%s.%s", k->section, k->name);
        snprintf(origin, sizeof origin, "--set #%d", df->line[i]);
        vc_design_format(orig, i, old, sizeof old);
        text = edit_one(text, key, df->text[i], origin, old);
    }
    return text;
}

/* A relative path in a written design is taken from the written file's folder, not the
 * input's: the file keys whose value is a relative path (a '/' in it; a bare name is a
 * shipped table) are written as the absolute path of the file they resolved to, so the
 * copy loads and runs wherever it lands (issue 27: run's sized copy in DIR). */
static char *edit_paths(const vc_design_file *df, const vc_design_file *orig, char *text)
{
    static const struct {
        const char *section, *name;
        size_t off; /* the resolved file in vc_design.files */
    } FILE_KEYS[] = {{"iron", "material", offsetof(vc_design, files.iron)},
                     {"wire", "table", offsetof(vc_design, files.wire)},
                     {"plant", "kfx", offsetof(vc_design, files.kfx)}};
    for (size_t k = 0; k < sizeof FILE_KEYS / sizeof FILE_KEYS[0] && text; k++) {
        int i = vc_design_find(FILE_KEYS[k].section, FILE_KEYS[k].name);
        const char *v = df->text[i], *resolved = (const char *)&df->d + FILE_KEYS[k].off;
        char abs[PATH_MAX], key[128], old[VC_DESIGN_STR];
        if (!strchr(v, '/') || v[0] == '/' || !resolved[0] || !realpath(resolved, abs) ||
            strlen(abs) >= VC_DESIGN_STR)
            continue;
        snprintf(key, sizeof key, "%s.%s", FILE_KEYS[k].section, FILE_KEYS[k].name);
        vc_design_format(orig, i, old, sizeof old);
        text = edit_one(text, key, abs, "the relative path made absolute", old);
    }
    return text;
}

/* --write's start: the input's text with the --set overrides written in (edit_sets),
 * and *orig, the file as it is without them (the old values). Refuses a design with no
 * file and an output that is the input. */
static vc_status write_begin(const vc_design_file *df, const char *path, char **text,
                             vc_design_file **orig, vc_error *err)
{
    if (!df->path[0])
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "%s: the design has no file to edit", path);
    if (vc_file_same(path, df->path))
        return vc_error_set(err, VC_ERR_INPUT, path, 0, "refusing to overwrite the input design");
    size_t len = 0;
    vc_status st = vc_file_read_all(df->path, text, &len, err);
    if (st != VC_OK)
        return st;
    st = vc_design_load_data(df->path, NULL, 0, df->d.files.data, orig, err);
    if (st != VC_OK) {
        free(*text);
        *text = NULL;
        return st;
    }
    *text = edit_paths(df, *orig, edit_sets(df, *orig, *text));
    return VC_OK;
}

/* A sizing that did not converge writes no file (issue 27): its point is not an
 * optimum, and a design "sized" there would be taken for one. */
static vc_status write_allowed(const vc_size_result *r, const char *path, vc_error *err)
{
    if (r->best && !r->best->r.converged)
        return vc_error_set(err, VC_ERR_NUMERIC, path, 0, "not written: the sizing did not converge (%s)",
                            vc_solve_outcome_str(r->best->r.outcome));
    if (r->fem && !r->fem->converged)
        return vc_error_set(err, VC_ERR_NUMERIC, path, 0,
                            "not written: the sizing with the FEM did not converge (%s)", r->fem->status);
    return VC_OK;
}

/* --write's end: text (NULL: out of memory) written atomically to path, orig freed. */
static vc_status write_end(const vc_design_file *df, vc_design_file *orig, char *text,
                           const char *path, vc_size_result *r, vc_error *err)
{
    vc_design_free(&orig);
    if (!text)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    const char *inputs[1] = {df->path};
    vc_afile f;
    vc_status st = vc_afile_open(&f, path, inputs, 1, err);
    if (st == VC_OK) {
        fputs(text, f.fp);
        st = vc_afile_commit(&f, err);
    }
    free(text);
    if (st == VC_OK)
        snprintf(r->written, sizeof r->written, "%s", path);
    return st;
}

/* The round sizing's file: round.coil_height and round.coil_depth at the final optimum,
 * rounded down to 1 nm (inside the radial, height and mass rows); coil.turns as written
 * (auto: the whole turns of the fill at the new winding). */
static vc_status size_round_write(const vc_design_file *df, vc_size_result *r,
                                  const char *path, vc_error *err)
{
    char *text = NULL;
    vc_design_file *orig = NULL;
    vc_status st = write_allowed(r, path, err);
    if (st == VC_OK)
        st = write_begin(df, path, &text, &orig, err);
    if (st != VC_OK)
        return st;
    const char *keys[2] = {"round.coil_height", "round.coil_depth"};
    const vc_sizing_point *opt = r->fem ? &r->fem->fem.pt : &r->best->pt;
    const double now[2] = {floor(opt->h_b_m * 1e9) * 1e-9, floor(opt->l_b_m * 1e9) * 1e-9};
    const char *why[2] = {r->fem ? "height, round FEM optimum" : "height, round analytic optimum",
                          r->fem ? "depth, round FEM optimum" : "depth, round analytic optimum"};
    const char *was[2] = {"coil_height", "coil_depth"};
    for (int k = 0; k < 2 && text; k++) {
        char v[64], old[VC_DESIGN_STR];
        snprintf(v, sizeof v, "%.6f mm", now[k] * 1e3);
        vc_design_format(orig, vc_design_find("round", was[k]), old, sizeof old);
        text = edit_one(text, keys[k], v, why[k], old);
    }
    return write_end(df, orig, text, path, r, err);
}

vc_status vc_size_write(const vc_design_file *df, vc_size_result *r, const char *path,
                        vc_error *err)
{
    if (r->round && r->complete)
        return size_round_write(df, r, path, err);
    if (!r->have_sized)
        return vc_error_set(err, VC_ERR_CHECK, NULL, 0, "%s: the sizing has no complete result", path);
    char *text = NULL;
    vc_design_file *orig = NULL;
    vc_status st = write_allowed(r, path, err);
    if (st == VC_OK)
        st = write_begin(df, path, &text, &orig, err);
    if (st != VC_OK)
        return st;
    const vc_design *sd = &r->sized;
    for (int k = 0; k < SIZED_KEYS && text; k++) {
        const char *dot = strchr(SIZED_KEY[k], '.');
        char sec[32];
        snprintf(sec, sizeof sec, "%.*s", (int)(dot - SIZED_KEY[k]), SIZED_KEY[k]);
        int i = vc_design_find(sec, dot + 1);
        char now[64], old[VC_DESIGN_STR];
        sized_text(sd, k, now, sizeof now);
        vc_design_format(orig, i, old, sizeof old);
        char oldv[64];
        sized_text(&orig->d, k, oldv, sizeof oldv);
        /* an explicit value the sizing kept stays as written */
        if (strcmp(old, "auto") != 0 && strcmp(now, oldv) == 0)
            continue;
        text = edit_one(text, SIZED_KEY[k], now, sized_origin(&df->d, r, k), old);
    }
    return write_end(df, orig, text, path, r, err);
}

/* The written file holds lengths to 1 nm: h_b and l_b rounded down (inside the mass
 * and underhang limits), D down from the rounded l_b (inside the width budget, which
 * vc_design_check holds to 1e-12), the magnet height up from the rounded h_b, the
 * window from the rounded values, so the file is feasible as read back. */
static double nm_down(double v)
{
    return floor(v * 1e9 + 1e-6) * 1e-9;
}

static double nm_up(double v)
{
    return ceil(v * 1e9 - 1e-6) * 1e-9;
}

static void round_sized(const vc_design *d, vc_design *out)
{
    /* the stroke to 1 um: the mesher needs the magnet's and the displaced coil's ends
     * either coincident or well apart (1 nm apart at a 6 mm stroke sample it refines
     * without end) */
    /* vc_actuator_layout_magnet_height solved for the stroke */
    double stroke = round(((out->magnet.height_m - out->coil.height_m) / 2 - d->magnet.overhang_m) * 1e6) * 1e-6;
    out->coil.height_m = nm_down(out->coil.height_m);
    out->coil.thickness_m = nm_down(out->coil.thickness_m);
    out->coil.wire_diameter_m = round(out->coil.wire_diameter_m * 1e9) * 1e-9;
    out->magnet.thickness_m =
        nm_down((d->key.width_m - out->coil.thickness_m - 2 * d->coil.clearance_m) / 2);
    if (d->magnet.height_m == 0 && d->magnet.overhang_m > 0) {
        out->magnet.height_m = nm_up(
            vc_actuator_layout_magnet_height(out->coil.height_m, stroke, d->magnet.overhang_m));
        out->iron.height_m = nm_up(vc_actuator_layout_iron_height(d->magnet.gap_m, out->magnet.height_m));
        out->coil.window_m =
            vc_actuator_layout_window(d->magnet.gap_m, out->magnet.height_m, out->coil.height_m);
    } else {
        out->magnet.height_m = nm_up(out->magnet.height_m);
        out->iron.height_m = nm_up(out->iron.height_m);
        out->coil.window_m = round(out->coil.window_m * 1e9) * 1e-9;
    }
    out->iron.thickness_m = round(out->iron.thickness_m * 1e9) * 1e-9;
}

vc_status vc_size_sized(const vc_design *d, const vc_size_result *r, vc_design *out,
                        vc_error *err)
{
    if (r->fem) {
        *out = *d;
        vc_size_fem_apply(r->fem, out);
        round_sized(d, out);
        return VC_OK;
    }
    vc_status st = vc_size_design(d, r, out, err);
    if (st != VC_OK)
        return st;
    /* the rest of the layout at the optimum, as the model placed it */
    vc_actuator a;
    st = vc_actuator_eval(vc_sizing_params(r->run[r->n_runs - 1].s), out->coil.height_m,
                          out->coil.thickness_m, &a, NULL, NULL, err);
    if (st != VC_OK)
        return st;
    out->magnet.thickness_m = a.D_m;
    if (d->magnet.height_m == 0) { /* underhung: magnets and iron follow the coil */
        out->magnet.height_m = a.magnet_height_m;
        out->iron.height_m = vc_actuator_layout_iron_height(d->magnet.gap_m, a.magnet_height_m);
    }
    out->coil.window_m = a.window_m;
    round_sized(d, out);
    return VC_OK;
}

vc_status vc_size_design(const vc_design *d, const vc_size_result *r, vc_design *out,
                         vc_error *err)
{
    if (!r->complete || !r->best || r->wire.N <= 0)
        return vc_error_set(err, VC_ERR_CHECK, NULL, 0, "the sizing has no complete result");
    *out = *d;
    out->coil.height_m = r->best->pt.h_b_m;
    out->coil.thickness_m = r->best->pt.l_b_m;
    out->coil.turns = r->wire.N;
    out->coil.wire_diameter_m = r->wire.d_m;
    return VC_OK;
}
