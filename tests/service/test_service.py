#!/usr/bin/python3
"""End-to-end tests of gantryd as a service on 127.0.0.1, through the HTTP API and gantryctl.

usage: test_service.py BIN_DIR SOURCE_DIR MODEL MATERIALS_DIR

Each daemon runs on the simulated gantry (config/sim.json at 50x real time, so that moves take real
time and can be interrupted), on a port it chooses itself, and is killed when its test ends.
"""
import json
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request

BIN, SRC, MODEL, MATERIALS = sys.argv[1:5]
GANTRYD, GANTRYCTL = os.path.join(BIN, "gantryd"), os.path.join(BIN, "gantryctl")
TMP = tempfile.mkdtemp(prefix="gantry-service-")
# How much slower than a plain build this one runs (the sanitizer build sets 10): every wait on real
# time is scaled by it.
SCALE = max(1.0, float(os.environ.get("GANTRY_TEST_TIME_SCALE", "1")))
failures = []


def check(cond, what):
    print(("ok:   " if cond else "FAIL: ") + what, flush=True)
    if not cond:
        failures.append(what)
    return cond


def fast_config(time_scale=0.02, lamp_drift=None):
    """config/sim.json on a faster clock; lamp_drift replaces the lamp's warm-up drift (0: none)."""
    j = json.load(open(os.path.join(SRC, "config", "sim.json")))
    j["simulation"]["time_scale"] = time_scale
    j["light"]["warmup_s"] = 5
    if lamp_drift is not None:
        j["light"]["backend"]["warmup_drift"] = lamp_drift
    path = os.path.join(TMP, "sim-fast-%g%s.json" % (time_scale, "" if lamp_drift is None else "-drift-%g" % lamp_drift))
    json.dump(j, open(path, "w"))
    return path


class Daemon:
    def __init__(self, data, extra=(), config=None, expect_start=True, env=None):
        self.data = data
        args = [GANTRYD, "--config", config or fast_config(), "--model", MODEL, "--data", data, "--materials", MATERIALS]
        if "--listen" not in extra:
            args += ["--listen", "127.0.0.1:0"]
        # One plan cache for every daemon of the run: a plan is computed once (docs/cli.md).
        if "--plan-cache" not in extra:
            args += ["--plan-cache", os.path.join(TMP, "plans")]
        if "--lock-dir" not in extra:
            args += ["--lock-dir", os.path.join(data, "..", "locks-" + os.path.basename(data.rstrip("/")))]
        args += list(extra)
        self.log_path = os.path.join(TMP, "gantryd-%d.log" % time.time_ns())
        self.log = open(self.log_path, "w")
        self.p = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=self.log, text=True, env=env)
        self.url = None
        if expect_start:
            deadline = time.time() + 60 * SCALE
            line = ""
            while time.time() < deadline:
                line = self.p.stdout.readline()
                m = re.search(r"listening on ([\d.]+):(\d+)", line)
                if m:
                    self.url = "http://127.0.0.1:%s" % m.group(2)
                    break
                if self.p.poll() is not None:
                    break
            if not self.url:
                raise RuntimeError("gantryd did not start: " + self.logs()[-2000:])

    def logs(self):
        with open(self.log_path) as f:
            return f.read()

    def stop(self):
        if self.p.poll() is None:
            self.p.kill()
            self.p.wait(10 * SCALE)


def call(d, method, path, body=None, raw=None, token=None, timeout=30):
    data = raw if raw is not None else (json.dumps(body).encode() if body is not None else None)
    req = urllib.request.Request(d.url + path, data=data, method=method)
    if data is not None:
        req.add_header("Content-Type", "application/json")
    if token:
        req.add_header("Authorization", "Bearer " + token)
    try:
        with urllib.request.urlopen(req, timeout=timeout * SCALE) as r:
            b = r.read()
            return r.status, (json.loads(b) if b[:1] in (b"{", b"[") else b)
    except urllib.error.HTTPError as e:
        b = e.read()
        try:
            return e.code, json.loads(b)
        except ValueError:
            return e.code, b


def ctl(d, *args, token_file=None):
    env = dict(os.environ, GANTRY_URL=d.url)
    env.pop("GANTRY_TOKEN_FILE", None)
    if token_file:
        env["GANTRY_TOKEN_FILE"] = token_file
    r = subprocess.run([GANTRYCTL] + list(args), env=env, capture_output=True, text=True, timeout=600 * SCALE)
    return r.returncode, r.stdout, r.stderr


def wait_for(pred, timeout=120, every=0.05):
    deadline = time.time() + timeout * SCALE
    while time.time() < deadline:
        v = pred()
        if v:
            return v
        time.sleep(every)
    return None


