/* haptic.c - the haptic simulator behind `vcoil haptic`: the key, Hall pair, filter, real-time action model,
 * eq. 8, drive and coil in closed loop against the acoustic action (seed 000, 3.3-3.4,
 * Figs. 19-23), and the loop's passivity. Model, conventions and figures:
 * docs/haptic.md. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "haptic/haptic.h"
#include "core/clock.h"
#include "core/consts.h"
#include "core/csv.h"
#include "device/device.h"
#include "plot/plot.h"
#include "transient/transient.h"

#define G VC_GRAVITY_M_PER_S2
#define FINGER_RAMP_S 0.005  /* finger force rise */
#define FINGER_LIFT_N 0.5    /* the finger's pull after the hold (lifts off the key) */
#define FINGER_REST_M 0.02   /* the finger stops 20 mm above the key's rest */
#define QCAP 16              /* pending commands (delay / update period < QCAP) */

static const char *const drive_names[] = {"dip", "press", "finger"};

vc_status vc_haptic_drive_parse(const char *s, vc_haptic_drive *out, vc_error *err)
{
    for (int i = 0; i < 3; i++)
        if (strcmp(s, drive_names[i]) == 0) {
            *out = (vc_haptic_drive)i;
            return VC_OK;
        }
    return vc_error_set(err, VC_ERR_USAGE, NULL, 0, "--drive: '%s' is not dip, press or finger", s);
}

const char *vc_haptic_drive_str(vc_haptic_drive d)
{
    return (int)d >= 0 && (int)d < 3 ? drive_names[d] : "unknown";
}

void vc_haptic_opts_default(vc_haptic_opts *o)
{
    memset(o, 0, sizeof *o);
    o->drive = VC_HAPTIC_DIP;
    o->speed_m_per_s = 0.01;
    o->velocity_m_per_s = 0.3;
    o->hold_s = 0.2;
    o->force_N = 5.0;
    /* assumed finger: fingertip pulp about 5 kN/m with 5 N s/m, 20 g effective
     * fingertip/hand mass behind it (docs/haptic.md) */
    o->finger_k_N_per_m = 5e3;
    o->finger_c_N_s_per_m = 5.0;
    o->finger_mass_kg = 0.02;
    o->finger_hold_s = 0.3;
    o->key_inertia_kg_m2 = 0.0; /* the action file's key.inertia */
    /* off: on the M4F the coupled step takes the grand's worst update to 297 us, over
     * its 250 us (docs/haptic.md, "The key inside the step") */
    o->model_key_mass_kg = 0.0;
    o->delay_s = -1.0;
    o->lead_s = -1.0; /* auto: the loop's mean delay, delay + half an update */
    o->felt_scale = 1.0;
    o->po_damping_N_s_per_m = -1.0; /* auto: (m_key + m_coil) / (2 T) at the coil */
    o->wall_at_m = 0.005;
    vc_ctl_opts_default(&o->co);
    /* the simulated bridge is averaged without dead time: no compensation */
    o->co.dead_comp = 0;
}

void vc_haptic_free(vc_haptic_result *r)
{
    double **a[] = {&r->t_s, &r->X_m, &r->X_ref_m, &r->F_hap_N, &r->F_hap_ref_N, &r->F_mod_N,
                    &r->F_act_calc_N, &r->F_act_N, &r->i_A, &r->D_m, &r->D_ref_m,
                    &r->kfx_y, &r->kfx_k};
    for (size_t k = 0; k < sizeof a / sizeof a[0]; k++) {
        free(*a[k]);
        *a[k] = NULL;
    }
    r->n = 0;
    r->kfx_n = 0;
}

/* ---- set-up ---- */

typedef struct {
    const vc_haptic_opts *o;
    vc_haptic_result *r;
    vc_tran_params pl;
    vc_keymotion km;
    int positional;          /* dip / press: key motion imposed */
    double t_end, h, Lf, ra, m_key, m_c;
    int nsub;                /* simulation steps per sensor sample */
} hctx;

static vc_status load_action(const vc_design *d, const vc_haptic_opts *o, vc_action_params *ap,
                             vc_error *err)
{
    vc_action_params_default(ap);
    const char *path = o->action;
    if (!path && d->files.action[0]) {
        struct stat st; /* stat, not fopen: a FIFO would block the open */
        if (stat(d->files.action, &st) == 0)
            path = d->files.action;
    }
    return path ? vc_action_load(path, ap, err) : VC_OK;
}

/* A dip to the key's full travel at speed v and back (ramps 0.2 s at 0.01 m/s, shorter
 * for faster touches so the cruise covers most of the travel). */
static vc_status dip_motion(const vc_action_params *ap, double v, double hold, vc_keymotion *km,
                            vc_error *err)
{
    vc_keymotion_init(km);
    double ramp = fmin(0.2, 0.2 * ap->key_dip_m / v);
    vc_status st = vc_keymotion_add(km, 0.05, 0.0, err);
    if (st == VC_OK)
        st = vc_keymotion_move_to(km, ap->key_dip_m, v, ramp, 0.5 * ramp, err);
    if (st == VC_OK)
        st = vc_keymotion_add(km, hold, 0.0, err);
    if (st == VC_OK)
        st = vc_keymotion_move_to(km, 0.0, v, ramp, 0.5 * ramp, err);
    if (st == VC_OK)
        st = vc_keymotion_add(km, 0.2, 0.0, err);
    return st;
}

/* A pressed touch (accelerating over 70 % of the travel, seed 001 4.1.4) reaching v at
 * the key bed, held, then released at 0.2 m/s. */
static vc_status press_motion(const vc_action_params *ap, double v, vc_keymotion *km, vc_error *err)
{
    vc_keymotion_init(km);
    double dip = ap->key_dip_m;
    vc_status st = vc_keymotion_add(km, 0.005, 0.0, err);
    if (st == VC_OK)
        st = vc_keymotion_move_to(km, dip, v, 1.4 * dip / v, 0.003, err);
    if (st == VC_OK)
        st = vc_keymotion_add(km, 0.15, 0.0, err);
    if (st == VC_OK)
        st = vc_keymotion_move_to(km, 0.0, 0.2, 0.005, 0.005, err);
    if (st == VC_OK)
        st = vc_keymotion_add(km, 0.1, 0.0, err);
    return st;
}

