/* design_schema.c - the one table of every design key (the README's design-file
 * reference is generated from it by `vcoil design schema --markdown`). */
#include <math.h>
#include <stddef.h>

#include "core/consts.h"
#include "core/design.h"

#define OFF(field) offsetof(vc_design, field)
#define Q(sec, nm, dim, def, lo, hi, lo_open, field, meaning) \
    {sec, nm, VC_KEY_QTY, dim, def, lo, hi, lo_open, 0, NULL, NULL, OFF(field), meaning, 0}
#define QA(sec, nm, dim, def, lo, hi, word, field, meaning) \
    {sec, nm, VC_KEY_QTY, dim, def, lo, hi, 1, 0, NULL, word, OFF(field), meaning, 0}
/* a quantity whose auto is held as NAN: 0 is one of its values */
#define QN(sec, nm, dim, def, lo, hi, word, field, meaning) \
    {sec, nm, VC_KEY_QTY, dim, def, lo, hi, 0, 0, NULL, word, OFF(field), meaning, 1}
#define I(sec, nm, def, lo, hi, word, field, meaning) \
    {sec, nm, VC_KEY_INT, VC_DIM_NONE, def, lo, hi, 0, 0, NULL, word, OFF(field), meaning, 0}
#define S(sec, nm, def, field, meaning) \
    {sec, nm, VC_KEY_STR, VC_DIM_NONE, def, 0, 0, 0, 0, NULL, NULL, OFF(field), meaning, 0}
#define E(sec, nm, def, choices, field, meaning) \
    {sec, nm, VC_KEY_ENUM, VC_DIM_NONE, def, 0, 0, 0, 0, choices, NULL, OFF(field), meaning, 0}

#define MM 1e-3
#define KEL 273.15

