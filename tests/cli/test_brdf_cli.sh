#!/usr/bin/env bash
# Command-line contract of `brdf` (../shared/docs/interfaces.md): exit codes 0 / 2 / 1 and messages
# that name the problem. Usage: test_brdf_cli.sh BIN_DIR
set -u
bin="$1/brdf"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
source "$(dirname "$0")/lib.sh"

expect 0 "train" -- "$bin" --help
expect 0 "--materials" -- "$bin" train --help
expect 0 "MODEL" -- "$bin" info --help
expect 2 "subcommand" -- "$bin"
expect 2 "--out" -- "$bin" train --builtin 3
expect 2 "--materials PATH..., --builtin N, or both" -- "$bin" train --out "$tmp/x.model"
expect 2 "no such material" -- "$bin" train --materials "$tmp/none" --out "$tmp/x.model"
expect 2 "at least 2 materials" -- "$bin" train --builtin 1 --out "$tmp/x.model"
expect 2 "not among the given materials" -- "$bin" train --builtin 4 --holdout paper10 --out "$tmp/x.model"
expect 2 "the only split" -- "$bin" train --builtin 4 --split halves --out "$tmp/x.model"
expect 2 "missing.model: model file: no such file" -- "$bin" info "$tmp/missing.model"
printf 'not a model at all, just text that is long enough to read a header from..........' >"$tmp/text.model"
expect 2 "text.model.*(header alone|magic)" -- "$bin" info "$tmp/text.model"

# A small built-in model: train, inspect, and a truncated copy is refused.
expect 0 "components    20" -- "$bin" train --builtin 7 --seed 3 --out "$tmp/b7.model"
expect 0 "builtin-004-plastic" -- "$bin" info "$tmp/b7.model"
expect 0 "cumulative" -- "$bin" info "$tmp/b7.model"
head -c 100000 "$tmp/b7.model" >"$tmp/cut.model"
expect 2 "cut.model.*truncated" -- "$bin" info "$tmp/cut.model"
# Same seed, same file: training is deterministic.
"$bin" train --builtin 7 --seed 3 --out "$tmp/b7b.model" >/dev/null
if cmp -s "$tmp/b7.model" "$tmp/b7b.model"; then echo "ok:   deterministic model file"; else
  echo "FAIL: the same training gave different model files"; fails=$((fails + 1)); fi