/* The drive: the imposed key motion (dip, press) or the finger's checked parameters. */
static vc_status drive_motion(const vc_haptic_opts *o, const vc_action_params *ap, hctx *c,
                              vc_error *err)
{
    c->positional = o->drive != VC_HAPTIC_FINGER;
    if (o->drive == VC_HAPTIC_DIP) {
        if (!(o->speed_m_per_s > 0) || !(o->hold_s >= 0))
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "dip speed %g m/s must be > 0",
                                o->speed_m_per_s);
        return dip_motion(ap, o->speed_m_per_s, o->hold_s, &c->km, err);
    }
    if (o->drive == VC_HAPTIC_PRESS) {
        if (!(o->velocity_m_per_s > 0))
            return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "press velocity %g m/s must be > 0",
                                o->velocity_m_per_s);
        return press_motion(ap, o->velocity_m_per_s, &c->km, err);
    }
    if (!(o->force_N > 0) || !(o->finger_k_N_per_m > 0) || !(o->finger_c_N_s_per_m >= 0) ||
        !(o->finger_mass_kg > 0) || !(o->finger_hold_s > 0))
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "finger force %g N, k %g N/m, c %g N s/m, mass %g kg, hold %g s",
                            o->force_N, o->finger_k_N_per_m, o->finger_c_N_s_per_m,
                            o->finger_mass_kg, o->finger_hold_s);
    return VC_OK;
}

/* The passivity controller's cap (vc_fw_params): the controller's damper b acts on the
 * key and the coil (mass m at the coil) one update late, v_k+1 = v_k - (b T / m) v_k-1,
 * whose roots z^2 - z + b T / m = 0 leave the unit circle at b = m / T; the default takes
 * half of it, a gain margin of 2 (|z| = 0.71 per update; docs/haptic.md, section 3). */
static double po_cap(const vc_haptic_opts *o, double m_kg, const vc_fw_params *fw)
{
    return o->po_damping_N_s_per_m >= 0 ? o->po_damping_N_s_per_m
                                        : 0.5 * m_kg / fw->update_period_s;
}

/* The plant and the firmware's parameters (vc_fw_params): the device's, the design's
 * measured Kf(x), the options' rate, delay, filter window, and --ideal's perfect plant. */
static vc_status setup_plant(const vc_design *d, const vc_haptic_opts *o, hctx *c, vc_error *err)
{
    vc_haptic_result *r = c->r;
    vc_status st = VC_OK;
    vc_ctl_opts co = o->co;
    /* the design's measured Kf(x) (plant.kfx): the plant's, and the controller
     * compensates with it, as the transient and the header do (docs/fit.md) */
    if (!o->ideal && (st = vc_ctl_design_kfx(d, r->kfx_from, sizeof r->kfx_from, &r->kfx_n,
                                             &r->kfx_y, &r->kfx_k, err)) != VC_OK)
        return st;
    if (r->kfx_n > 0) {
        co.kfx_n = r->kfx_n;
        co.kfx_y_m = r->kfx_y;
        co.kfx_N_per_A = r->kfx_k;
    }
    /* the device's plant and controller (device.h): the FEM's Kf and L where [plant] /
     * [control] leave them auto, the numbers transient and the header use */
    vc_device *own = NULL;
    if (!o->device && (st = vc_device_new(d, NULL, &own, err)) != VC_OK)
        return st;
    st = vc_ctl_from_device(o->device ? o->device : own, &co, &r->fw, &c->pl, err);
    vc_device_free(&own);
    if (st != VC_OK)
        return st;
    c->pl.kfx_n = r->kfx_n;
    c->pl.kfx_y_m = r->kfx_y;
    c->pl.kfx_N_per_A = r->kfx_k;
    vc_fw_params *fw = &r->fw;
    if (o->update_rate_Hz > 0) {
        fw->update_period_s = 1.0 / o->update_rate_Hz;
        c->pl.update_rate_Hz = o->update_rate_Hz;
    }
    if (o->delay_s >= 0)
        c->pl.delay_s = o->delay_s;
    if (o->filter_window > 0) {
        fw->window = o->filter_window;
        if (vc_fw_lr_weights(fw->window, co.lr_degree, fw->sample_period_s, fw->lr_wx, fw->lr_wv,
                             fw->lr_wa) != 0)
            return vc_error_set(err, VC_ERR_USAGE, "--window", 0, "%d samples are too few for the "
                                "degree-%d regression (expected %d..%d; --filter lr1 from 3)",
                                o->filter_window, co.lr_degree, co.lr_degree + 2, VC_FW_MAX_WINDOW);
    }
    if (c->pl.delay_s * c->pl.update_rate_Hz > QCAP - 2)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "delay %g s spans too many updates",
                            c->pl.delay_s);
    if (o->ideal) {
        /* perfect plant and sensors: the plant is what the controller believes */
        c->pl.noise_m = 0;
        c->pl.adc_bits = 0;
        c->pl.r_ref_ohm = fw->r_ohm;
        c->pl.alpha_per_K = 0;
        c->pl.l_H = fw->l_H;
        c->pl.kf_N_per_A = fw->kf_N_per_A;
        c->pl.mass_kg = fw->mass_kg;
        fw->kfx_n = 0;
    }
    fw->zoh_E = exp(-fw->update_period_s * fw->r_ohm / fw->l_H);
    return VC_OK;
}

/* The record over [0, c->t_end] at its step, every series allocated (the count bounded
 * first). */
static vc_status setup_record(const vc_haptic_opts *o, hctx *c, vc_error *err)
{
    vc_haptic_result *r = c->r;
    r->dt_s = o->drive == VC_HAPTIC_DIP ? 1e-3 : 1e-4;
    if (!(c->t_end > 0 && c->t_end <= 600)) /* the record's count fits an int, bounded before use */
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "the drive lasts %g s (0..600 s): a faster speed or a shorter hold",
                            c->t_end);
    r->n = (int)floor(c->t_end / r->dt_s + 1e-9) + 1;
    size_t sz = (size_t)r->n * sizeof(double);
    double **a[] = {&r->t_s, &r->X_m, &r->X_ref_m, &r->F_hap_N, &r->F_hap_ref_N, &r->F_mod_N,
                    &r->F_act_calc_N, &r->F_act_N, &r->i_A, &r->D_m, &r->D_ref_m};
    for (size_t k = 0; k < sizeof a / sizeof a[0]; k++)
        if (!(*a[k] = calloc(1, sz)))
            return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory for %d samples", r->n);
    for (int i = 0; i < r->n; i++)
        r->t_s[i] = i * r->dt_s;
    return VC_OK;
}

