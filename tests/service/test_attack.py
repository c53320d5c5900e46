#!/usr/bin/python3
"""gantryd attacked as a stranger would, over raw sockets on 127.0.0.1: bytes that are not UTF-8, slow and
idle connections and many streams against the e-stop, two daemons on one gantry or port, chunked and
pipelined requests, token and date edge cases, a full disk during a scan.

usage: test_attack.py BIN_DIR SOURCE_DIR MODEL MATERIALS_DIR

This client writes its own HTTP/1.1 bytes (RFC 9112) and reads the answers itself: it shares no code
with the server. Every socket it opens is closed when its test ends; every daemon is killed.
"""
import json
import os
import re
import signal
import socket
import statistics
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import test_service as rig  # noqa: E402  (the daemon rig: Daemon, call, check; the same argv)

check, Daemon, call, TMP, SCALE = rig.check, rig.Daemon, rig.call, rig.TMP, rig.SCALE


def port_of(d):
    return int(d.url.rsplit(":", 1)[1])


def raw(d, data, timeout=5.0, read_all=True):
    """Sends bytes on a new connection; returns what came back until the server closed or `timeout`."""
    s = socket.create_connection(("127.0.0.1", port_of(d)), timeout=timeout)
    try:
        s.sendall(data)
        out = b""
        deadline = time.time() + timeout * SCALE
        while time.time() < deadline:
            try:
                chunk = s.recv(65536)
            except socket.timeout:
                break
            if not chunk:
                break
            out += chunk
            if not read_all and b"\r\n\r\n" in out:
                break
        return out
    finally:
        s.close()


def status_code(answer):
    m = re.match(rb"HTTP/1\.[01] (\d{3}) ", answer)
    return int(m.group(1)) if m else None


def request(method, path, body=b"", headers=()):
    h = "%s %s HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n" % (method, path)
    for k, v in headers:
        h += "%s: %s\r\n" % (k, v)
    if body:
        h += "Content-Length: %d\r\n" % len(body)
    return h.encode("latin-1") + b"\r\n" + body


def timed_estop(d):
    t = time.time()
    a = raw(d, request("POST", "/api/v1/estop"), timeout=10, read_all=False)
    return status_code(a), (time.time() - t) * 1000


def test_bytes_never_end_the_service():
    d = Daemon(os.path.join(TMP, "bytes"))
    try:
        cut = "/api/v1/" + "a" * 119 + "%E2%82"  # a multi-byte character cut at byte 128
        corpus = [
            ("GET", "/api/v1/%ff", 404), ("GET", "/api/v1/%c3%28", 404), ("GET", cut, 404), ("GET", "/%00", 404),
            ("GET", "/api/v1/scans/%ff%fe", 404), ("GET", "/api/v1/scans/%ff/files", 404), ("POST", "/api/v1/scans/%ff/cancel", 404),
            ("GET", "/api/v1/scans/x/files/%ff", 404), ("GET", "/api/v1/history?name=%ff", 200), ("GET", "/api/v1/history?status=%ff", 400),
            ("GET", "/api/v1/history?%ff=1", 400), ("GET", "/api/v1/history?since=%ff", 400), ("GET", "/api/v1/events?scan=%ff", 404),
            ("GET", "/api/v1/events?after=%ff", 400), ("GET", "/api/v1/events?after=-1", 400), ("GET", "/api/v1/events?x=1", 400),
            ("GET", "/api/v1/history?since=2026-13-45", 400), ("GET", "/api/v1/history?since=2023-02-29", 400),
            ("GET", "/api/v1/history?until=2026-12-22T24:00:00Z", 400), ("GET", "/api/v1/history?since=2024-02-29", 200),
            ("DELETE", "/api/v1/status", 405), ("POST", "/api/v1/status", 405), ("GET", "/api/v1/estop", 405),
        ]
        for method, path, want in corpus:
            a = raw(d, request(method, path))
            check(status_code(a) == want, "%s %s -> %s (want %d)" % (method, path[:40], status_code(a), want))
        bodies = [b'{"name": "\xff"}', b'{"name": "a\xc3"}', b'{"name": "x", "\xff": 1}', b'{"name": "\\ud800"}', b"\xef\xbb\xbf{}",
                  b'{"name": "x"}\x00garbage', b"[" * 5000, b'{"name": "' + "\u00e9".encode() * 129 + b'"}', b"\x00" * 100]
        for b in bodies:
            a = raw(d, request("POST", "/api/v1/scans", b, [("Content-Type", "application/json")]))
            check(status_code(a) == 400, "POST /scans %r... -> %s (want 400)" % (b[:24], status_code(a)))
        a = raw(d, request("POST", "/api/v1/scans", b'{"name": "' + "\u00e9".encode() * 128 + b'", "samples": 0}'))
        check(b'"field":"samples"' in a, "a name of 128 two-byte characters is within the limit (characters, not bytes)")
        garbage = [b"\xff\xfe\r\n\r\n", b"GET\r\n\r\n", b"GET / HTTP/9.9\r\n\r\n", b"GET /api/v1/status HTTP/1.1\r\nHost: x\r\nBad Header\r\n\r\n",
                   b"GET /api/v1/status HTTP/1.1\r\nHost: x\r\nX: " + b"a" * 70000 + b"\r\n\r\n", b"G" * 100000,
                   b"POST /api/v1/pause HTTP/1.1\r\nHost: x\r\nContent-Length: -5\r\n\r\n",
                   b"POST /api/v1/pause HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n\r\nzz\r\n",
                   b"GET /api/v1/status HTTP/1.1\r\nHost: x\r\nX: a\x00b\r\n\r\n"]
        for g in garbage:
            a = raw(d, g, timeout=3)
            check(status_code(a) != 500 and d.p.poll() is None, "garbage %r... -> %s, service alive" % (g[:20], status_code(a)))
        code, st = call(d, "GET", "/api/v1/status")
        check(code == 200 and d.p.poll() is None, "the service still answers after %d hostile requests" % (len(corpus) + len(bodies) + len(garbage)))
        check("internal error" not in d.logs() and "500" not in d.logs(), "no internal error was logged")
    finally:
        d.stop()