# Directions, reconstruction and evaluation on the small model.
expect 0 "condition number" -- "$bin" directions --model "$tmp/b7.model" -n 4 --restarts 2 --out "$tmp/d4.json"
grep -q '"components_used"' "$tmp/d4.json" || { echo "FAIL: DIRS.json lacks components_used"; fails=$((fails + 1)); }
expect 2 "-n" -- "$bin" directions --model "$tmp/b7.model" -n 0 --out "$tmp/d0.json"
cat >"$tmp/samples.json" <<'JSON'
{"samples": [
 {"theta_h_deg": 1.0, "theta_d_deg": 10.0, "phi_d_deg": 90.0, "rgb": [2.0, 1.5, 1.0], "sigma": [0.1, 0.1, 0.1]},
 {"theta_h_deg": 30.0, "theta_d_deg": 20.0, "phi_d_deg": 45.0, "rgb": [0.1, 0.08, 0.05], "sigma": [0.01, 0.01, 0.01]},
 {"theta_h_deg": 5.5, "theta_d_deg": 60.2, "phi_d_deg": 170.0, "rgb": [0.5, 0.4, 0.3], "sigma": [0.05, 0.05, 0.05]},
 {"theta_h_deg": 60.0, "theta_d_deg": 5.0, "phi_d_deg": 10.0, "rgb": [0.09, 0.07, 0.05], "sigma": [0.01, 0.01, 0.01]}
]}
JSON
expect 0 "albedo" -- "$bin" reconstruct --model "$tmp/b7.model" --samples "$tmp/samples.json" --out "$tmp/r.binary" --json "$tmp/r.json"
size=$(stat -c %s "$tmp/r.binary" 2>/dev/null || echo 0)
[ "$size" -eq 34992012 ] && echo "ok:   reconstruction is a full MERL file" || { echo "FAIL: r.binary has $size bytes"; fails=$((fails + 1)); }
sed 's/"theta_h_deg": 60.0, "theta_d_deg": 5.0/"theta_h_deg": 80.0, "theta_d_deg": 80.0/' "$tmp/samples.json" >"$tmp/below.json"
expect 2 "sample 3.*horizon" -- "$bin" reconstruct --model "$tmp/b7.model" --samples "$tmp/below.json" --out "$tmp/x.binary"
echo '{"samples": [{"theta_h_deg": 1, "theta_d_deg": 10, "phi_d_deg": 90}]}' >"$tmp/norgb.json"
expect 2 "/samples/0.*rgb" -- "$bin" reconstruct --model "$tmp/b7.model" --samples "$tmp/norgb.json" --out "$tmp/x.binary"
echo '{"samples": [{"theta_h_deg": 100, "theta_d_deg": 10, "phi_d_deg": 90, "rgb": [1,1,1]}]}' >"$tmp/range.json"
expect 2 "/samples/0/theta_h_deg = 100" -- "$bin" reconstruct --model "$tmp/b7.model" --samples "$tmp/range.json" --out "$tmp/x.binary"
# Measured and built-in materials together; a material given twice is refused.
expect 0 "files: .*r.binary plus builtin analytic database, 4 materials" -- "$bin" train --materials "$tmp/r.binary" --builtin 4 --out "$tmp/mix.model"
expect 0 "training +5 materials" -- "$bin" info "$tmp/mix.model"
expect 0 "r +[0-9.]+ [0-9.]+" -- "$bin" info "$tmp/b7.model" --test "$tmp/r.binary"
expect 0 "r +[0-9.]+ .* [0-9.]+/[0-9]+/[0-9.]+  [0-9.]+/[0-9]+/[0-9.]+$" -- "$bin" info "$tmp/b7.model" --test "$tmp/r.binary" --image-size 24
expect 2 "image-size requires --test" -- "$bin" info "$tmp/b7.model" --image-size 24
expect 2 "image-size.*not in range|image-size.*5000" -- "$bin" info "$tmp/b7.model" --test "$tmp/r.binary" --image-size 5000
expect 2 "given twice" -- "$bin" train --materials "$tmp/r.binary" "$tmp/r.binary" --out "$tmp/x.model"
expect 2 "directions table1: the set has n = 1, 2, 5, 10 or 20, not 3" -- "$bin" eval --model "$tmp/b7.model" --test "$tmp/r.binary" --directions table1 -n 3
expect 0 "table1 +5" -- "$bin" eval --model "$tmp/b7.model" --test "$tmp/r.binary" --directions table1 -n 5 --json "$tmp/rep.json"
grep -q '"mean_mapped_rmse"' "$tmp/rep.json" || { echo "FAIL: REPORT.json lacks mean_mapped_rmse"; fails=$((fails + 1)); }
expect 0 "file +4" -- "$bin" eval --model "$tmp/b7.model" --test "$tmp/r.binary" --directions "$tmp/d4.json"

# Sphere mode and renderings.
expect 0 "sphere mode, n = 2 images" -- "$bin" directions --model "$tmp/b7.model" --mode sphere -n 2 --out "$tmp/s2.json"
grep -q '"mode": "sphere"' "$tmp/s2.json" || { echo "FAIL: sphere DIRS.json lacks its mode"; fails=$((fails + 1)); }
expect 0 "theta_d:" -- "$bin" eval --model "$tmp/b7.model" --test "$tmp/r.binary" --mode sphere --directions "$tmp/s2.json"
expect 2 "sphere-mode set" -- "$bin" eval --model "$tmp/b7.model" --test "$tmp/r.binary" --directions table2 -n 2
expect 0 "rendered r beside" -- "$bin" render --brdf "$tmp/r.binary" --reference "$tmp/r.binary" --out "$tmp/r.png" --size 64
head -c 8 "$tmp/r.png" | od -An -c | grep -q "P   N   G" && echo "ok:   PNG written" || { echo "FAIL: no PNG"; fails=$((fails + 1)); }
expect 2 "no such material" -- "$bin" render --brdf "$tmp/missing.binary" --out "$tmp/m.png"

# Numerical stress: every case finite or the expected error.
expect 0 "ok +a NaN sample" -- "$bin" stress --model "$tmp/b7.model" -n 5 --observations 3 --json "$tmp/stress.json"
grep -q '"ok": false' "$tmp/stress.json" && { echo "FAIL: a stress case failed"; fails=$((fails + 1)); }

# Cross-validation over a small set of built-in materials written as MERL files.
mkdir -p "$tmp/cv"
for i in 1 2 3 4 5 6; do cp "$tmp/r.binary" "$tmp/cv/m$i.binary"; done
expect 0 "cross-validated mean mapped RMSE" -- "$bin" crossval --materials "$tmp/cv" --folds 3 -n 4 --directions random --scratch "$tmp"
expect 2 "--folds: Value 1 not in range 2 to 1000" -- "$bin" crossval --materials "$tmp/cv" --folds 1 --scratch "$tmp"
# Options are range-checked, NaN included (they were replaced by defaults), and zero draws refused.
expect 2 "--eta: value nan is not a finite number above 0" -- "$bin" reconstruct --model "$tmp/b7.model" --samples "$tmp/none.json" --out "$tmp/x.binary" --eta nan
expect 2 "--components: Value -5 not in range" -- "$bin" reconstruct --model "$tmp/b7.model" --samples "$tmp/none.json" --out "$tmp/x.binary" --components -5
expect 2 "--exposure: value nan is not a finite number above 0" -- "$bin" render --brdf "$tmp/none.binary" --out "$tmp/x.png" --exposure nan
expect 2 "--random-draws: Value 0 not in range" -- "$bin" eval --model "$tmp/b7.model" --test "$tmp/none.binary" --directions random --random-draws 0

