/* vc_fw.c - the firmware loop (see vc_fw.h): no allocation, no libc, fixed state. */
#include "vc_fw.h"

/* Invariants: 0 <= head < window; count <= window; buf[(head - count + j) mod window],
 * j = 0..count-1, are the newest `count` positions, oldest first. Once the first sample
 * arrives the whole ring is filled with it (the key at rest before the loop starts),
 * so a regression always sees a full window. */

#define R(v) ((vc_fw_real)(v))

static vc_fw_real clamp(vc_fw_real v, vc_fw_real lo, vc_fw_real hi)
{
    return v < lo ? lo : (v > hi ? hi : v);
}

/* Weights of the least-squares polynomial through n equally spaced samples at
 * u_j = j - m, m = (n - 1)/2 (Savitzky & Golay, Anal. Chem. 36 (1964) 1627): with
 * M2 = n (n^2 - 1)/12, M4 = n (n^2 - 1)(3 n^2 - 7)/240 and D = n M4 - M2^2,
 *   c1 = sum u_j y_j / M2,  c2 = sum (n u_j^2 - M2) y_j / D,  c0 = sum (1 - M2 w2_j) y_j / n,
 * and at the newest sample u = m: x = c0 + c1 m + c2 m^2, v = (c1 + 2 c2 m)/h,
 * a = 2 c2 / h^2. A line fit has c2 = 0 and c0 = mean. */
int vc_fw_lr_weights(int window, int degree, vc_fw_real h_s, vc_fw_real *wx, vc_fw_real *wv,
                     vc_fw_real *wa)
{
    if (window < degree + 2 || window > VC_FW_MAX_WINDOW || (degree != 1 && degree != 2) ||
        !(h_s > R(0)))
        return -1;
    vc_fw_real n = R(window), m = R(0.5) * (n - R(1));
    vc_fw_real m2 = n * (n * n - R(1)) / R(12);
    vc_fw_real m4 = n * (n * n - R(1)) * (R(3) * n * n - R(7)) / R(240);
    vc_fw_real d = n * m4 - m2 * m2;
    for (int j = 0; j < window; j++) {
        vc_fw_real u = R(j) - m;
        vc_fw_real w1 = u / m2;
        vc_fw_real w2 = degree == 2 ? (n * u * u - m2) / d : R(0);
        vc_fw_real w0 = (R(1) - m2 * w2) / n;
        wx[j] = w0 + w1 * m + w2 * m * m;
        wv[j] = (w1 + R(2) * w2 * m) / h_s;
        wa[j] = R(2) * w2 / (h_s * h_s);
    }
    return 0;
}

/* Discrete white-jerk (Wiener process acceleration) model, Bar-Shalom et al. 6.2.3:
 * F = [1 h h^2/2; 0 1 h; 0 0 1], Q = q [h^5/20 h^4/8 h^3/6; h^4/8 h^3/3 h^2/2;
 * h^3/6 h^2/2 h]. */
void vc_fw_kalman_matrices(vc_fw_real h, vc_fw_real q, vc_fw_real F[3][3], vc_fw_real Q[3][3])
{
    vc_fw_real h2 = h * h, h3 = h2 * h, h4 = h3 * h, h5 = h4 * h;
    vc_fw_real f[3][3] = {{R(1), h, R(0.5) * h2}, {R(0), R(1), h}, {R(0), R(0), R(1)}};
    vc_fw_real g[3][3] = {{h5 / R(20), h4 / R(8), h3 / R(6)},
                          {h4 / R(8), h3 / R(3), h2 / R(2)},
                          {h3 / R(6), h2 / R(2), h}};
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            F[i][j] = f[i][j];
            Q[i][j] = q * g[i][j];
        }
}

void vc_fw_init(vc_fw *s, const vc_fw_params *p)
{
    s->p = *p;
    s->count = 0;
    s->head = 0;
    for (int i = 0; i < VC_FW_MAX_WINDOW; i++)
        s->buf[i] = R(0);
    for (int i = 0; i < 3; i++) {
        s->kx[i] = R(0);
        for (int j = 0; j < 3; j++)
            s->kP[i][j] = R(0);
    }
    s->x_last = R(0);
    s->i_prev = R(0);
    s->have_prev = 0;
    vc_fw_out z = {R(0), R(0), R(0), R(0), R(0), R(0), R(0), R(0), R(0), 0};
    s->last = z;
    s->po_E_J = R(0);
    s->po_x = R(0);
    s->po_F = R(0);
    s->po_F0 = R(0);
    s->po_have = 0;
}

vc_fw_real vc_fw_hall_position(const vc_fw_params *p, int count_front, int count_rear)
{
    vc_fw_real uf = p->adc_lsb_V * (R(count_front) + R(0.5));
    vc_fw_real ur = p->adc_lsb_V * (R(count_rear) + R(0.5));
    vc_fw_real u = p->hall_k_per_V * (uf * uf - ur * ur); /* eq. 2 */
    return p->hall_x0_m + p->hall_gain_m_per_V * u;
}