def test_estop_cannot_be_starved():
    d = Daemon(os.path.join(TMP, "starve"), config=rig.fast_config(1.0))
    socks = []
    try:
        port = port_of(d)
        streams_ok = streams_refused = 0
        for _ in range(64):  # more than the 16 streams one client may hold (32 in all)
            s = socket.create_connection(("127.0.0.1", port), timeout=10)
            s.sendall(b"GET /api/v1/events HTTP/1.1\r\nHost: x\r\n\r\n")
            head = s.recv(4096)
            code = status_code(head)
            if code == 503 and streams_refused == 0:
                check(b"too many open event streams (at most 32 in all, 16 per client)" in head, "a refused stream says why (%r)" % head[-120:])
            streams_ok += code == 200
            streams_refused += code == 503
            socks.append(s)
        check(streams_ok == 16 and streams_refused == 48, "64 streams from one client: 16 open, 48 refused with 503 (%d, %d)" % (streams_ok, streams_refused))
        for _ in range(200):  # idle connections that never send a byte
            socks.append(socket.create_connection(("127.0.0.1", port), timeout=10))
        slow = []
        for _ in range(20):  # slow headers
            s = socket.create_connection(("127.0.0.1", port), timeout=10)
            s.sendall(b"GET /api/v1/status HTTP/1.1\r\n")
            slow.append(s)
        socks += slow
        lat = []
        for i in range(20):
            for s in slow:
                try:
                    s.sendall(b"X")
                except OSError:
                    pass
            code, ms = timed_estop(d)
            check(code == 200, "e-stop %d under load answered 200 (%s)" % (i, code))
            lat.append(ms)
            code, st = call(d, "GET", "/api/v1/status", timeout=5)
            if i == 0:
                check(code == 200 and st["estop"], "status answers under load and shows the e-stop")
            time.sleep(0.25)
        lat.sort()
        print("e-stop latency under 64 streams, 200 idle and 20 slow connections: median %.1f ms, max %.1f ms" % (statistics.median(lat), lat[-1]))
        check(statistics.median(lat) < 100 * SCALE and lat[-1] < 1000 * SCALE, "the e-stop gets through within 100 ms (median %.1f ms, max %.1f ms)" % (statistics.median(lat), lat[-1]))
        # The slow ones are cut after the header timeout (5 s) even though they keep sending.
        closed = 0
        for s in slow:
            s.settimeout(0.2)
            try:
                closed += s.recv(10) == b""
            except socket.timeout:
                pass
            except OSError:
                closed += 1
        check(closed == len(slow), "connections sending a header at 4 bytes/s are closed after the header timeout (%d of %d)" % (closed, len(slow)))
    finally:
        for s in socks:
            s.close()
        d.stop()