def status(d):
    return call(d, "GET", "/api/v1/status")[1]


def scan_state(d, sid):
    return call(d, "GET", "/api/v1/scans/" + sid)[1].get("state")


def journal_lines(d, sid):
    p = os.path.join(d.data, "scans", sid, "journal.jsonl")
    return sum(1 for _ in open(p)) if os.path.exists(p) else 0


def submit(d, **kw):
    body = {"name": "panel", "samples": 10, "restarts": 3, "seed": 4}
    body.update(kw)
    code, r = call(d, "POST", "/api/v1/scans", body)
    assert code == 202, (code, r)
    return r["scan"]


def test_scan_and_bad_requests():
    d = Daemon(os.path.join(TMP, "data-a"))
    try:
        code, s = call(d, "GET", "/api/v1/status")
        check(code == 200 and s["state"] == "idle" and s["scan"] is None and s["samples_total"] == 0, "status of an idle service")
        check(all(a.get("homed") is not None for a in s["gantry"]["axes"]), "status lists every axis")

        rc, out, err = ctl(d, "scan", "--samples", "8", "--name", "panel 1", "--material", "blue-acrylic", "--wait")
        check(rc == 0 and "complete" in out, "gantryctl scan --wait completes (exit %d: %s%s)" % (rc, out, err[-300:]))
        sid = re.search(r"scan (\S+) queued", out).group(1)
        folder = os.path.join(d.data, "scans", sid)
        files = set(os.listdir(folder))
        check({"report.json", "reconstruction.binary", "reconstruction.png", "truth.png", "comparison.png", "journal.jsonl",
               "plan.json", "config.json", "request.json"} <= files, "the scan's folder holds its files: %s" % sorted(files))
        rep = json.load(open(os.path.join(folder, "report.json")))
        check(rep["status"] == "complete" and len(rep["samples"]) == 8 and rep["truth"]["mapped_rmse"] > 0, "report.json of the scan")
        check(journal_lines(d, sid) == 8, "one journal line per sample")

        rc, out, _ = ctl(d, "--json", "scan", "--samples", "5", "--name", "panel 2")
        first = json.loads(out.splitlines()[0])
        check(rc == 0 and "scan" in first and first["state"] == "queued", "gantryctl --json scan prints {\"scan\": ID} first")
        wait_for(lambda: scan_state(d, first["scan"]) == "complete")
        rc, out, _ = ctl(d, "--json", "status")
        st = json.loads(out)
        check(rc == 0 and {"scan", "state", "samples_done", "samples_total"} <= set(st), "gantryctl --json status has the contract's fields")
        rc, out, _ = ctl(d, "--json", "history", "--name", "panel 1")
        h = json.loads(out)["scans"]
        check(rc == 0 and len(h) == 1 and h[0]["status"] == "complete" and h[0]["mapped_rmse"] > 0, "history by name")
        rc, out, _ = ctl(d, "--json", "history", "--status", "complete", "--since", time.strftime("%Y-%m-%d", time.gmtime()))
        check(rc == 0 and len(json.loads(out)["scans"]) == 2, "history by status and date")
        other = [r["scan"] for r in json.loads(out)["scans"] if r["scan"] != sid]
        out_dir = os.path.join(TMP, "fetched")
        rc, out, _ = ctl(d, "fetch", sid, "--out", out_dir)
        check(rc == 0 and os.path.getsize(os.path.join(out_dir, "reconstruction.binary")) == os.path.getsize(os.path.join(folder, "reconstruction.binary")),
              "gantryctl fetch copies the scan's files")
        rc, _, _ = ctl(d, "fetch", sid, "--out", out_dir)
        check(rc == 0, "the same scan fetched again into its folder")
        rc, _, err = ctl(d, "fetch", other[0] if other else "none", "--out", out_dir)
        check(rc == 2 and ("holds scan " + sid) in err, "another scan is not fetched into that folder (%d: %s)" % (rc, err.strip()[:160]))
        rc, _, err = ctl(d, "fetch", sid, "--out", os.path.dirname(folder))
        check(rc == 2 and "holds other files" in err, "nor into a folder of other files (%d: %s)" % (rc, err.strip()[:160]))

        # Bad requests of every kind, each refused with a 4xx naming the problem.
        cases = [
            ("malformed JSON", "POST", "/api/v1/scans", b'{"name": "x", "samples": ', 400, "request body"),
            ("not an object", "POST", "/api/v1/scans", b'[1, 2]', 400, "not a JSON object"),
            ("unknown field", "POST", "/api/v1/scans", b'{"name": "x", "sampels": 5}', 400, "sampels: unknown field"),
            ("n = 0", "POST", "/api/v1/scans", b'{"name": "x", "samples": 0}', 400, "samples: 0 outside [1, 200]"),
            ("n = 500", "POST", "/api/v1/scans", b'{"name": "x", "samples": 500}', 400, "samples: 500 outside [1, 200]"),
            ("n not whole", "POST", "/api/v1/scans", b'{"name": "x", "samples": 2.5}', 400, "not a whole number"),
            ("n huge", "POST", "/api/v1/scans", b'{"name": "x", "samples": 1e400}', 400, "request body"),
            ("no name", "POST", "/api/v1/scans", b'{"samples": 5}', 400, "name: missing"),
            ("unknown material", "POST", "/api/v1/scans", b'{"name": "x", "material": "unobtainium"}', 400, "unknown material"),
            ("material path", "POST", "/api/v1/scans", b'{"name": "x", "material": "../../etc/passwd"}', 400, "not a material name"),
            ("table1 n = 7", "POST", "/api/v1/scans", b'{"name": "x", "samples": 7, "directions": "table1"}', 400, "n = 1, 2, 5, 10 or 20"),
            ("directions file", "POST", "/api/v1/scans", b'{"name": "x", "directions": "/etc/passwd"}', 400, "directions"),
            ("deep JSON", "POST", "/api/v1/scans", b'[' * 50000, 400, "request body"),
            ("oversized body", "POST", "/api/v1/scans", b'{"name": "' + b'x' * 200000 + b'"}', 413, "larger than the limit"),
            ("unknown scan", "GET", "/api/v1/scans/20990101-000000-001", None, 404, "unknown scan id"),
            ("bad scan id", "GET", "/api/v1/scans/..%2F..%2Fetc", None, 404, ""),
            ("scan id with a dot", "GET", "/api/v1/scans/..", None, 404, ""),
            ("traversal in a file name", "GET", "/api/v1/scans/%s/files/..%%2Fhistory.sqlite" % sid, None, 404, "has no file"),
            ("traversal in a file path", "GET", "/api/v1/scans/%s/files/../../lock" % sid, None, 404, ""),
            ("absolute file", "GET", "/api/v1/scans/%s/files//etc/passwd" % sid, None, 404, ""),
            ("history status", "GET", "/api/v1/history?status=great", None, 400, "status"),
            ("history date", "GET", "/api/v1/history?since=yesterday", None, 400, "since"),
            ("history param", "GET", "/api/v1/history?drop=table", None, 400, "unknown query parameter"),
            ("pause body", "POST", "/api/v1/pause", b'{"now": true}', 400, "now: unknown field"),
            ("pause idle", "POST", "/api/v1/pause", None, 409, "no scan is running"),
            ("reset without e-stop", "POST", "/api/v1/reset", None, 409, "no emergency stop"),
            ("cancel finished", "POST", "/api/v1/scans/%s/cancel" % sid, None, 409, "not queued"),
            ("resume complete", "POST", "/api/v1/scans/%s/resume" % sid, None, 409, "only interrupted"),
            ("no endpoint", "GET", "/api/v1/nothing", None, 404, "no such endpoint"),
        ]
        for what, method, path, raw, want, text in cases:
            code, r = call(d, method, path, raw=raw)
            msg = r.get("error", "") if isinstance(r, dict) else str(r)[:200]
            check(code == want and text in msg, "bad request: %s -> %d (want %d): %s" % (what, code, want, msg[:120]))
        code, r = call(d, "POST", "/api/v1/scans", raw=b'{"name": "x", "samples": 0}')
        check(r.get("field") == "samples", "a 400 names the field")
        rc, _, err = ctl(d, "scan", "--samples", "5", "--name", "x", "--material", "unobtainium")
        check(rc == 2 and "unknown material" in err, "gantryctl: a refused request exits 2 (%d: %s)" % (rc, err.strip()))
        rc, _, err = ctl(d, "pause")
        check(rc == 3, "gantryctl: pausing with nothing running exits 3 (%d)" % rc)

        # Two services on one data folder.
        other = Daemon(d.data, expect_start=False)
        other.p.wait(60 * SCALE)
        check(other.p.returncode == 2 and "is in use by another gantryd (pid " in other.logs(), "a second service on the same data folder is refused")
    finally:
        d.stop()


