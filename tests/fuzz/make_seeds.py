#!/usr/bin/python3
"""Writes the seed corpus of the fuzz targets (tests/fuzz/corpus/TARGET/): small valid and nearly
valid inputs of each format, from the project's own files and made here (never ../shared/data).
Re-run after a format changes: python3 tests/fuzz/make_seeds.py"""
import json
import os
import struct
import sys

here = os.path.dirname(os.path.abspath(__file__))
root = os.path.dirname(os.path.dirname(here))
corpus = os.path.join(here, "corpus")


def put(target, name, data):
    d = os.path.join(corpus, target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


def read(path):
    with open(os.path.join(root, path), "rb") as f:
        return f.read()


# MERL .binary: the header alone, a wrong header, a short payload, NaN and inf values.
header = struct.pack("<3i", 90, 90, 180)
put("merl_binary", "header-only", header)
put("merl_binary", "wrong-dims", struct.pack("<3i", 90, 90, 90) + bytes(64))
put("merl_binary", "short", header + struct.pack("<4d", 0.1, 0.2, -1.0, 0.5))
put("merl_binary", "nan", header + struct.pack("<2d", float("nan"), float("inf")))

# NBRDF (nbrdf-mlp-1): a tiny network, and broken variants.
net = {"format": "nbrdf-mlp-1", "material": "tiny", "layers": [
    {"in": 6, "out": 4, "activation": "relu", "kernel_in_by_out": [[0.1, -0.2, 0.3, 0.0]] * 6, "bias": [0.0, 0.1, 0.0, 0.2]},
    {"in": 4, "out": 3, "activation": "exp_minus_one", "kernel_in_by_out": [[0.05, 0.02, 0.01]] * 4, "bias": [-1.0, -1.1, -1.2]}]}
put("nbrdf_json", "tiny", json.dumps(net))
bad = dict(net, layers=[dict(net["layers"][0], **{"in": 5})] + net["layers"][1:])
put("nbrdf_json", "wrong-in", json.dumps(bad))
put("nbrdf_json", "not-object", "[1, 2, 3]")

# Model file: the 512-byte header of a version 2 file with a plausible section table.
def model_header(cells, k, obs):
    sections = []
    off = 512
    sizes = [64, cells * 4, 1458000 * 4, cells * 4, cells * 4, cells * 4, k * 8, cells * k * 4, obs * k * 8]
    for b in sizes:
        off = (off + 63) // 64 * 64
        sections.append((off, b))
        off += b
    h = b"GNTRYPCA" + struct.pack("<II3IIII", 2, 512, 90, 90, 180, obs, k, 0)
    h += struct.pack("<Qddq", cells, 0.001, 0.01, off)
    for o, b in sections:
        h += struct.pack("<QQ", o, b)
    h += struct.pack("<Q", 0) + bytes(280) + struct.pack("<Q", 0)
    assert len(h) == 512, len(h)
    return h
put("model_file", "header", model_header(4, 2, 6))
put("model_file", "header-v1", model_header(4, 2, 6).replace(struct.pack("<I", 2), struct.pack("<I", 1), 1))
put("model_file", "short", b"GNTRYPCA" + bytes(40))

# Gantry descriptions: the project's own.
put("gantry_config", "sim.json", read("config/sim.json"))
put("gantry_config", "sim-protocols.json", read("config/sim-protocols.json"))
put("gantry_config", "empty-object", "{}")

# SAMPLES.json and DIRS.json.
put("samples_json", "two", json.dumps({"samples": [
    {"theta_h_deg": 1.5, "theta_d_deg": 20, "phi_d_deg": 90, "rgb": [0.1, 0.2, 0.3], "sigma": [0.01, 0.01, 0.02]},
    {"theta_h_deg": 40, "theta_d_deg": 5, "phi_d_deg": -30, "rgb": [1e6, 0, 0]}]}))
put("samples_json", "bad-rgb", '{"samples": [{"theta_h_deg": 1, "theta_d_deg": 2, "phi_d_deg": 3, "rgb": [1, 2]}]}')
put("dirs_json", "point", json.dumps({"mode": "point", "n": 2, "directions": [
    {"theta_h_deg": 1.4, "theta_d_deg": 4.0, "phi_d_deg": 36.0, "cell": [13, 4, 36]},
    {"theta_h_deg": 30, "theta_d_deg": 60, "phi_d_deg": 90}], "condition_number": 1.9, "components_used": 2, "model_checksum": "ab"}))
put("dirs_json", "singular", '{"mode": "point", "directions": [{"theta_h_deg": 1, "theta_d_deg": 1, "phi_d_deg": 0}], "condition_number": null}')
put("dirs_json", "sphere", '{"mode": "sphere", "n": 2, "directions": [{"theta_d_deg": 5}, {"theta_d_deg": 70}]}')

# MASK.bin: short ones (the target also tiles them to the full size).
put("mask", "zeros", bytes(16))
put("mask", "ones", bytes([1]) * 16)
put("mask", "two", bytes([1, 0, 2, 1]))

# Register maps and light protocols: the shipped files.
put("register_map", "oriental-az.json", read("config/drives/oriental-az.json"))
put("register_map", "cia402.json", read("config/drives/cia402.json"))
put("light_protocol", "led-controller.json", read("config/lights/led-controller.json"))

# GRBL lines.
for i, line in enumerate(["<Idle|MPos:0.000,10.000,0.000|Bf:15,128|FS:0,0>", "<Hold:1|WPos:1.0,2.0,3.0|WCO:10.0,0.0,-1.0>",
                          "<Run|MPos:1,2,3,4,5,6|Pn:XYZ|Ov:100,100,100>", "error:22", "ALARM:1", "<Alarm|MPos:1,2,3"]):
    put("grbl_status", "line%d" % i, line)

# Pixel payloads: format, width + 1, height + 1, then bytes.
put("pixel_payload", "mono8", bytes([0, 5, 5]) + bytes(range(16)))
put("pixel_payload", "bayer12", bytes([4, 3, 3]) + struct.pack("<4H", 4095, 0, 4096, 12))
put("pixel_payload", "mono16-ids", bytes([2, 2, 2]) + struct.pack(">6H", 65534, 65535, 1, 4, 4, 2))
# Files of an earlier scan read back: a simulated and a real scan's report.json, a plan.json, a run.json.
put("scan_folder", "report-simulated", json.dumps({"seeds": {"simulation": 7}, "material": {"spec": "sample:orange-lacquer"}}))
put("scan_folder", "report-real", json.dumps({"seeds": {}, "material": {"name": "part 17"}}))
put("scan_folder", "report-bad-material", json.dumps({"seeds": {"simulation": 7}, "material": "sample:orange-lacquer"}))
put("scan_folder", "plan", json.dumps({"poses": [{"index": 0, "axes": {"light": 10.0}}], "unreachable": []}))
put("scan_folder", "run", json.dumps({"run": "dry-run-1", "files": ["report.json", "samples.json", "../x"]}))
# Plan cache entries: a body of three cells on the default gantry's five axes, whole and broken (the
# checksum is not computed here: the target reads the body alone too).
import math
def cell_start(i, j, k):
    return [(i / 90.0) ** 2 * math.pi / 2, j * math.pi / 180, k * math.pi / 180]
cells = [(13, 4, 36), (40, 20, 90), (70, 60, 120)]
body = {"cells": [k + 180 * (j + 90 * i) for i, j, k in cells], "condition_number": 2.5,
        "poses": [{"index": n, "direction": cell_start(*c), "axes": [10.0 * n, 20.0, 0.0, 5.0, 0.0],
                   "light": [0.0, 0.5, 0.8], "camera": [0.1, -0.5, 0.8], "swapped": n == 1, "rotation_rad": 0.25,
                   "move_time_s": 1.5} for n, c in enumerate(cells)],
        "unreachable": [], "unresolved": [{"index": 2, "direction": cell_start(*cells[2]), "reason": "finer than the resolution"}],
        "planned_time_s": 30.0, "table_order_time_s": 40.0, "reachable_cells": 900000, "plan_json": {"poses": []}}
key = {"program": "program", "model_checksum": "model", "config_hash": "0", "set": "optimized", "n": 4, "seed": 1, "restarts": 2}
put("plan_cache", "entry", json.dumps({"format": "gantryd-plan-cache 1", "key": key, "checksum": "0" * 16, "plan": body}))
put("plan_cache", "body", json.dumps(body))
put("plan_cache", "torn", json.dumps(body)[:200])
put("plan_cache", "bad-index", json.dumps(dict(body, poses=[dict(body["poses"][0], index=3)])))
rows = [{"n": n, "planned_time_s": 20.0 + 2.5 * n, "expected_mapped_rmse": 0.5 / n, "expected_mapped_rmse_se": 0.01,
         "worst_mapped_rmse": 0.9 / n, "condition_number": None if n == 1 else 3.0 * n, "unreachable": 0} for n in (1, 2, 3)]
budget = {"rows": rows, "restarts": 10, "seed": 1, "materials": {"first": "analytic:2000", "count": 12}, "fixed_time_s": 300,
          "fixed_times": {"warmup_s": 300, "dark_frames_s": 4, "homing_max_s": 40, "calibration_s": 5}}
put("budget_table", "budget", json.dumps(budget))
put("budget_table", "lab", json.dumps(dict(budget, materials={"folder": "/m", "names": ["a", "b"], "count": 2})))
put("budget_table", "torn", json.dumps(budget)[:150])
put("budget_table", "gap", json.dumps(dict(budget, rows=[rows[0], rows[2]])))
print("seeds written to", corpus)
