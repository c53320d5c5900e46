#!/usr/bin/python3
"""gantryd's log under systemd, against a journal socket of the test's own: when standard error is the
stream JOURNAL_STREAM names, each line reaches the journal natively (sd_journal_send's datagrams on
/run/systemd/journal/socket) with PRIORITY, SYSLOG_IDENTIFIER and MESSAGE, a warning as priority 4;
when it is not, the lines go to standard error with date, level and program. The socket lives in a
private mount namespace (unshare, as root), so the machine's own journal is never touched; without
root or unshare the test is skipped (exit 77), never passed.

usage: test_journal.py BIN_DIR SOURCE_DIR MODEL MATERIALS_DIR
"""
import os
import re
import select
import socket
import struct
import subprocess
import sys
import time

SKIP = 77


def in_private_namespace():
    """Re-runs this script in a private mount namespace with a tmpfs over /run; returns its exit code."""
    if os.geteuid() != 0:
        print("skipped: needs root for a private mount namespace")
        return SKIP
    if subprocess.run(["unshare", "--mount", "--propagation", "private", "true"], capture_output=True).returncode != 0:
        print("skipped: unshare cannot make a mount namespace here")
        return SKIP
    script = "mount -t tmpfs tmpfs /run && mkdir -p /run/systemd/journal && exec \"$@\""
    r = subprocess.run(["unshare", "--mount", "--propagation", "private", "sh", "-c", script, "sh", sys.executable] + sys.argv,
                       env=dict(os.environ, GANTRY_JOURNAL_NAMESPACE="1"), timeout=600)
    return r.returncode


def parse_entry(data):
    """The journal's native protocol: FIELD=value lines, or FIELD, newline, 64-bit little-endian length, value."""
    fields, i = {}, 0
    while i < len(data):
        nl = data.index(b"\n", i)
        line = data[i:nl]
        if b"=" in line:
            k, v = line.split(b"=", 1)
            fields[k.decode()] = v.decode(errors="replace")
            i = nl + 1
        else:
            n = struct.unpack("<Q", data[nl + 1:nl + 9])[0]
            fields[line.decode()] = data[nl + 9:nl + 9 + n].decode(errors="replace")
            i = nl + 9 + n + 1
    return fields


def run_service(bin_dir, src, model, materials, tmp, journal_stream):
    """Starts gantryd, e-stops it, ends it; returns the journal entries it sent and its standard error."""
    sock = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
    path = "/run/systemd/journal/socket"
    if os.path.exists(path):
        os.unlink(path)
    sock.bind(path)
    err_path = os.path.join(tmp, "stderr-%d.log" % time.time_ns())
    err = open(err_path, "w")
    st = os.fstat(err.fileno())
    env = dict(os.environ, JOURNAL_STREAM=journal_stream or "%d:%d" % (st.st_dev, st.st_ino))
    data = os.path.join(tmp, "data-%d" % time.time_ns())
    p = subprocess.Popen([os.path.join(bin_dir, "gantryd"), "--config", os.path.join(src, "config", "sim.json"), "--model", model,
                          "--data", data, "--materials", materials, "--listen", "127.0.0.1:0", "--lock-dir", data + "-locks"],
                         stdout=subprocess.PIPE, stderr=err, env=env, text=True)
    entries = []
    try:
        url = None
        deadline = time.time() + 60
        while time.time() < deadline and not url:
            line = p.stdout.readline()
            m = re.search(r"listening on [\d.]+:(\d+)", line)
            if m:
                url = "http://127.0.0.1:" + m.group(1)
            if p.poll() is not None:
                break
        if url:
            import urllib.request
            urllib.request.urlopen(urllib.request.Request(url + "/api/v1/estop", data=b"", method="POST"), timeout=10).read()
        p.terminate()
        p.wait(30)
        while True:
            r, _, _ = select.select([sock], [], [], 0.5)
            if not r:
                break
            entries.append(parse_entry(sock.recv(1 << 20)))
    finally:
        if p.poll() is None:
            p.kill()
            p.wait(10)
        sock.close()
        os.unlink(path)
        err.close()
    return entries, open(err_path).read()


def main():
    if os.environ.get("GANTRY_JOURNAL_NAMESPACE") != "1":
        return in_private_namespace()
    bin_dir, src, model, materials = sys.argv[1:5]
    tmp = "/run/gantry-journal-test"
    os.makedirs(tmp, exist_ok=True)
    failures = []

    def check(cond, what):
        print(("ok:   " if cond else "FAIL: ") + what, flush=True)
        if not cond:
            failures.append(what)

    entries, err = run_service(bin_dir, src, model, materials, tmp, None)
    stop = [e for e in entries if "EMERGENCY STOP" in e.get("MESSAGE", "")]
    check(bool(stop) and stop[0].get("PRIORITY") == "4" and stop[0].get("SYSLOG_IDENTIFIER") == "gantryd",
          "under systemd the e-stop reaches the journal as a warning, PRIORITY=4, SYSLOG_IDENTIFIER=gantryd (%s)" % stop[:1])
    check(any(e.get("PRIORITY") == "6" for e in entries), "info lines are PRIORITY=6 (%d entries)" % len(entries))
    check(all(not re.match(r"\d{4}-\d\d-\d\d ", e.get("MESSAGE", "")) for e in entries),
          "journal messages carry no date of their own (the journal stamps them)")
    check("EMERGENCY STOP" not in err, "nothing logged twice on standard error")

    entries, err = run_service(bin_dir, src, model, materials, tmp, "1:2")
    check(not entries, "a JOURNAL_STREAM that is not standard error: nothing sent to the journal (%d)" % len(entries))
    check(re.search(r"^\d{4}-\d\d-\d\d \d\d:\d\d:\d\d\.\d{3} [+-]\d\d:\d\d warning gantryd: EMERGENCY STOP", err, re.M) is not None,
          "then the lines go to standard error with date, level and program (%s)" % err[-300:])
    print("%d failure(s)" % len(failures))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