def test_pause_abort_estop_and_queue():
    d = Daemon(os.path.join(TMP, "data-b"))
    try:
        sid = submit(d, samples=12)
        wait_for(lambda: status(d).get("samples_done", 0) >= 2 and status(d).get("scan") == sid)
        rc, _, _ = ctl(d, "pause")
        check(rc == 0, "gantryctl pause")
        paused = wait_for(lambda: status(d).get("stage") == "paused" and status(d))
        check(bool(paused) and paused["state"] == "paused", "the scan holds after its current sample")
        k = paused["samples_done"] if paused else -1
        time.sleep(1.0)
        check(status(d)["samples_done"] == k and journal_lines(d, sid) == k, "nothing is measured while paused (%d)" % k)
        queued = submit(d, samples=4, name="waiting")
        code, r = call(d, "POST", "/api/v1/scans/%s/cancel" % queued)
        check(code == 200 and scan_state(d, queued) == "cancelled", "a queued scan can be cancelled")
        rc, _, _ = ctl(d, "resume")
        check(rc == 0 and wait_for(lambda: scan_state(d, sid) == "complete"), "gantryctl resume finishes the paused scan")

        sid = submit(d, samples=12)
        wait_for(lambda: status(d).get("samples_done", 0) >= 2 and status(d).get("scan") == sid)
        rc, _, _ = ctl(d, "abort")
        check(rc == 0 and wait_for(lambda: scan_state(d, sid) == "aborted"), "gantryctl abort ends the scan as aborted")
        rec = call(d, "GET", "/api/v1/scans/" + sid)[1]
        check(journal_lines(d, sid) == rec["samples_done"] >= 2, "an aborted scan keeps every measured sample")

    finally:
        d.stop()
    # E-stop in the middle of a move (a slower simulation, so that moves last): the axes stop at once,
    # the scan ends, the queue waits.
    d = Daemon(os.path.join(TMP, "data-b2"), config=fast_config(0.2))
    try:
        sid = submit(d, samples=12)
        moving = wait_for(lambda: (lambda s: s.get("samples_done", 0) >= 1 and any(a.get("moving") for a in s["gantry"]["axes"]) and s)(status(d)), every=0.01)
        check(bool(moving), "caught the gantry in a move")
        t0 = time.time()
        rc, _, _ = ctl(d, "estop")
        s = status(d)
        check(rc == 0 and s["state"] == "estop" and not any(a.get("moving") for a in s["gantry"]["axes"]),
              "after estop no axis moves (%.2f s)" % (time.time() - t0))
        pos = [a["position"] for a in s["gantry"]["axes"]]
        time.sleep(0.5)
        check([a["position"] for a in status(d)["gantry"]["axes"]] == pos, "the axes stay where they stopped")
        check(wait_for(lambda: scan_state(d, sid) == "stopped"), "the scan ends as stopped")
        later = submit(d, samples=4, name="after estop")
        time.sleep(1.0)
        check(scan_state(d, later) == "queued" and status(d)["state"] == "estop", "no scan starts while the e-stop is latched")
        rc, _, _ = ctl(d, "reset")
        check(rc == 0 and wait_for(lambda: scan_state(d, later) == "complete"), "after reset the queue runs again")
        rc, out, _ = ctl(d, "resume", sid, "--wait")
        check(rc == 0, "an e-stopped scan resumes to completion (%d: %s)" % (rc, out.strip()))
        check(journal_lines(d, sid) == 12, "its journal has every sample once")

        # The event stream of one scan.
        sid = submit(d, samples=4)
        req = urllib.request.Request(d.url + "/api/v1/events?scan=%s&after=0" % sid)
        seen = []
        with urllib.request.urlopen(req, timeout=60 * SCALE) as r:
            for line in r:
                line = line.decode().strip()
                if line.startswith("event: "):
                    seen.append(line[7:])
                    if line == "event: scan":
                        break
        check("progress" in seen and seen[-1] == "scan", "server-sent events: progress, then the scan's end (%d events)" % len(seen))
    finally:
        d.stop()


