/* action_params.c - action model parameters: defaults, INI loading (inih), validation. */
#include "profiles/action.h"

#include <ini.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/fileio.h"
#include "core/ini_read.h"
#include "core/units.h"

/* One row per INI key. Dimensions without a vc_dim (felt constants K in N/m^p,
 * Hunt-Crossley alpha in s/m, mass moments in kg m) are plain SI numbers. */
typedef struct {
    const char *section, *key;
    vc_dim dim;
    size_t off;
} param_row;

#define ROW(s, k, d, f) {s, k, d, offsetof(vc_action_params, f)}
static const param_row rows[] = {
    ROW("key", "front_arm", VC_DIM_LENGTH, key_front_arm_m),
    ROW("key", "capstan_arm", VC_DIM_LENGTH, key_capstan_arm_m),
    ROW("key", "actuator_arm", VC_DIM_LENGTH, key_actuator_arm_m),
    ROW("key", "dip", VC_DIM_LENGTH, key_dip_m),
    ROW("key", "bottom", VC_DIM_LENGTH, key_bottom_m),
    ROW("key", "bottom_stiffness", VC_DIM_NONE, key_bottom_k),
    ROW("key", "balance", VC_DIM_MASS, key_balance_kg),
    ROW("key", "friction", VC_DIM_FORCE, key_friction_N),
    ROW("key", "inertia", VC_DIM_INERTIA, key_inertia),
    ROW("wippen", "inertia", VC_DIM_INERTIA, w_inertia),
    ROW("wippen", "mass_moment", VC_DIM_NONE, w_mass_moment),
    ROW("wippen", "capstan_arm", VC_DIM_LENGTH, w_capstan_arm_m),
    ROW("wippen", "jack_arm", VC_DIM_LENGTH, w_jack_arm_m),
    ROW("wippen", "friction", VC_DIM_TORQUE, w_friction_Nm),
    ROW("wippen", "cushion_k", VC_DIM_NONE, cap_k),
    ROW("wippen", "cushion_p", VC_DIM_NONE, cap_p),
    ROW("wippen", "cushion_alpha", VC_DIM_NONE, cap_alpha),
    ROW("hammer", "mass", VC_DIM_MASS, h_mass_kg),
    ROW("hammer", "inertia", VC_DIM_INERTIA, h_inertia),
    ROW("hammer", "com_arm", VC_DIM_LENGTH, h_com_arm_m),
    ROW("hammer", "strike_arm", VC_DIM_LENGTH, h_strike_arm_m),
    ROW("hammer", "roller_arm", VC_DIM_LENGTH, h_roller_arm_m),
    ROW("hammer", "tail_arm", VC_DIM_LENGTH, h_tail_arm_m),
    ROW("hammer", "blow", VC_DIM_LENGTH, h_blow_m),
    ROW("hammer", "friction", VC_DIM_TORQUE, h_friction_Nm),
    ROW("hammer", "rail_gap", VC_DIM_LENGTH, rail_gap_m),
    ROW("hammer", "rail_k", VC_DIM_NONE, rail_k),
    ROW("hammer", "rail_p", VC_DIM_NONE, rail_p),
    ROW("hammer", "rail_alpha", VC_DIM_NONE, rail_alpha),
    ROW("jack", "felt_k", VC_DIM_NONE, jack_k),
    ROW("jack", "felt_p", VC_DIM_NONE, jack_p),
    ROW("jack", "felt_alpha", VC_DIM_NONE, jack_alpha),
    ROW("jack", "letoff", VC_DIM_LENGTH, letoff_m),
    ROW("jack", "trip", VC_DIM_LENGTH, trip_m),
    ROW("jack", "escape_friction", VC_DIM_NONE, esc_friction),
    ROW("repetition", "preload", VC_DIM_FORCE, rep_preload_N),
    ROW("repetition", "stiffness", VC_DIM_STIFFNESS, rep_k),
    ROW("repetition", "free_height", VC_DIM_LENGTH, rep_free_m),
    ROW("repetition", "drop", VC_DIM_LENGTH, rep_drop_m),
    ROW("string", "k", VC_DIM_NONE, str_k),
    ROW("string", "p", VC_DIM_NONE, str_p),
    ROW("string", "alpha", VC_DIM_NONE, str_alpha),
    ROW("backcheck", "check", VC_DIM_LENGTH, bc_check_m),
    ROW("backcheck", "gain", VC_DIM_NONE, bc_gain),
    ROW("backcheck", "engage", VC_DIM_NONE, bc_arm_fraction),
    ROW("backcheck", "k", VC_DIM_NONE, bc_k),
    ROW("backcheck", "p", VC_DIM_NONE, bc_p),
    ROW("backcheck", "alpha", VC_DIM_NONE, bc_alpha),
    ROW("backcheck", "hold", VC_DIM_FORCE, bc_hold_N),
    ROW("backcheck", "release", VC_DIM_LENGTH, bc_release_m),
    ROW("damper", "mass", VC_DIM_MASS, d_mass_kg),
    ROW("damper", "arm", VC_DIM_LENGTH, d_arm_m),
    ROW("damper", "engage", VC_DIM_LENGTH, d_engage_m),
    ROW("damper", "k", VC_DIM_NONE, d_k),
    ROW("damper", "p", VC_DIM_NONE, d_p),
    ROW("damper", "alpha", VC_DIM_NONE, d_alpha),
    ROW("integration", "friction_regularisation", VC_DIM_NONE, omega_eps),
    ROW("integration", "rtol", VC_DIM_NONE, rtol),
    ROW("integration", "atol", VC_DIM_NONE, atol),
};
#define PZ(s, k, d, f) {s, k, d, offsetof(vc_action_params, pzm) + offsetof(vc_pzm_params, f)}
static const param_row rows_pzm[] = {
    ROW("key", "front_arm", VC_DIM_LENGTH, key_front_arm_m),
    PZ("key", "kapsel_arm", VC_DIM_LENGTH, kapsel_arm_m),
    ROW("key", "actuator_arm", VC_DIM_LENGTH, key_actuator_arm_m),
    ROW("key", "dip", VC_DIM_LENGTH, key_dip_m),
    ROW("key", "bottom", VC_DIM_LENGTH, key_bottom_m),
    ROW("key", "bottom_stiffness", VC_DIM_NONE, key_bottom_k),
    ROW("key", "balance", VC_DIM_MASS, key_balance_kg),
    ROW("key", "friction", VC_DIM_FORCE, key_friction_N),
    ROW("key", "inertia", VC_DIM_INERTIA, key_inertia),
    ROW("hammer", "mass", VC_DIM_MASS, h_mass_kg),
    ROW("hammer", "inertia", VC_DIM_INERTIA, h_inertia),
    ROW("hammer", "com_arm", VC_DIM_LENGTH, h_com_arm_m),
    ROW("hammer", "strike_arm", VC_DIM_LENGTH, h_strike_arm_m),
    PZ("hammer", "beak_arm", VC_DIM_LENGTH, beak_arm_m),
    ROW("hammer", "blow", VC_DIM_LENGTH, h_blow_m),
    ROW("hammer", "friction", VC_DIM_TORQUE, h_friction_Nm),
    PZ("loop", "arm", VC_DIM_LENGTH, loop_arm_m),
    PZ("loop", "k", VC_DIM_NONE, loop_k),
    PZ("loop", "p", VC_DIM_NONE, loop_p),
    PZ("loop", "alpha", VC_DIM_NONE, loop_alpha),
    PZ("pawl", "gap", VC_DIM_LENGTH, gap_m),
    PZ("pawl", "overlap", VC_DIM_LENGTH, overlap_m),
    PZ("pawl", "stop_shift", VC_DIM_LENGTH, stop_shift_m),
    PZ("pawl", "escape_arm", VC_DIM_LENGTH, escape_arm_m),
    PZ("pawl", "edge", VC_DIM_LENGTH, edge_m),
    PZ("pawl", "lip_k", VC_DIM_NONE, lip_k),
    PZ("pawl", "lip_p", VC_DIM_NONE, lip_p),
    PZ("pawl", "lip_alpha", VC_DIM_NONE, lip_alpha),
    PZ("pawl", "friction", VC_DIM_NONE, lip_mu),
    PZ("pawl", "spring_preload", VC_DIM_FORCE, spring_preload_N),
    PZ("pawl", "spring_k", VC_DIM_STIFFNESS, spring_k),
    ROW("string", "k", VC_DIM_NONE, str_k),
    ROW("string", "p", VC_DIM_NONE, str_p),
    ROW("string", "alpha", VC_DIM_NONE, str_alpha),
    ROW("integration", "friction_regularisation", VC_DIM_NONE, omega_eps),
    ROW("integration", "rtol", VC_DIM_NONE, rtol),
    ROW("integration", "atol", VC_DIM_NONE, atol),
};
#undef PZ
#undef ROW
enum { N_ROWS = (int)(sizeof rows / sizeof rows[0]) };
enum { N_ROWS_PZM = (int)(sizeof rows_pzm / sizeof rows_pzm[0]) };