def test_two_daemons():
    locks = os.path.join(TMP, "locks-shared")
    a = Daemon(os.path.join(TMP, "two-a"), extra=["--lock-dir", locks])
    try:
        # The same gantry (lock folder), another data folder and port.
        b = Daemon(os.path.join(TMP, "two-b"), extra=["--lock-dir", locks], expect_start=False)
        b.p.wait(60 * SCALE)
        check(b.p.returncode == 2 and ('gantry "sim-two-arm" is in use by another gantryd (pid %d' % a.p.pid) in b.logs(),
              "a second daemon on the same gantry exits 2 naming the first (%s): %s" % (b.p.returncode, b.logs()[-300:]))
        # The same port, another gantry lock.
        c = Daemon(os.path.join(TMP, "two-c"), extra=["--listen", "127.0.0.1:%d" % port_of(a), "--lock-dir", locks + "-c"], expect_start=False)
        c.p.wait(60 * SCALE)
        check(c.p.returncode == 2 and ("in use by pid %d" % a.p.pid) in c.logs(),
              "a second daemon on the same port exits 2 naming the first (%s): %s" % (c.p.returncode, c.logs()[-300:]))
        out = subprocess.run(["ss", "-Hltn", "sport = :%d" % port_of(a)], capture_output=True, text=True).stdout
        check(len(out.strip().splitlines()) == 1, "one listener on the port (%r)" % out)
        codes = [call(a, "GET", "/api/v1/status")[0] for _ in range(40)]
        check(codes == [200] * 40, "the first daemon answers every request")
    finally:
        a.stop()


def test_bodies_and_pipelining():
    d = Daemon(os.path.join(TMP, "bodies"))
    try:
        port = port_of(d)
        body = b'{"name": "' + b"a" * 70000 + b'"}'
        chunked = b"POST /api/v1/scans HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\nConnection: close\r\n\r\n"
        for i in range(0, len(body), 8192):
            part = body[i:i + 8192]
            chunked += b"%x\r\n%s\r\n" % (len(part), part)
        chunked += b"0\r\n\r\n"
        check(status_code(raw(d, chunked)) == 413, "a 70 KB chunked POST /scans gets 413")
        rss0 = int(open("/proc/%d/status" % d.p.pid).read().split("VmRSS:")[1].split()[0])
        s = socket.create_connection(("127.0.0.1", port), timeout=30)
        s.sendall(b"POST /api/v1/pause HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n\r\n")
        block = b"10000\r\n" + b"a" * 0x10000 + b"\r\n"
        for _ in range(1024):  # 64 MiB
            s.sendall(block)
        s.sendall(b"0\r\n\r\n")
        a = s.recv(4096)
        s.close()
        rss1 = int(open("/proc/%d/status" % d.p.pid).read().split("VmRSS:")[1].split()[0])
        check(status_code(a) == 413 and rss1 - rss0 < 16 * 1024, "a 64 MiB chunked POST /pause gets 413 and is not kept (RSS +%d KiB)" % (rss1 - rss0))
        three = b"".join(b"GET %s HTTP/1.1\r\nHost: x\r\n\r\n" % p for p in (b"/api/v1/status", b"/api/v1/history", b"/api/v1/nothing"))
        t = time.time()
        s = socket.create_connection(("127.0.0.1", port), timeout=10)
        s.sendall(three + b"GET /api/v1/status HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n")
        out = b""
        while True:
            chunk = s.recv(65536)
            if not chunk:
                break
            out += chunk
        s.close()
        codes = [int(c) for c in re.findall(rb"HTTP/1\.1 (\d{3}) ", out)]
        check(codes == [200, 200, 404, 200] and time.time() - t < 2 * SCALE, "four pipelined requests answered in order (%s) at once" % codes)
    finally:
        d.stop()


