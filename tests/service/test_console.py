#!/usr/bin/python3
"""The web console in a real browser (Debian's chromium through chromium-driver and python3-selenium),
against a running service on loopback: each page loads, the live page follows a scan to its end with
its samples as they come and a QC job's running verdict, history filters, a scan's page shows its
report, labelled figures and files, the e-stop button stops a running scan, and a service with a token
asks for it. The browser and the daemons stop by themselves (timeouts on every wait, killed at the end).

usage: test_console.py BIN_DIR SOURCE_DIR MODEL MATERIALS_DIR
"""
import os
import shutil
import sys
import time
import urllib.request

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import test_service as rig  # noqa: E402  (the daemon rig: Daemon, call, check; the same argv)

from selenium import webdriver  # noqa: E402
from selenium.common.exceptions import StaleElementReferenceException, TimeoutException  # noqa: E402
from selenium.webdriver.chrome.service import Service as DriverService  # noqa: E402
from selenium.webdriver.common.by import By  # noqa: E402
from selenium.webdriver.support.ui import Select, WebDriverWait  # noqa: E402

check, Daemon, call, TMP, SCALE = rig.check, rig.Daemon, rig.call, rig.TMP, rig.SCALE


def browser():
    o = webdriver.ChromeOptions()
    for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--no-first-run",
              "--disable-extensions", "--user-data-dir=" + os.path.join(TMP, "chromium-profile")):
        o.add_argument(a)
    o.binary_location = shutil.which("chromium") or "/usr/bin/chromium"
    o.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    d = webdriver.Chrome(service=DriverService(shutil.which("chromedriver") or "/usr/bin/chromedriver"), options=o)
    d.set_page_load_timeout(30 * SCALE)
    d.set_script_timeout(30 * SCALE)
    return d


def wait(drv, pred, what, timeout=60):
    try:
        # The pages redraw as events come: an element found a moment ago may be gone; look again.
        return WebDriverWait(drv, timeout * SCALE, poll_frequency=0.1,
                             ignored_exceptions=(StaleElementReferenceException,)).until(lambda d: pred(d))
    except TimeoutException:
        check(False, what + " (timed out; page text: %s)" % drv.find_element(By.TAG_NAME, "body").text[:400].replace("\n", " | "))
        return None


def text(drv, element_id):
    """The element's text, read in one step (the page may redraw it between two)."""
    return drv.execute_script("const e = document.getElementById(arguments[0]); return e ? e.textContent : ''", element_id)


def verdict_shown(drv):
    return drv.execute_script("const e = document.querySelector('#live-qc [data-verdict]'); return e ? e.dataset.verdict : null")


def console_errors(drv):
    """Errors the page's scripts raised (not failed requests the page handles, such as a 401)."""
    return [e["message"] for e in drv.get_log("browser")
            if e["level"] == "SEVERE" and "Failed to load resource" not in e["message"]]