static vc_status setup(const vc_design *d, const vc_haptic_opts *o, hctx *c, vc_error *err)
{
    vc_haptic_result *r = c->r;
    vc_status st = load_action(d, o, &r->ap, err);
    if (st != VC_OK)
        return st;
    const vc_action_params *ap = &r->ap; /* the grand or Stein's PZM (vc_fw_action) */
    double I_key = o->key_inertia_kg_m2 > 0 ? o->key_inertia_kg_m2 : ap->key_inertia;
    if (!(I_key > 0) || !(o->felt_scale > 0))
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0,
                            "key inertia %g kg m2 and felt scale %g must be > 0", I_key,
                            o->felt_scale);
    if ((st = setup_plant(d, o, c, err)) != VC_OK)
        return st;
    vc_fw_params *fw = &r->fw;
    if ((st = vc_ctl_action_params(ap, 0.0, &r->fap, err)) != VC_OK)
        return st;
    for (int k = 0; k < 6; k++)
        r->fap.cK[k] *= o->felt_scale;
    r->kf_plant = c->pl.kf_N_per_A;
    r->r_plant = c->pl.r_ref_ohm * (1.0 + c->pl.alpha_per_K * (c->pl.ambient_K - c->pl.t_ref_K));
    r->l_plant = c->pl.l_H;
    r->m_coil = c->pl.mass_kg;
    c->Lf = ap->key_front_arm_m;
    c->ra = ap->key_actuator_arm_m;
    c->m_key = I_key / (c->Lf * c->Lf);
    c->m_c = r->m_coil;
    double kc = c->ra / c->Lf;
    if ((st = vc_ctl_action_key(&r->fap, c->m_key + c->m_c * kc * kc, o->model_key_mass_kg,
                                err)) != VC_OK)
        return st;
    /* the simulation step: the semi-implicit bound, so the acoustic reference (and the
     * key, the coil) stay resolved whatever step the firmware stepper takes */
    c->nsub = (int)ceil(fw->sample_period_s / vc_ctl_action_substep(ap, VC_CTL_ACTION_F_MAX_N) -
                        1e-9);
    if (c->nsub < 1)
        c->nsub = 1;
    c->h = fw->sample_period_s / c->nsub;
    if ((st = drive_motion(o, ap, c, err)) != VC_OK)
        return st;
    c->t_end = c->positional ? vc_keymotion_end(&c->km) : FINGER_RAMP_S + o->finger_hold_s + 0.25;
    if ((st = setup_record(o, c, err)) != VC_OK)
        return st;
    r->latency_s = fw->update_period_s + c->pl.delay_s;
    return VC_OK;
}

/* ---- the key's own forces (profiles/action.c action_record: key bed, bushings, leads)
 * plus its rest on the back rail (same felt as the key bed). alpha: the felts'
 * Hunt-Crossley damping (s/m) where the key moves freely (finger drive: the cushion's,
 * assumed, so a released key does not bounce on a lossless felt); 0 for the imposed
 * motions, as action.c's front force. ---- */

static double key_force(const vc_action_params *ap, double X, double V, double alpha)
{
    double kb = X > ap->key_bottom_m ? ap->key_bottom_k * pow(X - ap->key_bottom_m, 1.5) : 0.0;
    double rest = X < 0.0 ? -ap->key_bottom_k * pow(-X, 1.5) : 0.0;
    kb = fmax(kb * (1.0 + 1.5 * alpha * V), 0.0);
    rest = fmin(rest * (1.0 - 1.5 * alpha * V), 0.0);
    double kf = ap->key_friction_N * tanh(V / (ap->omega_eps * ap->key_front_arm_m));
    return kb + rest + kf - ap->key_balance_kg * G;
}

static double finger_source(const vc_haptic_opts *o, double t)
{
    if (t < FINGER_RAMP_S)
        return o->force_N * t / FINGER_RAMP_S;
    if (t < FINGER_RAMP_S + o->finger_hold_s)
        return o->force_N;
    return -FINGER_LIFT_N;
}

/* Finger contact force (compressive only) and one semi-implicit step of the finger. */
static double finger_contact(const vc_haptic_opts *o, double z, double zv, double X, double V)
{
    double f = o->finger_k_N_per_m * (z - X) + o->finger_c_N_s_per_m * (zv - V);
    return z > X && f > 0 ? f : 0.0;
}

static void finger_step(const vc_haptic_opts *o, double t, double h, double Fc, double *z,
                        double *zv)
{
    *zv += h * (finger_source(o, t) - Fc) / o->finger_mass_kg;
    *z += h * *zv;
    if (*z < -FINGER_REST_M) {
        *z = -FINGER_REST_M;
        *zv = 0.0;
    }
}

/* A virtual wall instead of the action (Z-width): K (X - at) at the front, as F_mod at
 * the coil. */
typedef struct {
    double K, at, k; /* k: L_f / r_a */
} wall;

static double wall_fmod(double t, double x, double v, double a, void *user)
{
    (void)t;
    (void)v;
    (void)a;
    const wall *w = user;
    double X = x * w->k;
    return X > w->at ? w->K * (X - w->at) * w->k : 0.0;
}

/* Hall pair, noise, ADC (transient/transient.h's sensor model) into the loop. */
typedef struct {
    unsigned long long s;
} rng;

