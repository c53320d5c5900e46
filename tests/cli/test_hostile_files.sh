#!/usr/bin/env bash
# Hostile inputs and outputs through the command line (docs/reliability.md): outputs pointed at inputs
# or at devices, a full disk (a 256 KiB tmpfs, when this test may mount one), FIFOs and devices as
# inputs, a dry run into a folder of an earlier run. Usage: test_hostile_files.sh BIN_DIR SOURCE_DIR
set -u
brdf="$1/brdf"
gantryd="$1/gantryd"
src="$2"
tmp=$(mktemp -d)
full="$tmp/full"
cleanup() { mountpoint -q "$full" && umount "$full"; rm -rf "$tmp"; }
trap cleanup EXIT
source "$(dirname "$0")/lib.sh"

python3 - "$tmp" <<'PY'
import json, sys
s = [{"theta_h_deg": 2 + 3 * i, "theta_d_deg": 10 + 2 * i, "phi_d_deg": 90, "rgb": [0.2, 0.15, 0.1]} for i in range(8)]
json.dump({"samples": s}, open(sys.argv[1] + "/samples.json", "w"))
PY
# A small model of the analytic database (121 MB; the built-in one is 1.75 GB, and this test copies and
# rewrites its model several times).
"$brdf" train --builtin 8 --out "$tmp/m.model" > /dev/null || { echo "FAIL: brdf train --builtin 8"; exit 1; }
expect 0 "reconstructed" -- "$brdf" reconstruct --model "$tmp/m.model" --samples "$tmp/samples.json" --out "$tmp/r.binary"

# Outputs that are inputs, devices or folders are refused before anything is replaced.
cp "$tmp/m.model" "$tmp/m.copy"
expect 2 "the same file as an input" -- "$brdf" reconstruct --model "$tmp/m.model" --samples "$tmp/samples.json" --out "$tmp/m.model"
cmp -s "$tmp/m.model" "$tmp/m.copy" && echo "ok:   model kept" || { echo "FAIL: model changed"; fails=$((fails + 1)); }
expect 2 "the same file as an input" -- "$brdf" reconstruct --model "$tmp/m.model" --samples "$tmp/samples.json" --out "$tmp/samples.json"
ln "$tmp/samples.json" "$tmp/hardlink.json"
expect 2 "the same file as an input" -- "$brdf" reconstruct --model "$tmp/m.model" --samples "$tmp/samples.json" --out "$tmp/hardlink.json"
expect 2 "the same file as an input" -- "$brdf" render --brdf "$tmp/r.binary" --out "$tmp/r.binary"
# ... and before the long work: the optimiser and the reachability sweep never start.
expect 2 "m.model: DIRS.json: the same file as an input" -- timeout 5 "$brdf" directions --model "$tmp/m.model" -n 20 --restarts 1000 --out "$tmp/m.model"
cp "$src/config/sim.json" "$tmp/sim.json"
expect 2 "sim.json: MASK.bin: the same file as an input" -- timeout 5 "$gantryd" reachable --config "$tmp/sim.json" --out "$tmp/sim.json"
expect 2 "/dev/null: .*not a regular file; refusing to replace it" -- "$brdf" reconstruct --model "$tmp/m.model" --samples "$tmp/samples.json" --out /dev/null
[ -c /dev/null ] && echo "ok:   /dev/null is still a device" || { echo "FAIL: /dev/null replaced"; fails=$((fails + 1)); }
mkdir "$tmp/adir"
expect 2 "adir: .*not a regular file" -- "$brdf" render --brdf "$tmp/r.binary" --out "$tmp/adir"