static const param_row *kind_rows(vc_action_kind k, int *n)
{
    if (k == VC_ACTION_PZM) {
        *n = N_ROWS_PZM;
        return rows_pzm;
    }
    *n = N_ROWS;
    return rows;
}

const char *vc_action_kind_str(vc_action_kind k)
{
    switch (k) {
    case VC_ACTION_GRAND: return "grand";
    case VC_ACTION_PZM: return "pzm";
    }
    return "unknown";
}

static void pzm_values(vc_pzm_params *q);

static void grand_values(vc_action_params *p)
{
    /* Sources for each value are in data/actions/grand.ini. */
    p->key_front_arm_m = 0.25;
    p->key_capstan_arm_m = 0.125;
    p->key_actuator_arm_m = 0.125;
    p->key_dip_m = 0.010;
    p->key_bottom_m = 0.0095;
    p->key_bottom_k = 1e6;
    p->key_balance_kg = 0.015;
    p->key_friction_N = 0.05;
    p->key_inertia = 2.5e-3;
    p->w_inertia = 6.3e-5;
    p->w_mass_moment = 1.125e-3;
    p->w_capstan_arm_m = 0.060;
    p->w_jack_arm_m = 0.084;
    p->w_friction_Nm = 2.5e-3;
    p->cap_k = 5e8;
    p->cap_p = 2.0;
    p->cap_alpha = 20.0;
    p->h_mass_kg = 0.010;
    p->h_inertia = 1.6e-4;
    p->h_com_arm_m = 0.11;
    p->h_strike_arm_m = 0.13;
    p->h_roller_arm_m = 0.0175;
    p->h_tail_arm_m = 0.115;
    p->h_blow_m = 0.046;
    p->h_friction_Nm = 1.5e-3;
    p->rail_gap_m = 0.0005;
    p->rail_k = 5e5;
    p->rail_p = 1.5;
    p->rail_alpha = 5.0;
    p->jack_k = 5e8;
    p->jack_p = 2.0;
    p->jack_alpha = 20.0;
    p->letoff_m = 0.0018;
    p->trip_m = 0.0005;
    p->esc_friction = 0.15;
    p->rep_preload_N = 0.8;
    p->rep_k = 200.0;
    p->rep_free_m = 0.0001;
    p->rep_drop_m = 0.0033;
    p->str_k = 1e9;
    p->str_p = 2.5;
    p->str_alpha = 0.15;
    p->bc_check_m = 0.015;
    p->bc_gain = 1.0;
    p->bc_arm_fraction = 0.75;
    p->bc_k = 2e4;
    p->bc_p = 1.5;
    p->bc_alpha = 3.0;
    p->bc_hold_N = 0.5;
    p->bc_release_m = 0.0003;
    p->d_mass_kg = 0.020;
    p->d_arm_m = 0.20;
    p->d_engage_m = 0.004;
    p->d_k = 5e6;
    p->d_p = 1.5;
    p->d_alpha = 20.0;
    p->omega_eps = 2e-3;
    p->rtol = 1e-6;
    p->atol = 1e-9;
}