static double rng_u01(rng *g)
{
    /* splitmix64 (Steele, Lea & Flood, OOPSLA 2014) */
    unsigned long long z = (g->s += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    z ^= z >> 31;
    return ((double)(z >> 11) + 0.5) / 9007199254740992.0;
}

static double rng_normal(rng *g)
{
    /* Box-Muller */
    double u1 = rng_u01(g), u2 = rng_u01(g);
    return sqrt(-2.0 * log(u1)) * cos(2.0 * VC_PI * u2);
}

static void sample(const vc_tran_params *p, vc_fw *fw, rng *g, double x, FILE *trace)
{
    double sd = sqrt(2.0) * p->noise_m;
    double nf = sd > 0 ? sd * rng_normal(g) : 0, nr = sd > 0 ? sd * rng_normal(g) : 0;
    if (p->adc_bits > 0) {
        double adc_max = ldexp(1.0, p->adc_bits) - 1.0;
        double vfs = p->adc_fullscale_V, lsb = vfs / (adc_max + 1.0);
        double uf = vfs * (0.5 + (x + nf - p->hall_center_m) / p->range_m);
        double ur = vfs * (0.5 - (x + nr - p->hall_center_m) / p->range_m);
        double cf = fmin(fmax(floor(uf / lsb), 0.0), adc_max);
        double cr = fmin(fmax(floor(ur / lsb), 0.0), adc_max);
        vc_fw_sample(fw, (int)cf, (int)cr);
        if (trace)
            fprintf(trace, "S %d %d\n", (int)cf, (int)cr);
    } else {
        vc_fw_sample_position(fw, x + 0.5 * (nf + nr));
        if (trace)
            fprintf(trace, "P %a\n", x + 0.5 * (nf + nr));
    }
}

/* Linear interpolation of a recorded series at t. */
static double at_time(const vc_haptic_result *r, const double *y, double t)
{
    double u = t / r->dt_s;
    if (!(u > 0))
        return y[0];
    if (u >= r->n - 1) /* before the cast: a huge t would overflow the int */
        return y[r->n - 1];
    int i = (int)u;
    return y[i] + (u - i) * (y[i + 1] - y[i]);
}

/* ---- the device in closed loop ---- */

/* The loop's state between its steps: the firmware and the force it renders (the
 * real-time action or a virtual wall), the commands on their way to the bridge, the
 * coil current, the key (and finger), the energies and the record cursor. */
typedef struct {
    vc_fw *fw;
    vc_fw_action *act;
    wall wl;
    vc_fw_fmod_fn fmod;
    void *fuser;
    rng g;
    vc_fw_out out;
    double k_cf, m_eq, R, L, Kf, Vs;   /* k_cf: front -> coil */
    double q_t[QCAP], q_u[QCAP];       /* pending commands: due time, duty */
    int q_head, q_n;
    double T, next_upd;                /* update period, next update's time */
    double V_app, i, i0;               /* bridge voltage, current, current at t = 0 */
    double X, V, A, z, zv;             /* key front, finger */
    double last_Fmod, last_Fact, F_dev, F_contact;
    int rec;                           /* next sample of the record */
    FILE *trace;                       /* the record for the target's replay, or NULL */
    char trace_tmp[4096];              /* written here, renamed to o->trace at the end */
    double worst;                      /* the slowest update's wall time */
} dev;

/* The firmware and the action model, the rendered force, and a settled start: the
 * filter full of the rest position, the first command held from t = 0 and the current
 * at its steady state. */
static vc_status dev_start(hctx *c, dev *s, vc_error *err)
{
    const vc_haptic_opts *o = c->o;
    vc_haptic_result *r = c->r;
    const vc_tran_params *pl = &c->pl;
    memset(s, 0, sizeof *s);
    s->fw = malloc(sizeof *s->fw);
    s->act = malloc(sizeof *s->act);
    if (!s->fw || !s->act)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    if (vc_fw_action_init(s->act, &r->fap) != 0)
        return vc_error_set(err, VC_ERR_NUMERIC, NULL, 0,
                            "real-time action model: rest not found (felts too soft?)");
    /* delay compensation: the action runs ahead of the newest sample, along the filter's
     * quadratic, by the loop's mean delay, the transport delay plus half an update (a
     * zero-order hold delays by T/2 on average; Franklin, Powell & Workman, Digital
     * Control of Dynamic Systems, 3rd ed., 1998, 6.3), so the rendered felts are not
     * springs seen late (a delayed spring K puts K tau v^2 into the key; docs/haptic.md) */
    r->lead_s = o->lead_s >= 0 ? o->lead_s : c->pl.delay_s + 0.5 * r->fw.update_period_s;
    s->act->lead_s = (vc_fw_real)r->lead_s;
    r->fw.po_damping_max_N_s_per_m =
        po_cap(o, c->m_key * c->Lf * c->Lf / (c->ra * c->ra) + c->m_c, &r->fw);
    if (o->trace) {
        /* the record for make target (docs/firmware.md): the lead, then every sample and
         * update as the target's replay reads them; written whole or not at all */
        if (snprintf(s->trace_tmp, sizeof s->trace_tmp, "%s.tmp", o->trace) >=
                (int)sizeof s->trace_tmp ||
            !(s->trace = fopen(s->trace_tmp, "w")))
            return vc_error_set(err, VC_ERR_IO, o->trace, 0, "cannot write the trace");
        fprintf(s->trace, "# vcoil haptic --trace: L lead | S front rear | U t F_mod u\nL %a\n",
                r->lead_s);
    }
    vc_fw_init(s->fw, &r->fw);
    s->wl = (wall){o->wall_k_N_per_m, o->wall_at_m, c->Lf / c->ra};
    if (o->wall_k_N_per_m > 0 && o->wall_at_m < 0) {
        /* auto: the wall where the full dip asks for half the drive's force, so the
         * current limit does not clip it (a clipped wall is a constant force) */
        double F_lim = r->fw.kf_N_per_A * r->fw.current_max_A * c->ra / c->Lf;
        s->wl.at = r->ap.key_dip_m - 0.5 * F_lim / o->wall_k_N_per_m;
    }
    s->fmod = o->wall_k_N_per_m > 0 ? wall_fmod : vc_fw_action_fmod;
    s->fuser = o->wall_k_N_per_m > 0 ? (void *)&s->wl : (void *)s->act;
    s->g = (rng){pl->seed};
    s->k_cf = c->ra / c->Lf;
    s->m_eq = c->m_key + c->m_c * s->k_cf * s->k_cf;
    s->R = r->r_plant;
    s->L = r->l_plant;
    s->Kf = r->kf_plant;
    s->Vs = pl->supply_V;
    for (int k = 0; k < r->fw.window + 1; k++)
        sample(pl, s->fw, &s->g, 0.0, s->trace);
    double u = vc_fw_update(s->fw, 0.0, s->fmod, s->fuser, &s->out);
    if (s->trace)
        fprintf(s->trace, "U %a %a %a\n", 0.0, (double)s->out.F_mod_N, (double)u);
    r->updates = 1;
    s->V_app = u * s->Vs;
    s->i = s->V_app / s->R;
    s->T = r->fw.update_period_s;
    s->next_upd = s->T;
    s->last_Fmod = s->out.F_mod_N;
    s->last_Fact = s->out.F_act_N;
    s->F_dev = s->Kf * s->i;
    s->i0 = s->i;
    return VC_OK;
}

/* The command that is due, then the coil over [t0, t0 + h]: the exact RL step with
 * w = -v_coil (the force resists the press) and the energies it moves. */
static void dev_coil(hctx *c, dev *s, double t0)
{
    vc_haptic_result *r = c->r;
    while (s->q_n > 0 && s->q_t[s->q_head] <= t0 + 1e-12) {
        s->V_app = s->q_u[s->q_head] * s->Vs;
        s->q_head = (s->q_head + 1) % QCAP;
        s->q_n--;
    }
    double vcoil = s->k_cf * s->V, acoil = s->k_cf * s->A;
    if (c->pl.kfx_n >= 2) /* Kf at the coil's travel, k_cf X in the press direction */
        s->Kf = vc_tran_plant_kf(&c->pl, s->k_cf * s->X);
    double ints[3];
    double i1 = vc_tran_rl_step(s->i, c->h, s->V_app, s->R, s->L, s->Kf, -vcoil, -acoil, ints);
    r->E_in_J += s->V_app * ints[0];
    r->E_joule_J += s->R * ints[1];
    r->E_mech_J += s->Kf * (-vcoil * ints[0] - acoil * ints[2]);
    s->F_dev = s->Kf * ints[0] / c->h;
    s->i = i1;
}

/* The key at t1: imposed (dip, press) or moved by the finger, the device and its own
 * forces (semi-implicit Euler); then the key bushings' work (their dissipation, < 0). */
static void dev_key(hctx *c, dev *s, double t0, double t1)
{
    const vc_haptic_opts *o = c->o;
    vc_haptic_result *r = c->r;
    const vc_action_params *ap = &r->ap;
    if (c->positional) {
        vc_keymotion_eval(&c->km, t1, &s->X, &s->V, &s->A);
    } else {
        s->F_contact = finger_contact(o, s->z, s->zv, s->X, s->V);
        double F = s->F_contact - key_force(ap, s->X, s->V, ap->cap_alpha) -
                   s->k_cf * (s->F_dev + c->m_c * G);
        double A1 = F / s->m_eq;
        finger_step(o, t0, c->h, s->F_contact, &s->z, &s->zv);
        s->V += c->h * A1;
        s->X += c->h * s->V;
        s->A = A1;
    }
    r->W_key_J -= ap->key_friction_N * tanh(s->V / (ap->omega_eps * c->Lf)) * s->V * c->h;
}

/* Step k's sensor sample (every nsub steps), then the update that is due at t1, its
 * command queued for t1 + delay. */
static void dev_update(hctx *c, dev *s, long k, double t1)
{
    vc_haptic_result *r = c->r;
    if ((k + 1) % c->nsub == 0)
        sample(&c->pl, s->fw, &s->g, s->k_cf * s->X, s->trace);
    if (t1 < s->next_upd - 1e-12)
        return;
    double w0 = vc_clock_s();
    double uu = vc_fw_update(s->fw, t1, s->fmod, s->fuser, &s->out);
    double dt = vc_clock_s() - w0;
    if (s->trace)
        fprintf(s->trace, "U %a %a %a\n", t1, (double)s->out.F_mod_N, uu);
    s->worst = dt > s->worst ? dt : s->worst;
    r->updates++;
    if (s->out.saturated)
        r->n_saturated++;
    s->last_Fmod = s->out.F_mod_N;
    s->last_Fact = s->out.F_act_N;
    if (s->q_n < QCAP) {
        int slot = (s->q_head + s->q_n) % QCAP;
        s->q_t[slot] = t1 + c->pl.delay_s;
        s->q_u[slot] = uu;
        s->q_n++;
    }
    s->next_upd += s->T;
}

/* Record sample s->rec from the state (all but F_haptic). */
static void dev_row(hctx *c, dev *s)
{
    vc_haptic_result *r = c->r;
    int k = s->rec;
    r->X_m[k] = s->X;
    r->F_mod_N[k] = s->last_Fmod;
    r->F_act_calc_N[k] = s->last_Fact;
    r->F_act_N[k] = s->Kf * s->i;
    r->i_A[k] = s->i;
    r->D_m[k] = vc_fw_action_hammer_distance(s->act);
}

/* The record's samples up to t1; F_haptic is the force the driver needs: the finger's
 * contact, or for an imposed motion the key's inertia, own forces and the coil's. */
static void dev_record(hctx *c, dev *s, double t1)
{
    vc_haptic_result *r = c->r;
    for (; s->rec < r->n && r->t_s[s->rec] <= t1 + 1e-12; s->rec++) {
        dev_row(c, s);
        if (c->positional)
            r->F_hap_N[s->rec] = c->m_key * s->A + key_force(&r->ap, s->X, s->V, 0.0) +
                                 s->k_cf * (s->Kf * s->i + c->m_c * (s->k_cf * s->A + G));
        else
            r->F_hap_N[s->rec] = s->F_contact;
    }
}

/* After the last step: the device's work, the record's tail, the rendered action's
 * events. */
static void dev_finish(hctx *c, dev *s)
{
    vc_haptic_result *r = c->r;
    /* the coil mass's work on the key over the run: -(kinetic + potential change) */
    double xc0 = 0, vc0 = 0, xc1 = s->k_cf * s->X, vc1 = s->k_cf * s->V;
    double W_mass = -(0.5 * c->m_c * (vc1 * vc1 - vc0 * vc0) + c->m_c * G * (xc1 - xc0));
    r->W_dev_J = r->E_mech_J + W_mass;
    r->dE_mag_J = 0.5 * s->L * (s->i * s->i - s->i0 * s->i0);
    for (; s->rec < r->n; s->rec++) { /* the grid's last point beyond the final step */
        dev_row(c, s);
        r->F_hap_N[s->rec] = r->F_hap_N[s->rec - 1];
    }
    r->worst_update_s = s->worst;
    r->action_substeps = s->act->substeps;
    const vc_fw_action_events *ev = &s->act->ev;
    r->ph_dev_m[VC_HAPTIC_PH_B] = ev->t_damper >= 0 ? at_time(r, r->X_m, ev->t_damper) : -1;
    r->ph_dev_m[VC_HAPTIC_PH_C] = ev->n_trip > 0 ? at_time(r, r->X_m, ev->t_trip[0]) : -1;
    r->t_letoff_s = ev->n_letoff > 0 ? ev->t_letoff[0] : -1;
    r->v_letoff = ev->n_letoff > 0 ? ev->v_letoff[0] : 0;
    r->t_strike_s = ev->n_strike > 0 ? ev->t_strike[0] : -1;
    r->v_strike = ev->n_strike > 0 ? ev->v_strike[0] : 0;
}

/* The closed loop at the simulation step h: coil, key, sensors and updates, record. */
static vc_status run_device(hctx *c, vc_error *err)
{
    dev *s = malloc(sizeof *s);
    if (!s)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    vc_status st = dev_start(c, s, err);
    if (st == VC_OK) {
        long nstep = (long)ceil(c->t_end / c->h - 1e-9);
        for (long k = 0; k < nstep; k++) {
            double t0 = k * c->h, t1 = (k + 1) * c->h;
            dev_coil(c, s, t0);
            dev_key(c, s, t0, t1);
            dev_update(c, s, k, t1);
            dev_record(c, s, t1);
        }
        dev_finish(c, s);
    }
    if (s->trace) {
        int bad = fclose(s->trace) != 0;
        if (st == VC_OK && (bad || rename(s->trace_tmp, c->o->trace) != 0))
            st = vc_error_set(err, VC_ERR_IO, c->o->trace, 0, "cannot write the trace");
        if (st != VC_OK)
            remove(s->trace_tmp);
    }
    free(s->fw);
    free(s->act);
    free(s);
    return st;
}

/* ---- the acoustic reference ---- */

/* Dip and press: the adaptive model under the same key motion. */
static vc_status run_reference_adaptive(hctx *c, vc_error *err)
{
    vc_haptic_result *r = c->r;
    vc_action_sim_opts so;
    vc_action_sim_opts_default(&so);
    so.dt_s = r->dt_s;
    so.t_end_s = (r->n - 1) * r->dt_s;
    vc_action_result *ar = NULL;
    vc_status st = vc_action_simulate(&r->ap, &c->km, &so, &ar, err);
    if (st != VC_OK)
        return st;
    int n = ar->profile->n < r->n ? ar->profile->n : r->n;
    double W = 0;
    for (int k = 0; k < n; k++) {
        double X, V, A;
        vc_keymotion_eval(&c->km, r->t_s[k], &X, &V, &A);
        r->X_ref_m[k] = ar->x_front_m[k];
        /* F_front_N = action + key bushings + key bed - leads (action.c) */
        r->F_hap_ref_N[k] = c->m_key * A + ar->F_front_N[k] +
                            (X < 0.0 ? -r->ap.key_bottom_k * pow(-X, 1.5) : 0.0);
        r->D_ref_m[k] = ar->hammer_dist_m[k];
        if (k > 0) {
            double dX = ar->x_front_m[k] - ar->x_front_m[k - 1];
            W -= 0.5 * (ar->F_front_action_N[k] + ar->F_front_action_N[k - 1]) * dX;
        }
    }
    for (int k = n; k < r->n; k++) {
        r->X_ref_m[k] = r->X_ref_m[n - 1];
        r->F_hap_ref_N[k] = r->F_hap_ref_N[n - 1];
        r->D_ref_m[k] = r->D_ref_m[n - 1];
    }
    r->W_ref_J = W;
    const vc_action_events *ev = &ar->ev;
    r->ph_ref_m[VC_HAPTIC_PH_B] = ev->t_damper >= 0 ? at_time(r, r->X_ref_m, ev->t_damper) : -1;
    r->ph_ref_m[VC_HAPTIC_PH_C] = ev->n_trip > 0 ? at_time(r, r->X_ref_m, ev->t_trip[0]) : -1;
    r->t_letoff_ref_s = ev->n_letoff > 0 ? ev->t_letoff[0] : -1;
    r->v_letoff_ref = 0;
    r->t_strike_ref_s = ev->n_strike > 0 ? ev->t_strike[0] : -1;
    r->v_strike_ref = ev->n_strike > 0 ? ev->v_strike[0] : 0;
    vc_action_result_free(&ar);
    return VC_OK;
}

/* Finger: the same finger on the acoustic key, the action equations (vc_fw_action, the
 * design's felts) coupled to the key at the simulation step, no device. */
static vc_status run_reference_finger(hctx *c, vc_error *err)
{
    const vc_haptic_opts *o = c->o;
    vc_haptic_result *r = c->r;
    vc_fw_action_params fap;
    vc_status st = vc_ctl_action_params(&r->ap, 0.0, &fap, err);
    if (st != VC_OK)
        return st;
    if (fap.h_max_s < c->h)
        fap.h_max_s = c->h;
    vc_fw_action *act = malloc(sizeof *act);
    if (!act)
        return vc_error_set(err, VC_ERR_NOMEM, NULL, 0, "out of memory");
    if (vc_fw_action_init(act, &fap) != 0) {
        free(act);
        return vc_error_set(err, VC_ERR_NUMERIC, NULL, 0, "action rest not found");
    }
    double X = 0, V = 0, z = 0, zv = 0, W = 0, Fc = 0;
    double Fa = act->F_front;
    long nstep = (long)ceil(c->t_end / c->h - 1e-9);
    int rec = 0;
    for (long k = 0; k < nstep; k++) {
        double t0 = k * c->h, t1 = (k + 1) * c->h;
        Fc = finger_contact(o, z, zv, X, V);
        double A = (Fc - key_force(&r->ap, X, V, r->ap.cap_alpha) - Fa) / c->m_key;
        finger_step(o, t0, c->h, Fc, &z, &zv);
        double Xo = X;
        V += c->h * A;
        X += c->h * V;
        Fa = vc_fw_action_step(act, c->h, X, V);
        W -= Fa * (X - Xo);
        while (rec < r->n && r->t_s[rec] <= t1 + 1e-12) {
            r->X_ref_m[rec] = X;
            r->F_hap_ref_N[rec] = Fc;
            r->D_ref_m[rec] = vc_fw_action_hammer_distance(act);
            rec++;
        }
    }
    for (; rec < r->n; rec++) {
        r->X_ref_m[rec] = X;
        r->F_hap_ref_N[rec] = Fc;
        r->D_ref_m[rec] = vc_fw_action_hammer_distance(act);
    }
    r->W_ref_J = W;
    const vc_fw_action_events *ev = &act->ev;
    r->ph_ref_m[VC_HAPTIC_PH_B] = ev->t_damper >= 0 ? at_time(r, r->X_ref_m, ev->t_damper) : -1;
    r->ph_ref_m[VC_HAPTIC_PH_C] = ev->n_trip > 0 ? at_time(r, r->X_ref_m, ev->t_trip[0]) : -1;
    r->t_letoff_ref_s = ev->n_letoff > 0 ? ev->t_letoff[0] : -1;
    r->v_letoff_ref = ev->n_letoff > 0 ? ev->v_letoff[0] : 0;
    r->t_strike_ref_s = ev->n_strike > 0 ? ev->t_strike[0] : -1;
    r->v_strike_ref = ev->n_strike > 0 ? ev->v_strike[0] : 0;
    free(act);
    return VC_OK;
}

/* ---- figures ---- */

static double first_time_beyond(const vc_haptic_result *r, const double *X, double x)
{
    for (int k = 0; k < r->n; k++)
        if (X[k] > x)
            return r->t_s[k];
    return -1;
}

static void figures(hctx *c)
{
    vc_haptic_result *r = c->r;
    const vc_action_params *ap = &r->ap;
    double se = 0, pk = 0, sx = 0;
    for (int k = 0; k < r->n; k++) {
        double e = r->F_hap_N[k] - r->F_hap_ref_N[k];
        se += e * e;
        pk = fabs(e) > pk ? fabs(e) : pk;
        double dx = r->X_m[k] - r->X_ref_m[k];
        sx += dx * dx;
    }
    r->rms_diff_N = sqrt(se / r->n);
    r->peak_diff_N = pk;
    r->traj_rms_m = sqrt(sx / r->n);
    r->t_bed_s = first_time_beyond(r, r->X_m, ap->key_bottom_m);
    r->t_bed_ref_s = first_time_beyond(r, r->X_ref_m, ap->key_bottom_m);
    r->ph_dev_m[VC_HAPTIC_PH_D] = r->t_bed_s >= 0 ? ap->key_bottom_m : -1;
    r->ph_ref_m[VC_HAPTIC_PH_D] = r->t_bed_ref_s >= 0 ? ap->key_bottom_m : -1;
    /* the static down-weight: the reference's mean front force over 1.5-3.5 mm going
     * down (vc_action_static_weights' window) */
    double s = 0;
    int ns = 0;
    for (int k = 1; k < r->n; k++)
        if (r->X_ref_m[k] > 0.0015 && r->X_ref_m[k] < 0.0035 && r->X_ref_m[k] > r->X_ref_m[k - 1]) {
            s += r->F_hap_ref_N[k];
            ns++;
        }
    r->down_weight_N = ns && r->drive == VC_HAPTIC_DIP ? s / ns : 0;
}

static vc_status write_csv(const char *path, const vc_haptic_result *r, vc_error *err)
{
    enum { NC = 11 };
    const char *names[NC] = {"t_s",      "X_m",        "X_ref_m",  "F_haptic_N",
                             "F_haptic_ref_N", "F_mod_N", "F_act_calc_N", "F_act_N",
                             "i_A",      "D_m",        "D_ref_m"};
    double *rows = malloc((size_t)r->n * NC * sizeof(double));
    if (!rows)
        return vc_error_set(err, VC_ERR_NOMEM, path, 0, "out of memory");
    for (int k = 0; k < r->n; k++) {
        double *w = rows + (size_t)k * NC;
        const double v[NC] = {r->t_s[k],   r->X_m[k],    r->X_ref_m[k],     r->F_hap_N[k],
                              r->F_hap_ref_N[k], r->F_mod_N[k], r->F_act_calc_N[k], r->F_act_N[k],
                              r->i_A[k],   r->D_m[k],    r->D_ref_m[k]};
        memcpy(w, v, sizeof v);
    }
    vc_status st = vc_csv_write(path,
                                "vcoil haptic: X key-front dip (down +); F_haptic the force at the "
                                "key front the driver needs (device, acoustic reference); F_mod, "
                                "F_act at the coil (calculated by the firmware, rendered Kf i); D "
                                "hammer-string distance",
                                names, NC, rows, r->n, err);
    free(rows);
    return st;
}

static vc_status plot23(const char *path, const vc_haptic_result *r, vc_error *err)
{
    double *xd = malloc((size_t)r->n * sizeof(double) * 2);
    if (!xd)
        return vc_error_set(err, VC_ERR_NOMEM, path, 0, "out of memory");
    double *xr = xd + r->n;
    for (int k = 0; k < r->n; k++) {
        xd[k] = 1e3 * r->X_m[k];
        xr[k] = 1e3 * r->X_ref_m[k];
    }
    double px[2 * VC_HAPTIC_NPH], py[2 * VC_HAPTIC_NPH];
    int np = 0;
    for (int p = 0; p < VC_HAPTIC_NPH; p++)
        for (int s = 0; s < 2; s++) {
            double x = s ? r->ph_dev_m[p] : r->ph_ref_m[p];
            if (x < 0)
                continue;
            px[np] = 1e3 * x;
            py[np] = 0.0;
            np++;
        }
    /* the noisy closed loop first, the reference drawn over it (it stayed hidden under) */
    vc_series s[3] = {{"prototype (closed loop)", xd, r->F_hap_N, r->n, VC_LINE_DASHED, 2},
                      {"acoustic (reference)", xr, r->F_hap_ref_N, r->n, VC_LINE_SOLID, 1},
                      {"phase starts B, C, D", px, py, np, VC_LINE_POINTS, 4}};
    vc_panel pn = {"F haptic (N)", s, np > 0 ? 3 : 2, 0};
    vc_figure f = {"F haptic against key-tip position (seed 000 Fig. 23)", "key-tip dip (mm)", 0, 0,
                   0};
    vc_status st = vc_plot_panels(path, &f, &pn, 1, err);
    free(xd);
    return st;
}

static vc_status plot21(const char *path, const vc_haptic_result *r, vc_error *err)
{
    vc_series s1[2] = {{"F act calculated (eq. 8)", r->t_s, r->F_act_calc_N, r->n, VC_LINE_SOLID, 1},
                       {"F act rendered (Kf i)", r->t_s, r->F_act_N, r->n, VC_LINE_DASHED, 2}};
    vc_series s2[1] = {{"F mod (real-time action)", r->t_s, r->F_mod_N, r->n, VC_LINE_SOLID, 4}};
    vc_panel pn[2] = {{"F act at the coil (N)", s1, 2, 0}, {"F mod at the coil (N)", s2, 1, 0}};
    vc_figure f = {"Actuator force calculated and rendered, action force (seed 000 Fig. 21)",
                   "t (s)", 0, 0, 0};
    return vc_plot_panels(path, &f, pn, 2, err);
}

vc_status vc_haptic_run(const vc_design *d, const vc_haptic_opts *o, vc_haptic_result *r,
                        vc_error *err)
{
    memset(r, 0, sizeof *r);
    if (vc_device_supports(d->actuator.kind, "haptic", err) != VC_OK)
        return err->status;
    r->drive = o->drive;
    hctx c;
    memset(&c, 0, sizeof c);
    c.o = o;
    c.r = r;
    vc_status st = setup(d, o, &c, err);
    if (st == VC_OK)
        st = run_device(&c, err);
    if (st == VC_OK)
        st = c.positional ? run_reference_adaptive(&c, err) : run_reference_finger(&c, err);
    if (st == VC_OK)
        figures(&c);
    if (st == VC_OK && o->csv)
        st = write_csv(o->csv, r, err);
    if (st == VC_OK && o->plot23)
        st = plot23(o->plot23, r, err);
    if (st == VC_OK && o->plot21)
        st = plot21(o->plot21, r, err);
    if (st != VC_OK)
        vc_haptic_free(r);
    return st;
}

/* ---- passivity ---- */

static vc_status energy_at(const vc_design *d, const vc_haptic_opts *base, double v, double wall_k,
                           vc_haptic_result *r, vc_error *err)
{
    vc_haptic_opts o = *base;
    o.drive = VC_HAPTIC_DIP;
    o.speed_m_per_s = v;
    o.hold_s = 0.05;
    o.wall_k_N_per_m = wall_k;
    o.wall_at_m = 0.005;
    o.csv = o.plot21 = o.plot23 = NULL;
    return vc_haptic_run(d, &o, r, err);
}

/* Dips and releases at each speed: the device's and the acoustic action's net work. */
static vc_status passivity_dips(const vc_design *d, const vc_haptic_opts *o,
                                const double *speeds, int n, vc_haptic_passivity *r,
                                vc_error *err)
{
    for (int k = 0; k < n; k++) {
        vc_haptic_result hr;
        vc_status st = energy_at(d, o, speeds[k], 0.0, &hr, err);
        if (st != VC_OK)
            return st;
        r->speed_m_per_s[k] = speeds[k];
        r->W_dev_J[k] = hr.W_dev_J;
        r->W_ref_J[k] = hr.W_ref_J;
        r->rms_diff_N[k] = hr.rms_diff_N;
        if (hr.W_dev_J > 0)
            r->passive = 0;
        vc_haptic_free(&hr);
        r->n = k + 1;
    }
    return VC_OK;
}

/* Finger presses of 1-20 N: the net work and the hammer's let-off speed against the
 * acoustic action's. */
static vc_status passivity_fingers(const vc_design *d, const vc_haptic_opts *o,
                                   vc_haptic_passivity *r, vc_error *err)
{
    static const double forces[] = {1.0, 2.0, 5.0, 10.0, 20.0};
    for (int k = 0; k < (int)(sizeof forces / sizeof forces[0]); k++) {
        vc_haptic_opts fo = *o;
        fo.drive = VC_HAPTIC_FINGER;
        fo.force_N = forces[k];
        fo.csv = fo.plot21 = fo.plot23 = NULL;
        fo.wall_k_N_per_m = 0;
        vc_haptic_result hr;
        vc_status st = vc_haptic_run(d, &fo, &hr, err);
        if (st != VC_OK)
            return st;
        r->finger_N[k] = forces[k];
        r->W_fdev_J[k] = hr.W_dev_J;
        r->W_fref_J[k] = hr.W_ref_J;
        r->v_letoff_rel[k] = hr.v_letoff_ref > 0 ? hr.v_letoff / hr.v_letoff_ref - 1.0 : (double)NAN;
        if (hr.W_dev_J > 0)
            r->passive = 0;
        vc_haptic_free(&hr);
        r->n_finger = k + 1;
    }
    return VC_OK;
}

/* Z-width: the stiffest virtual wall at the front (5 mm in, 5 mm of penetration)
 * that a dip and release at 0.1 m/s leaves passive; bisection in log K over
 * 10..1e5 N/m (capped); a wall that saturates the drive counts as too stiff */
static vc_status passivity_zwidth(const vc_design *d, const vc_haptic_opts *o,
                                  vc_haptic_passivity *r, vc_error *err)
{
    double lo = 10, hi = 1e5, v = 0.1;
    r->zwidth_speed_m_per_s = v;
    for (int it = 0; it < 14 && hi / lo > 1.05; it++) {
        double mid = sqrt(lo * hi);
        vc_haptic_result hr;
        vc_status st = energy_at(d, o, v, mid, &hr, err);
        if (st != VC_OK)
            return st;
        if (it == 0) {
            /* the energy estimate: a spring K delayed by tau generates K tau v^2 over
             * the 2 dx / v in contact; the bushings dissipate 2 F_f dip */
            double dx = hr.ap.key_dip_m - 0.005;
            r->zwidth_estimate_N_per_m =
                hr.ap.key_friction_N * hr.ap.key_dip_m / (hr.latency_s * v * dx);
        }
        if (hr.n_saturated > 0) {
            vc_haptic_free(&hr);
            hi = mid;
            continue;
        }
        /* a lossless wall through a delay is never passive alone (Colgate & Schenkel,
         * J. Robotic Syst. 14 (1997) 37): what the key's own bushings dissipate is
         * the physical damping it may spend */
        int passive = hr.W_dev_J + hr.W_key_J <= 0;
        vc_haptic_free(&hr);
        if (passive)
            lo = mid;
        else
            hi = mid;
    }
    r->zwidth_N_per_m = lo;
    return VC_OK;
}

static vc_status passivity_plot(const char *plot, const vc_haptic_passivity *r,
                                vc_error *err)
{
    double ew[VC_HAPTIC_MAX_SPEEDS], er[VC_HAPTIC_MAX_SPEEDS];
    for (int k = 0; k < r->n; k++) {
        ew[k] = 1e3 * r->W_dev_J[k];
        er[k] = 1e3 * r->W_ref_J[k];
    }
    double fw[VC_HAPTIC_MAX_SPEEDS], fr[VC_HAPTIC_MAX_SPEEDS], fx[VC_HAPTIC_MAX_SPEEDS];
    for (int k = 0; k < r->n_finger; k++) {
        fw[k] = 1e3 * r->W_fdev_J[k];
        fr[k] = 1e3 * r->W_fref_J[k];
        fx[k] = r->finger_N[k]; /* its own axis: one quantity per axis */
    }
    vc_series s[2] = {{"device (> 0: active)", r->speed_m_per_s, ew, r->n, VC_LINE_SOLID, 2},
                      {"acoustic action", r->speed_m_per_s, er, r->n, VC_LINE_DASHED, 1}};
    vc_series sf[2] = {{"device, finger press", fx, fw, r->n_finger, VC_LINE_SOLID, 2},
                       {"acoustic, finger press", fx, fr, r->n_finger, VC_LINE_DASHED, 1}};
    vc_panel pn[2] = {{"dips: W (mJ)", s, 2, 0}, {"finger: W (mJ)", sf, 2, 0}};
    vc_figure f = {"Passivity of the rendered action (device work on the key > 0: active)",
                   NULL, 0, 0, 0};
    static const char *const xl[2] = {"dip: key-tip speed (m/s)", "finger press: force (N)"};
    return vc_plot_panels_own_x(plot, &f, pn, r->n_finger > 0 ? 2 : 1, xl, err);
}

vc_status vc_haptic_passivity_run(const vc_design *d, const vc_haptic_opts *o,
                                  const double *speeds, int n, const char *plot,
                                  vc_haptic_passivity *r, vc_error *err)
{
    static const double def[] = {0.01, 0.05, 0.1, 0.2, 0.4, 0.6};
    memset(r, 0, sizeof *r);
    if (!speeds) {
        speeds = def;
        n = (int)(sizeof def / sizeof def[0]);
    }
    if (n < 1 || n > VC_HAPTIC_MAX_SPEEDS)
        return vc_error_set(err, VC_ERR_INPUT, NULL, 0, "%d speeds (1..%d)", n, VC_HAPTIC_MAX_SPEEDS);
    r->passive = 1;
    /* one device for every run (its FEM solved once) */
    vc_haptic_opts od = *o;
    vc_device *own = NULL;
    vc_status st = o->device ? VC_OK : vc_device_new(d, NULL, &own, err);
    if (own)
        od.device = own;
    if (st == VC_OK)
        st = passivity_dips(d, &od, speeds, n, r, err);
    if (st == VC_OK)
        st = passivity_fingers(d, &od, r, err);
    if (st == VC_OK)
        st = passivity_zwidth(d, &od, r, err);
    vc_device_free(&own);
    if (st != VC_OK)
        return st;
    return plot ? passivity_plot(plot, r, err) : VC_OK;
}