def test_kill_and_sigterm():
    data = os.path.join(TMP, "data-c")
    d = Daemon(data)
    try:
        sid = submit(d, samples=10, seed=5)
        wait_for(lambda: journal_lines(d, sid) >= 4, every=0.01)
        d.p.send_signal(signal.SIGKILL)
        d.p.wait(10 * SCALE)
        k = journal_lines(d, sid)
        check(k >= 4, "kill -9 in the middle of a scan: %d samples journaled" % k)
        d = Daemon(data)
        check(scan_state(d, sid) == "interrupted", "the restarted daemon lists the scan as interrupted")
        rc, out, err = ctl(d, "resume", sid, "--wait")
        check(rc == 0, "gantryctl resume SCAN --wait completes it (%d: %s %s)" % (rc, out.strip(), err[-200:]))
        rep = json.load(open(os.path.join(data, "scans", sid, "report.json")))
        check(rep["resumed_samples"] >= k - 1 and journal_lines(d, sid) == 10, "every journaled sample kept (%d resumed)" % rep["resumed_samples"])
        ref = submit(d, samples=10, seed=5, name="uninterrupted")
        wait_for(lambda: scan_state(d, ref) == "complete")
        a = rep["truth"]["mapped_rmse"]
        b = call(d, "GET", "/api/v1/scans/" + ref)[1]["mapped_rmse"]
        check(abs(a - b) < 0.02 + 0.1 * b, "resumed result within noise of an uninterrupted scan (%.4f vs %.4f)" % (a, b))

        sid = submit(d, samples=12)
        wait_for(lambda: journal_lines(d, sid) >= 2, every=0.01)
        t0 = time.time()
        d.p.send_signal(signal.SIGTERM)
        rc = d.p.wait(30 * SCALE)
        check(rc == 0 and time.time() - t0 < 20 * SCALE, "SIGTERM: clean exit 0 in %.1f s" % (time.time() - t0))
        check("stopping the axes" in d.logs(), "SIGTERM stops the axes")
        k = journal_lines(d, sid)
        d = Daemon(data)
        check(scan_state(d, sid) == "interrupted" and k >= 2, "after SIGTERM the scan is interrupted with %d samples journaled" % k)
    finally:
        d.stop()