# Paths the file system refuses: the path and the system's reason, exit 2, never a library's wording
# (`filesystem error: ...`) and never a link replaced by a file.
ln -s "$tmp/loop-b" "$tmp/loop-a" && ln -s "$tmp/loop-a" "$tmp/loop-b"
expect 2 "loop-a: MERL .binary: a symbolic link to .*loop-b \(Too many levels of symbolic links\)" -- "$brdf" reconstruct --model "$tmp/m.model" --samples "$tmp/samples.json" --out "$tmp/loop-a"
ln -s "$tmp/nowhere/x.binary" "$tmp/dangling"
expect 2 "dangling: MERL .binary: a symbolic link to .*nowhere/x.binary \(No such file or directory\); refusing to replace it" -- "$brdf" reconstruct --model "$tmp/m.model" --samples "$tmp/samples.json" --out "$tmp/dangling"
[ -L "$tmp/dangling" ] && echo "ok:   the dangling link is still a link" || { echo "FAIL: the dangling link was replaced"; fails=$((fails + 1)); }
ln -s "$tmp/r.binary" "$tmp/link.binary"
expect 2 "link.binary: PNG image: a symbolic link to .*r.binary; refusing" -- "$brdf" render --brdf "$tmp/r.binary" --out "$tmp/link.binary"
expect 2 "nowhere/m.model: model: the folder .*nowhere: No such file or directory" -- timeout 3 "$brdf" train --builtin 3 --out "$tmp/nowhere/m.model"
long=$(printf 'n%.0s' $(seq 300))
expect 2 "model: File name too long" -- "$brdf" train --builtin 3 --out "$tmp/$long.model"
expect 2 "gantryd dry-run: error: .*loop-a.*(Too many levels of symbolic links|not a folder)" -- "$gantryd" dry-run --config "$src/config/sim.json" --samples 5 --restarts 2 --out "$tmp/loop-a/run"
expect 2 "gantryd dry-run: error: .*File name too long" -- "$gantryd" dry-run --config "$src/config/sim.json" --samples 5 --restarts 2 --out "$tmp/$long"
if [ "$(id -u)" -eq 0 ] && mkdir "$tmp/ro" && mount -t tmpfs -o ro,size=64k tmpfs "$tmp/ro" 2>/dev/null; then
  expect 2 "ro/m.model: model: the folder .*ro does not take files: Read-only file system" -- timeout 3 "$brdf" train --builtin 3 --out "$tmp/ro/m.model"
  expect 2 "gantryd dry-run: error: .*ro/run.*Read-only file system" -- "$gantryd" dry-run --config "$src/config/sim.json" --samples 5 --restarts 2 --out "$tmp/ro/run"
  umount "$tmp/ro"
else
  echo "note: a read-only folder needs root to mount one; not checked"
fi

# Inputs that are not regular files are refused before they are opened: nothing blocks.
mkfifo "$tmp/fifo"
expect 2 "fifo: model file: a FIFO, not a regular file" -- timeout 10 "$brdf" info "$tmp/fifo"
expect 2 "/dev/zero: MASK.bin: a character device" -- timeout 10 "$brdf" directions --model "$tmp/m.model" -n 5 --mask /dev/zero --out "$tmp/d.json"
expect 2 "fifo: JSON file: a FIFO" -- timeout 10 "$gantryd" plan --config "$tmp/fifo" --directions table1 --json "$tmp/p.json"
expect 2 "${tmp}: SAMPLES.json: a directory" -- "$brdf" reconstruct --model "$tmp/m.model" --samples "$tmp" --out "$tmp/x.binary"

