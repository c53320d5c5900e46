#!/usr/bin/env bash
# Command-line contract of `gantryd` (../shared/docs/interfaces.md): plan, reachable, dry-run and check, their
# files, exit codes 0 / 2 / 1 and messages naming the problem. Usage: test_gantryd_cli.sh BIN_DIR SOURCE_DIR
set -u
bin="$1/gantryd"
src="$2"
cfg="$src/config/sim.json"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# The plan cache of these runs is their own, not the user's.
export XDG_CACHE_HOME="$tmp/cache"
source "$(dirname "$0")/lib.sh"
# check PYTHON-EXPRESSION FILE: a JSON property that must hold.
check() {
  if python3 -c "import json,sys; j=json.load(open(sys.argv[1])); sys.exit(0 if ($1) else 1)" "$2"; then
    echo "ok:   $1"
  else
    echo "FAIL: $1 ($2)"
    fails=$((fails + 1))
  fi
}

expect 0 "plan" -- "$bin" --help
expect 0 "--directions" -- "$bin" plan --help
expect 0 "--material" -- "$bin" dry-run --help
expect 2 "subcommand" -- "$bin"
expect 2 "--config" -- "$bin" plan --directions table1 --json "$tmp/p.json"
# Values as a person means them: empty is not "not given", whole numbers are decimal and in range.
expect 2 "-n 0 outside \[1, 200\]" -- "$bin" plan --config "$cfg" --directions table1 -n 0 --json "$tmp/p.json"
expect 2 "-n: value 017 is not a whole number in decimal" -- "$bin" plan --config "$cfg" --directions table1 -n 017 --json "$tmp/p.json"
expect 2 "--seed: value -1 is not a whole number in decimal >= 0" -- "$bin" plan --config "$cfg" --directions table1 --seed -1 --json "$tmp/p.json"
expect 2 "--seed: value 18446744073709551616 is out of range" -- "$bin" plan --config "$cfg" --directions table1 --seed 18446744073709551616 --json "$tmp/p.json"
expect 2 "--json: an empty value" -- "$bin" plan --config "$cfg" --directions table1 --json ""
expect 2 "--material: an empty value" -- "$bin" dry-run --config "$cfg" --material "" --out "$tmp/d"
expect 2 "--clients: value 0x10 is not a whole number in decimal" -- "$bin" soak --config "$cfg" --clients 0x10
[ ! -e "$tmp/p.json" ] && echo "ok:   no refused command wrote its output" || { echo "FAIL: a refused command wrote PLAN.json"; fails=$((fails + 1)); }