TOKEN = "s3cret-token-0123456789"


def token_file(name, mode):
    """A token file holding TOKEN and a newline, with the given mode."""
    path = os.path.join(TMP, name)
    with open(path, "w") as f:
        f.write(TOKEN + "\n")
    os.chmod(path, mode)
    return path


def test_token():
    token = token_file("token", 0o644)
    data = os.path.join(TMP, "data-d")
    d = Daemon(data, extra=["--listen", "0.0.0.0:0"], expect_start=False)
    d.p.wait(60 * SCALE)
    check(d.p.returncode == 2 and "needs --token-file" in d.logs(), "a non-loopback bind without a token is refused")
    d = Daemon(data, extra=["--listen", "0.0.0.0:0", "--token-file", token], expect_start=False)
    d.p.wait(60 * SCALE)
    check(d.p.returncode == 2 and "chmod 600" in d.logs(), "a token file others can read is refused")
    os.chmod(token, 0o600)
    d = Daemon(data, extra=["--listen", "0.0.0.0:0", "--token-file", token])
    try:
        code, r = call(d, "GET", "/api/v1/status")
        check(code == 401, "missing token on a non-loopback bind -> 401")
        code, r = call(d, "GET", "/api/v1/status", token="wrong-token-000000000")
        check(code == 401, "wrong token -> 401")
        code, r = call(d, "GET", "/api/v1/status", token=TOKEN)
        check(code == 200, "right token -> 200")
        code, r = call(d, "POST", "/api/v1/estop")
        check(code == 401 and status_unauth(d), "even an e-stop needs the token off loopback")
        rc, _, _ = ctl(d, "status")
        check(rc == 4, "gantryctl without the token exits 4 (%d)" % rc)
        rc, out, _ = ctl(d, "--json", "status", token_file=token)
        check(rc == 0 and json.loads(out)["state"] == "idle", "gantryctl with the token file")
    finally:
        d.stop()


def test_systemd_notify():
    """READY=1 once serving, WATCHDOG=1 while the worker checks in, STOPPING=1 on SIGTERM (sd_notify)."""
    path = os.path.join(TMP, "notify")
    sock = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
    sock.bind(path)
    sock.settimeout(30 * SCALE)
    env = dict(os.environ, NOTIFY_SOCKET=path, WATCHDOG_USEC="1000000")
    d = Daemon(os.path.join(TMP, "data-e"), env=env)
    try:
        got = []
        deadline = time.time() + 30 * SCALE
        while time.time() < deadline and not any("WATCHDOG=1" in m for m in got):
            got.append(sock.recv(4096).decode())
        check(any(m.startswith("READY=1") for m in got), "sd_notify READY=1")
        check(any("WATCHDOG=1" in m for m in got), "sd_notify WATCHDOG=1 while idle")
        d.p.send_signal(signal.SIGTERM)
        d.p.wait(30 * SCALE)
        more = []
        sock.settimeout(2)
        try:
            while True:
                more.append(sock.recv(4096).decode())
        except (socket.timeout, BlockingIOError):
            pass
        check(any("STOPPING=1" in m for m in more), "sd_notify STOPPING=1 on SIGTERM")
    finally:
        d.stop()
        sock.close()