void vc_action_params_default(vc_action_params *p)
{
    memset(p, 0, sizeof *p);
    grand_values(p);
    pzm_values(&p->pzm); /* unused by the grand */
    p->kind = VC_ACTION_GRAND;
}

void vc_action_params_default_pzm(vc_action_params *p)
{
    /* Sources for each value are in data/actions/stein.ini. Fields the PZM does not
     * use keep the grand's values (unused). */
    memset(p, 0, sizeof *p);
    grand_values(p);
    p->key_front_arm_m = 0.24;
    p->key_actuator_arm_m = 0.125;
    p->key_dip_m = 0.0047;
    p->key_bottom_m = 0.0045;
    p->key_bottom_k = 1e6;
    p->key_balance_kg = 0.0;
    p->key_friction_N = 0.03;
    p->key_inertia = 5.8e-4;
    p->h_mass_kg = 0.004;
    p->h_inertia = 4.0e-5;
    p->h_com_arm_m = 0.096;
    p->h_strike_arm_m = 0.110;
    p->h_blow_m = 0.027;
    p->h_friction_Nm = 5e-4;
    p->str_k = 1e9;
    p->str_p = 2.5;
    p->str_alpha = 0.15;
    p->omega_eps = 2e-3;
    p->rtol = 1e-6;
    p->atol = 1e-9;
    pzm_values(&p->pzm);
    p->kind = VC_ACTION_PZM;
}