static const vc_key KEYS[] = {
    Q("key", "width", VC_DIM_LENGTH, NULL, 1 * MM, 200 * MM, 1, key.width_m,
      "width budget: 2 magnet.thickness + coil.thickness + 2 coil.clearance <= key.width"),

    Q("coil", "thickness", VC_DIM_LENGTH, "2.1 mm", 0.05 * MM, 50 * MM, 1, coil.thickness_m,
      "l_b: one active bundle's size across the gap"),
    Q("coil", "height", VC_DIM_LENGTH, "19.8 mm", 0.2 * MM, 300 * MM, 1, coil.height_m,
      "h_b: one active bundle's vertical size"),
    Q("coil", "window", VC_DIM_LENGTH, "3 mm", 0, 300 * MM, 0, coil.window_m,
      "vertical gap between the upper and lower bundles (upper spans window/2 .. window/2 + height)"),
    Q("coil", "length", VC_DIM_LENGTH, "100 mm", 1 * MM, 2.0, 1, coil.length_m,
      "active length l along the key (the planar depth of the 2D model)"),
    Q("coil", "clearance", VC_DIM_LENGTH, "1 mm", 0, 20 * MM, 0, coil.clearance_m,
      "air between coil and magnet face, per side (g)"),
    QN("coil", "rest_offset", VC_DIM_LENGTH, "auto", -100 * MM, 100 * MM, "auto", coil.rest_offset_m,
       "the coil's rest position relative to the field's centre (the magnets' mid-plane), positive "
       "as the key goes down (the profiles' x_m); every position the FEM, the plant and the "
       "firmware take is a displacement from rest (docs/fem.md, \"Rest position\"); auto: the "
       "middle of the profiles' travel sits at the centre, -(min x_m + max x_m)/2"),
    Q("coil", "fill_factor", VC_DIM_NONE, "0.5", 0, 0.95, 1, coil.fill_factor,
      "copper area / bundle area, used for the turns when coil.turns = auto"),
    Q("coil", "wire_diameter", VC_DIM_LENGTH, "0.33 mm", 0.01 * MM, 5 * MM, 1, coil.wire_diameter_m,
      "bare copper diameter of the wire"),
    I("coil", "turns", "auto", 1, 1e6, "auto", coil.turns,
      "turns N; auto: floor(fill_factor * height * thickness / (pi d^2 / 4))"),
    Q("coil", "former_mass", VC_DIM_MASS, "0 g", 0, 10.0, 0, coil.former_mass_kg,
      "moving mass besides the copper (former, glue, support) added to the coil mass"),
    Q("coil", "temperature", VC_DIM_TEMPERATURE, "20 degC", KEL - 60, KEL + 250, 0,
      coil.temperature_K, "copper temperature for the resistance"),
    Q("coil", "j_design", VC_DIM_CURRENT_DENSITY, "5 A/mm2", 0, 1e9, 1, coil.j_design_A_per_m2,
      "bundle current density N i / (h_b l_b) for the model's example current and FEM force checks"),
    Q("coil", "support_density", VC_DIM_DENSITY, "0 kg/m3", 0, 30000, 0, coil.support_density_kg_per_m3,
      "moving support mass per unit winding volume (h_b l_b times the mean turn: resin, former "
      "shell), added to the coil mass besides coil.former_mass"),

    Q("wire", "resistivity", VC_DIM_RESISTIVITY, "1.7241e-8 ohm m", 1e-9, 1e-6, 1,
      wire.resistivity_ohm_m, "conductor resistivity at 20 degC (annealed copper, IEC 60028)"),
    Q("wire", "temp_coeff", VC_DIM_PER_KELVIN, "0.00393 1/K", 0, 0.1, 0, wire.temp_coeff_per_K,
      "resistivity temperature coefficient at 20 degC (copper, IEC 60028)"),
    Q("wire", "density", VC_DIM_DENSITY, "8890 kg/m3", 100, 30000, 1, wire.density_kg_per_m3,
      "conductor density for the coil mass (copper, IEC 60028)"),
    S("wire", "table", "iec60317_grade1", wire.table,
      "enamelled-wire table for the wire choice: a name under the data directory's wires/, or a path (relative to the design file)"),
    Q("wire", "space_factor", VC_DIM_NONE, "0.8", 0.05, 1.16, 0, wire.space_factor,
      "FEM sizing: N d_overall^2 / (h_b l_b) the winding achieves with the table's overall "
      "diameter, so each wire fills pi/4 (d / d_overall)^2 of it with copper (at most 1 for a "
      "layer winding, 2/sqrt(3) orthocyclic; 0.8 is the paper's fill 0.5 with its 0.33 mm wire)"),

    Q("magnet", "br", VC_DIM_FLUX_DENSITY, "1.3 T", 0.01, 2.0, 1, magnet.br_T,
      "remanence Br"),
    Q("magnet", "mu_rec", VC_DIM_NONE, "1.05", 1.0, 10.0, 0, magnet.mu_rec,
      "relative recoil permeability"),
    QA("magnet", "thickness", VC_DIM_LENGTH, "auto", 0, 200 * MM, "auto", magnet.thickness_m,
       "D across the gap; auto: the largest the width budget allows"),
    QA("magnet", "height", VC_DIM_LENGTH, "20 mm", 0, 300 * MM, "auto", magnet.height_m,
       "each magnet's height (the upper spans gap/2 .. gap/2 + height); auto (sizing only): "
       "coil.height + 2 stroke + 2 magnet.overhang, the stroke from the profiles"),
    Q("magnet", "gap", VC_DIM_LENGTH, "3 mm", 0, 300 * MM, 0, magnet.gap_m,
      "vertical gap between the upper and lower magnets"),
    E("magnet", "b_formula", "circuit", VC_CHOICE_NAMES(VC_B_FORMULA_LIST), magnet.b_formula,
      "analytic gap field: circuit Br/(1 + mu_rec e/(2D)) or the paper's eq. (6) Br/(1 + e/D)"),
    Q("magnet", "flux_factor", VC_DIM_NONE, "1", 0, 1, 1, magnet.flux_factor,
      "multiplies the analytic gap field (leakage and iron saturation; the FEM can calibrate it)"),
    S("magnet", "grade", "", magnet.grade,
      "magnet grade (N35..N52), a row of the data directory's materials/magnets.csv: sets magnet.br and magnet.mu_rec where they are not given (a given br must agree within 3 %); empty: none"),
    QA("magnet", "overhang", VC_DIM_LENGTH, "none", 0, 100 * MM, "none", magnet.overhang_m,
       "underhung coil: the sizing keeps each bundle this far inside its magnet at the stroke's "
       "ends (coil centred, window = magnet.gap + magnet.height - coil.height, "
       "coil.height + 2 stroke + 2 overhang <= magnet.height); none: the magnet height is ignored "
       "(paper 2.5.1)"),
    Q("magnet", "density", VC_DIM_DENSITY, "7500 kg/m3", 100, 30000, 1, magnet.density_kg_per_m3,
      "magnet density for the magnet mass (sintered NdFeB 7.4-7.6 g/cm3)"),
    QA("magnet", "length", VC_DIM_LENGTH, "auto", 0, 2.0, "auto", magnet.length_m,
       "the magnets' length along the key, for the FEM's Kf with the end effect (the nested "
       "turns' straight parts against it, docs/fem.md); auto: coil.length"),
    Q("magnet", "temperature", VC_DIM_TEMPERATURE, "20 degC", KEL - 60, KEL + 250, 0,
      magnet.temperature_K,
      "the magnets' hottest temperature: the FEM's Br and the demagnetisation check's HcJ are "
      "taken there (magnet.br and magnet.hcj are at 20 degC)"),
    Q("magnet", "temp_coeff_br", VC_DIM_PER_KELVIN, "-0.0012 1/K", -0.01, 0.01, 0,
      magnet.temp_coeff_br_per_K,
      "reversible temperature coefficient of Br, relative to 20 degC (sintered NdFeB -0.12 %/K; "
      "set by magnet.grade where its table gives it)"),
    QA("magnet", "hcj", VC_DIM_FIELD_STRENGTH, "none", 0, 1e7, "none", magnet.hcj_A_per_m,
       "intrinsic coercivity HcJ at 20 degC, the knee of the demagnetisation check (set by "
       "magnet.grade); none: the check is skipped, saying so"),
    Q("magnet", "temp_coeff_hcj", VC_DIM_PER_KELVIN, "-0.006 1/K", -0.05, 0.01, 0,
      magnet.temp_coeff_hcj_per_K,
      "temperature coefficient of HcJ, relative to 20 degC (sintered NdFeB about -0.6 %/K; set "
      "by magnet.grade where its table gives it)"),

    Q("iron", "thickness", VC_DIM_LENGTH, "12 mm", 0.1 * MM, 500 * MM, 1, iron.thickness_m,
      "thickness of the wall behind each magnet"),
    Q("iron", "height", VC_DIM_LENGTH, "43 mm", 1 * MM, 1.0, 1, iron.height_m,
      "the wall's total height, centred on y = 0"),
    S("iron", "material", "1010", iron.material,
      "B-H table: a file name under the data directory's materials/ (without .csv), or a path (relative to the design file)"),
    Q("iron", "density", VC_DIM_DENSITY, "7870 kg/m3", 100, 30000, 1, iron.density_kg_per_m3,
      "iron density for the iron mass per key (low-carbon steel)"),
    QA("iron", "length", VC_DIM_LENGTH, "auto", 0, 2.0, "auto", iron.length_m,
       "the iron walls' length along the key; the end model needs them to run past the "
       "magnets' ends as far as iron.height runs past the magnets' top (another length is "
       "refused, docs/fem.md); auto: magnet.length"),
    QA("iron", "mu_r", VC_DIM_NONE, "none", 1, 1e8, "none", iron.mu_r,
       "linear iron of this constant relative permeability (the FEM; B = mu_r mu0 H at every "
       "field, no saturation); none: the B-H curve of iron.material"),

    Q("drive", "supply_voltage", VC_DIM_VOLTAGE, "15 V", 0.1, 1000, 1, drive.supply_V,
      "H-bridge supply voltage (the largest |V| it can apply)"),
    Q("drive", "current_max", VC_DIM_CURRENT, "2 A", 1e-3, 1000, 1, drive.current_max_A,
      "largest current the drive delivers"),
    Q("drive", "pwm_frequency", VC_DIM_FREQUENCY, "20 kHz", 100, 10e6, 1, drive.pwm_frequency_Hz,
      "PWM switching frequency"),
    Q("drive", "dead_time", VC_DIM_TIME, "0.5 us", 0, 1e-3, 0, drive.dead_time_s,
      "H-bridge dead time per switching edge"),

    Q("limits", "mass_max", VC_DIM_MASS, "75 g", 1e-4, 10, 1, limits.mass_max_kg,
      "largest moving coil mass (sizing constraint)"),
    Q("limits", "magnet_min_thickness", VC_DIM_LENGTH, "1 mm", 0, 100 * MM, 0,
      limits.magnet_min_thickness_m, "smallest magnet thickness D the sizing may use"),
    QA("limits", "coil_height_max", VC_DIM_LENGTH, "none", 0, 1.0, "none", limits.coil_height_max_m,
       "largest bundle height h_b"),
    QA("limits", "j_peak_max", VC_DIM_CURRENT_DENSITY, "none", 0, 1e10, "none",
       limits.j_peak_max_A_per_m2, "largest peak bundle current density"),
    QA("limits", "j_rms_max", VC_DIM_CURRENT_DENSITY, "none", 0, 1e10, "none",
       limits.j_rms_max_A_per_m2, "largest RMS bundle current density"),
    QA("limits", "voltage_peak_max", VC_DIM_VOLTAGE, "none", 0, 1e4, "none", limits.voltage_peak_max_V,
       "largest coil voltage; none: drive.supply_voltage"),
    QA("limits", "current_peak_max", VC_DIM_CURRENT, "none", 0, 1e4, "none", limits.current_peak_max_A,
       "largest coil current; none: drive.current_max"),
    QA("limits", "temperature_rise_max", VC_DIM_TEMPERATURE_DIFF, "none", 0, 1000, "none",
       limits.temperature_rise_max_K, "largest coil temperature rise"),
    QA("limits", "force_rms_error_max", VC_DIM_FORCE, "none", 0, 1e5, "none",
       limits.force_rms_error_max_N, "largest RMS force tracking error"),
    QA("limits", "force_peak_error_max", VC_DIM_FORCE, "none", 0, 1e5, "none",
       limits.force_peak_error_max_N, "largest peak force tracking error"),
    QA("limits", "magnet_mass_max", VC_DIM_MASS, "none", 0, 100, "none", limits.magnet_mass_max_kg,
       "largest mass of the four magnets (4 D magnet.height coil.length magnet.density; a sizing "
       "constraint, binding where magnet.height = auto grows the magnets with the coil)"),
    QA("limits", "iron_field_loss_max", VC_DIM_NONE, "none", 0, 0.9, "none", limits.iron_field_loss_max,
       "FEM sizing: the thinnest iron.thickness whose gap field is at most this fraction below "
       "ideal iron's at the same geometry (e.g. 0.02); none: iron.thickness as given"),
    QA("limits", "kf_stroke_min", VC_DIM_NONE, "none", 0, 1, "none", limits.kf_stroke_min,
       "FEM sizing: Kf(x) at least this fraction of its largest value over the profiles' travel "
       "(e.g. 0.9; the loudspeaker's X_Bl is where it falls to 0.82); none: not limited"),
    Q("limits", "current_headroom", VC_DIM_NONE, "0", 0, 0.5, 0, limits.current_headroom,
      "FEM sizing: a margin kept below the current limit beyond the loop's own response (the "
      "current row holds the closed loop's peak, the transient check's loop run on the "
      "design, docs/sizing.md); the row's limit is the limit times 1 - this"),

    E("fem", "symmetry", "quarter", VC_CHOICE_NAMES(VC_SYMMETRY_LIST), fem.symmetry,
      "model extent: quarter (x, y >= 0), half (x >= 0) or full"),
    E("fem", "outer", "open", VC_CHOICE_NAMES(VC_FEM_OUTER_LIST), fem.outer,
      "far boundary: box (A = 0 on a large box) or open (exact open boundary on a circle)"),
    QA("fem", "outer_radius", VC_DIM_LENGTH, "auto", 0, 10.0, "auto", fem.outer_radius_m,
       "far-boundary radius or box half-size; auto: 5 times the device extent"),
    Q("fem", "h_gap", VC_DIM_LENGTH, "0.25 mm", 1e-6, 0.1, 1, fem.h_gap_m,
      "target edge length in the gap and the coil"),
    Q("fem", "h_magnet", VC_DIM_LENGTH, "0.5 mm", 1e-6, 0.1, 1, fem.h_magnet_m,
      "target edge length in the magnets"),
    Q("fem", "h_iron", VC_DIM_LENGTH, "1 mm", 1e-6, 0.1, 1, fem.h_iron_m,
      "target edge length in the iron"),
    Q("fem", "h_air", VC_DIM_LENGTH, "2 mm", 1e-6, 1.0, 1, fem.h_air_m,
      "target edge length in the air near the device"),
    Q("fem", "h_far", VC_DIM_LENGTH, "10 mm", 1e-6, 1.0, 1, fem.h_far_m,
      "target edge length on the far boundary"),
    Q("fem", "grading", VC_DIM_NONE, "0.3", 0, 10, 0, fem.grading,
      "growth of the edge length with distance from the gap (h <= h_gap + grading * distance)"),
    Q("fem", "size_scale", VC_DIM_NONE, "1", 0.01, 100, 1, fem.size_scale,
      "multiplies every edge length (mesh density knob)"),
    Q("fem", "min_angle", VC_DIM_ANGLE, "20 deg", 0.1 * VC_PI / 180,
      30 * VC_PI / 180, 0, fem.min_angle_rad,
      "Delaunay refinement bound on the smallest triangle angle (at most 30 deg)"),
    Q("fem", "corner_distance", VC_DIM_LENGTH, "1 mm", 0, 0.1, 0, fem.corner_distance_m,
      "the mesh-independent iron peak |B| excludes this distance around the iron's corners "
      "and every junction of three regions"),
    Q("fem", "newton_tol", VC_DIM_NONE, "1e-10", 1e-15, 1e-2, 1, fem.newton_tol,
      "Newton stop: residual norm relative to the source norm"),
    I("fem", "newton_max_iter", "30", 1, 1000, NULL, fem.newton_max_iter,
      "cap on Newton iterations"),
    I("fem", "keys", "1", 1, VC_MESH_MAX_KEYS_DESIGN, NULL, fem.keys,
      "actuators side by side sharing the magnets between them (iron only behind the outer "
      "magnets); 1: one actuator"),

    Q("optim", "h_b_min", VC_DIM_LENGTH, "2 mm", 0.1 * MM, 1.0, 1, optim.h_b_min_m,
      "lower bound of the bundle height h_b in the sizing"),
    Q("optim", "h_b_max", VC_DIM_LENGTH, "60 mm", 0.1 * MM, 1.0, 1, optim.h_b_max_m,
      "upper bound of h_b"),
    Q("optim", "l_b_min", VC_DIM_LENGTH, "0.3 mm", 0.01 * MM, 1.0, 1, optim.l_b_min_m,
      "lower bound of the bundle thickness l_b"),
    Q("optim", "l_b_max", VC_DIM_LENGTH, "10 mm", 0.01 * MM, 1.0, 1, optim.l_b_max_m,
      "upper bound of l_b"),
    E("optim", "objective", "sum", VC_CHOICE_NAMES(VC_OBJECTIVE_LIST), optim.objective,
      "how E_j of several profiles combine"),
    S("optim", "weights", "", optim.weights,
      "comma-separated weights for objective = weighted, in profile order"),
    S("optim", "profiles", "soft,double-blow", optim.profiles,
      "comma-separated profiles for size/run: built-in kinds or CSV paths (relative to the design file)"),
    E("optim", "optimizer", "both", VC_CHOICE_NAMES(VC_OPTIMIZER_LIST), optim.optimizer,
      "which solver(s) size runs"),
    E("optim", "field", "analytic", VC_CHOICE_NAMES(VC_FIELD_LIST), optim.field,
      "Kf of the sizing: analytic (eq. 6-7) or fem (the FEM in the loop, docs/sizing.md)"),
    E("optim", "global", "crs2", VC_CHOICE_NAMES(VC_GLOBAL_LIST), optim.global,
      "NLopt global stage (stand-in for the paper's genetic algorithm)"),
    E("optim", "local", "slsqp", VC_CHOICE_NAMES(VC_LOCAL_LIST), optim.local, "NLopt local gradient stage"),
    I("optim", "seed", "1", 0, 2147483647.0, NULL, optim.seed, "seed of the stochastic global stage"),
    I("optim", "max_eval", "20000", 10, 1e8, NULL, optim.max_eval, "cap on objective evaluations"),
    Q("optim", "xtol", VC_DIM_NONE, "1e-10", 1e-16, 1e-2, 1, optim.xtol,
      "relative tolerance on the variables"),
    Q("optim", "wire_fill_min", VC_DIM_NONE, "0.85", 0.01, 1.0, 0, optim.wire_fill_min,
      "fewest turns the wire choice may wind, as a fraction of what coil.fill_factor allows "
      "(E_j grows as 1/fraction; the paper's 218 of 243 turns is 0.9)"),

    Q("thermal", "r_th", VC_DIM_THERMAL_RESISTANCE, "15 K/W", 1e-3, 1e5, 1, thermal.r_th_K_per_W,
      "coil-to-ambient thermal resistance (lumped model)"),
    Q("thermal", "c_th", VC_DIM_HEAT_CAPACITY, "20 J/K", 1e-3, 1e6, 1, thermal.c_th_J_per_K,
      "coil heat capacity (lumped model)"),
    Q("thermal", "ambient", VC_DIM_TEMPERATURE, "20 degC", KEL - 60, KEL + 200, 0, thermal.ambient_K,
      "ambient temperature"),
    QA("thermal", "magnet_coupling", VC_DIM_NONE, "none", 0, 1, "none", thermal.magnet_coupling,
       "the fraction of the coil's temperature rise above thermal.ambient that reaches the "
       "magnets: `run` adds it (times the profiles' worst steady rise) to magnet.temperature "
       "for the demagnetisation check's Br and HcJ; none: the magnets stay at "
       "magnet.temperature"),

    Q("sensors", "sample_rate", VC_DIM_FREQUENCY, "23 kHz", 1, 10e6, 1, sensors.sample_rate_Hz,
      "position sensor sampling rate"),
    I("sensors", "adc_bits", "12", 4, 32, NULL, sensors.adc_bits, "ADC resolution"),
    Q("sensors", "range", VC_DIM_LENGTH, "12 mm", 1e-5, 1.0, 1, sensors.range_m,
      "position span the ADC full scale covers"),
    Q("sensors", "noise", VC_DIM_LENGTH, "10 um", 0, 0.01, 0, sensors.noise_m,
      "RMS position noise"),
    QA("sensors", "hall_k", VC_DIM_NONE, "auto", 0, 1, "auto", sensors.hall_k_m_per_V2,
       "measured Hall-pair map x = k (U_front^2 - U_rear^2) + x0 (eq. 2): k in m/V^2, a "
       "bare number (`vcoil fit hall --update` sets it); the firmware header uses it; auto: "
       "range over the ADC full scale"),
    Q("sensors", "hall_x0", VC_DIM_LENGTH, "0 mm", -0.1, 0.1, 0, sensors.hall_x0_m,
      "x0 of the measured Hall-pair map (with hall_k; `vcoil fit hall --update` sets it)"),

    Q("control", "update_rate", VC_DIM_FREQUENCY, "1 kHz", 1, 1e6, 1, control.update_rate_Hz,
      "control loop update rate"),
    Q("control", "delay", VC_DIM_TIME, "100 us", 0, 1, 0, control.delay_s,
      "computation delay between sampling and applying the new voltage"),
    I("control", "filter_window", "23", 3, 4096, NULL, control.filter_window,
      "samples in the linear-regression velocity filter"),
    QA("control", "kf", VC_DIM_FORCE_PER_CURRENT, "auto", 0, 1e4, "auto", control.kf_N_per_A,
       "Kf the controller uses; auto: the model's"),
    QA("control", "r", VC_DIM_RESISTANCE, "auto", 0, 1e6, "auto", control.r_ohm,
       "R the controller uses; auto: the model's"),
    QA("control", "l", VC_DIM_INDUCTANCE, "auto", 0, 10, "auto", control.l_H,
       "L the controller uses; auto: the model's"),

    QA("plant", "kf", VC_DIM_FORCE_PER_CURRENT, "auto", 0, 1e4, "auto", plant.kf_N_per_A,
       "the real actuator's Kf (measured); auto: the model's"),
    QA("plant", "r", VC_DIM_RESISTANCE, "auto", 0, 1e6, "auto", plant.r_ohm,
       "the real coil's R at 20 degC (measured); auto: the model's"),
    QA("plant", "l", VC_DIM_INDUCTANCE, "auto", 0, 10, "auto", plant.l_H,
       "the real coil's L (measured); auto: the model's"),
    QA("plant", "mass", VC_DIM_MASS, "auto", 0, 10, "auto", plant.mass_kg,
       "the real moving mass (measured); auto: the model's"),
    S("plant", "kfx", "", plant.kfx,
      "the real actuator's Kf over the stroke: a CSV table x_m,Kf_N_per_A (or x_m,i_A,F_N), "
      "relative to the design's folder (`vcoil fit kfx --update` writes one); `transient` "
      "and `run` give the plant this Kf(x) and `firmware` (and the simulated controller) "
      "compensates with it, unless `--kfx` gives another; empty: constant Kf"),

    /* round actuators (docs/round.md): the (r, z) half-plane, z = 0 the cup's outer bottom */
    E("actuator", "kind", "flat", VC_CHOICE_NAMES(VC_ACTUATOR_KIND_LIST), actuator.kind,
      "flat: the paper's planar coil between magnet walls; round: a cylindrical voice coil in "
      "an annular gap (the round.* keys)"),
    E("round", "magnet", "disc", VC_CHOICE_NAMES(VC_ROUND_MAGNET_LIST), round.magnet,
      "disc: an axially magnetised disc on the cup's bottom under a pole piece; ring: a "
      "radially magnetised ring on the cup's wall facing a core (the pole to the top)"),
    Q("round", "cup_radius", VC_DIM_LENGTH, "15 mm", 1 * MM, 0.5, 1, round.cup_radius_m,
      "outer radius of the cup (the device's outer diameter / 2)"),
    Q("round", "cup_wall", VC_DIM_LENGTH, "2.5 mm", 0.1 * MM, 0.2, 1, round.cup_wall_m,
      "radial thickness of the cup's wall"),
    Q("round", "cup_bottom", VC_DIM_LENGTH, "3 mm", 0.1 * MM, 0.2, 1, round.cup_bottom_m,
      "axial thickness of the cup's bottom (back iron)"),
    Q("round", "magnet_radius", VC_DIM_LENGTH, "9 mm", 0.5 * MM, 0.5, 1, round.magnet_radius_m,
      "disc: the magnet's radius (ring: unused)"),
    Q("round", "magnet_thickness", VC_DIM_LENGTH, "5 mm", 0.1 * MM, 0.2, 1,
      round.magnet_thickness_m,
      "along the magnetisation: disc axial thickness, ring radial thickness"),
    Q("round", "magnet_height", VC_DIM_LENGTH, "6 mm", 0.1 * MM, 0.2, 1, round.magnet_height_m,
      "ring: axial height at the top of the wall (disc: unused)"),
    Q("round", "pole_radius", VC_DIM_LENGTH, "9 mm", 0.5 * MM, 0.5, 1, round.pole_radius_m,
      "radius of the pole piece (disc) or core (ring): the gap's inner face"),
    Q("round", "pole_thickness", VC_DIM_LENGTH, "4 mm", 0.1 * MM, 0.2, 1, round.pole_thickness_m,
      "disc: axial thickness of the pole piece on the magnet; its top is the wall's top"),
    Q("round", "plate_thickness", VC_DIM_LENGTH, "0 mm", 0, 0.2, 0, round.plate_thickness_m,
      "top plate: an iron washer this thick at the top of the wall reaching in to "
      "pole_radius + (cup gap - former - coil clearances) (0: none, the wall's face is the gap)"),
    QA("round", "coil_inner_radius", VC_DIM_LENGTH, "auto", 0, 0.5, "auto",
       round.coil_inner_radius_m,
       "inner radius of the winding; auto: pole_radius + former_thickness + coil.clearance"),
    Q("round", "coil_depth", VC_DIM_LENGTH, "2 mm", 0.05 * MM, 0.1, 1, round.coil_depth_m,
      "radial winding depth"),
    Q("round", "coil_height", VC_DIM_LENGTH, "8 mm", 0.2 * MM, 0.3, 1, round.coil_height_m,
      "axial winding height (centred on the gap's mid-height at coil.rest_offset 0)"),
    Q("round", "former_thickness", VC_DIM_LENGTH, "0.2 mm", 0, 5 * MM, 0, round.former_thickness_m,
      "radial thickness of the coil former inside the winding (its mass is coil.former_mass)"),
    Q("round", "stroke", VC_DIM_LENGTH, "3 mm", 0, 0.1, 0, round.stroke_m,
      "half range of the Bl(x), Le(x) and force-stroke sweep"),
    S("study", "tolerances", "", study.tolerances,
      "tolerance file (`KEY = normal(MEAN, SD)` lines): run adds a tolerance study of this many points to its report; a name under the data directory's studies/ (without .ini), or a path (relative to the design file); empty: none"),
    I("study", "samples", "200", 2, 100000, NULL, study.samples,
      "points of run's tolerance study (vcoil study --tolerances FILE --samples N)"),
};

int vc_design_n_keys(void)
{
    return (int)(sizeof KEYS / sizeof KEYS[0]);
}

const vc_key *vc_design_key(int i)
{
    return (i >= 0 && i < vc_design_n_keys()) ? &KEYS[i] : NULL;
}