def seeded_config(seed):
    """The simulation on its virtual clock (time_scale 0: a scan takes no real time; QC needs no
    interruption) with another noise seed."""
    j = json.load(open(fast_config(0)))
    j["simulation"]["seed"] = seed
    path = os.path.join(TMP, "sim-fast-seed-%d.json" % seed)
    json.dump(j, open(path, "w"))
    return path


def test_qc():
    data = os.path.join(TMP, "data-qc")
    # The golden sample, scanned by a service whose simulation has seed 1.
    d = Daemon(data, config=seeded_config(1))
    try:
        rc, out, err = ctl(d, "--json", "scan", "--samples", "20", "--name", "golden", "--material", "analytic:1012", "--wait")
        check(rc == 0, "golden scan completes (%d %s)" % (rc, err[-300:]))
        golden = json.loads(out.splitlines()[0])["scan"]
    finally:
        d.stop()
    # The parts, on a service whose simulation has another seed, against the golden scan by id.
    d = Daemon(data, config=seeded_config(2))
    try:
        def qc(*args):
            rc, out, err = ctl(d, "--json", "qc", "--reference", golden, *args)
            lines = [json.loads(l) for l in out.splitlines() if l.startswith("{")]
            qcs = [l["qc"] for l in lines if "qc" in l]
            return rc, (qcs[-1] if qcs else None), lines, err

        rc, q, lines, err = qc("--material", "analytic:1012", "--name", "part-ok")
        check(rc == 0 and q and q["verdict"] == "pass", "same material, another seed: pass, exit 0 (%d %s)" % (rc, err[-300:]))
        if q:
            check(q["reference"]["kind"] == "scan" and q["reference"]["spec"] == golden, "the reference is the golden scan")
            check(len(q["criteria"]) == 9 and all(c["state"] == "pass" for c in q["criteria"]), "every criterion passes")
            check(all(c["low"] <= c["value"] <= c["high"] for c in q["criteria"]), "each value lies in its interval")
            check(q.get("plot") == "qc.png", "the QC plot is written")
        pass_id = lines[0]["scan"] if lines else None

        rc, q, lines, err = qc("--material", "analytic:1012,tint=1.3/1/1", "--name", "part-red")
        check(rc == 3 and q and q["verdict"] == "fail", "a redder part: fail, exit 3 (%d)" % rc)
        if q:
            states = {c["name"]: c["state"] for c in q["criteria"]}
            check(any(states[k] == "fail" for k in states if k.startswith("dE00")), "colour fails")
            check(all(states[k] != "fail" for k in states if k.startswith("gloss")), "gloss does not")
            # Decided against the golden scan's samples at the part's directions, early or at the end.
            check(q["reference_samples_compared"] == q["samples_used"], "compared at the part's directions")
            check(q["stopped_early"] == (q["samples_used"] < 20), "stopped early exactly when samples were left (%d)" % q["samples_used"])
            code, files = call(d, "GET", "/api/v1/scans/%s/files" % lines[0]["scan"])
            names = [f["name"] if isinstance(f, dict) else f for f in files.get("files", [])]
            check(code == 200 and "journal.jsonl" in names, "its files are listed")
            check(journal_lines(d, lines[0]["scan"]) == q["samples_used"], "the journal holds exactly the samples used")
            check("qc-report.html" in names and "qc-report.csv" in names and q["reports"] == ["qc-report.html", "qc-report.csv"],
                  "the customer's report is written as HTML and CSV")
            req = urllib.request.Request(d.url + "/api/v1/scans/%s/files/qc-report.html" % lines[0]["scan"])
            with urllib.request.urlopen(req, timeout=30) as r:
                page = r.read().decode()
                check(r.headers["Content-Type"].startswith("text/html") and "sandbox" in r.headers["Content-Security-Policy"],
                      "the HTML report is served as a page that runs nothing")
            check("part-red" in page and "class=\"verdict fail\"" in page and golden in page and "dE00" in page,
                  "the HTML report names part, verdict and reference")
            code, text = call(d, "GET", "/api/v1/scans/%s/files/qc-report.csv" % lines[0]["scan"])
            text = text.decode() if isinstance(text, bytes) else str(text)
            check(code == 200 and "colour,-15,dE00," in text and "gloss,60,GU," in text and ("samples used,%d of 20 planned" % q["samples_used"]) in text,
                  "the CSV report has a line per quantity and the samples used")
            rc2, out2, _ = ctl(d, "history", "--name", "part-red")
            check(rc2 == 0 and (" %d/20 " % q["samples_used"]) in out2, "history shows the samples the job used (%s)" % out2[-200:])

        tol = os.path.join(TMP, "near-specular-tolerances.json")
        # Wide where a rougher finish moves the colour (its true differences: 8.1, 5.9, 2.2 and 1.7 at
        # -15, 15, 25 and 45 deg), the default elsewhere (0.6 and 0.4 at 75 and 110 deg).
        json.dump({"delta_e00": {"-15": 15.0, "15": 10.0, "25": 5.0, "45": 5.0}, "gloss_gu": 5}, open(tol, "w"))
        # The whole plan: an early fail is right, but which criteria it names beyond the measured
        # directions is the prior's extrapolation of the difference (docs/qc.md).
        rc, q, lines, err = qc("--material", "analytic:1012,roughness=2", "--tolerances", tol, "--name", "part-rough",
                               "--no-early-stop")
        check(rc == 3 and q and q["verdict"] == "fail", "a rougher part: fail, exit 3 (%d)" % rc)
        if q:
            states = {c["name"]: c["state"] for c in q["criteria"]}
            check(all(states[k] != "fail" for k in states if k.startswith("dE00")), "colour within tolerance (%s)" % states)
            check(any(states[k] == "fail" for k in states if k.startswith("gloss")), "gloss fails")
            check(q["tolerances"]["delta_e00"]["-15"] == 15.0 and q["tolerances"]["delta_e00"]["75"] == 2.0,
                  "the tolerance file applies per angle, the rest stay default")

        rc, q, lines, err = qc("--material", "analytic:1012", "--samples", "4", "--min-samples", "4", "--name", "part-few")
        check(rc == 4 and q and q["verdict"] == "undecided", "4 samples cannot decide: exit 4 (%d)" % rc)
        if q:
            check("holds its tolerance" in q.get("advice", "") and "more samples (it had 4)" in q.get("advice", ""),
                  "an undecided verdict says what would decide it (%s)" % q.get("advice", "")[:200])
            rc2, out2, _ = ctl(d, "qc", "--reference", golden, "--material", "analytic:1012", "--samples", "4", "--min-samples", "4",
                               "--name", "part-few-2")
            check(rc2 == 4 and "what would decide it:" in out2 and "report for the customer: qc-report.html" in out2,
                  "gantryctl qc prints the advice and names the customer's report (%s)" % out2[-300:])

        # References by name: the golden scan named, taken by a QC job, listed, refused where ambiguous, removed.
        rc2, out2, err2 = ctl(d, "reference", "add", "golden-1012", golden)
        check(rc2 == 0 and "reference golden-1012 names scan " + golden in out2, "a complete scan gets a reference name (%s)" % (out2 + err2)[-200:])
        rc, out2, err2 = ctl(d, "--json", "qc", "--reference", "golden-1012", "--material", "analytic:1012,tint=1.3/1/1", "--name", "by-name")
        named = [j["qc"] for j in (json.loads(l) for l in out2.splitlines() if l.startswith("{")) if "qc" in j]
        check(rc == 3 and named and named[-1]["reference"]["kind"] == "scan" and named[-1]["reference"]["spec"] == "golden-1012" and
              golden in named[-1]["reference"]["name"], "gantryctl qc --reference NAME takes the named scan (%d %s)" % (rc, err2[-200:]))
        rc2, out2, err2 = ctl(d, "reference", "add", "golden-1012", pass_id or golden)
        check(rc2 != 0 and "already names scan " + golden in err2, "a name is not taken twice (%s)" % err2[-200:])
        rc2, out2, err2 = ctl(d, "reference", "add", "blue-acrylic", golden)
        check(rc2 == 2 and "is a material of" in err2, "a name that is a material of --materials is refused (%s)" % err2[-200:])
        for name in (golden, "20991231-235959-001"):
            rc2, out2, err2 = ctl(d, "reference", "add", name, golden)
            check(rc2 == 2 and "has the form of a scan id" in err2, "a name of a scan id's form is refused, %s (%s)" % (name, err2[-200:]))
        # Hostile bodies: each refused naming its field, nothing named.
        for body, want in (({"name": "n" * 10000, "scan": golden}, "name"), ({"name": 7, "scan": golden}, "name"),
                           ({"name": "ok-name"}, "scan"), ({"name": "ok-name", "scan": golden, "x": 1}, "x"),
                           ({"name": "ok-name", "scan": ["a"]}, "scan"), ({"name": "ok-name", "scan": "no-such-scan"}, None)):
            code, r = call(d, "POST", "/api/v1/references", body)
            check(code in (400, 404) and (want is None or r.get("field") == want), "POST /references %s: %d naming %s (%s)" %
                  (str(body)[:40], code, r.get("field"), r.get("error", "")[:80]))
        code, r = call(d, "POST", "/api/v1/references", raw=b"[" * 100 + b"]" * 100)
        check(code == 400, "a deeply nested body is refused (%d)" % code)
        code, r = call(d, "POST", "/api/v1/references", raw=b'{"name": "ok-na')
        check(code == 400, "a truncated body is refused (%d)" % code)
        code, r = call(d, "GET", "/api/v1/references")
        check(code == 200 and [x["name"] for x in r["references"]] == ["golden-1012"], "none of them named anything")
        rc2, out2, err2 = ctl(d, "reference", "add", "x y", golden)
        check(rc2 == 2 and "is not a reference name" in err2, "a name with a space is refused (%s)" % err2[-200:])
        rc2, out2, _ = ctl(d, "reference", "list")
        check(rc2 == 0 and "golden-1012" in out2 and golden in out2 and "analytic:1012" in out2, "reference list names it (%s)" % out2[-300:])
        rc2, out2, _ = ctl(d, "reference", "remove", "golden-1012")
        check(rc2 == 0 and "removed" in out2, "a reference name is removed")
        rc2, out2, err2 = ctl(d, "qc", "--reference", "golden-1012")
        check(rc2 == 2 and "qc/reference" in err2, "a removed name is no reference any more (%s)" % err2[-200:])
        rc2, out2, err2 = ctl(d, "qc", "--reference", "no-such-scan-or-material")
        check(rc2 == 2 and "qc/reference" in err2, "an unknown reference: exit 2 naming qc/reference (%d %s)" % (rc2, err2[-200:]))
        bad_tol = os.path.join(TMP, "bad-tolerances.json")
        json.dump({"delta_e00": {"30": 1.0}}, open(bad_tol, "w"))
        rc2, out2, err2 = ctl(d, "qc", "--reference", golden, "--tolerances", bad_tol)
        check(rc2 == 2 and "qc/tolerances/delta_e00/30" in err2, "a bad tolerance file: exit 2 naming the angle (%s)" % err2[-200:])

        code, h = call(d, "GET", "/api/v1/history?limit=20")
        verdicts = {r["name"]: r.get("qc_verdict") for r in h.get("scans", [])}
        check(verdicts.get("part-ok") == "pass" and verdicts.get("part-red") == "fail" and verdicts.get("part-few") == "undecided",
              "the history holds each verdict (%s)" % verdicts)
        check(verdicts.get("golden") in (None, ""), "a plain scan has no verdict")
        ok_rec = [r for r in h.get("scans", []) if r["name"] == "part-ok"]
        check(bool(ok_rec) and len((ok_rec[0].get("qc") or {}).get("criteria", {})) == 9 and ok_rec[0]["qc"]["reference"] == golden,
              "the history holds the QC figures")
        rc2, out2, err2 = ctl(d, "--json", "history", "--qc-verdict", "fail")
        failed = json.loads(out2).get("scans", []) if rc2 == 0 else []
        check(rc2 == 0 and sorted(r["name"] for r in failed) == ["by-name", "part-red", "part-rough"], "history filters by verdict (%s)" % out2[-300:])
        if pass_id:
            code, png = call(d, "GET", "/api/v1/scans/%s/files/qc.png" % pass_id)
            check(code == 200 and png[:8] == b"\x89PNG\r\n\x1a\n", "qc.png is served")
    finally:
        d.stop()


def status_unauth(d):
    return call(d, "GET", "/api/v1/status", token=TOKEN)[1]["state"] == "idle"


def run_tests(tests):
    """Runs the tests ($GANTRY_SERVICE_TESTS=a,b picks some by name); the exit code."""
    only = os.environ.get("GANTRY_SERVICE_TESTS")
    for t in tests:
        if only and t.__name__ not in only.split(","):
            continue
        print("== " + t.__name__, flush=True)
        try:
            t()
        except Exception as e:  # a test that throws is a failure, not a crash of the suite
            check(False, "%s raised %r" % (t.__name__, e))
    print("%d failure(s)" % len(failures))
    # The daemons' data folders hold whole scans (hundreds of MB): removed unless asked to keep them.
    if os.environ.get("GANTRY_KEEP_TEST_FILES") == "1":
        print("kept " + TMP)
    else:
        shutil.rmtree(TMP, ignore_errors=True)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(run_tests((test_scan_and_bad_requests, test_pause_abort_estop_and_queue, test_kill_and_sigterm, test_token,
                        test_systemd_notify, test_qc)))
