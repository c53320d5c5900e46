#!/usr/bin/python3
"""Random kills with resume (docs/reliability.md, issue 30's evidence): N scans of the same request, each
killed with SIGKILL at a random moment of its life (queued to just after its report), the daemon
restarted and the scan resumed. Counts samples lost and measured twice, scans that did not complete,
report/history disagreements, and compares each result with the uninterrupted scan's.

usage: bench/kill_resume.py BIN_DIR SOURCE_DIR MODEL MATERIALS_DIR [KILLS] [SEED] [LAMP_DRIFT]
e.g.   bench/kill_resume.py build/bin . build/default.model ../shared/data/nbrdf/merl 50 1 0
LAMP_DRIFT (default 0, a lamp without warm-up drift, with which a resumed scan's RMSE equals the
uninterrupted one's to the bit; 0.03 is config/sim.json's lamp).
"""
import json
import os
import random
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "tests", "service"))
KILLS = int(sys.argv[5]) if len(sys.argv) > 5 else 50
SEED = int(sys.argv[6]) if len(sys.argv) > 6 else 1
LAMP_DRIFT = float(sys.argv[7]) if len(sys.argv) > 7 else 0.0
sys.argv = sys.argv[:5]
import test_service as rig  # noqa: E402  (the daemon rig)


def indices(data, sid):
    p = os.path.join(data, "scans", sid, "journal.jsonl")
    if not os.path.exists(p):
        return []
    return [(j["index"], j.get("attempt", 1)) for j in (json.loads(x) for x in open(p).read().split("\n")[:-1])]


def main():
    rng = random.Random(SEED)
    data = os.path.join(rig.TMP, "kill-resume")
    cfg = rig.fast_config(lamp_drift=LAMP_DRIFT)
    d = rig.Daemon(data, config=cfg)
    ref = rig.submit(d, material="blue-acrylic", name="uninterrupted")
    t0 = time.time()
    rig.wait_for(lambda: rig.scan_state(d, ref) == "complete")
    life_s = time.time() - t0
    want = rig.call(d, "GET", "/api/v1/scans/" + ref)[1]["mapped_rmse"]
    lost = twice = incomplete = disagree = 0
    stages, diffs = {}, []
    for k in range(KILLS):
        sid = rig.submit(d, material="blue-acrylic", name="kill-%d" % k)
        time.sleep(rng.uniform(0, life_s * 1.1))
        stage = rig.call(d, "GET", "/api/v1/status")[1].get("stage") or rig.scan_state(d, sid)
        d.p.kill()
        d.p.wait(10)
        stages[stage] = stages.get(stage, 0) + 1
        before = indices(data, sid)
        d = rig.Daemon(data, config=cfg)
        if rig.scan_state(d, sid) != "complete":
            rc, _, _ = rig.ctl(d, "resume", sid, "--wait")
        after = indices(data, sid)
        firsts = [i for i, a in after if a == 1]
        lost += after[:len(before)] != before
        twice += len(firsts) != len(set(firsts))
        rec = rig.call(d, "GET", "/api/v1/scans/" + sid)[1]
        if rec.get("state") != "complete" or len(set(firsts)) != 10:
            incomplete += 1
            continue
        rep = json.load(open(os.path.join(data, "scans", sid, "report.json")))
        disagree += rep["status"] != rec["state"] or rec["samples_done"] != 10
        diffs.append(rep["truth"]["mapped_rmse"] - want)
    d.stop()
    diffs.sort()
    print("kills %d (seed %d), at: %s" % (KILLS, SEED, ", ".join("%s %d" % kv for kv in sorted(stages.items()))))
    print("journals with a sample lost %d, with a sample measured twice %d, scans not completed %d, report/history disagreeing %d" %
          (lost, twice, incomplete, disagree))
    if diffs:
        print("mapped RMSE of the resumed scans minus the uninterrupted %.4f: median %+.4f, min %+.4f, max %+.4f, exact %d of %d" %
              (want, diffs[len(diffs) // 2], diffs[0], diffs[-1], sum(1 for x in diffs if abs(x) < 1e-12), len(diffs)))
    return 0 if lost == twice == incomplete == disagree == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
