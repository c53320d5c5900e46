#!/usr/bin/python3
"""gantryctl as a technician meets it: an address with a trailing slash or no service behind it, a
mistyped material or status, control commands that answer in sentences, a queue held by the e-stop,
Ctrl-C while following a scan, `gantryctl watch` coming back to it, and a progress bar that stays on
one line of a narrow terminal (a pseudo-terminal of 60 columns).

usage: test_client.py BIN_DIR SOURCE_DIR MODEL MATERIALS_DIR
"""
import fcntl
import json
import os
import pty
import re
import select
import signal
import socket
import struct
import subprocess
import sys
import termios
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import test_service as rig  # noqa: E402  (the daemon rig: Daemon, call, check; the same argv)

check, Daemon, call, ctl, TMP, SCALE = rig.check, rig.Daemon, rig.call, rig.ctl, rig.TMP, rig.SCALE


def ctl_at(url, *args):
    env = dict(os.environ, GANTRY_URL=url)
    env.pop("GANTRY_TOKEN_FILE", None)
    r = subprocess.run([rig.GANTRYCTL] + list(args), env=env, capture_output=True, text=True, timeout=120 * SCALE)
    return r.returncode, r.stdout, r.stderr


def free_port():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


def on_pty(d, args, columns, timeout):
    """Runs gantryctl on a pseudo-terminal `columns` wide; returns its exit code and everything it wrote."""
    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, columns, 0, 0))
    env = dict(os.environ, GANTRY_URL=d.url)
    p = subprocess.Popen([rig.GANTRYCTL] + list(args), stdin=slave, stdout=slave, stderr=slave, env=env, close_fds=True)
    os.close(slave)
    out = b""
    deadline = time.time() + timeout * SCALE
    while time.time() < deadline:
        r, _, _ = select.select([master], [], [], 0.2)
        if r:
            try:
                chunk = os.read(master, 65536)
            except OSError:  # the child closed the terminal
                break
            if not chunk:
                break
            out += chunk
        elif p.poll() is not None:
            break
    if p.poll() is None:
        p.kill()
    p.wait(10 * SCALE)
    os.close(master)
    return p.returncode, out.decode(errors="replace")


def test_addresses_and_names():
    d = Daemon(os.path.join(TMP, "data-client-a"))
    try:
        rc, out, err = ctl_at(d.url + "/", "status")
        check(rc == 0 and "state: idle" in out, "--url with a trailing slash reaches the service (%d: %s)" % (rc, err.strip()[:160]))
        rc, _, err = ctl_at(d.url + "/gantry", "status")
        check(rc == 2 and "no path" in err, "--url with a path is refused naming it (%d: %s)" % (rc, err.strip()[:160]))
        nowhere = "http://127.0.0.1:%d" % free_port()
        rc, _, err = ctl_at(nowhere, "status")
        check(rc == 1 and nowhere in err and "is gantryd running" in err,
              "no service: the error names the URL and asks whether gantryd runs (%d: %s)" % (rc, err.strip()[:200]))

        rc, _, err = ctl(d, "scan", "--samples", "3", "--name", "x", "--material", "blue-acrilyc")
        check(rc == 2 and "unknown material" in err and "did you mean blue-acrylic" in err,
              "a near-miss material name suggests the closest (%d: %s)" % (rc, err.strip()[:200]))
        rc, _, err = ctl(d, "scan", "--samples", "3", "--name", "x", "--material", "qqqqqqqqqqqq")
        check(rc == 2 and "unknown material" in err and "did you mean" not in err, "a name near nothing suggests nothing (%s)" % err.strip()[:160])
        rc, _, err = ctl(d, "history", "--status", "great")
        check(rc == 2 and "complete" in err and "cancelled" in err and "paused" not in err,
              "history --status lists the valid values (%d: %s)" % (rc, err.strip()[:200]))
        code, r = call(d, "GET", "/api/v1/history?status=great")
        check(code == 400 and "interrupted" in r.get("error", ""), "the API's refusal lists them too (%s)" % r.get("error", "")[:160])
    finally:
        d.stop()


