/* actuator.h - the analytic voice-coil model (paper 2.5, eqs. 3-7; Tables 1-2):
 * geometry -> gap, magnet thickness, gap field, turns, R, mass, Kf, L estimate,
 * with exact derivatives of every output with respect to h_b and l_b.
 *
 * Geometry (docs/architecture.md, "Geometry"): two active bundles, each l_b thick (across the gap) and h_b
 * high, active length l; a magnet of thickness D each side; gap between magnet
 * faces e = l_b + 2 g; width budget 2 D + e <= w_key. Moving mass: copper, a
 * fixed former and a support scaling with the winding volume; the magnets'
 * mass from their height (fixed, or following the coil when underhung). */
#ifndef VC_ACTUATOR_H
#define VC_ACTUATOR_H

#include "core/choices.h"
#include "core/design.h"
#include "core/error.h"

/* Which analytic gap-field formula: vc_b_formula (core/choices.h). */

/* Everything the model needs besides the two sizing variables (SI). */
typedef struct {
    double width_m, clearance_m, length_m, window_m;
    double fill_factor, wire_d_m;
    double turns;              /* > 0: fixed N; 0: N = fill h_b l_b / A_wire (continuous) */
    int turns_floor;           /* with turns = 0, round N down to whole turns (no derivative) */
    double magnet_thickness_m; /* > 0 fixed D; 0: D = (w_key - e) / 2 */
    double br_T, mu_rec, flux_factor;
    vc_b_formula b_formula;
    double rho20_ohm_m, alpha_per_K, temperature_K, density_kg_per_m3, former_mass_kg;
    double j_design_A_per_m2;  /* bundle current density for the example current */
    /* Support and magnets (the coil mass and the magnet mass; none enter B or Kf:
     * the analytic field assumes magnets that cover the bundle). */
    double support_density_kg_per_m3; /* support mass per winding volume h_b l_b l_turn */
    double magnet_height_m;    /* > 0 fixed h_m; 0: h_m = h_b + 2 (stroke + overhang) */
    double magnet_gap_m;       /* vertical gap between the upper and lower magnets */
    double stroke_m, overhang_m; /* largest |x| of the coil, magnet beyond it at that x */
    int centred;               /* 1: each bundle centred on its magnet, window = gap + h_m - h_b
                                  (replaces window_m); 0: window_m as given */
    double magnet_density_kg_per_m3;
} vc_actuator_params;

/* Parameters from a design; h_b and l_b are returned separately (the variables). */
void vc_actuator_params_from_design(const vc_design *d, vc_actuator_params *p, double *h_b_m,
                                    double *l_b_m);

/* The model's outputs. Only doubles, so a derivative has the same layout. */
typedef struct {
    double e_m;                /* gap between magnet faces */
    double D_m;                /* magnet thickness */
    double width_margin_m;     /* w_key - (2 D + e); >= 0 when feasible */
    double B_T;                /* gap field (formula per b_formula, times flux_factor) */
    double N;                  /* turns */
    double A_bundle_m2;        /* h_b l_b */
    double A_wire_m2;          /* pi d^2 / 4 */
    double l_turn_m;           /* mean turn 2 (l + window + h_b) */
    double wire_length_m;      /* N l_turn */
    double R_ohm;              /* rho(T) N l_turn / A_wire */
    double mass_cu_kg;         /* density N A_wire l_turn */
    double mass_kg;            /* copper + former + support */
    double Kf_N_per_A;         /* 2 N l B (eq. 7) */
    double L_H;                /* ideal-iron estimate mu0 N^2 l (window + 2 h_b / 3) / g_eff */
    double R_over_Kf2;         /* R / Kf^2: E_j = R/Kf^2 * integral F_act^2 dt */
    double i_per_N_A;          /* current for 1 N: 1 / Kf */
    double i_design_A;         /* current at j_design: j h_b l_b / N */
    double j_wire_design_A_per_m2; /* copper current density at i_design */
    double window_m;           /* vertical gap between the bundles (centred: gap + h_m - h_b) */
    double magnet_height_m;    /* h_m, given or h_b + 2 (stroke + overhang) */
    double underhang_m;        /* h_m - h_b - 2 stroke - 2 overhang: >= 0 keeps the bundle
                                  inside its magnet through the stroke */
    double support_mass_kg;    /* support_density h_b l_b l_turn (former_mass apart) */
    double magnet_mass_kg;     /* four magnets: 4 D h_m l density */
} vc_actuator;

/* ---- the flat magnet layout (docs/sizing.md; paper Fig. 5): the one place its
 * formulas are; the evaluation, the sizing's constraint, the FEM geometry of an auto
 * magnet height and the written design all use them ---- */