def test_pages_and_a_scan(drv):
    d = Daemon(os.path.join(TMP, "data-console-a"))
    try:
        # The files themselves: the page, its script and style, with a policy that keeps them to this origin.
        with urllib.request.urlopen(d.url + "/", timeout=10) as r:
            body = r.read().decode()
            check(r.status == 200 and r.headers["Content-Type"].startswith("text/html") and "EMERGENCY STOP" in body,
                  "GET / serves the console page")
            check("default-src 'self'" in (r.headers["Content-Security-Policy"] or ""), "the page carries a content security policy")
        code, _ = call(d, "GET", "/console/nothing.js")
        check(code == 404, "an unknown console file is 404 (%d)" % code)
        code, _ = call(d, "POST", "/", body={})
        check(code == 405, "POST / is 405 (%d)" % code)

        drv.get(d.url + "/")
        wait(drv, lambda x: x.find_element(By.ID, "state").get_attribute("data-state") == "idle", "the header shows the state: idle")
        check("sim" in text(drv, "gantry-name"), "the header names the gantry (%s)" % text(drv, "gantry-name"))
        wait(drv, lambda x: len(x.find_elements(By.CSS_SELECTOR, "#gantry-body tr[data-axis]")) == 5, "the gantry panel lists the five axes")
        check("No scan runs" in text(drv, "scan-body"), "the live page says no scan runs")

        # A scan followed live: stage, sample k of n, its samples as they come, to its end.
        sid = rig.submit(d, samples=8, name="console scan", operator="kim")
        wait(drv, lambda x: text(x, "live-scan-id") == sid, "the live page picks up the running scan")
        wait(drv, lambda x: "sample " in text(x, "live-samples") and text(x, "live-stage") in ("measuring", "calibrating", "preparing"),
             "the live page shows the stage and sample k of n")
        wait(drv, lambda x: len(x.find_elements(By.CSS_SELECTOR, "#samples-table tr.sample-row")) >= 1, "samples appear as they are measured")
        # A row on the page stays the same element while later samples come (appended, not redrawn).
        drv.execute_script("arguments[0].dataset.kept = 'yes'", drv.find_element(By.CSS_SELECTOR, "#samples-table tr.sample-row"))
        wait(drv, lambda x: text(x, "live-stage") == "complete", "the live page follows the scan to complete", timeout=180)
        rows = drv.find_elements(By.CSS_SELECTOR, "#samples-table tr.sample-row")
        check(len(rows) >= 8, "the live page lists every sample measured (%d of 8)" % len(rows))
        check(rows[0].get_attribute("data-kept") == "yes", "the first sample's row was kept while the others were appended")
        check(len(drv.find_elements(By.CSS_SELECTOR, "#samples-chart circle")) >= 8 * 3, "the samples' chart has R, G, B points")
        check(text(drv, "live-samples") == "sample 8 of 8", "the live page ends at sample 8 of 8 (%s)" % text(drv, "live-samples"))

        # History, filtered, and the scan's own page.
        drv.get(d.url + "/#/history")
        wait(drv, lambda x: len(x.find_elements(By.CSS_SELECTOR, "tr.history-row")) >= 1, "history lists the scan")
        form = drv.find_element(By.ID, "history-filters")
        form.find_element(By.NAME, "name").send_keys("no such name")
        form.find_element(By.CSS_SELECTOR, "button[type=submit]").click()
        wait(drv, lambda x: "No scan matches" in text(x, "history-body"), "a filter that matches nothing says so")
        drv.get(d.url + "/#/history?name=console%20scan")
        wait(drv, lambda x: len(x.find_elements(By.CSS_SELECTOR, "tr.history-row[data-scan='%s']" % sid)) == 1, "the name filter finds the scan")
        Select(drv.find_element(By.NAME, "status")).select_by_value("failed")
        drv.find_element(By.CSS_SELECTOR, "#history-filters button[type=submit]").click()
        wait(drv, lambda x: "No scan matches" in text(x, "history-body"), "the status filter leaves a complete scan out of failed ones")
        drv.get(d.url + "/#/history")
        wait(drv, lambda x: x.find_elements(By.CSS_SELECTOR, "tr.history-row[data-scan='%s'] a" % sid), "history links the scan")
        drv.find_element(By.CSS_SELECTOR, "tr.history-row[data-scan='%s'] a" % sid).click()
        wait(drv, lambda x: text(x, "scan-state") == "complete", "the scan's page shows its state")
        check("kim" in text(drv, "scan-facts") and "console scan" in text(drv, "scan-facts"), "the scan's page names the scan and its operator")
        check(text(drv, "scan-rmse").split(" ")[0].replace(".", "").isdigit(), "the scan's page shows the mapped RMSE (%s)" % text(drv, "scan-rmse"))
        wait(drv, lambda x: all(x.execute_script("return arguments[0].complete && arguments[0].naturalWidth > 0", i)
                                for i in x.find_elements(By.CSS_SELECTOR, "#scan-figures img")) and
             len(x.find_elements(By.CSS_SELECTOR, "#scan-figures img")) >= 3, "the scan's figures load")
        captions = [c.text for c in drv.find_elements(By.CSS_SELECTOR, "#scan-figures figcaption")]
        check("truth" in captions and "reconstruction" in captions, "the renderings are labelled truth and reconstruction (%s)" % captions)
        files = [a.get_attribute("data-file") for a in drv.find_elements(By.CSS_SELECTOR, "#scan-files a")]
        check("report.json" in files and "reconstruction.binary" in files, "the scan's page lists its files (%s)" % files[:6])
        drv.get(d.url + "/#/scan/no-such-scan")
        wait(drv, lambda x: "unknown" in text(x, "scan-error") or "no such" in text(x, "scan-error").lower(), "an unknown scan's page says so")

        # A QC job: the live page shows its running verdict.
        qc = rig.submit(d, samples=8, name="console qc", qc={"reference": "analytic:1001", "early_stop": False, "min_samples": 3})
        drv.get(d.url + "/")
        wait(drv, lambda x: text(x, "live-scan-id") == qc, "the live page follows the QC job")
        wait(drv, verdict_shown, "the live page shows the running QC verdict", timeout=180)
        wait(drv, lambda x: text(x, "live-stage") == "complete", "the QC job runs to its end", timeout=180)
        verdict = verdict_shown(drv)
        _, rec = call(d, "GET", "/api/v1/scans/" + qc)
        check(verdict == rec.get("qc_verdict"), "the live verdict is the job's verdict (%s, %s)" % (verdict, rec.get("qc_verdict")))
        drv.get(d.url + "/#/scan/" + qc)
        wait(drv, lambda x: len(x.find_elements(By.CSS_SELECTOR, "#qc-section tr.qc-row")) >= 1, "the QC job's page has its criteria table")
        check(not console_errors(drv), "no script errors in the page (%s)" % console_errors(drv)[:3])
    finally:
        d.stop()


