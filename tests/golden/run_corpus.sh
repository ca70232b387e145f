#!/bin/sh
# run_corpus.sh BIN OUTDIR - run a corpus of vcoil commands (every command and its
# major options on the shipped design, profiles and bench records, with and without
# --json) and keep, per case, stdout (NAME.out), stderr (NAME.err), the exit code
# (NAME.rc) and the files it wrote (under OUTDIR/files/NAME/). Run from the source
# tree (the commands read data/ relative to it). Compare two corpora with
# tests/golden/compare.sh REF NEW, which filters the timing figures.
set -u
BIN=$1
OUT=$2
D=data/designs/grand_key.ini
B=data/bench
rm -rf "$OUT"
mkdir -p "$OUT/files"

# case NAME ARGS...: '@F' in an argument is replaced by this case's file folder
case_() {
    name=$1
    shift
    f="$OUT/files/$name"
    mkdir -p "$f"
    args=""
    for a in "$@"; do
        a=$(printf '%s' "$a" | sed "s|@F|$f|g")
        args="$args '$a'"
    done
    eval "\"$BIN\" $args" >"$OUT/$name.out" 2>"$OUT/$name.err"
    echo $? >"$OUT/$name.rc"
    rmdir "$f" 2>/dev/null
}

# both: the case without and with --json
both() {
    name=$1
    shift
    case_ "$name" "$@"
    case_ "$name.json" "$@" --json
}

case_ help --help
case_ noargs
case_ unknown frobnicate
for c in design model profile mesh fem size transient firmware fit run; do
    case_ "help_$c" "$c" --help
done

both design_show design show $D
both design_show_set design show $D --set coil.turns=200 --set key.width=15mm
case_ design_schema design schema
case_ design_schema.md design schema --markdown
case_ design_schema.json design schema --json
case_ design_bad design show tests/data/bad/does_not_exist.ini
case_ design_badset design show $D --set coil.nosuchkey=1

both model model $D
both model_current model $D --current 1.5
both model_set model $D --set coil.turns=150 --set magnet.br=1.3T
case_ model_usage model
case_ model_badopt model $D --frob

for k in static-dip soft double-blow spring-escapement; do
    both "profile_gen_$k" profile gen $k -o @F/p.csv --plot @F/p.png
done
both profile_gen_custom profile gen custom --touch struck --velocity 0.8 -o @F/p.csv
both profile_gen_pressed profile gen custom --touch pressed --velocity 0.3 --dt 2e-4 -o @F/p.csv
for p in data/profiles/*.csv; do
    n=$(basename "$p" .csv)
    both "profile_check_$n" profile check "$p"
    both "profile_check_design_$n" profile check "$p" --design $D
done
both profile_check_paper profile check data/profiles/soft.csv data/profiles/double-blow.csv --paper --plot @F/c.png
both profile_check_rkf profile check data/profiles/soft.csv --R 10 --Kf 30 --m-coil 50g --window 7
case_ profile_check_missing profile check no/such.csv

both mesh mesh $D -o @F/m.msh --vtk @F/m.vtu
both mesh_half mesh $D -o @F/m.msh --symmetry half --position 3mm
both mesh_full mesh $D -o @F/m.msh --symmetry full

both fem fem $D
both fem_design fem $D --current design --plot @F/f.png --vtk @F/f.vtu
both fem_half fem $D --symmetry half --current 1 --position 2mm
both fem_full fem $D --symmetry full --current -0.5
both fem_sweep fem $D --sweep iron.thickness=4mm:12mm:3 --csv @F/s.csv --plot @F/s.png
both fem_stroke fem $D --stroke -8mm:8mm:5 --csv @F/k.csv --plot @F/k.png
case_ fem_badsweep fem $D --sweep nosuch.key=1:2:3

both size size $D
both size_ipopt size $D --optimizer ipopt --profile data/profiles/soft.csv
both size_both size $D --optimizer both --plot @F/map.png --history @F/h.png
both size_sweep size $D --sweep key.width=12mm:16mm:3 --csv @F/s.csv
both size_pareto size $D --pareto 4 --csv @F/p.csv --plot @F/p.png
case_ size_badopt size $D --optimizer frob

for p in soft double-blow; do
    both "transient_$p" transient $D --profile $p
done
both transient_plot transient $D --profile data/profiles/soft.csv --plot @F/t --csv @F/t.csv --trace @F/t.txt
both transient_kalman transient $D --profile soft --filter kalman --kalman-q 1e5 --law eq9 --seed 3
both transient_lr1 transient $D --profile soft --filter lr1 --no-dead-comp
both transient_pwm transient $D --profile soft --pwm switched
both transient_kfx transient $D --profile soft --kfx $B/kfx.csv --kfx-comp
both transient_sweep transient $D --profile soft --sweep coil.turns=150:300:4 --csv @F/s.csv
both transient_fail transient $D --profile double-blow --set drive.supply=3V
case_ transient_noprofile transient $D

both firmware firmware $D -o @F/p.h
both firmware_kalman firmware $D -o @F/p.h --filter kalman --law eq9 --no-dead-comp
both firmware_kfx firmware $D -o @F/p.h --kfx $B/kfx.csv

both fit_kf fit kf $B/kf.csv --plot @F/kf.png
both fit_kf_norobust fit kf $B/kf.csv --no-robust --confidence 0.9
both fit_r fit r $B/r.csv
both fit_r_alpha fit r $B/r.csv --alpha 0.004
both fit_l fit l $B/l_step.csv --plot @F/l.png
for f in dynamic dynamic_free_coil; do
    both "fit_$f" fit dynamic $B/$f.csv
done
both fit_dynamic_window fit dynamic $B/dynamic.csv --window 21 --cond-warn 10
both fit_kfx fit kfx $B/kfx.csv --plot @F/kfx.png
both fit_kfx_order fit kfx $B/kfx.csv --max-order 4 --limit 0.9
for h in hall_fast hall_ideal hall_slow; do
    both "fit_$h" fit hall $B/$h.csv
done
both fit_hall_order fit hall $B/hall_slow.csv --order 3 --plot @F/h.png
both fit_compare fit compare $B/kf.csv $B/dynamic.csv
cp $D "$OUT/files/upd.ini" 2>/dev/null
both fit_update fit kf $B/kf.csv --update "$OUT/files/upd.ini"
case_ fit_badkind fit frob $B/kf.csv

# error paths: what is printed before the error, and the exit code
both size_jpeak size $D --set limits.j_peak_max=0.5A/mm2
case_ fem_quarter_position fem $D --position 2mm
case_ fem_stroke_quarter fem $D --stroke -8mm:8mm:5 --symmetry quarter
case_ fem_sweep_bad fem $D --sweep key.width=14mm:1mm:2
case_ transient_sweep_bad transient $D --profile soft --sweep key.width=14mm:1mm:2
case_ size_sweep_bad size $D --sweep key.width=14mm:1mm:2
case_ fit_plot_bad fit kf $B/kf.csv --plot /nonexistent/dir/kf.png
case_ profile_plot_bad profile check data/profiles/soft.csv --plot /nonexistent/dir/p.png
case_ firmware_bad firmware $D -o /nonexistent/dir/p.h
case_ run_infeasible run $D -o @F/run --set limits.j_peak_max=0.5A/mm2
case_ run_fem_fails run $D -o @F/run --set iron.material=nosuch
both transient_fail_sweep transient $D --profile double-blow --sweep drive.supply_voltage=3V:15V:3

both run run $D -o @F/run
case_ run_set run $D -o @F/run --set coil.turns=200 --json
case_ run_usage run $D
