#!/usr/bin/env python3
"""Instrument exports of one synthetic actuator, for tests/data/bench/ (docs/fit.md,
"Records from the instrument").

Each record is written the way a bench instrument or its logging software writes it
(a metadata block before the header, timestamps, ';' or tab separators, decimal
commas, a units row, units such as kgf, lbf, mN, mA, mV, degF, in), from one known
truth, the paper's prototype (paper 3.1, Table 2):

    Kf = 35.72 N/A, F0 = -0.64 N, R = 12.6 ohm at 20 degC (copper, 0.00393 1/K),
    V0 = 20 mV, L = 10.64 mH; Kf(x) = Kf (1 - 0.0015 (x/mm - 0.4)^2) over +-6 mm;
    Hall pair x = k (U_front^2 - U_rear^2) + x0, k = 1 mm/V^2, x0 = 0.2 mm.

truth.txt lists, for every record, the kind `vcoil fit` runs on it, the quantities
checked with their true values (SI, as the fit reports them) and the outliers
planted. tests/test_fit_corpus.c fits every record without options and checks that
each 95 % interval covers its truth. The seeds are fixed: the files come out the
same on every run (python3 tests/tools/gen_instrument.py tests/data/bench).
"""
import math
import os
import random
import sys

KF, F0, R20, ALPHA, V0, L = 35.72, -0.64, 12.6, 0.00393, 0.02, 10.64e-3
KFX_A, KFX_XC = 0.0015, 0.4e-3  # Kf(x) = KF (1 - KFX_A ((x - KFX_XC)/mm)^2)
HALL_K, HALL_X0 = 1e-3, 0.2e-3   # m/V^2, m
G0 = 9.80665                     # standard gravity: kgf, gf
LBF = 0.45359237 * G0            # N
OZF = LBF / 16.0


def num(v, fmt, comma=False):
    s = format(v, fmt)
    return s.replace(".", ",") if comma else s