def test_estop_button(drv):
    d = Daemon(os.path.join(TMP, "data-console-b"))
    try:
        drv.get(d.url + "/")
        wait(drv, lambda x: x.find_element(By.ID, "state").get_attribute("data-state") == "idle", "the second service's page loads")
        sid = rig.submit(d, samples=30, name="to stop")
        wait(drv, lambda x: text(x, "live-scan-id") == sid and text(x, "live-stage") == "measuring", "the scan measures")
        t0 = time.time()
        drv.find_element(By.ID, "estop").click()
        rig.wait_for(lambda: rig.status(d).get("estop") is True, timeout=10)
        dt = time.time() - t0
        check(rig.status(d).get("estop") is True, "the e-stop button latches the service's e-stop (%.2f s after the click)" % dt)
        rig.wait_for(lambda: rig.scan_state(d, sid) == "stopped")
        check(rig.scan_state(d, sid) == "stopped", "the running scan ends as stopped")
        wait(drv, lambda x: x.find_element(By.ID, "estop-banner").is_displayed(), "the page shows the latched e-stop")
        check(all(not a.get("moving") for a in rig.status(d)["gantry"]["axes"]), "no axis moves after the e-stop")
        drv.find_element(By.ID, "reset").click()
        wait(drv, lambda x: x.find_element(By.ID, "state").get_attribute("data-state") == "idle" and
             not x.find_element(By.ID, "estop-banner").is_displayed(), "reset from the page clears the e-stop")
        check(not console_errors(drv), "no script errors (%s)" % console_errors(drv)[:3])
    finally:
        d.stop()


def test_token(drv):
    token = os.path.join(TMP, "console-token")
    with open(token, "w") as f:
        f.write("console-secret-0123456789abcdef\n")
    os.chmod(token, 0o600)
    d = Daemon(os.path.join(TMP, "data-console-c"), extra=["--token-file", token])
    try:
        drv.get(d.url + "/")
        wait(drv, lambda x: x.find_element(By.ID, "token-form").is_displayed(), "a service with a token: the page asks for it")
        check(text(drv, "state") == "token needed", "the header says a token is needed (%s)" % text(drv, "state"))
        drv.find_element(By.ID, "token").send_keys("wrong")
        drv.find_element(By.ID, "token-submit").click()
        wait(drv, lambda x: x.find_element(By.ID, "token-form").is_displayed(), "a wrong token: it asks again")
        field = drv.find_element(By.ID, "token")
        field.clear()
        field.send_keys("console-secret-0123456789abcdef")
        drv.find_element(By.ID, "token-submit").click()
        wait(drv, lambda x: x.find_element(By.ID, "state").get_attribute("data-state") == "idle", "with the token the page shows the state")
        drv.find_element(By.ID, "estop").click()
        rig.wait_for(lambda: call(d, "GET", "/api/v1/status", token="console-secret-0123456789abcdef")[1].get("estop") is True, timeout=10)
        check(call(d, "GET", "/api/v1/status", token="console-secret-0123456789abcdef")[1].get("estop") is True,
              "the e-stop button works with the token")
    finally:
        d.stop()


def main():
    drv = browser()
    try:
        tests = [test_pages_and_a_scan, test_estop_button, test_token]
        only = os.environ.get("GANTRY_SERVICE_TESTS")
        for t in tests:
            if only and t.__name__ not in only.split(","):
                continue
            print("==", t.__name__, flush=True)
            t(drv)
    finally:
        drv.quit()
    if not os.environ.get("GANTRY_KEEP_TEST_FILES"):
        shutil.rmtree(TMP, ignore_errors=True)
    if rig.failures:
        print("%d FAILED" % len(rig.failures))
        sys.exit(1)
    print("all passed")


if __name__ == "__main__":
    main()