static void pzm_values(vc_pzm_params *q)
{
    q->kapsel_arm_m = 0.150;
    q->beak_arm_m = 0.008;
    q->loop_arm_m = 0.100;
    q->loop_k = 5e5;
    q->loop_p = 1.5;
    q->loop_alpha = 5.0;
    q->gap_m = 0.0012;
    q->overlap_m = 0.00116;
    q->stop_shift_m = 0.0;
    q->escape_arm_m = 0.0059;
    q->edge_m = 0.0001;
    q->lip_k = 5e8;
    q->lip_p = 2.0;
    q->lip_alpha = 20.0;
    q->lip_mu = 0.3;
    q->spring_preload_N = 0.3;
    q->spring_k = 200.0;
}

typedef struct {
    vc_action_params *p;
    const char *path;
    vc_error *err;
    int failed;
    int seen; /* entries read so far (action.kind must come first) */
    int kind; /* action.kind was read */
    vc_ini_read rd; /* lines of any length (core/ini_read.h) */
} load_ctx;

static int handler(void *user, const char *section, const char *name, const char *value)
{
    load_ctx *c = user;
    if (!(value = vc_ini_value(&c->rd, value))) {
        vc_error_set(c->err, VC_ERR_NOMEM, c->path, 0, "out of memory");
        c->failed = 1;
        return 0;
    }
    if (!strcmp(section, "action") && !strcmp(name, "kind")) {
        if (c->seen) {
            vc_error_set(c->err, VC_ERR_INPUT, c->path, 0, "action.kind must come first");
            c->failed = 1;
            return 0;
        }
        c->seen++;
        c->kind = 1;
        /* another kind starts from that kind's defaults; the same kind overlays */
        if (!strcmp(value, "pzm")) {
            if (c->p->kind != VC_ACTION_PZM)
                vc_action_params_default_pzm(c->p);
        } else if (!strcmp(value, "grand")) {
            if (c->p->kind != VC_ACTION_GRAND)
                vc_action_params_default(c->p);
        } else {
            vc_error_set(c->err, VC_ERR_INPUT, c->path, 0,
                         "action.kind '%s' (expected grand or pzm)", value);
            c->failed = 1;
            return 0;
        }
        return 1;
    }
    c->seen++;
    int n_rows;
    const param_row *tab = kind_rows(c->p->kind, &n_rows);
    for (int i = 0; i < n_rows; i++) {
        if (strcmp(tab[i].section, section) != 0 || strcmp(tab[i].key, name) != 0)
            continue;
        double si;
        vc_error e;
        vc_error_clear(&e);
        if (vc_units_parse(value, tab[i].dim, &si, &e) != VC_OK) {
            vc_error_set(c->err, VC_ERR_INPUT, c->path, 0, "%s.%s: %s", section, name, e.msg);
            c->failed = 1;
            return 0;
        }
        *(double *)((char *)c->p + tab[i].off) = si;
        return 1;
    }
    int known_section = 0;
    for (int i = 0; i < n_rows; i++)
        if (strcmp(tab[i].section, section) == 0)
            known_section = 1;
    if (known_section)
        vc_error_set(c->err, VC_ERR_INPUT, c->path, 0, "unknown key %s.%s (%s action)", section,
                     name, vc_action_kind_str(c->p->kind));
    else if (c->p->kind == VC_ACTION_PZM)
        vc_error_set(c->err, VC_ERR_INPUT, c->path, 0,
                     "unknown section [%s] (expected action, key, hammer, loop, pawl, string, "
                     "integration)",
                     section);
    else
        vc_error_set(c->err, VC_ERR_INPUT, c->path, 0,
                     "unknown section [%s] (expected action, key, wippen, hammer, jack, "
                     "repetition, string, backcheck, damper, integration)",
                     section);
    c->failed = 1;
    return 0;
}