def test_token_is_exact():
    token = rig.token_file("attack-token", 0o600)
    d = Daemon(os.path.join(TMP, "tok"), extra=["--token-file", token])
    try:
        t = rig.TOKEN
        cases = [([("Authorization", "Bearer " + t)], 200), ([], 401), ([("Authorization", "Bearer " + t + "x")], 401),
                 ([("Authorization", "bearer " + t)], 401), ([("Authorization", "Bearer  " + t)], 401),
                 ([("Authorization", "Bearer " + t), ("Authorization", "Bearer " + t)], 401),
                 ([("Authorization", "Bearer wrong"), ("Authorization", "Bearer " + t)], 401)]
        for headers, want in cases:
            a = raw(d, request("GET", "/api/v1/status", headers=headers))
            check(status_code(a) == want, "token %r -> %s (want %d)" % ([v[-6:] for _, v in headers], status_code(a), want))
        # libmicrohttpd ends a header value at a NUL byte: a NUL can only cut the value, and a cut token
        # is a wrong token (the comparison is of the whole value, length included).
        nul = b"GET /api/v1/status HTTP/1.1\r\nHost: x\r\nConnection: close\r\nAuthorization: Bearer " + t[:10].encode() + b"\x00" + t[10:].encode() + b"\r\n\r\n"
        a = raw(d, nul)
        check(status_code(a) == 401, "a token cut by a NUL byte is refused (%r)" % a[:40])
        # ... and the whole token followed by a NUL and anything is not the token either: libmicrohttpd
        # counts the bytes it did not hand over in the head's size (RFC 9110 5.5: a NUL is never valid).
        auth = b"Authorization: Bearer " + t.encode()
        head = lambda line, *hs: line + b"\r\n" + b"".join(h + b"\r\n" for h in hs) + b"\r\n"
        get = b"GET /api/v1/status HTTP/1.1"
        for what, bad in (("the token, a NUL and more", head(get, b"Host: x", b"Connection: close", auth + b"\x00x")),
                          ("the token and a NUL", head(get, b"Host: x", b"Connection: close", auth + b"\x00")),
                          ("a NUL in another header", head(get, b"Host: x", b"User-Agent: a\x00b", b"Connection: close", auth))):
            a = raw(d, bad)
            check(status_code(a) == 401 and b"cannot read" in a, "%s: refused, named (%r)" % (what, a[-120:]))
        a = raw(d, head(get, b"Host: x", b"Connection: close", auth + b"  "))
        check(status_code(a) == 401, "spaces after the token: refused (%r)" % a[-60:])
        # Canonical heads, however written, pass: a query, percent-encoding, bare LF, no space after ':'.
        for what, good in (("a query and percent-encoding", head(b"GET /api/v1/%73tatus?x=%41 HTTP/1.1", b"Host: x", b"Connection: close", auth)),
                           ("bare LF", get + b"\nHost: x\nConnection: close\n" + auth + b"\n\n"),
                           ("no space after ':'", head(get, b"Host:x", b"Connection: close", auth)),
                           ("a header without a value", head(get, b"Host: x", b"X-Empty:", b"Connection: close", auth))):
            a = raw(d, good)
            check(status_code(a) == 200, "%s: the token is read (%r)" % (what, a[:60]))
        os.chmod(token, 0o644)
        env = dict(os.environ, GANTRY_URL=d.url, GANTRY_TOKEN_FILE=token)
        r = subprocess.run([rig.GANTRYCTL, "status"], env=env, capture_output=True, text=True, timeout=60)
        check(r.returncode == 2 and "chmod 600" in r.stderr, "gantryctl refuses a token file others can read (%d: %s)" % (r.returncode, r.stderr.strip()[:160]))
    finally:
        d.stop()


def journal_indices(data, sid):
    """The (index, attempt) of every whole journal line."""
    p = os.path.join(data, "scans", sid, "journal.jsonl")
    if not os.path.exists(p):
        return []
    out = []
    for line in open(p).read().split("\n")[:-1]:
        j = json.loads(line)
        out.append((j["index"], j.get("attempt", 1)))
    return out


