#!/usr/bin/env python3
"""bench_layouts.py - data/bench/layouts/: canonical bench records of data/bench/
rewritten as instruments and spreadsheets write them (docs/fit.md, "Bench files").
tests/test_fit_formats.c checks that each fits like its canonical file.
Run from the repository root: python3 tests/tools/bench_layouts.py"""
import os

SRC = "data/bench"
DST = "data/bench/layouts"


def read(name):
    rows, head = [], None
    for line in open(os.path.join(SRC, name)):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        if head is None:
            head = line.split(",")
        else:
            rows.append([float(v) for v in line.split(",")])
    return head, rows


def num(v, comma=False):
    s = "%.17g" % v
    return s.replace(".", ",") if comma else s


def write(name, text):
    with open(os.path.join(DST, name), "w", encoding="utf-8", newline="") as f:
        f.write(text)


# Excel in a decimal-comma locale: BOM, ';', quoted headers with units, mA, CRLF.
h, rows = read("kf.csv")
t = "\ufeff" + '"Current (mA)";"Force (N)"\r\n'
for i, F in rows:
    t += "%s;%s\r\n" % (num(i * 1e3, True), num(F, True))
write("kf_excel.csv", t)

# A logger with unit suffixes in the names: i_mA (scaled to A), F_N.
t = "# force-current pairs of data/bench/kf.csv, current in mA\ni_mA,F_N\n"
for i, F in rows:
    t += "%s,%s\n" % (num(i * 1e3), num(F))
write("kf_mA.csv", t)

# Rigol-style: a comma after every field, // comments, the canonical names.
h, rows = read("r.csv")
t = "// data/bench/r.csv as an oscilloscope export writes it\n" + ",".join(h) + ",\n"
for r in rows:
    t += ",".join(num(v) for v in r) + ",\n"
write("r_rigol.csv", t)

# Tab-separated with a units row under short names (x in mm), % comments.
h, rows = read("kfx.csv")
t = "% data/bench/kfx.csv, tab-separated, position in mm\nx\ti\tF\nmm\tA\tN\n"
for x, i, F in rows:
    t += "%s\t%s\t%s\n" % (num(x * 1e3), num(i), num(F))
write("kfx_tab.csv", t)

# ';' with decimal commas, a units row in brackets, quoted names, trailing ';'.
h, rows = read("hall_slow.csv")
t = '# data/bench/hall_slow.csv from a spreadsheet\n"x";"U_front";"U_rear";\n"[mm]";"[V]";"[V]";\n'
for x, uf, ur in rows:
    t += "%s;%s;%s;\n" % (num(x * 1e3, True), num(uf, True), num(ur, True))
write("hall_semicolon.csv", t)
