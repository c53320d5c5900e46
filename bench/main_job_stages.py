#!/usr/bin/env python3
"""Where the main job's time goes: runs `gantryd dry-run` (the README's main job: config/sim.json, the
built-in model, 20 samples) into a fresh folder and prints its wall time beside report.json's compute_s,
the seconds of each stage (docs/benchmarks.md, "Where the main job's time goes").

usage: bench/main_job_stages.py BUILD_DIR [extra dry-run flags...]"""
import json
import pathlib
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]


def main() -> int:
    if len(sys.argv) < 2:
        print(__doc__)
        return 2
    build = pathlib.Path(sys.argv[1])
    with tempfile.TemporaryDirectory(prefix="gantry-main-job-") as tmp:
        out = pathlib.Path(tmp) / "run"
        cmd = [str(build / "bin" / "gantryd"), "dry-run", "--config", str(ROOT / "config" / "sim.json"),
               "--model", str(build / "default.model"), "--samples", "20", "--out", str(out), *sys.argv[2:]]
        t0 = time.monotonic()
        run = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
        wall = time.monotonic() - t0
        if run.returncode != 0:
            print(run.stdout + run.stderr)
            return 1
        stages = json.loads((out / "report.json").read_text())["compute_s"]
    print(run.stdout.strip())
    print(f"{'stage':32s} {'s':>8s} {'share':>6s}")
    for name, s in sorted(stages.items(), key=lambda kv: -kv[1]):
        print(f"{name:32s} {s:8.3f} {100 * s / wall:5.1f}%")
    timed = sum(stages.values())
    print(f"{'(outside the stages: model, session, files)':32s} {wall - timed:8.3f} {100 * (wall - timed) / wall:5.1f}%")
    print(f"{'wall':32s} {wall:8.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