def iso(t0_s, t_s):
    """ISO 8601 date-time (UTC, 'Z') of t0 + t, with milliseconds."""
    tot = t0_s + t_s
    ms = int(round((tot - math.floor(tot)) * 1000.0))
    sec = int(math.floor(tot)) + ms // 1000
    ms %= 1000
    days, rem = divmod(sec, 86400)
    # days since 1970-01-01 to a civil date (H. Hinnant's civil_from_days)
    z = days + 719468
    era = z // 146097
    doe = z - era * 146097
    yoe = (doe - doe // 1460 + doe // 36524 - doe // 146096) // 365
    y = yoe + era * 400
    doy = doe - (365 * yoe + yoe // 4 - yoe // 100)
    mp = (5 * doy + 2) // 153
    d = doy - (153 * mp + 2) // 5 + 1
    m = mp + 3 if mp < 10 else mp - 9
    y += m <= 2
    return "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ" % (y, m, d, rem // 3600, rem // 60 % 60,
                                                   rem % 60, ms)


def clock(t_s, comma=False, digits=1):
    """Elapsed time hh:mm:ss.s (digits after the point)."""
    h, rem = divmod(round(t_s, digits), 3600.0)
    m, s = divmod(rem, 60.0)
    return "%02d:%02d:%s" % (h, m, num(s, "0%d.%df" % (3 + digits, digits), comma))


def write(folder, name, lines, truth, out):
    with open(os.path.join(folder, name), "w", newline="") as f:
        f.write("".join(lines))
    out.extend(truth)
    print("wrote %s/%s (%d lines)" % (folder, name, len(lines)))


def psu_r(folder, truth):
    """A PSU/DMM logger: metadata block, ISO 8601 date-times, current in mA, degC."""
    g = random.Random(2601)
    t0 = 1796117400.0  # 2026-12-01T09:30:00Z
    ls = ["Instrument,Keysight E36312A + 34465A\r\n", "Serial,MY59001234\r\n",
          "Firmware,2.1.5\r\n", "Start,2026-12-01T09:30:00Z\r\n", "Interval (s),2\r\n",
          "Channel,CH1 4-wire\r\n", "\r\n",
          "Timestamp,Current (mA),Voltage (V),Temperature (degC)\r\n"]
    n = 24
    for j in range(n):
        i = 0.05 + 0.95 * j / (n - 1)
        T = 20.0 + 14.0 * j / (n - 1)
        v = R20 * (1 + ALPHA * (T - 20.0)) * i + V0 + g.gauss(0, 4e-3)
        ls.append("%s,%s,%s,%s\r\n" % (iso(t0, 2.0 * j), num(i * 1e3, ".3f"), num(v, ".5f"),
                                       num(T + g.gauss(0, 0.05), ".2f")))
    write(folder, "psu_log_r.csv", ls,
          ["psu_log_r.csv r R_20degC %.10g" % R20, "psu_log_r.csv r V0 %.10g" % V0,
           "psu_log_r.csv r n_outliers 0"], truth)


def loadcell_kgf(folder, truth):
    """A load-cell logger in a decimal-comma locale: ';', a metadata block, a units
    row, elapsed hh:mm:ss,s, force in kgf; one glitch (a knock on the bench)."""
    g = random.Random(2602)
    ls = ["Device;QuantumX MX840B\n", "Transducer;U9C 50 N\n", "Operator;bench 2\n",
          "Date;01.12.2026\n", "Sample rate;1 Hz\n", "\n",
          "Time;Force;Current\n", "hh:mm:ss.s;kgf;A\n"]
    n = 25
    for j in range(n):
        i = -1.5 + 3.0 * j / (n - 1)
        F = KF * i + F0 + g.gauss(0, 0.12) + (4.0 if j == 17 else 0.0)
        ls.append("%s;%s;%s\n" % (clock(1.5 * j, True), num(F / G0, ".5f", True),
                                  num(i, ".4f", True)))
    write(folder, "loadcell_kf_kgf.csv", ls,
          ["loadcell_kf_kgf.csv kf Kf %.10g" % KF, "loadcell_kf_kgf.csv kf F0 %.10g" % F0,
           "loadcell_kf_kgf.csv kf n_outliers 1"], truth)


def gauge_lbf(folder, truth):
    """A force gauge's tab-separated export: reading number, elapsed seconds, lbf, mA."""
    g = random.Random(2603)
    ls = ["Model\tM5-20 (Series 5)\n", "Units\tlbf\n", "Capacity\t20 lbf\n", "\n",
          "Reading\tElapsed (s)\tLoad [lbf]\tI [mA]\n"]
    n = 21
    for j in range(n):
        i = -1.0 + 2.0 * j / (n - 1)
        F = KF * i + F0 + g.gauss(0, 0.1)
        ls.append("%d\t%s\t%s\t%s\n" % (j + 1, num(0.5 * j, ".1f"), num(F / LBF, ".4f"),
                                        num(i * 1e3, ".1f")))
    write(folder, "gauge_kf_lbf.tsv", ls,
          ["gauge_kf_lbf.tsv kf Kf %.10g" % KF, "gauge_kf_lbf.tsv kf n_outliers 0"], truth)


def psu_degf(folder, truth):
    """A supply in a decimal-comma locale: ';', mV, mA, degF (a US thermocouple meter)."""
    g = random.Random(2604)
    ls = ["% exported by PowerLog 4.2\n", "Source;E3631A\n", "Probe;K-type, degF\n",
          "Voltage [mV];Current [mA];Temperature [degF]\n"]
    n = 18
    for j in range(n):
        i = 0.1 + 0.8 * j / (n - 1)
        T = 68.0 + 30.0 * j / (n - 1)
        Tc = (T - 32.0) * 5.0 / 9.0
        v = R20 * (1 + ALPHA * (Tc - 20.0)) * i + V0 + g.gauss(0, 3e-3)
        ls.append("%s;%s;%s\n" % (num(v * 1e3, ".2f", True), num(i * 1e3, ".2f", True),
                                  num(T + g.gauss(0, 0.1), ".1f", True)))
    write(folder, "psu_r_degF.csv", ls,
          ["psu_r_degF.csv r R_20degC %.10g" % R20, "psu_r_degF.csv r n_outliers 0"], truth)


def scope_step(folder, truth):
    """An oscilloscope export of the blocked coil's 5 V step: metadata, ms, V, mA."""
    g = random.Random(2605)
    ls = ["Model,DS1104Z\n", "Sample rate,100 kSa/s\n", "Record length,1200\n",
          "Probe CH2,current probe 100 mV/A\n",
          "Time (ms),Voltage (V),Current (mA)\n"]
    fs, n, t0, vs = 1e5, 1200, 1.0e-3, 5.0
    for j in range(n):
        t = j / fs
        on = t > t0
        i = vs / R20 * (1 - math.exp(-(t - t0) * R20 / L)) if on else 0.0
        ls.append("%s,%s,%s\n" % (num(t * 1e3, ".2f"), num(vs * on + g.gauss(0, 5e-3), ".4f"),
                                  num((i + g.gauss(0, 5e-4)) * 1e3, ".3f")))
    write(folder, "scope_l_step.csv", ls,
          ["scope_l_step.csv l L %.10g" % L, "scope_l_step.csv l R %.10g" % R20,
           "scope_l_step.csv l t0 %.10g" % t0], truth)


def daq_dynamic(folder, truth):
    """A DAQ's tab-separated export of the key moved by hand while a two-tone voltage
    drives the coil: metadata, elapsed time hh:mm:ss.ssss, a units row (V, mA, mm).
    V = R i + L di/dt + Kf v
    (eq. 4) with i and x given, so the record satisfies the model exactly before
    its sensor noise (V 10 mV, i 0.5 mA, x 1 um)."""
    g = random.Random(2606)
    ls = ["DAQ\tNI USB-6211\n", "Rate\t10000 S/s\n", "Position\tlaser LK-G152, 1 V/mm\n",
          "Start\t2026-12-01 10:12:03\n", "\n",
          "Time\tVoltage\tCurrent\tPosition\n", "hh:mm:ss.ssss\tV\tmA\tmm\n"]
    fs, n = 1e4, 4000
    cur = [(0.20, 2 * math.pi * 37.0, 0.0), (0.08, 2 * math.pi * 173.0, 1.0)]
    pos = [(4e-3, 2 * math.pi * 2.5, 0.3), (1e-3, 2 * math.pi * 7.1, -0.7)]
    for j in range(n):
        t = j / fs
        i = sum(a * math.sin(w * t + p) for a, w, p in cur)
        di = sum(a * w * math.cos(w * t + p) for a, w, p in cur)
        x = sum(a * math.sin(w * t + p) for a, w, p in pos)
        v = sum(a * w * math.cos(w * t + p) for a, w, p in pos)
        V = R20 * i + L * di + KF * v
        ls.append("%s\t%s\t%s\t%s\n" % (clock(754.0 + t, digits=4), num(V + g.gauss(0, 0.01), ".5f"),
                                        num((i + g.gauss(0, 5e-4)) * 1e3, ".4f"),
                                        num((x + g.gauss(0, 1e-6)) * 1e3, ".5f")))
    write(folder, "daq_dynamic.tsv", ls,
          ["daq_dynamic.tsv dynamic R %.10g" % R20, "daq_dynamic.tsv dynamic L %.10g" % L,
           "daq_dynamic.tsv dynamic Kf %.10g" % KF], truth)


def stroke_kfx(folder, truth):
    """A force-over-stroke sweep at 0.5 A in a decimal-comma locale: position in
    inches from a dial stage, force in mN."""
    g = random.Random(2607)
    ls = ["Stage;Mitutoyo 0-1 in\n", "Load cell;LSB200 10 lb, readout in mN\n",
          "Current;0,5 A constant\n", "\n",
          "Position (in);Current (A);Force (mN)\n"]
    n = 49
    for j in range(n):
        x_in = -0.24 + 0.48 * j / (n - 1)
        x = x_in * 0.0254
        kf = KF * (1 - KFX_A * ((x - KFX_XC) / 1e-3) ** 2)
        F = 0.5 * kf + g.gauss(0, 0.02)
        ls.append("%s;%s;%s\n" % (num(x_in, ".3f", True), num(0.5, ".3f", True),
                                  num(F * 1e3, ".1f", True)))
    xmin, xmax = -0.24 * 0.0254, 0.24 * 0.0254
    loss = [KFX_A * ((xe - KFX_XC) / 1e-3) ** 2 for xe in (xmin, xmax)]
    write(folder, "stroke_kfx_mN_in.csv", ls,
          ["stroke_kfx_mN_in.csv kfx Kf_center %.10g" % KF,
           "stroke_kfx_mN_in.csv kfx loss_x_min %.10g" % loss[0],
           "stroke_kfx_mN_in.csv kfx loss_x_max %.10g" % loss[1]], truth)


def hall_mv(folder, truth):
    """The Hall pair against the laser: sensors in mV, the laser in um, one ISO
    8601 date-time per sample (ignored: the hall fit needs no time)."""
    g = random.Random(2608)
    t0 = 1796120000.0
    ls = ["Logger,PicoLog 1216\n", "Laser,LK-G152\n", "\n",
          "Timestamp,x (um),U_front (mV),U_rear (mV)\n"]
    n, u0 = 61, 2.5
    for j in range(n):
        x = -6e-3 + 12e-3 * j / (n - 1)
        d = (x - HALL_X0) / (4.0 * u0 * HALL_K)  # U_f^2 - U_r^2 = 4 u0 d
        ls.append("%s,%s,%s,%s\n" % (iso(t0, 0.1 * j), num((x + g.gauss(0, 5e-6)) * 1e6, ".1f"),
                                     num((u0 + d) * 1e3, ".2f"), num((u0 - d) * 1e3, ".2f")))
    write(folder, "hall_mV_um.csv", ls,
          ["hall_mV_um.csv hall k %.10g" % HALL_K, "hall_mV_um.csv hall x0 %.10g" % HALL_X0],
          truth)


def kf_ozf(folder, truth):
    """A small gauge logging ozf with a date-time in local time with its offset."""
    g = random.Random(2609)
    ls = ["# Imada DST-44A, ozf\n", "Serial: 2026-1187\n",
          "Date Time,Force (ozf),Current (A)\n"]
    n = 16
    for j in range(n):
        i = 0.1 + 0.5 * j / (n - 1)
        F = KF * i + F0 + g.gauss(0, 0.05)
        ls.append("2026-12-01 11:%02d:%02d+01:00,%s,%s\n" % (j // 60, j % 60,
                                                             num(F / OZF, ".3f"), num(i, ".4f")))
    write(folder, "gauge_kf_ozf.csv", ls,
          ["gauge_kf_ozf.csv kf Kf %.10g" % KF, "gauge_kf_ozf.csv kf n_outliers 0"], truth)


def main():
    folder = sys.argv[1] if len(sys.argv) > 1 else "tests/data/bench"
    os.makedirs(folder, exist_ok=True)
    truth = []
    for f in (psu_r, loadcell_kgf, gauge_lbf, psu_degf, scope_step, daq_dynamic, stroke_kfx,
              hall_mv, kf_ozf):
        f(folder, truth)
    with open(os.path.join(folder, "truth.txt"), "w") as f:
        f.write("# made by tests/tools/gen_instrument.py (its docstring states the truth)\n")
        f.write("# record kind quantity truth (SI, as vcoil fit reports it; n_outliers: "
                "the planted outliers)\n")
        f.write("".join(line + "\n" for line in truth))
    print("wrote %s/truth.txt (%d checks)" % (folder, len(truth)))


if __name__ == "__main__":
    main()