def test_kill_at_every_stage():
    data = os.path.join(TMP, "kills")
    cfg = rig.fast_config(lamp_drift=0)  # a lamp without drift: a resumed scan measures as the uninterrupted one
    # A plan cache of its own: planning is the first stage to kill in, so no other test's plan may be there.
    own = ["--plan-cache", os.path.join(TMP, "kills-plans")]
    d = Daemon(data, config=cfg, extra=own)
    try:
        hit, rmse = [], {}
        # Planning first: a fresh cache has no plan (later scans of the same request reuse it).
        for stage in ("planning", "queued", "preparing", "measuring", "parking", "reconstructing", "writing", "complete"):
            sid = rig.submit(d, material="blue-acrylic", name="kill-" + stage)
            # Until the stage shows or the scan is complete (a short stage can pass between two looks:
            # then it is not counted as hit, and the kill lands later).
            def reached():
                if call(d, "GET", "/api/v1/status")[1].get("stage") == stage:
                    return "hit"
                return "complete" if rig.scan_state(d, sid) == "complete" else None
            got = "hit" if stage == "queued" else rig.wait_for(reached, timeout=120, every=0.002)
            seen = got == "hit" or (stage == "complete" and got == "complete")
            d.p.kill()
            d.p.wait(10 * SCALE)
            if seen:
                hit.append(stage)
            before = journal_indices(data, sid)
            d = Daemon(data, config=cfg, extra=own)
            st = rig.scan_state(d, sid)
            files = call(d, "GET", "/api/v1/scans/%s/files" % sid)[1].get("files", [])
            check(not any(f.startswith(".") or ".tmp." in f for f in files), "killed at %s: no temporary file listed (%s)" % (stage, files))
            left = [f for f in os.listdir(os.path.join(data, "scans", sid)) if f.startswith(".")]
            check(not left, "killed at %s: the restart removed the leftovers (%s)" % (stage, left))
            rec = call(d, "GET", "/api/v1/scans/" + sid)[1]
            check(rec.get("samples_done") == len({i for i, _ in before}),
                  "killed at %s: history counts %s samples, the journal holds %d" % (stage, rec.get("samples_done"), len({i for i, _ in before})))
            if st != "complete":
                check(st == "interrupted", "killed at %s: the scan is interrupted (%s)" % (stage, st))
                rc, out, err = rig.ctl(d, "resume", sid, "--wait")
                check(rc == 0, "killed at %s: resume completes it (%d: %s)" % (stage, rc, (out + err)[-300:]))
            after = journal_indices(data, sid)
            firsts = [i for i, a in after if a == 1]
            check(after[:len(before)] == before and len(firsts) == len(set(firsts)) == 10,
                  "killed at %s: no journaled sample lost (%d kept) or measured twice (%d first measurements of 10)" % (stage, len(before), len(firsts)))
            rep = json.load(open(os.path.join(data, "scans", sid, "report.json")))
            rec = call(d, "GET", "/api/v1/scans/" + sid)[1]
            check(rep["status"] == rec["state"] == "complete" and rec["samples_done"] == 10, "killed at %s: report and history agree (%s, %s)" % (stage, rep["status"], rec["state"]))
            rmse[stage] = rep["truth"]["mapped_rmse"]
        ref = rig.submit(d, material="blue-acrylic", name="uninterrupted")
        rig.wait_for(lambda: rig.scan_state(d, ref) == "complete")
        want = call(d, "GET", "/api/v1/scans/" + ref)[1]["mapped_rmse"]
        for stage, got in rmse.items():
            check(got == want, "killed at %s: RMSE %.17g equal to the bit to the uninterrupted %.17g" % (stage, got, want))
        print("stages killed in: %s" % hit)
        check({"planning", "measuring", "writing"} <= set(hit), "the kills hit planning, measuring and writing at least (%s)" % hit)
    finally:
        d.stop()