/* Kalman predict and update with position z (scalar innovation, H = [1 0 0]). */
static void kalman_push(vc_fw *s, vc_fw_real z)
{
    const vc_fw_params *p = &s->p;
    if (s->count == 0) {
        /* first sample: position known to r, v and a unknown (wide finite prior) */
        vc_fw_real h = p->sample_period_s;
        s->kx[0] = z;
        s->kx[1] = R(0);
        s->kx[2] = R(0);
        s->kP[0][0] = p->kal_r_m2;
        s->kP[1][1] = R(1e6) * p->kal_r_m2 / (h * h);
        s->kP[2][2] = R(1e6) * p->kal_r_m2 / (h * h * h * h);
        return;
    }
    vc_fw_real xp[3], FP[3][3], Pp[3][3];
    for (int i = 0; i < 3; i++) {
        xp[i] = R(0);
        for (int j = 0; j < 3; j++)
            xp[i] += p->kal_F[i][j] * s->kx[j];
    }
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            FP[i][j] = R(0);
            for (int l = 0; l < 3; l++)
                FP[i][j] += p->kal_F[i][l] * s->kP[l][j];
        }
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            Pp[i][j] = p->kal_Q[i][j];
            for (int l = 0; l < 3; l++)
                Pp[i][j] += FP[i][l] * p->kal_F[j][l];
        }
    vc_fw_real S = Pp[0][0] + p->kal_r_m2;
    vc_fw_real K[3] = {Pp[0][0] / S, Pp[1][0] / S, Pp[2][0] / S};
    vc_fw_real innov = z - xp[0];
    for (int i = 0; i < 3; i++)
        s->kx[i] = xp[i] + K[i] * innov;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            s->kP[i][j] = Pp[i][j] - K[i] * Pp[0][j];
    for (int i = 0; i < 3; i++) /* keep P symmetric against round-off */
        for (int j = i + 1; j < 3; j++) {
            vc_fw_real m = R(0.5) * (s->kP[i][j] + s->kP[j][i]);
            s->kP[i][j] = m;
            s->kP[j][i] = m;
        }
}

void vc_fw_sample_position(vc_fw *s, vc_fw_real x)
{
    int w = s->p.window;
    if (s->p.filter == VC_FW_FILTER_KALMAN)
        kalman_push(s, x);
    if (s->count == 0) {
        for (int j = 0; j < w; j++)
            s->buf[j] = x;
        s->head = 0;
        s->count = w;
    } else {
        s->buf[s->head] = x;
        s->head = s->head + 1 == w ? 0 : s->head + 1;
    }
    s->x_last = x;
}

vc_fw_real vc_fw_sample(vc_fw *s, int count_front, int count_rear)
{
    vc_fw_real x = vc_fw_hall_position(&s->p, count_front, count_rear);
    vc_fw_sample_position(s, x);
    return x;
}

void vc_fw_kinematics(const vc_fw *s, vc_fw_real *x, vc_fw_real *v, vc_fw_real *a)
{
    const vc_fw_params *p = &s->p;
    if (s->count == 0) {
        *x = R(0);
        *v = R(0);
        *a = R(0);
        return;
    }
    if (p->filter == VC_FW_FILTER_KALMAN) {
        *x = s->kx[0];
        *v = s->kx[1];
        *a = s->kx[2];
        return;
    }
    /* data relative to the newest sample: the weights of x sum to 1, those of v and
     * a to 0, so this is exact and keeps single precision accurate */
    vc_fw_real sx = R(0), sv = R(0), sa = R(0), ref = s->x_last;
    int w = p->window, h = s->head; /* head is the oldest sample in a full ring */
    /* oldest to newest, in the same order as one loop with a wrapping index (the sums
     * alike to the bit), without the wrap test per sample */
    const vc_fw_real *wx = p->lr_wx, *wv = p->lr_wv, *wa = p->lr_wa;
    for (int part = 0; part < 2; part++) {
        int k0 = part ? 0 : h, k1 = part ? h : w;
        for (int k = k0; k < k1; k++) {
            vc_fw_real y = s->buf[k] - ref;
            sx += *wx++ * y;
            sv += *wv++ * y;
            sa += *wa++ * y;
        }
    }
    *x = ref + sx;
    *v = sv;
    *a = sa;
}

