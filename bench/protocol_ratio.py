#!/usr/bin/env python3
"""The protocol dry run against the in-process one (issue 33's target: at most 1.5x the wall).

Runs `gantryd dry-run --samples 20` on config/sim.json and config/sim-protocols.json, alternating,
RUNS times each with one plan cache (a first run of each, not counted, fills it), and prints each
run's wall time with the wall seconds between the stage lines `-v` logs (start: to the first line;
connect: preparing to homing; samples: the first sample's move to the last sample; write: writing to
complete; end: complete to the process's exit), then the means and their ratio
(docs/benchmarks.md, "Protocol dry runs").

usage: bench/protocol_ratio.py BUILD_DIR [RUNS]"""
import datetime
import pathlib
import re
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
LINE = re.compile(r"(\d{4}-\d\d-\d\d \d\d:\d\d:\d\d\.\d{3}) \+00:00 \w+ gantryd: (.*)")
# (name, the line that begins the span, the line that ends it); None: the process's start or exit.
SPANS = [("start", None, "optimized"), ("plan", "optimized", "preparing 0/"), ("connect", "preparing 0/", "preparing: homing"),
         ("dark", "preparing: dark frames", "preparing: lamp warm-up"), ("calibrate", "calibrating", "measuring 0/"),
         ("samples", "measuring 0/", "measuring 20/"), ("park", "measuring 20/", "parking"),
         ("reconstruct", "parking", "writing"), ("write", "writing", "complete"), ("end", "complete", None)]


def run_once(build: pathlib.Path, config: str, out: pathlib.Path, cache: pathlib.Path) -> dict:
    cmd = [str(build / "bin" / "gantryd"), "dry-run", "-v", "--config", str(ROOT / "config" / f"{config}.json"),
           "--model", str(build / "default.model"), "--samples", "20", "--out", str(out), "--plan-cache", str(cache)]
    t0 = time.time()
    run = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    t1 = time.time()
    if run.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed ({run.returncode}):\n{run.stdout}{run.stderr}")
    lines = []
    for text in (run.stderr + run.stdout).splitlines():
        m = LINE.match(text)
        if m:
            at = datetime.datetime.strptime(m.group(1), "%Y-%m-%d %H:%M:%S.%f").replace(tzinfo=datetime.timezone.utc)
            lines.append((at.timestamp(), m.group(2)))

    def at(key, last=False):
        found = [t for t, s in lines if key in s]
        if key is None or not found:
            return None
        return found[-1] if last else found[0]

    spans = {"wall": t1 - t0}
    for name, begin, end in SPANS:
        # "measuring 0/" comes twice (before and after the calibration): the samples begin at the last.
        b = t0 if begin is None else at(begin, last=begin == "measuring 0/")
        e = t1 if end is None else at(end, last=end == "measuring 0/")
        if b is not None and e is not None:
            spans[name] = e - b
    return spans


def main() -> int:
    if len(sys.argv) < 2:
        print(__doc__)
        return 2
    build = pathlib.Path(sys.argv[1])
    runs = int(sys.argv[2]) if len(sys.argv) > 2 else 5
    configs = ["sim", "sim-protocols"]
    results = {c: [] for c in configs}
    with tempfile.TemporaryDirectory(prefix="gantry-protocol-ratio-") as tmp:
        cache = pathlib.Path(tmp) / "plans"
        for c in configs:
            run_once(build, c, pathlib.Path(tmp) / f"warm-{c}", cache)
        for i in range(runs):
            for c in configs:
                r = run_once(build, c, pathlib.Path(tmp) / c, cache)
                results[c].append(r)
                print(f"{c:14s} " + " ".join(f"{k} {v:.3f}" for k, v in r.items()), flush=True)
    means = {c: statistics.mean(r["wall"] for r in results[c]) for c in configs}
    for name in ["wall"] + [s[0] for s in SPANS]:
        a = [r[name] for r in results["sim"] if name in r]
        b = [r[name] for r in results["sim-protocols"] if name in r]
        if a and b:
            print(f"{name:12s} in-process {statistics.mean(a):7.3f}  protocols {statistics.mean(b):7.3f}")
    print(f"mean wall: in-process {means['sim']:.2f} s, protocols {means['sim-protocols']:.2f} s: "
          f"{means['sim-protocols'] / means['sim']:.2f}x ({runs} runs each)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