def test_full_disk():
    data = os.path.join(TMP, "full")
    os.makedirs(data, exist_ok=True)
    if subprocess.run(["mount", "-t", "tmpfs", "-o", "size=64m", "tmpfs", data], capture_output=True).returncode != 0:
        print("skip: cannot mount a tmpfs here (not root)")
        return
    d = None
    try:
        d = Daemon(data)
        sid = rig.submit(d, material="blue-acrylic", samples=12)
        rig.wait_for(lambda: rig.journal_lines(d, sid) >= 2, every=0.01)
        with open(os.path.join(data, "filler"), "wb") as f:
            try:
                while True:
                    f.write(b"\0" * 65536)
                    f.flush()
            except OSError:
                pass
        rig.wait_for(lambda: rig.scan_state(d, sid) not in ("running", "queued"), timeout=120)
        code, st = call(d, "GET", "/api/v1/status")
        check(d.p.poll() is None and code == 200, "the service lives on a full disk")
        rec = call(d, "GET", "/api/v1/scans/" + sid)[1]
        check(rec.get("state") == "failed" and "No space left" in (rec.get("error") or ""), "the scan fails naming the disk (%s: %s)" % (rec.get("state"), rec.get("error")))
        check("history_error" in st or "history" in d.logs(), "the failed history write is reported, not fatal")
        code, r = call(d, "POST", "/api/v1/scans", {"name": "more", "samples": 5})
        check(code == 507, "a scan submitted on a full disk is refused with 507 (%d: %s)" % (code, r))
        kept = rig.journal_lines(d, sid)
        d.stop()
        os.remove(os.path.join(data, "filler"))
        d = Daemon(data)
        check(rig.journal_lines(d, sid) == kept and kept >= 2, "after the restart the journal holds the %d samples measured" % kept)
        rc, out, err = rig.ctl(d, "resume", sid, "--wait")
        check(rc == 0 and rig.scan_state(d, sid) == "complete", "and the scan resumes to the end (%d: %s)" % (rc, (out + err)[-200:]))
    finally:
        if d:
            d.stop()
        subprocess.run(["umount", data], capture_output=True)


def test_stop_while_planning():
    data = os.path.join(TMP, "planning")
    d = Daemon(data)
    try:
        for how in ("abort", "estop", "SIGTERM"):
            sid = rig.submit(d, samples=20, restarts=500, seed=int(time.time() * 1000) % 100000 + 7, name="plan-" + how)
            rig.wait_for(lambda: call(d, "GET", "/api/v1/status")[1].get("stage") == "planning", every=0.01)
            time.sleep(0.5)
            t = time.time()
            if how == "SIGTERM":
                d.p.send_signal(signal.SIGTERM)
                rc = d.p.wait(30 * SCALE)
                took = time.time() - t
                check(rc == 0 and took < 2 * SCALE, "SIGTERM while planning 500 restarts: exit %s in %.2f s" % (rc, took))
                d = Daemon(data)
                check(rig.scan_state(d, sid) == "interrupted", "and the scan is interrupted, resumable")
                continue
            code, _ = call(d, "POST", "/api/v1/" + how)
            ended = rig.wait_for(lambda: rig.scan_state(d, sid) not in ("running", "queued"), timeout=30, every=0.01)
            took = time.time() - t
            want = {"abort": "aborted", "estop": "stopped"}[how]
            check(code == 200 and ended and rig.scan_state(d, sid) == want and took < 1 * SCALE,
                  "%s while planning 500 restarts: the scan is %s after %.2f s" % (how, rig.scan_state(d, sid), took))
            if how == "estop":
                call(d, "POST", "/api/v1/reset")
    finally:
        d.stop()


def test_resume_reads_the_request_strictly():
    d = Daemon(os.path.join(TMP, "edited"))
    try:
        sid = rig.submit(d, samples=10)
        rig.wait_for(lambda: rig.journal_lines(d, sid) >= 1, every=0.01)
        call(d, "POST", "/api/v1/abort")
        rig.wait_for(lambda: rig.scan_state(d, sid) == "aborted")
        path = os.path.join(d.data, "scans", sid, "request.json")
        original = json.load(open(path))
        for field, value in (("directions", "/etc/passwd"), ("sim_seed", 777), ("samples", 0)):
            edited = dict(original, **{field: value})
            json.dump(edited, open(path, "w"))
            code, r = call(d, "POST", "/api/v1/scans/%s/resume" % sid)
            check(code == 409 and "request.json" in r.get("error", "") and field in r.get("error", ""),
                  "resume of a request.json with %s = %r is refused naming it (%d: %s)" % (field, value, code, r.get("error", "")[:120]))
        json.dump(original, open(path, "w"))
        code, r = call(d, "POST", "/api/v1/scans/%s/resume" % sid)
        check(code == 202, "the request as written resumes (%d)" % code)
        rig.wait_for(lambda: rig.scan_state(d, sid) == "complete")
    finally:
        d.stop()


if __name__ == "__main__":
    sys.exit(rig.run_tests((test_bytes_never_end_the_service, test_estop_cannot_be_starved, test_two_daemons, test_bodies_and_pipelining,
                            test_token_is_exact, test_stop_while_planning, test_resume_reads_the_request_strictly,
                            test_kill_at_every_stage, test_full_disk)))