/* Kf at position x from the uniform table (vc_fw.h), else the constant. */
static vc_fw_real kf_at(const vc_fw_params *p, vc_fw_real x)
{
    if (p->kfx_n < 2)
        return p->kf_N_per_A;
    vc_fw_real u = (-x - p->kfx_y0_m) / p->kfx_dy_m;
    if (!(u > R(0)))
        return p->kfx_N_per_A[0];
    if (u >= (vc_fw_real)(p->kfx_n - 1))
        return p->kfx_N_per_A[p->kfx_n - 1];
    int j = (int)u; /* u > 0: truncation is the floor */
    vc_fw_real f = u - (vc_fw_real)j;
    return p->kfx_N_per_A[j] + f * (p->kfx_N_per_A[j + 1] - p->kfx_N_per_A[j]);
}

/* Time-domain passivity observer and controller (Hannaford & Ryu 2002, eqs. 8-10 in
 * its impedance form): the key's work on the device over the previous update, the mean
 * force the coil carried (the ZOH law takes the model coil from the previous update's
 * force to the last one's over the period: about their half-sum) times the filtered
 * displacement (F resists the press, x grows with it), summed
 * since the start; while the sum is negative the device has given more energy than it
 * took, and a damper alpha v is added that dissipates the deficit over the coming
 * update at the present speed, alpha = -E / (v^2 T), capped at the largest damping. */
static vc_fw_real po_force(vc_fw *s, const vc_fw_out *o)
{
    const vc_fw_params *p = &s->p;
    if (s->po_have)
        s->po_E_J += R(0.5) * (s->po_F0 + s->po_F) * (o->x_m - s->po_x);
    s->po_F0 = s->po_F;
    s->po_x = o->x_m;
    if (s->po_E_J >= R(0))
        return R(0);
    vc_fw_real v2T = o->v_m_per_s * o->v_m_per_s * p->update_period_s;
    vc_fw_real alpha = p->po_damping_max_N_s_per_m;
    if (-s->po_E_J < alpha * v2T)
        alpha = -s->po_E_J / v2T;
    return alpha * o->v_m_per_s;
}

vc_fw_real vc_fw_update(vc_fw *s, vc_fw_real t_s, vc_fw_fmod_fn fmod, void *user, vc_fw_out *out)
{
    const vc_fw_params *p = &s->p;
    vc_fw_out o;
    o.t_s = t_s;
    vc_fw_kinematics(s, &o.x_m, &o.v_m_per_s, &o.a_m_per_s2);
    o.F_mod_N = fmod(t_s, o.x_m, o.v_m_per_s, o.a_m_per_s2, user);
    o.F_act_N = o.F_mod_N - p->mass_kg * (o.a_m_per_s2 + p->g_m_per_s2);  /* eq. 8 */
    vc_fw_real kf = kf_at(p, o.x_m);
    if (p->po_damping_max_N_s_per_m > R(0))
        o.F_act_N += po_force(s, &o);
    o.i_ref_A = clamp(o.F_act_N / kf, -p->current_max_A, p->current_max_A); /* eq. 5 */
    vc_fw_real i0 = s->have_prev ? s->i_prev : o.i_ref_A;
    /* back-EMF of eq. 4 along the force: x grows with the press and F_act opposes it
     * (profiles.h), so the coil's velocity along its force is -v */
    vc_fw_real emf = -kf * o.v_m_per_s;
    if (p->law == VC_FW_LAW_EQ9)                                             /* eq. 9 */
        o.V_ref_V = p->r_ohm * o.i_ref_A + p->l_H * (o.i_ref_A - i0) / p->update_period_s + emf;
    else
        o.V_ref_V = emf + p->r_ohm * (o.i_ref_A - p->zoh_E * i0) / (R(1) - p->zoh_E);
    vc_fw_real u = o.V_ref_V / p->supply_V;
    if (o.i_ref_A > R(0))
        u += p->dead_comp;
    else if (o.i_ref_A < R(0))
        u -= p->dead_comp;
    o.saturated = u > R(1) || u < R(-1);
    o.u = clamp(u, R(-1), R(1));
    s->i_prev = o.i_ref_A;
    if (o.saturated && p->law == VC_FW_LAW_ZOH) {
        /* the model coil did not reach i_ref: where the applied voltage takes it */
        vc_fw_real comp = o.i_ref_A > R(0) ? p->dead_comp : (o.i_ref_A < R(0) ? -p->dead_comp : R(0));
        vc_fw_real v_app = (o.u - comp) * p->supply_V;
        s->i_prev = p->zoh_E * i0 + (R(1) - p->zoh_E) * (v_app - emf) / p->r_ohm;
    }
    s->have_prev = 1;
    if (p->po_damping_max_N_s_per_m > R(0)) {
        /* the force the model coil reaches at the update's end (i_ref, or where the
         * saturated voltage takes it) */
        s->po_F = s->i_prev * kf;
        if (!s->po_have)
            s->po_F0 = s->po_F; /* the first command is held from the start (i0 above) */
        s->po_have = 1;
    }
    s->last = o;
    if (out)
        *out = o;
    return o.u;
}