vc_status vc_action_load(const char *path, vc_action_params *p, vc_error *err)
{
    load_ctx c = {p, path, err, 0, 0, 0, {0}};
    /* read through core/fileio's text reader: a regular file only, recorded as an input
     * that no output of the command may replace (core/guard.h), every byte text (a NUL
     * would silently cut the file) */
    char *text = NULL;
    vc_status rs = vc_file_read_text(path, "action file", &text, NULL, err);
    if (rs != VC_OK)
        return rs;
    vc_ini_read_init(&c.rd, text);
    int rc = ini_parse_stream(vc_ini_read_line, &c.rd, handler, &c);
    vc_ini_read_free(&c.rd);
    free(text);
    if (rc == 0 && c.rd.too_long)
        return vc_error_set(err, VC_ERR_INPUT, path, c.rd.too_long,
                            "a section header or key name longer than %d characters", 199);
    if (rc == -1)
        return vc_error_set(err, VC_ERR_IO, path, 0, "cannot open the action file");
    if (rc == -2)
        return vc_error_set(err, VC_ERR_NOMEM, path, 0, "out of memory reading the action file");
    if (rc > 0) {
        if (!c.failed)
            vc_error_set(err, VC_ERR_INPUT, path, rc, "INI syntax error");
        else if (err)
            err->line = rc;
        return VC_ERR_INPUT;
    }
    vc_status vs = vc_action_validate(p, err);
    /* an empty or kind-less file is no action: it would silently be the defaults */
    if (vs == VC_OK && !c.kind)
        return vc_error_set(err, VC_ERR_INPUT, path, 0,
                            "no action.kind (grand or pzm): an action file names its kind first");
    return vs;
}

static vc_status validate_pzm(const vc_action_params *p, vc_error *err)
{
    for (int i = 0; i < N_ROWS_PZM; i++) {
        const param_row *r = &rows_pzm[i];
        double v = *(const double *)((const char *)p + r->off);
        if (!isfinite(v))
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "%s.%s is not set or not finite",
                                r->section, r->key);
        int signed_ok = !strcmp(r->key, "stop_shift") || !strcmp(r->key, "balance");
        int may_be_zero = signed_ok || strstr(r->key, "alpha") || strstr(r->key, "friction") ||
                          !strcmp(r->key, "spring_preload");
        if (!strcmp(r->key, "friction_regularisation"))
            may_be_zero = 0;
        if (v < 0.0 && !signed_ok)
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "%s.%s = %g (expected >= 0)",
                                r->section, r->key, v);
        if (v == 0.0 && !may_be_zero)
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "%s.%s = 0 (expected > 0)",
                                r->section, r->key);
    }
    const vc_pzm_params *q = &p->pzm;
    if (p->key_bottom_m > p->key_dip_m)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "key.bottom must lie within key.dip");
    if (q->lip_p < 1.0 || q->loop_p < 1.0 || p->str_p < 1.0)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "contact exponents must be >= 1 (C1 contact onset)");
    if (q->loop_arm_m > p->h_strike_arm_m || p->h_com_arm_m > p->h_strike_arm_m)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "loop.arm and hammer.com_arm must lie within hammer.strike_arm");
    return VC_OK;
}

vc_status vc_action_validate(const vc_action_params *p, vc_error *err)
{
    if (p->kind == VC_ACTION_PZM)
        return validate_pzm(p, err);
    if (p->kind != VC_ACTION_GRAND)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "unknown action kind %d", (int)p->kind);
    for (int i = 0; i < N_ROWS; i++) {
        double v = *(const double *)((const char *)p + rows[i].off);
        if (!isfinite(v))
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "%s.%s is not set or not finite",
                                rows[i].section, rows[i].key);
        int may_be_zero = strstr(rows[i].key, "alpha") || strstr(rows[i].key, "friction") ||
                          !strcmp(rows[i].key, "free_height") || !strcmp(rows[i].key, "balance") ||
                          !strcmp(rows[i].key, "preload") || !strcmp(rows[i].section, "repetition") ||
                          !strcmp(rows[i].key, "hold");
        if (strcmp(rows[i].key, "friction_regularisation") == 0)
            may_be_zero = 0;
        if (v < 0.0 && strcmp(rows[i].key, "balance") != 0 && strcmp(rows[i].key, "free_height") != 0)
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "%s.%s = %g (expected >= 0)",
                                rows[i].section, rows[i].key, v);
        if (v == 0.0 && !may_be_zero)
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "%s.%s = 0 (expected > 0)",
                                rows[i].section, rows[i].key);
    }
    if (p->letoff_m >= p->h_blow_m || p->rep_drop_m >= p->h_blow_m)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "jack.letoff %g m and repetition.drop %g m must be below hammer.blow %g m",
                            p->letoff_m, p->rep_drop_m, p->h_blow_m);
    if (p->key_bottom_m > p->key_dip_m || p->d_engage_m >= p->key_dip_m)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "key.bottom and damper.engage must lie within key.dip");
    if (p->bc_arm_fraction >= 1.0)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "backcheck.engage must be below 1");
    if (p->cap_p < 1.0 || p->jack_p < 1.0 || p->str_p < 1.0 || p->bc_p < 1.0 || p->d_p < 1.0 ||
        p->rail_p < 1.0)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "contact exponents must be >= 1 (C1 contact onset)");
    return VC_OK;
}