# Hostile JSON and models: a number beyond double, nesting 150,000 deep, a flipped byte, an old version.
python3 - "$src/config/sim.json" "$tmp" <<'PY'
import json, sys
t = open(sys.argv[1]).read().replace('"max_velocity": 20', '"max_velocity": 1e400', 1)
open(sys.argv[2] + "/huge-number.json", "w").write(t)
open(sys.argv[2] + "/deep.json", "w").write('{"name": ' + "[" * 150000 + "]" * 150000 + "}")
PY
expect 2 "huge-number.json: number overflow parsing '1e400'" -- "$gantryd" plan --config "$tmp/huge-number.json" --directions table1 --json "$tmp/p.json"
expect 2 "deep.json: nested deeper than 64 levels" -- "$gantryd" reachable --config "$tmp/deep.json" --out "$tmp/m.bin"
python3 - "$tmp/m.model" "$tmp" <<'PY'
import sys
b = bytearray(open(sys.argv[1], "rb").read())
f = bytearray(b); f[len(f) // 2] ^= 0x01
open(sys.argv[2] + "/flipped.model", "wb").write(f)
v = bytearray(b); v[8] = 1  # format version 1
open(sys.argv[2] + "/v1.model", "wb").write(v)
open(sys.argv[2] + "/short.model", "wb").write(b[: len(b) - 4096])
PY
expect 2 "flipped.model: not a valid model file: payload checksum mismatch" -- "$brdf" reconstruct --model "$tmp/flipped.model" --samples "$tmp/samples.json" --out "$tmp/f.binary"
expect 2 "v1.model: not a valid model file: format version 1, written by an older build.*train it again" -- "$brdf" info "$tmp/v1.model"
expect 2 "short.model: not a valid model file: .*truncated" -- "$gantryd" plan --config "$src/config/sim.json" --model "$tmp/short.model" --directions table1 --json "$tmp/p.json"

# A DIRS.json with a singular set (condition number null) reads back.
python3 - "$tmp" <<'PY'
import json, sys
d = {"mode": "point", "n": 2, "directions": [{"theta_h_deg": 1, "theta_d_deg": 1, "phi_d_deg": 0}] * 2,
     "condition_number": None, "components_used": 2, "model_checksum": "x"}
json.dump(d, open(sys.argv[1] + "/singular.json", "w"))
PY
expect 0 "file +2 .* inf" -- "$brdf" eval --model "$tmp/m.model" --test "$tmp/r.binary" --directions "$tmp/singular.json" --json "$tmp/e.json"

# A full disk: the command fails (exit 1, naming the file), the earlier file stays, nothing is left.
mkdir -p "$full"
if mount -t tmpfs -o size=256k tmpfs "$full" 2>/dev/null; then
  expect 0 "condition number" -- "$brdf" directions --model "$tmp/m.model" -n 5 --restarts 2 --out "$full/dirs.json"
  cp "$full/dirs.json" "$tmp/dirs.before"
  printf 'x' >"$full/small.png"
  cp "$full/small.png" "$tmp/png.before"
  dd if=/dev/zero of="$full/filler" bs=1k count=1024 2>/dev/null
  expect 1 "dirs.json: JSON output: write failed: No space left on device" -- "$brdf" directions --model "$tmp/m.model" -n 6 --restarts 2 --out "$full/dirs.json"
  cmp -s "$full/dirs.json" "$tmp/dirs.before" && echo "ok:   earlier DIRS.json kept" || { echo "FAIL: DIRS.json changed"; fails=$((fails + 1)); }
  expect 1 "r2.binary: MERL .binary file: write failed: No space left on device" -- "$brdf" reconstruct --model "$tmp/m.model" --samples "$tmp/samples.json" --out "$full/r2.binary"
  [ ! -e "$full/r2.binary" ] && echo "ok:   no partial .binary" || { echo "FAIL: partial .binary"; fails=$((fails + 1)); }
  expect 1 "small.png: PNG image: write failed: No space left on device" -- "$brdf" render --brdf "$tmp/r.binary" --out "$full/small.png" --size 256
  cmp -s "$full/small.png" "$tmp/png.before" && echo "ok:   earlier PNG kept" || { echo "FAIL: PNG changed"; fails=$((fails + 1)); }
  expect 1 "mask.bin: MASK.bin: write failed" -- "$gantryd" reachable --config "$src/config/sim.json" --out "$full/mask.bin"
  left=$(find "$full" -name '*.tmp.*' | wc -l)
  [ "$left" -eq 0 ] && echo "ok:   no temporary files left" || { echo "FAIL: $left temporary files left"; fails=$((fails + 1)); }
else
  echo "skip: cannot mount a tmpfs here (not root?): the full-disk checks did not run"
fi

# A dry run into the folder of an earlier one replaces that run's files: no stale report beside a new plan.
expect 0 "mapped RMSE" -- "$gantryd" dry-run --config "$src/config/sim.json" --samples 5 --restarts 2 --out "$tmp/dry"
python3 - "$src/config/sim.json" "$tmp" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
j["simulation"]["faults"] = [{"device": "light", "kind": "failure", "at": 12}]
json.dump(j, open(sys.argv[2] + "/lamp.json", "w"))
PY
expect 1 "lamp failure" -- "$gantryd" dry-run --config "$tmp/lamp.json" --samples 10 --restarts 2 --out "$tmp/dry"
[ ! -e "$tmp/dry/reconstruction.binary" ] && [ ! -e "$tmp/dry/truth.png" ] && echo "ok:   the earlier run's files are gone" || { echo "FAIL: stale files of the earlier run"; fails=$((fails + 1)); }
python3 -c "import json,sys; r=json.load(open(sys.argv[1]+'/report.json')); m=json.load(open(sys.argv[1]+'/run.json')); sys.exit(0 if r['scan']==m['run'] and r['status']=='failed' else 1)" "$tmp/dry" \
  && echo "ok:   report.json belongs to run.json's run" || { echo "FAIL: report and run marker disagree"; fails=$((fails + 1)); }

# A run.json is an input too: it removes only files a dry run writes, and never an input of this run
# (refused before anything is removed); a name that is not a plain file name refuses the whole file.
mkdir "$tmp/dry2"
echo '{"run": "x", "files": ["plan.json", "keep.txt", "reconstruction.binary", "../m.model"]}' > "$tmp/dry2/run.json"
echo '{}' > "$tmp/dry2/plan.json"
echo keep > "$tmp/dry2/keep.txt"
cp "$tmp/r.binary" "$tmp/dry2/reconstruction.binary"
expect 2 "dry2/run.json: /files/3 = \"../m.model\": is not a plain file name" -- \
  "$gantryd" dry-run --config "$src/config/sim.json" --samples 5 --restarts 2 --out "$tmp/dry2"
echo '{"run": "x", "files": ["plan.json", "keep.txt", "reconstruction.binary"]}' > "$tmp/dry2/run.json"
expect 2 "dry2: dry-run folder: holds .*dry2/reconstruction.binary, an input of this command" -- \
  "$gantryd" dry-run --config "$src/config/sim.json" --samples 5 --restarts 2 --material "$tmp/dry2/reconstruction.binary" --out "$tmp/dry2"
[ -f "$tmp/dry2/keep.txt" ] && [ -f "$tmp/dry2/plan.json" ] && cmp -s "$tmp/dry2/reconstruction.binary" "$tmp/r.binary" && [ -f "$tmp/m.model" ] \
  && echo "ok:   unlisted files and inputs kept" || { echo "FAIL: a run.json removed what it must not"; fails=$((fails + 1)); }

# Values that parse but cannot be meant (issue 30, row 13): denormals, an eps that swamps every value,
# a network weight beyond float32.
expect 2 "--eta: value 4e-320 is below the smallest normal double" -- "$brdf" reconstruct --model "$tmp/m.model" --samples "$tmp/samples.json" --eta 4e-320 --out "$tmp/r2.binary"
expect 2 "--eps: value 1e308 is not a finite number within \[1e-09, 1000\]" -- "$brdf" train --builtin 3 --eps 1e308 --out "$tmp/eps.model"
[ ! -e "$tmp/eps.model" ] && echo "ok:   no model of 0 components written" || { echo "FAIL: brdf train wrote a model of 0 components"; fails=$((fails + 1)); }
python3 - "$src/../shared/data/nbrdf/merl/blue-acrylic.json" "$tmp/big.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
j["layers"][0]["kernel_in_by_out"][0][0] = 1e39
json.dump(j, open(sys.argv[2], "w"))
PY
expect 2 "big.json: /layers/0/kernel_in_by_out/0/0: 1e\+39 beyond float32" -- "$brdf" render --brdf "$tmp/big.json" --out "$tmp/big.png"

# No output folder holds an input, and nothing is removed before the new set is whole (issue 30, row 13).
expect 0 "mapped RMSE" -- "$gantryd" dry-run --config "$src/config/sim.json" --samples 5 --restarts 2 --out "$tmp/golden"
cp "$tmp/golden/samples.json" "$tmp/golden.samples"
expect 2 "golden: holds --qc-reference .*golden, an input of this run" -- \
  "$gantryd" dry-run --config "$src/config/sim.json" --samples 5 --restarts 2 --qc-reference "$tmp/golden" --out "$tmp/golden"
expect 2 "golden: holds --directions .*golden/plan.json, an input of this run" -- \
  "$gantryd" dry-run --config "$src/config/sim.json" --samples 5 --directions "$tmp/golden/plan.json" --out "$tmp/golden"
cmp -s "$tmp/golden/samples.json" "$tmp/golden.samples" && [ -f "$tmp/golden/plan.json" ] && [ -f "$tmp/golden/report.json" ] \
  && echo "ok:   a refused dry run keeps the scan that holds its inputs" || { echo "FAIL: a refused dry run lost an input"; fails=$((fails + 1)); }
mkdir "$tmp/fetched" && echo '{"samples": []}' > "$tmp/fetched/samples.json" && echo '{}' > "$tmp/fetched/report.json"
expect 2 "fetched: holds files no dry run wrote .*no run.json" -- \
  "$gantryd" dry-run --config "$src/config/sim.json" --samples 5 --restarts 2 --out "$tmp/fetched"
[ ! -e "$tmp/fetched/run.json" ] && [ "$(cat "$tmp/fetched/report.json")" = "{}" ] \
  && echo "ok:   a folder of another scan is refused and left as it was" || { echo "FAIL: a refused dry run wrote into a foreign folder"; fails=$((fails + 1)); }
expect 2 "folder .*golden is in use by another gantryd" -- \
  flock "$tmp/golden/.dry-run.lock" "$gantryd" dry-run --config "$src/config/sim.json" --samples 5 --restarts 2 --out "$tmp/golden"

echo "$fails failure(s)"
[ "$fails" -eq 0 ]