# Bad configs name the file, the JSON pointer, the value and the bound.
python3 - "$cfg" "$tmp" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
j["axes"][1]["acceleration"] = 0
json.dump(j, open(sys.argv[2] + "/bad-accel.json", "w"))
j = json.load(open(sys.argv[1]))
j["geometry"]["type"] = "hexapod"
json.dump(j, open(sys.argv[2] + "/bad-geometry.json", "w"))
j = json.load(open(sys.argv[1]))
j["constraints"]["min_separation_deg"] = 13
json.dump(j, open(sys.argv[2] + "/wide.json", "w"))
PY
python3 - "$cfg" "$tmp" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
j["axes"][0]["backend"]["positioning_error_sd"] = -1
json.dump(j, open(sys.argv[2] + "/bad-sim.json", "w"))
j = json.load(open(sys.argv[1]))
j["simulation"]["time_scale"] = -3
json.dump(j, open(sys.argv[2] + "/bad-time.json", "w"))
PY
# plan and reachable read the whole description as dry-run does (backend and /simulation settings).
expect 2 "bad-sim.json: /axes/0/backend/positioning_error_sd = -1: must lie within \[0, 10\]" -- "$bin" plan --config "$tmp/bad-sim.json" --directions table1 --json "$tmp/p.json"
expect 2 "bad-time.json: /simulation/time_scale = -3: must lie within \[0, 10\]" -- "$bin" reachable --config "$tmp/bad-time.json" --out "$tmp/m.bin"
expect 0 "20 poses" -- "$bin" plan --config "$src/config/sim-protocols.json" --directions table1 -n 20 --json "$tmp/pp.json"
expect 2 "bad-accel.json: /axes/1/acceleration = 0: must lie within \\[0.001, 1e\\+07\\]" -- "$bin" reachable --config "$tmp/bad-accel.json" --out "$tmp/m.bin"
expect 2 "/geometry/type = \"hexapod\": unknown geometry" -- "$bin" plan --config "$tmp/bad-geometry.json" --directions table1 --json "$tmp/p.json"
expect 2 "none.json: JSON file: no such file" -- "$bin" plan --config "$tmp/none.json" --directions table1 --json "$tmp/p.json"
echo '{"name": ' >"$tmp/broken.json"
expect 2 "broken.json: not valid JSON" -- "$bin" plan --config "$tmp/broken.json" --directions table1 --json "$tmp/p.json"
expect 2 "no n = 7 variant|table1" -- "$bin" plan --config "$cfg" --directions table1 -n 7 --json "$tmp/p.json"
expect 2 "no such file" -- "$bin" dry-run --config "$cfg" --material "$tmp/none.binary" --out "$tmp/d"
expect 2 "analytic:INDEX" -- "$bin" dry-run --config "$cfg" --material analytic:x --out "$tmp/d"

# reachable: MASK.bin of 1,458,000 bytes.
expect 0 "reachable" -- "$bin" reachable --config "$cfg" --out "$tmp/mask.bin"
size=$(stat -c %s "$tmp/mask.bin")
[ "$size" -eq 1458000 ] && echo "ok:   mask size" || { echo "FAIL: mask size $size"; fails=$((fails + 1)); }

# plan: PLAN.json with the contract's fields; Table 1 n = 20 at least 30 % faster than the table order.
expect 0 "20 poses, 0 unreachable" -- "$bin" plan --config "$cfg" --directions table1 -n 20 --json "$tmp/plan.json"
check "len(j['poses']) == 20 and j['unreachable'] == []" "$tmp/plan.json"
check "j['planned_time_s'] <= 0.7 * j['table_order_time_s']" "$tmp/plan.json"
check "set(j['poses'][0]['axes']) == {'light_az', 'light_el', 'cam_az', 'cam_el', 'tile_slide'}" "$tmp/plan.json"
check "all(isinstance(p['swapped'], bool) and 'theta_d_deg' in p['direction'] for p in j['poses'])" "$tmp/plan.json"
check "sorted(p['index'] for p in j['poses']) == list(range(20))" "$tmp/plan.json"
# A wider separation: Table 1 n = 10's theta_d = 4 and 6 deg are unreachable, with substitutes.
expect 0 "2 unreachable" -- "$bin" plan --config "$tmp/wide.json" --directions table1 -n 10 --json "$tmp/wide-plan.json"
check "len(j['unreachable']) == 2 and all('below the minimum 13.00 deg' in u['reason'] for u in j['unreachable'])" "$tmp/wide-plan.json"
check "all(u['nearest_reachable']['theta_d_deg'] >= 6.5 and u['condition_number_substituted'] > 0 for u in j['unreachable'])" "$tmp/wide-plan.json"