/* The magnet height that keeps a bundle of height h_b inside its magnet over the
 * stroke, with overhang beyond its end at the stroke's ends: h_b + 2 (stroke + overhang). */
double vc_actuator_layout_magnet_height(double h_b_m, double stroke_m, double overhang_m);
/* The window of a centred coil, each bundle's middle at its magnet's: gap + h_m - h_b. */
double vc_actuator_layout_window(double magnet_gap_m, double magnet_height_m, double h_b_m);
/* The iron height that covers both magnets and the gap between them: 2 h_m + gap. */
double vc_actuator_layout_iron_height(double magnet_gap_m, double magnet_height_m);

enum { VC_ACTUATOR_NFIELDS = (int)(sizeof(vc_actuator) / sizeof(double)) };
/* Field k's name ("R_ohm"), in struct order. */
const char *vc_actuator_field_name(int k);
static inline double *vc_actuator_fields(vc_actuator *a) { return (double *)a; }

/* Evaluate at (h_b, l_b). d_hb / d_lb (may be NULL) get the partial derivative of
 * every field. VC_ERR_INPUT when the geometry is impossible (no room for the
 * magnets, non-positive sizes), with the reason. */
vc_status vc_actuator_eval(const vc_actuator_params *p, double h_b_m, double l_b_m,
                           vc_actuator *out, vc_actuator *d_hb, vc_actuator *d_lb, vc_error *err);

/* Bundle and copper current densities at current i (A). */
void vc_actuator_current_density(const vc_actuator *a, double i_A, double *j_bundle_A_per_m2,
                                 double *j_wire_A_per_m2);

/* ---- round actuators (actuator_round.c, docs/round.md, "Presizing") ----
 * The round coil's winding: turns, mean turn, wire, R at the coil's temperature,
 * moving mass, with exact derivatives with respect to the winding depth and
 * height (the round sizing variables). */
typedef struct {
    double N;              /* turns: coil.turns, else fill depth height / A_wire */
    double r_inner_m;      /* round.coil_inner_radius, else pole + former + clearance */
    double r_mean_m;       /* r_inner + depth / 2 */
    double l_turn_m;       /* 2 pi r_mean */
    double wire_length_m;  /* N l_turn */
    double A_wire_m2;      /* pi d^2 / 4 */
    double A_bundle_m2;    /* depth height */
    double R_ohm;          /* rho20 (1 + alpha (T - 20 degC)) N l_turn / A_wire */
    double mass_cu_kg;     /* density N A_wire l_turn */
    double mass_kg;        /* copper + coil.former_mass */
} vc_actuator_round;

/* At (depth_m, height_m); continuous: N = fill depth height / A_wire unrounded when
 * coil.turns is auto (0: rounded down to whole turns as the FEM does; the
 * derivatives are then those of the continuous N). d_depth / d_height may be NULL.
 * VC_ERR_INPUT for non-positive sizes or no whole turn. */
vc_status vc_actuator_round_eval(const vc_design *d, double depth_m, double height_m,
                                 int continuous, vc_actuator_round *a,
                                 vc_actuator_round *d_depth, vc_actuator_round *d_height,
                                 vc_error *err);

/* The round disc circuit's gap field and Bl (actuator_round.c, docs/round.md, "Gap-field
 * circuit"): a permeance network with leakage (the magnet's Norton source Br A_m and
 * internal permeance, the cylindrical gap, the side and top-fringe leakage paths) and
 * the flux the coil of the given height links; Bl = N Phi_link / height. */
typedef struct {
    double mmf_A;          /* magnetic potential across the gap */
    double P_magnet_H, P_gap_H, P_side_H, P_top_H; /* permeances */
    double Phi_gap_Wb;     /* flux across the pole face's gap */
    double leakage_factor; /* magnet flux / gap flux */
    double Phi_link_Wb;    /* flux crossing the coil's mean radius over its height */
    double B_gap_T;        /* Phi_gap / (2 pi r_mean h_gap): B_r at the coil's mean radius */
    double Bl_N_per_A;     /* N Phi_link / height */
} vc_actuator_round_circuit;

/* At (depth_m, height_m) with the winding w of vc_actuator_round_eval at the same sizes
 * (and its derivatives wd, wh, or NULL): only Phi_link, B_gap and Bl carry derivatives.
 * A disc magnet without a top plate; VC_ERR_INPUT otherwise. */
vc_status vc_actuator_round_circuit_eval(const vc_design *d, double depth_m, double height_m,
                                         const vc_actuator_round *w, const vc_actuator_round *wd,
                                         const vc_actuator_round *wh,
                                         vc_actuator_round_circuit *c,
                                         vc_actuator_round_circuit *c_depth,
                                         vc_actuator_round_circuit *c_height, vc_error *err);

#endif