def test_leave_and_come_back():
    d = Daemon(os.path.join(TMP, "data-client-b"))
    try:
        # Ctrl-C while following: the client says what goes on and how to follow it again.
        env = dict(os.environ, GANTRY_URL=d.url)
        p = subprocess.Popen([rig.GANTRYCTL, "scan", "--samples", "20", "--name", "left", "--wait"], env=env,
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        line = p.stdout.readline()
        m = re.search(r"scan (\S+) queued", line)
        sid = m.group(1) if m else ""
        check(bool(m), "scan --wait names the scan first (%s)" % line.strip())
        rig.wait_for(lambda: rig.status(d).get("scan") == sid and rig.status(d).get("samples_done", 0) >= 1)
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=30 * SCALE)
        check(p.returncode == 130 and "goes on" in err and ("gantryctl watch " + sid) in err,
              "Ctrl-C in --wait says the scan goes on and how to follow it (%d: %s)" % (p.returncode, err.strip()[-240:]))
        check(rig.scan_state(d, sid) == "running", "the scan goes on after the client left")

        # Coming back on a terminal of 60 columns: every redraw stays on its one line.
        rc, text = on_pty(d, ["watch"], 60, 300)
        redraws = [s.replace("\033[K", "") for s in text.replace("\r\n", "\n").split("\r") if s.replace("\033[K", "").startswith("[")]
        longest = max((len(s.split("\n")[0]) for s in redraws), default=0)  # the summary follows the last one
        check(rc == 0 and ("watching scan " + sid) in text and "complete" in text,
              "gantryctl watch follows the running scan to its end (%d: %s)" % (rc, text.strip()[-200:]))
        check(len(redraws) >= 2 and longest <= 59 and text.count("\n") <= 4,
              "the bar fits 60 columns: %d redraws, longest %d, %d lines" % (len(redraws), longest, text.count("\n")))

        # The e-stop: a sentence, not JSON; a queued scan says what holds it and follows on after reset.
        sid = rig.submit(d, samples=12)
        rig.wait_for(lambda: rig.status(d).get("scan") == sid and rig.status(d).get("samples_done", 0) >= 1)
        rc, out, _ = ctl(d, "estop")
        check(rc == 0 and out.startswith("EMERGENCY STOP") and "gantryctl reset" in out and "{" not in out,
              "estop answers in a sentence (%s)" % out.strip())
        rc, out, _ = ctl(d, "--json", "estop")
        check(rc == 0 and json.loads(out)["state"] == "estop", "--json estop answers in JSON")
        rig.wait_for(lambda: rig.scan_state(d, sid) == "stopped")
        later = rig.submit(d, samples=3, name="held")
        rc, out, _ = ctl(d, "status")
        check(rc == 0 and "held:" in out and "gantryctl reset" in out, "status says the e-stop holds the queue (%s)" % out.strip()[:300])
        watcher = subprocess.Popen([rig.GANTRYCTL, "watch", later], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        first = watcher.stdout.readline() + watcher.stdout.readline()
        check(("watching scan " + later) in first and "position 1" in first and "held:" in first,
              "watch of a held scan says its place and what holds it (%s)" % first.strip())
        rc, out, _ = ctl(d, "reset")
        check(rc == 0 and out.startswith("emergency stop cleared"), "reset answers in a sentence (%s)" % out.strip())
        out, err = watcher.communicate(timeout=120 * SCALE)
        check(watcher.returncode == 0 and ("scan " + later) in out and "complete" in out,
              "the watch follows the held scan once reset (%d: %s)" % (watcher.returncode, (out + err).strip()[-200:]))
        rc, out, _ = ctl(d, "resume", sid)
        check(rc == 0 and "queued again" in out, "the stopped scan resumes")
        rig.wait_for(lambda: rig.status(d).get("scan") == sid)
        rc, out, _ = ctl(d, "pause")
        check(rc == 0 and ("scan %s pauses" % sid) in out, "pause answers in a sentence (%s)" % out.strip())
        rc, out, _ = ctl(d, "abort")
        check(rc == 0 and ("scan %s is aborting" % sid) in out, "abort answers in a sentence (%s)" % out.strip())
        rig.wait_for(lambda: rig.scan_state(d, sid) == "aborted")
        rc, _, err = ctl(d, "watch")
        check(rc == 3 and "nothing to watch" in err, "watch with nothing running says so (%d: %s)" % (rc, err.strip()))

        # The service's log: date, time and offset, the level, the program; the e-stop is a warning.
        stamp = r"^\d{4}-\d\d-\d\d \d\d:\d\d:\d\d\.\d{3} [+-]\d\d:\d\d "
        lines = d.logs().splitlines()
        logged = [line for line in lines if re.match(stamp + r"(info|warning|error|critical) gantryd: ", line)]
        check(len(logged) >= 0.9 * len(lines) > 0, "log lines carry date, level and program (%d of %d; first %r)" %
              (len(logged), len(lines), lines[0] if lines else ""))
        check(any(re.match(stamp + r"warning gantryd: EMERGENCY STOP", line) for line in lines), "the e-stop is logged as a warning")
    finally:
        d.stop()


def test_reading_of_figures():
    """The summary reads the mapped RMSE against the service's cached budget for that n, names the
    model's floor and the rendering error in words, and lists the samples measured again or left out."""
    data = os.path.join(TMP, "data-client-c")
    config = rig.fast_config()
    # Where the service keeps its budget of this model, gantry and materials: gantryd budget says.
    r = subprocess.run([rig.GANTRYD, "budget", "--config", config, "--model", rig.MODEL, "--lab-materials", rig.MATERIALS,
                        "--data", (os.makedirs(os.path.join(data, "cache"), exist_ok=True) or data), "--n-max", "1",
                        "--materials", "1", "--restarts", "1", "--no-plan-cache"], capture_output=True, text=True, timeout=300 * SCALE)
    m = re.search(r"at (\S+budget-\S+\.json)", r.stderr)
    check(r.returncode == 0 and m is not None, "gantryd budget --data names the service's budget file (%s)" % r.stderr.strip()[:200])
    if not m:
        return
    rows = [{"n": n, "planned_time_s": 30.0 + 2 * n, "expected_mapped_rmse": 0.05, "expected_mapped_rmse_se": 0.005,
             "worst_mapped_rmse": 0.2, "condition_number": 3.0, "unreachable": 0} for n in range(1, 41)]
    with open(m.group(1), "w") as f:
        json.dump({"rows": rows, "restarts": 10, "seed": 1, "materials": {"folder": rig.MATERIALS, "count": 12}}, f)
    d = Daemon(data, config=config)
    try:
        rc, out, err = ctl(d, "scan", "--samples", "20", "--name", "reading", "--material", "blue-acrylic", "--wait")
        check(rc == 0 and "times the budget's 0.0500 +- 0.0050 for this n over 12 materials of" in out,
              "the summary places the mapped RMSE against the budget for that n (%s)" % out.strip()[-400:])
        check("the model's own projection of this material is off by" in out and "grey levels on average" in out,
              "the summary names the model's floor and the rendering error in words")
        sid = re.search(r"scan (\S+) ", out).group(1)
        _, rec = call(d, "GET", "/api/v1/scans/" + sid)
        outliers = rec["report"]["outliers"]
        lines = ["sample %d measured once more" % i for i in outliers["remeasured"]] + \
                ["sample %d left out of the reconstruction" % x["index"] for x in outliers["rejected"]]
        check(lines and all(s in out for s in lines), "the summary lists the samples measured again or left out (%s)" % lines)
        check(rec["report"]["reading"]["ratio"] > 1, "report.json has the reading with its ratio")
    finally:
        d.stop()


if __name__ == "__main__":
    sys.exit(rig.run_tests((test_addresses_and_names, test_leave_and_come_back, test_reading_of_figures)))