# A samples file beyond the reconstruction's size limit is refused before any work.
python3 -c 'import json; print(json.dumps({"samples": [{"theta_h_deg": 10, "theta_d_deg": 10, "phi_d_deg": 90, "rgb": [1, 1, 1]}] * 20001}))' >"$tmp/many.json"
expect 2 "many.json: /samples: 20001 samples, at most 20000" -- "$bin" reconstruct --model "$tmp/b7.model" --samples "$tmp/many.json" --out "$tmp/x.binary"
# An image-based scan's thousands of samples reconstruct (the cost grows with the count, docs/estimation.md).
python3 -c '
import json, math
s = [{"theta_h_deg": 0.5 + (i % 60), "theta_d_deg": 1 + (i // 60) % 60, "phi_d_deg": 90, "rgb": [0.3, 0.3, 0.3], "sigma": [0.01, 0.01, 0.01]} for i in range(3000)]
print(json.dumps({"samples": s}))' >"$tmp/thousands.json"
expect 0 "" -- "$bin" reconstruct --model "$tmp/b7.model" --samples "$tmp/thousands.json" --out "$tmp/thousands.binary"

# Sec. 8 models: a set from one training reconstructs; a sibling from another training is refused,
# naming the files (peak ratios of the 8 materials: 1, 1.71, 3.18, 4.05, 36.1, 155, 692, 8.85e4).
for t in 3 4; do
  "$bin" train --builtin 8 --seed 3 --components 3 --split soft-specular --split-threshold $t --out "$tmp/s$t.model" >/dev/null
done
"$bin" train --builtin 8 --seed 4 --components 3 --split soft-specular --split-threshold 3 --out "$tmp/o.model" >/dev/null
expect 0 "reconstructed .*ss.binary" -- "$bin" reconstruct --model "$tmp/s3.model" --samples "$tmp/samples.json" --soft-specular --out "$tmp/ss.binary"
mkdir -p "$tmp/mix1" "$tmp/mix2"
cp "$tmp/s3.model" "$tmp/s3.specular.model" "$tmp/mix1/" && cp "$tmp/s4.soft.model" "$tmp/mix1/s3.soft.model"
expect 2 "soft/specular models .*mix1/s3.model.* are not one training: .*mix1/s3.soft.model records another soft/specular rule" -- \
  "$bin" reconstruct --model "$tmp/mix1/s3.model" --samples "$tmp/samples.json" --soft-specular --out "$tmp/x.binary"
cp "$tmp/s3.model" "$tmp/s3.soft.model" "$tmp/mix2/" && cp "$tmp/o.specular.model" "$tmp/mix2/s3.specular.model"
expect 2 "not one training: .*mix2/s3.specular.model comes from .*seed 4" -- \
  "$bin" reconstruct --model "$tmp/mix2/s3.model" --samples "$tmp/samples.json" --soft-specular --out "$tmp/x.binary"
cp "$tmp/s3.soft.model" "$tmp/mix2/s3.model"
expect 2 "mix2/s3.model has role \"soft\", expected \"all\"" -- \
  "$bin" reconstruct --model "$tmp/mix2/s3.model" --samples "$tmp/samples.json" --soft-specular --out "$tmp/x.binary"
[ ! -e "$tmp/x.binary" ] && echo "ok:   nothing written from a mixed set" || { echo "FAIL: x.binary written"; fails=$((fails + 1)); }
rm -rf "$tmp/mix1" "$tmp/mix2" "$tmp"/s3.* "$tmp"/s4.* "$tmp"/o.*

# The whole report, reduced: every file it promises.
expect 0 "report written" -- "$bin" report --model "$tmp/b7.model" --test "$tmp/r.binary" --out "$tmp/report" --max-n 5 --restarts 1
for f in accuracy.md report.json error_vs_n.png error_vs_time.png render-r-n5.png render-sphere-r-n2.png; do
  [ -s "$tmp/report/$f" ] || { echo "FAIL: report lacks $f"; fails=$((fails + 1)); }
done

echo "$fails failed"
[ "$fails" -eq 0 ]