# The plan cache (docs/cli.md): the same inputs a second time are read, not planned, and give the same
# PLAN.json; another seed is another entry; a damaged entry is planned again and replaced.
plan6=("$bin" plan --config "$cfg" --directions optimized -n 6 --restarts 2 --plan-cache "$tmp/pc")
expect 0 "6 poses, 0 unreachable; planned [0-9.]+ s, table order [0-9.]+ s \([0-9]+ % faster\)$" -- "${plan6[@]}" --json "$tmp/c1.json"
expect 0 "6 poses.*; from the plan cache$" -- "${plan6[@]}" --json "$tmp/c2.json"
cmp -s "$tmp/c1.json" "$tmp/c2.json" && echo "ok:   a cached plan is the same PLAN.json" || { echo "FAIL: cached PLAN.json differs"; fails=$((fails + 1)); }
expect 0 "faster\)$" -- "${plan6[@]}" --seed 9 --json "$tmp/c3.json"
[ "$(ls "$tmp/pc"/*.json | wc -l)" -eq 2 ] && echo "ok:   two entries" || { echo "FAIL: plan cache holds $(ls "$tmp/pc")"; fails=$((fails + 1)); }
[ "$(ls "$tmp/pc/verified" | wc -l)" -eq 1 ] && echo "ok:   the model checked once, stamped" || { echo "FAIL: verified holds $(ls "$tmp/pc/verified")"; fails=$((fails + 1)); }
for f in "$tmp"/pc/*.json; do printf 'x' >> "$f"; done
expect 0 "plan cache: .*pc/[0-9a-f]{16}.json.*planning again" -- "${plan6[@]}" --json "$tmp/c4.json"
cmp -s "$tmp/c1.json" "$tmp/c4.json" && echo "ok:   planned again, the same" || { echo "FAIL: replanned PLAN.json differs"; fails=$((fails + 1)); }
expect 0 "from the plan cache$" -- "${plan6[@]}" --json "$tmp/c5.json"
expect 0 "faster\)$" -- "$bin" plan --config "$cfg" --directions optimized -n 6 --restarts 2 --no-plan-cache --json "$tmp/c6.json"
expect 2 "--plan-cache $tmp/pc and --no-plan-cache: give one of them" -- "${plan6[@]}" --no-plan-cache --json "$tmp/c6.json"
expect 2 "plan cache $tmp/dry/pc: inside the output folder" -- "$bin" dry-run --config "$cfg" --samples 4 --restarts 2 --out "$tmp/dry" --plan-cache "$tmp/dry/pc"

# dry-run with the default analytic material and the built-in model.
expect 0 "sample-orange-lacquer.*mapped RMSE" -- "$bin" dry-run --config "$cfg" --samples 10 --restarts 4 --out "$tmp/dry"
check "j['skipped']['plan_source'] == 'computed' and 'plan.directions' in j['compute_s']" "$tmp/dry/report.json"
# Again: the plan from the user's plan cache ($XDG_CACHE_HOME/gantryd/plans), the same files.
expect 0 "sample-orange-lacquer.*mapped RMSE" -- "$bin" dry-run --config "$cfg" --samples 10 --restarts 4 --out "$tmp/dry-again"
check "j['skipped']['plan_source'] == 'disk' and not any(s.startswith('plan.') and s != 'plan.cache' for s in j['compute_s'])" "$tmp/dry-again/report.json"
for f in samples.json plan.json reconstruction.binary; do
  cmp -s "$tmp/dry/$f" "$tmp/dry-again/$f" && echo "ok:   cached plan, same $f" || { echo "FAIL: $f differs with the cached plan"; fails=$((fails + 1)); }
done
check "j['status'] == 'complete' and len(j['samples']) == 10" "$tmp/dry/report.json"
check "j['truth']['mapped_rmse'] <= 1.25 * j['truth']['mapped_rmse_noise_free'] + 0.01" "$tmp/dry/report.json"
check "j['material']['spec'] == 'sample:orange-lacquer' and len(j['config']['hash']) == 16 and len(j['model']['checksum']) == 16" "$tmp/dry/report.json"
for f in reconstruction.binary truth.png reconstruction.png comparison.png samples.json plan.json; do
  [ -s "$tmp/dry/$f" ] && echo "ok:   $f" || { echo "FAIL: missing $f"; fails=$((fails + 1)); }
done
# comparison.png: the two 256-pixel renderings under their labels (a title row above, as made by
# gantryd's labelled_pair), not the bare pair (512 + 4 by 256).
python3 - "$tmp/dry/comparison.png" <<'PY' && echo "ok:   comparison.png has the labelled layout" || { echo "FAIL: comparison.png is not labelled"; fails=$((fails + 1)); }
import struct, sys
head = open(sys.argv[1], "rb").read(24)
w, h = struct.unpack(">II", head[16:24])
sys.exit(0 if head[:8] == b"\x89PNG\r\n\x1a\n" and (w, h) == (2 * 256 + 8, 256 + 36) else 1)
PY
# The journal is a SAMPLES.json that `brdf reconstruct` takes.
expect 0 "" -- "$1/brdf" reconstruct --model "$(dirname "$1")/default.model" --samples "$tmp/dry/samples.json" --out "$tmp/r.binary"

# A MERL .binary as the simulated sample's ground truth (the reconstruction just written).
expect 0 "mapped RMSE" -- "$bin" dry-run --config "$cfg" --material "$tmp/r.binary" --samples 5 --restarts 2 --no-render --out "$tmp/dry-binary"
check "j['material']['name'] == 'r' and j['status'] == 'complete'" "$tmp/dry-binary/report.json"

# A scan that fails (lamp failure) exits 1 and keeps what it measured.
python3 - "$cfg" "$tmp" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
j["simulation"]["faults"] = [{"device": "light", "kind": "failure", "at": 9}]
json.dump(j, open(sys.argv[2] + "/lamp.json", "w"))
PY
expect 1 "lamp failure.*samples.json" -- "$bin" dry-run --config "$tmp/lamp.json" --samples 10 --restarts 4 --no-render --out "$tmp/lamp"
check "j['status'] == 'failed' and 0 < len(j['samples']) < 10" "$tmp/lamp/report.json"
check "len(j['samples']) > 0" "$tmp/lamp/samples.json"

# check: every device answers on the simulated gantry; on a gantry whose devices are all absent, each
# is named FAILED with its link within a few seconds (exit 1); bad backend parameters are exit 2.
expect 0 "ok: 7 of 7 devices answer" -- "$bin" check --config "$cfg"
"$bin" check --config "$cfg" --json >"$tmp/check.json"
check "j['all_answer'] and [d['device'] for d in j['devices']] == ['light_az', 'light_el', 'cam_az', 'cam_el', 'tile_slide', 'camera', 'light']" "$tmp/check.json"
# A GRBL controller whose own limits ($$) are below what the config asks: attention, with the setting
# to change in GRBL's unit (the stock-GRBL peer follows gnea/grbl 1.1h's settings).
python3 - "$src/config/sim-protocols.json" "$tmp/slow-grbl.json" <<'PY'
import json, os, sys
j = json.load(open(sys.argv[1]))
config_dir = os.path.abspath(os.path.dirname(sys.argv[1]))
j["light"]["backend"]["protocol"] = os.path.join(config_dir, j["light"]["backend"]["protocol"])
for a in j["axes"]:
    if "register_map" in a["backend"]: a["backend"]["register_map"] = os.path.join(config_dir, a["backend"]["register_map"])
j["simulation"]["peers"]["grbl0"]["settings"] = {"110": 1200, "120": 50, "22": 0}
json.dump(j, open(sys.argv[2], "w"))
PY
expect 0 "ok: 7 of 7 devices answer; needing attention: tile_slide" -- "$bin" check --config "$tmp/slow-grbl.json"
# A drive at an address of its own while its peer serves a simulated one: the simulated camera would
# image an axis that never moves; refused, naming the backend and the way out (a readback peer). A
# readback peer whose axis still names "${peer}" is refused too.
python3 - "$tmp/slow-grbl.json" "$tmp" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
del j["simulation"]["peers"]["grbl0"]["settings"]
j["axes"][0]["backend"]["tcp"] = "127.0.0.1:5020"
json.dump(j, open(sys.argv[2] + "/foreign-az.json", "w"))
j["axes"][0]["backend"]["tcp"] = "${peer}"
j["simulation"]["peers"]["light_az"] = {"kind": "readback"}
json.dump(j, open(sys.argv[2] + "/readback-peer.json", "w"))
j["simulation"]["peers"]["light_az"] = {"kind": "modbus_drive", "family": "az", "transport": "tcp"}
j["simulation"]["peers"]["grbl0"] = {"kind": "readback"}
json.dump(j, open(sys.argv[2] + "/readback-grbl.json", "w"))
PY
expect 2 '/axes/0/backend: names no "\$\{peer\}".*\{"kind": "readback"\}' -- "$bin" check --config "$tmp/foreign-az.json"
expect 2 '/axes/0/backend: names "\$\{peer\}", but /simulation/peers/light_az is a readback peer' -- "$bin" check --config "$tmp/readback-peer.json"
expect 2 '/controllers/grbl0: names "\$\{peer\}", but /simulation/peers/grbl0 is a readback peer' -- "$bin" check --config "$tmp/readback-grbl.json"
"$bin" check --config "$tmp/slow-grbl.json" --json >"$tmp/slow-check.json"
check "j['attention'] == ['tile_slide']" "$tmp/slow-check.json"
check "[d['verdict'] for d in j['devices'] if d['device'] == 'tile_slide'] == ['attention']" "$tmp/slow-check.json"
check "'set \$110 to at least 3000 mm/min' in [d['reason'] for d in j['devices'] if d['device'] == 'tile_slide'][0]" "$tmp/slow-check.json"
check "'set \$120 to at least 200 mm/s^2' in [d['reason'] for d in j['devices'] if d['device'] == 'tile_slide'][0]" "$tmp/slow-check.json"
check "'\$22 = 0' in [d['reason'] for d in j['devices'] if d['device'] == 'tile_slide'][0]" "$tmp/slow-check.json"
# A home_machine_position the controller's homing contradicts ($23, $27, $130): every target would be
# off in machine space; attention, with the value the member must have.
python3 - "$tmp/slow-grbl.json" "$tmp/grbl-home.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
del j["simulation"]["peers"]["grbl0"]["settings"]
j["axes"][4]["backend"]["home_machine_position"] = 0
json.dump(j, open(sys.argv[2], "w"))
PY
"$bin" check --config "$tmp/grbl-home.json" --json >"$tmp/grbl-home-check.json"
check "j['attention'] == ['tile_slide']" "$tmp/grbl-home-check.json"
check "'machine position -120 mm (-\$130+\$27), which the config reads as -120 mm, not /axes/4/home/position 0 mm: set /axes/4/backend/home_machine_position = -120' in [d['reason'] for d in j['devices'] if d['device'] == 'tile_slide'][0]" "$tmp/grbl-home-check.json"
python3 - "$src/config/sim-protocols.json" "$tmp" <<'PY'
import json, os, sys
j = json.load(open(sys.argv[1]))
config_dir = os.path.abspath(os.path.dirname(sys.argv[1]))
del j["simulation"]
j["light"]["backend"]["protocol"] = os.path.join(config_dir, j["light"]["backend"]["protocol"])
for i, a in enumerate(j["axes"]):
    b = a["backend"]
    if "register_map" in b: b["register_map"] = os.path.join(config_dir, b["register_map"])
    if "tcp" in b: b["tcp"] = "127.0.0.1:1"
    if "rtu" in b: b["rtu"]["device"] = sys.argv[2] + "/no-such-tty"
j["controllers"]["grbl0"]["serial"]["device"] = sys.argv[2] + "/no-such-tty"
j["light"]["backend"]["serial"]["device"] = sys.argv[2] + "/no-such-tty"
j["camera"]["backend"]["address"] = "127.0.0.1"
json.dump(j, open(sys.argv[2] + "/absent.json", "w"))
j["axes"][0]["backend"]["slave"] = 300
json.dump(j, open(sys.argv[2] + "/bad-slave.json", "w"))
PY
start=$(date +%s)
expect 1 "FAILED: 0 of 7 devices answer" -- "$bin" check --config "$tmp/absent.json"
took=$(( $(date +%s) - start ))
[ "$took" -le 20 ] && echo "ok:   absent devices reported in ${took} s" || { echo "FAIL: check took ${took} s"; fails=$((fails + 1)); }
expect 1 "light_az: disconnected: cannot connect: Connection refused \\(modbus tcp 127.0.0.1:1 slave 1\\)" -- "$bin" check --config "$tmp/absent.json"
expect 2 "bad-slave.json: /axes/0/backend/slave = 300: must lie within \[1, 247\]" -- "$bin" check --config "$tmp/bad-slave.json"

# The service's command line, budget and soak (the service itself: tests/service/test_service.py).
ctl="$(dirname "$bin")/gantryctl"
expect 0 "budget" -- "$bin" --help
expect 0 "--n-max" -- "$bin" budget --help
expect 0 "--scans" -- "$bin" soak --help
expect 2 "--check \"9\"" -- "$bin" budget --config "$cfg" --n-max 3 --check 9
# qc-study's measured materials: a folder without a family (or none at all) is refused before --out is made.
mkdir -p "$tmp/lonely" && cp "$src/../shared/data/nbrdf/merl/blue-acrylic.json" "$tmp/lonely/"
expect 2 "--materials .*lonely: no two material files whose names differ only in a trailing number" -- "$bin" qc-study --config "$cfg" --out "$tmp/study-refused" --materials "$tmp/lonely"
expect 2 "--materials .*no-such-folder: no two material files" -- "$bin" qc-study --config "$cfg" --out "$tmp/study-refused" --materials "$tmp/no-such-folder"
[ ! -e "$tmp/study-refused" ] && echo "ok:   a refused qc-study made no --out folder" || { echo "FAIL: a refused qc-study made $tmp/study-refused"; fails=$((fails + 1)); }
expect 0 "^\| 3 \| 0 min [0-9]+ s \| [0-9.]+ \+- [0-9.]+ \|" -- "$bin" budget --config "$cfg" --n-max 3 --materials 2 --restarts 2 --json "$tmp/b.json"
expect 0 "On top of the poses: lamp warm-up 300 s once per switch-on, dark frames 4 s once per service start, homing at most" -- "$bin" budget --config "$cfg" --n-max 3 --materials 2 --restarts 2
check "len(j['rows']) == 3 and all(r['expected_mapped_rmse'] > 0 and r['planned_time_s'] > 0 and r['expected_mapped_rmse_se'] >= 0 for r in j['rows'])" "$tmp/b.json"
# The budget plans through the plan cache: a dry run of the same n, seed and restarts reads its plan.
expect 0 "mapped RMSE" -- "$bin" dry-run --config "$cfg" --samples 3 --restarts 2 --no-render --out "$tmp/dry-b3"
check "j['skipped']['plan_source'] == 'disk'" "$tmp/dry-b3/report.json"
# The expected error against whole simulated scans of the same materials.
expect 0 "scans complete" -- "$bin" budget --config "$cfg" --n-max 6 --materials 2 --restarts 2 --check 6 --check-materials 2 --json "$tmp/bc.json"
check "all(c['scans_complete'] >= 1 and abs(c['measured_mapped_rmse'] - c['expected_mapped_rmse']) <= 0.15 * c['expected_mapped_rmse'] + 0.01 for c in j['check'])" "$tmp/bc.json"
# The budget over a lab's own materials, its fixed times, and a service's cached budget read back.
merl="$src/../shared/data/nbrdf/merl"
expect 0 "over 2 of the materials in .*merl \(alum-bronze, pearl-paint\)" \
  -- "$bin" budget --config "$cfg" --n-max 3 --materials 2 --restarts 2 --lab-materials "$merl" --json "$tmp/lab.json"
check "j['materials']['count'] == 2 and j['materials']['names'][0] == 'alum-bronze' and j['fixed_times']['warmup_s'] == 300 and j['fixed_times']['homing_max_s'] > 0 and j['fixed_times']['calibration_s'] > 0" "$tmp/lab.json"
mkdir -p "$tmp/svc-data/cache"
out=$("$bin" budget --config "$cfg" --n-max 3 --materials 2 --restarts 2 --lab-materials "$merl" --data "$tmp/svc-data" 2>&1)
cache=$(grep -oE "at [^ ]+budget-[^ ]+\.json" <<<"$out" | cut -c4-)
[ -n "$cache" ] && grep -q "computing it here" <<<"$out" && echo "ok:   no cached budget: it says where it looked and computes" || { echo "FAIL: budget --data without a cache: $out" | head -3; fails=$((fails + 1)); }
cp "$tmp/lab.json" "$cache"
expect 0 "from the service's cache .*budget-" -- "$bin" budget --config "$cfg" --n-max 3 --materials 2 --restarts 2 --lab-materials "$merl" --data "$tmp/svc-data" --json "$tmp/lab2.json"
check "[r['expected_mapped_rmse'] for r in j['rows']] == [r['expected_mapped_rmse'] for r in json.load(open('$tmp/lab.json'))['rows']]" "$tmp/lab2.json"
expect 0 "restarts 2, seed 1, 2 materials, n up to 3, not those asked for; computing" -- "$bin" budget --config "$cfg" --n-max 3 --materials 2 --restarts 3 --lab-materials "$merl" --data "$tmp/svc-data"
python3 -c "import json,sys; j=json.load(open(sys.argv[1])); j['rows'][1]['n']=7; json.dump(j, open(sys.argv[1],'w'))" "$cache"
expect 0 "the cached budget is not used: .*rows/1/n: 7 outside \[2, 2\]; computing" -- "$bin" budget --config "$cfg" --n-max 3 --materials 2 --restarts 2 --lab-materials "$merl" --data "$tmp/svc-data"
expect 2 "--lab-materials: Directory does not exist" -- "$bin" budget --config "$cfg" --lab-materials "$tmp/nowhere"
expect 2 "no material files" -- "$bin" budget --config "$cfg" --n-max 2 --lab-materials "$tmp/svc-data"
mkdir -p "$tmp/bad-lab" && head -c 300 "$merl/alum-bronze.json" > "$tmp/bad-lab/cut.json"
expect 2 "cut.json" -- "$bin" budget --config "$cfg" --n-max 2 --lab-materials "$tmp/bad-lab"
expect 2 "needs --token-file" -- "$bin" --config "$cfg" --listen 0.0.0.0:0 --data "$tmp/svc"
expect 2 "port \"99999\" outside" -- "$bin" --config "$cfg" --listen 127.0.0.1:99999 --data "$tmp/svc"
expect 2 "expected HOST:PORT" -- "$bin" --config "$cfg" --listen localhost --data "$tmp/svc"
expect 2 "token file .*cannot be read" -- "$bin" --config "$cfg" --token-file "$tmp/none" --data "$tmp/svc"
expect 0 "--wait" -- "$ctl" scan --help
expect 0 "fetch" -- "$ctl" --help
expect 2 "required" -- "$ctl" scan --samples 5
expect 2 "--samples: Value 0 not in range" -- "$ctl" scan --samples 0 --name x
expect 1 "no answer from http://127.0.0.1:1 .Connection.; is gantryd running there" -- "$ctl" --url http://127.0.0.1:1 status
expect 2 "expected http://HOST:PORT" -- "$ctl" --url ftp://127.0.0.1:1 status

echo "$fails failure(s)"
[ "$fails" -eq 0 ]
