// gantryd console: the gantry's state and e-stop, the queue, the running scan live over the event
// stream, history with filters and each scan's page. Everything comes from the API (docs/api.md) with
// the same bearer token rules; nothing is stored but the token, for this tab only (sessionStorage).
"use strict";

const API = "/api/v1";
const console_ = {
  token: sessionStorage.getItem("gantry-token"),
  status: null,        // the last GET /status
  live: null,          // {scan, progress, samples: [journal lines], qc}
  lastSeq: null,       // the last event number read
  route: "",
  objectUrls: [],
};

// ---------- small helpers ----------

function el(tag, attrs, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) {
    if (v === null || v === undefined || v === false) continue;
    if (k === "class") e.className = v;
    else if (k.startsWith("on")) e.addEventListener(k.slice(2), v);
    else e.setAttribute(k, v === true ? "" : String(v));
  }
  for (const c of children.flat()) {
    if (c === null || c === undefined || c === false) continue;
    e.append(c instanceof Node ? c : document.createTextNode(String(c)));
  }
  return e;
}

function svg(tag, attrs, ...children) {
  const e = document.createElementNS("http://www.w3.org/2000/svg", tag);
  for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, String(v));
  for (const c of children.flat()) if (c !== null && c !== undefined) e.append(c instanceof Node ? c : document.createTextNode(String(c)));
  return e;
}

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

function fmt(v, digits = 3) {
  if (v === null || v === undefined || Number.isNaN(v)) return "–";
  if (typeof v !== "number") return String(v);
  return v.toFixed(digits);
}

// Seconds as h:mm:ss or m:ss.
function clock(s) {
  if (s === null || s === undefined || !Number.isFinite(s)) return "–";
  s = Math.max(0, Math.round(s));
  const h = Math.floor(s / 3600), m = Math.floor((s % 3600) / 60), r = s % 60;
  const two = (x) => String(x).padStart(2, "0");
  return h ? `${h}:${two(m)}:${two(r)}` : `${m}:${two(r)}`;
}

function verdictSpan(v) {
  return v ? el("span", { class: v, "data-verdict": v }, v) : el("span", { class: "muted" }, "–");
}

function showError(text) {
  const b = document.getElementById("error-banner");
  b.textContent = text || "";
  b.hidden = !text;
}

// ---------- the API ----------

function headers(extra) {
  const h = Object.assign({}, extra || {});
  if (console_.token) h.Authorization = "Bearer " + console_.token;
  return h;
}

class ApiError extends Error {
  constructor(status, message) {
    super(message);
    this.status = status;
  }
}

async function api(method, path, body) {
  const init = { method, headers: headers(body === undefined ? {} : { "Content-Type": "application/json" }) };
  if (body !== undefined) init.body = JSON.stringify(body);
  let r;
  try {
    r = await fetch(API + path, init);
  } catch (e) {
    throw new ApiError(0, "no answer from gantryd at " + location.host + " (is it running?)");
  }
  if (r.status === 401) needToken();
  const text = await r.text();
  let j = null;
  try {
    j = text ? JSON.parse(text) : null;
  } catch (e) {
    j = null;
  }
  if (!r.ok) throw new ApiError(r.status, (j && j.error) || `${method} ${path}: HTTP ${r.status}`);
  return j;
}

// A scan's file as an object URL (an <img> cannot send the bearer token itself).
async function fileUrl(scan, name) {
  const r = await fetch(`${API}/scans/${encodeURIComponent(scan)}/files/${name.split("/").map(encodeURIComponent).join("/")}`,
                        { headers: headers() });
  if (!r.ok) throw new ApiError(r.status, `${name}: HTTP ${r.status}`);
  const url = URL.createObjectURL(await r.blob());
  console_.objectUrls.push(url);
  return url;
}

function needToken() {
  const f = document.getElementById("token-form");
  if (!f.hidden) return;
  f.hidden = false;
  document.getElementById("token").focus();
}

document.getElementById("token-form").addEventListener("submit", (ev) => {
  ev.preventDefault();
  console_.token = document.getElementById("token").value.trim() || null;
  if (console_.token) sessionStorage.setItem("gantry-token", console_.token);
  else sessionStorage.removeItem("gantry-token");
  document.getElementById("token-form").hidden = true;
  refreshStatus();
  render();
});

// ---------- the e-stop: one request, no confirmation, never queued behind anything of ours ----------

document.getElementById("estop").addEventListener("click", async () => {
  try {
    const r = await fetch(API + "/estop", { method: "POST", headers: headers(), keepalive: true });
    const j = await r.json().catch(() => ({}));
    if (!r.ok) showError("EMERGENCY STOP refused: " + (j.error || "HTTP " + r.status));
    else showError("");
  } catch (e) {
    showError("EMERGENCY STOP: no answer from gantryd. Use the gantry's hardware e-stop.");
  }
  refreshStatus();
});

document.getElementById("reset").addEventListener("click", () => control("/reset"));

async function control(path) {
  try {
    await api("POST", path);
    showError("");
  } catch (e) {
    showError(e.message);
  }
  refreshStatus();
}

// ---------- status, polled every second ----------

async function refreshStatus() {
  try {
    const s = await api("GET", "/status");
    console_.status = s;
    renderHeader(s);
    if (console_.route === "live") renderLiveStatus(s);
  } catch (e) {
    const b = document.getElementById("state");
    b.textContent = e.status === 401 ? "token needed" : "offline";
    b.className = "badge offline";
    if (e.status !== 401) showError(e.message);
  }
}

function renderHeader(s) {
  const b = document.getElementById("state");
  b.textContent = s.state;
  b.className = "badge " + s.state;
  b.dataset.state = s.state;
  if (s.gantry && s.gantry.name) document.getElementById("gantry-name").textContent = "gantryd · " + s.gantry.name;
  const banner = document.getElementById("estop-banner");
  banner.hidden = !s.estop;
  document.getElementById("estop-text").textContent =
    "EMERGENCY STOP latched: every axis stopped" + (s.held ? "; " + s.held : "; nothing moves until it is reset") + ".";
  document.getElementById("footer").textContent =
    s.gantry ? `config ${s.gantry.config_hash || ""} · model ${s.gantry.model_checksum || ""}` + (s.gantry.simulated ? " · simulated gantry" : "") : "";
  if (s.history_error) showError("history: " + s.history_error);
}

// ---------- the event stream (fetch, so that the token can go with it) ----------

async function followEvents() {
  for (;;) {
    try {
      const q = console_.lastSeq !== null ? "?after=" + console_.lastSeq : "";
      const r = await fetch(API + "/events" + q, { headers: headers() });
      if (r.status === 401) needToken();
      if (r.ok && r.body) {
        const reader = r.body.getReader();
        const dec = new TextDecoder();
        let buf = "";
        for (;;) {
          const { value, done } = await reader.read();
          if (done) break;
          buf += dec.decode(value, { stream: true });
          let i;
          while ((i = buf.indexOf("\n\n")) >= 0) {
            onEventBlock(buf.slice(0, i));
            buf = buf.slice(i + 2);
          }
        }
      }
    } catch (e) {
      // The service went away or restarted: try again in a moment.
    }
    await sleep(1000);
  }
}

function onEventBlock(block) {
  let id = null, type = "message", data = "";
  for (const line of block.split("\n")) {
    if (line.startsWith(":")) continue;
    const c = line.indexOf(":");
    const k = c < 0 ? line : line.slice(0, c), v = c < 0 ? "" : line.slice(c + 1).replace(/^ /, "");
    if (k === "id") id = Number(v);
    else if (k === "event") type = v;
    else if (k === "data") data += v;
  }
  if (id !== null) console_.lastSeq = id;
  if (!data) return;
  let d;
  try {
    d = JSON.parse(data);
  } catch (e) {
    return;
  }
  if (type === "progress") onProgress(d);
  else if (type === "state" || type === "scan") refreshStatus();
}

function onProgress(p) {
  if (!console_.live || console_.live.scan !== p.scan) console_.live = { scan: p.scan, samples: [], progress: p, qc: null };
  const live = console_.live;
  live.progress = p;
  if (p.sample) live.samples.push(p.sample);
  if (p.qc) live.qc = p.qc;
  if (console_.route === "live") renderLiveScan();
}

// Samples measured before this page opened come from the scan's journal.
async function loadJournal(scan) {
  try {
    const r = await fetch(`${API}/scans/${encodeURIComponent(scan)}/files/journal.jsonl`, { headers: headers() });
    if (!r.ok) return;
    const lines = (await r.text()).split("\n").filter((l) => l.trim());
    const samples = [];
    for (const l of lines) {
      try {
        const j = JSON.parse(l);
        if (j && Array.isArray(j.rgb)) samples.push(j);
      } catch (e) { /* a line cut by a kill: the service skips it too */ }
    }
    const live = console_.live;
    if (live && live.scan === scan && live.samples.length < samples.length) {
      // The samples the events brought are the journal's first ones when the page followed the scan
      // from its start: the rest is appended (the rows shown stay); otherwise the journal's list
      // replaces them.
      const same = (a, b) => a.index === b.index && (a.attempt || 1) === (b.attempt || 1);
      if (live.samples.every((x, i) => same(x, samples[i]))) live.samples.push(...samples.slice(live.samples.length));
      else live.samples = samples;
      renderLiveScan();
    }
  } catch (e) { /* the next events fill in */ }
}

// ---------- the live page ----------

function viewLive() {
  const v = document.getElementById("view");
  v.replaceChildren(
    el("section", { id: "scan-panel" }, el("h2", {}, "Running scan"), el("div", { id: "scan-body" }, el("p", { class: "muted" }, "…"))),
    el("section", { id: "queue-panel" }, el("h2", {}, "Queue"), el("div", { id: "queue-body" })),
    el("section", { id: "gantry-panel" }, el("h2", {}, "Gantry"), el("div", { id: "gantry-body" })),
  );
  if (console_.status) renderLiveStatus(console_.status);
  renderLiveScan();
}

function renderLiveStatus(s) {
  if (!document.getElementById("gantry-body")) return;
  if (s.scan && (!console_.live || console_.live.scan !== s.scan)) {
    console_.live = { scan: s.scan, samples: [], progress: s.progress || null, qc: null };
    loadJournal(s.scan);
  }
  if (!s.scan && console_.live && console_.live.progress && ["complete", "failed", "stopped", "aborted", "interrupted"].indexOf(console_.live.progress.stage) < 0)
    console_.live.ended = true;
  renderGantry(s);
  renderQueue(s);
  renderLiveScan();
}

function renderGantry(s) {
  const g = s.gantry || {};
  const pose = console_.live && console_.live.progress && console_.live.progress.pose;
  const rows = (g.axes || []).map((a) =>
    el("tr", { "data-axis": a.name }, el("td", {}, a.name),
       a.fault ? el("td", { colspan: 5, class: "fail" }, a.fault) : [
         el("td", { class: "num" }, fmt(a.position, 3) + " " + (a.unit || "")),
         el("td", { class: "num" }, pose && pose[a.name] !== undefined ? fmt(pose[a.name], 3) : fmt(a.target, 3)),
         el("td", {}, a.homed ? "homed" : "not homed"),
         el("td", {}, a.moving ? "moving" : "still"),
         el("td", { class: a.alarm ? "fail" : "" }, a.alarm ? "ALARM " + (a.alarm_text || "") : "ok"),
       ]));
  const light = g.light || {};
  const cam = g.camera || {};
  document.getElementById("gantry-body").replaceChildren(
    el("table", {}, el("thead", {}, el("tr", {}, el("th", {}, "axis"), el("th", { class: "num" }, "position"),
                                       el("th", { class: "num" }, "target (next pose)"), el("th", {}, "homing"), el("th", {}, "motion"), el("th", {}, "alarm"))),
       el("tbody", {}, rows)),
    el("dl", { class: "facts" },
       el("dt", {}, "light"), el("dd", {}, light.on === undefined ? "–" : (light.on ? "on for " + clock(light.on_time_s) : "off") +
                                            (light.lamp_ok === false ? " · LAMP FAILURE" : "")),
       el("dt", {}, "camera"), el("dd", {}, cam.frames === undefined ? "–" :
                                              `${cam.frames} frames, ${cam.dropped || 0} dropped, ${cam.incomplete || 0} incomplete`)),
    el("div", { class: "controls" },
       el("button", { type: "button", id: "home", disabled: s.state !== "idle", onclick: () => control("/home") }, "Home axes")),
  );
}

async function renderQueue(s) {
  const body = document.getElementById("queue-body");
  if (!body) return;
  const ids = s.queue || [];
  if (!ids.length) {
    body.replaceChildren(el("p", { class: "muted" }, "No scan waits."));
    return;
  }
  const key = ids.join(",") + (s.held || "");
  if (body.dataset.key === key) return;
  body.dataset.key = key;
  const rows = await Promise.all(ids.map(async (id, i) => {
    let r = {};
    try { r = await api("GET", "/scans/" + encodeURIComponent(id)); } catch (e) { /* it started or left meanwhile */ }
    return el("tr", { "data-scan": id }, el("td", { class: "num" }, i + 1), el("td", {}, el("a", { href: "#/scan/" + encodeURIComponent(id) }, id)),
              el("td", {}, r.name || ""), el("td", { class: "num" }, r.n || ""),
              el("td", {}, el("button", { type: "button", onclick: () => control("/scans/" + encodeURIComponent(id) + "/cancel") }, "Remove")));
  }));
  body.replaceChildren(
    s.held ? el("p", { class: "fail" }, "Held: " + s.held) : "",
    el("table", {}, el("thead", {}, el("tr", {}, el("th", { class: "num" }, "#"), el("th", {}, "scan"), el("th", {}, "name"),
                                       el("th", { class: "num" }, "samples"), el("th", {}, ""))),
       el("tbody", {}, rows)));
}

function renderLiveScan() {
  const body = document.getElementById("scan-body");
  if (!body) return;
  const s = console_.status || {};
  const live = console_.live;
  if (!live) {
    body.replaceChildren(el("p", { class: "muted", id: "no-scan" }, "No scan runs."));
    return;
  }
  const p = live.progress || {};
  const done = p.samples_done || 0, total = p.samples_total || 0;
  const running = s.scan === live.scan;
  const fraction = total ? Math.min(1, done / total) : 0;
  const bar = el("div", { class: "bar" }, el("div", {}));
  bar.firstChild.style.width = (100 * fraction).toFixed(1) + "%";
  const view = liveSamplesView(live, total);
  body.replaceChildren(
    el("dl", { class: "facts" },
       el("dt", {}, "scan"), el("dd", {}, el("a", { href: "#/scan/" + encodeURIComponent(live.scan), id: "live-scan-id" }, live.scan),
                                  running ? "" : el("span", { class: "muted" }, " (ended)")),
       el("dt", {}, "stage"), el("dd", { id: "live-stage" }, p.stage || "–"),
       el("dt", {}, "samples"), el("dd", { id: "live-samples" }, `sample ${done} of ${total}`),
       el("dt", {}, "time left"), el("dd", { id: "live-left" }, clock(p.time_left_s), el("span", { class: "muted" }, " (gantry time; elapsed " + clock(p.elapsed_s) + ")")),
       el("dt", {}, "last exposure"), el("dd", {}, p.last_exposure_s ? fmt(p.last_exposure_s, 3) + " s" : "–"),
       live.qc ? [el("dt", {}, "QC verdict"), el("dd", { id: "live-qc" }, verdictSpan(live.qc.verdict), ` after ${live.qc.samples} samples`)] : ""),
    bar,
    el("div", { class: "controls" },
       el("button", { type: "button", id: "pause", disabled: !(running && s.state === "running"), onclick: () => control("/pause") }, "Pause"),
       el("button", { type: "button", id: "resume", disabled: !(running && s.state === "paused"), onclick: () => control("/resume") }, "Resume"),
       el("button", { type: "button", id: "abort", disabled: !running, onclick: () => control("/abort") }, "Abort")),
    view.chart,
    view.table,
  );
}

// The samples' reflectance (R, G, B, log scale) against their order: whole decades around the
// values, `n` places along the axis (at least the plan's samples, so that the scale holds as they come).
function chartScale(samples, n) {
  const vals = samples.flatMap((s) => s.rgb.filter((v) => v > 0));
  if (!vals.length) return { lo: 0, hi: 0, n, empty: true };
  const lo = Math.floor(Math.log10(Math.min(...vals)));
  return { lo, hi: Math.max(lo + 1, Math.ceil(Math.log10(Math.max(...vals)))), n: Math.max(n, 2), empty: false };
}

const CHART = { W: 640, H: 180, L: 48, B: 24 };

function chartFrame(scale) {
  const { W, H, L } = CHART;
  const root = svg("svg", { width: W, height: H, id: "samples-chart", role: "img", "aria-label": "measured reflectance per sample" });
  if (scale.empty) return root;
  for (let e = scale.lo; e <= scale.hi; ++e) {
    const y = chartY(scale, 10 ** e);
    root.append(svg("line", { x1: L, x2: W - 10, y1: y, y2: y, stroke: "#e3e6ea" }), svg("text", { x: 4, y: y + 4 }, "1e" + e));
  }
  root.append(svg("text", { x: L, y: H - 6 }, "sample (in measured order)"), svg("text", { x: W - 200, y: 12 }, "reflectance [1/sr], R G B"));
  return root;
}

function chartY(scale, v) {
  const { H, B } = CHART;
  return H - B - ((Math.log10(v) - scale.lo) / (scale.hi - scale.lo)) * (H - B - 10);
}

function chartPoints(root, scale, samples, from) {
  const { W, L } = CHART;
  const colours = ["#d0021b", "#1b7f3b", "#1a56db"];
  for (let i = from; i < samples.length; ++i) {
    const x = L + (i / (scale.n - 1)) * (W - L - 10);
    samples[i].rgb.forEach((v, c) => {
      if (v > 0) root.append(svg("circle", { cx: x + (c - 1) * 2, cy: chartY(scale, v), r: 3, fill: colours[c] }));
    });
  }
}

function sampleRow(s, i) {
  const d = s.planned_direction || {};
  return el("tr", { class: "sample-row" }, el("td", { class: "num" }, i + 1), el("td", { class: "num" }, s.index),
            el("td", { class: "num" }, fmt(d.theta_h_deg, 1)), el("td", { class: "num" }, fmt(d.theta_d_deg, 1)), el("td", { class: "num" }, fmt(d.phi_d_deg, 1)),
            s.rgb.map((v) => el("td", { class: "num" }, fmt(v, 4))), el("td", {}, s.attempt === 2 ? "measured again" : ""));
}

function samplesTable() {
  const tbody = el("tbody", {});
  const table = el("table", { id: "samples-table" },
                   el("thead", {}, el("tr", {}, el("th", { class: "num" }, "#"), el("th", { class: "num" }, "pose"), el("th", { class: "num" }, "θh°"),
                                      el("th", { class: "num" }, "θd°"), el("th", { class: "num" }, "φd°"), el("th", { class: "num" }, "R"),
                                      el("th", { class: "num" }, "G"), el("th", { class: "num" }, "B"), el("th", {}, ""))),
                   tbody);
  return { table, tbody };
}

// The live scan's chart and table, kept between events: a new sample appends its row and points (a
// scan of thousands of samples costs each event one row, not the whole table); they are drawn anew
// only when the journal's samples replace the list or the chart's scale has to change.
function liveSamplesView(live, total) {
  const scale = chartScale(live.samples, Math.max(total, live.samples.length));
  let v = live.view;
  const same = (a, b) => a.lo === b.lo && a.hi === b.hi && a.n === b.n && a.empty === b.empty;
  if (!v || v.samples !== live.samples) {
    v = live.view = { samples: live.samples, ...samplesTable(), rows: 0, chart: chartFrame(scale), scale, points: 0 };
  } else if (!same(v.scale, scale)) {
    v.chart = chartFrame(scale);
    v.scale = scale;
    v.points = 0;
  }
  for (; v.rows < live.samples.length; ++v.rows) v.tbody.append(sampleRow(live.samples[v.rows], v.rows));
  if (!scale.empty) chartPoints(v.chart, scale, live.samples, v.points);
  v.points = live.samples.length;
  return v;
}

// ---------- history ----------

const HISTORY_FILTERS = ["name", "status", "qc_verdict", "since", "until", "limit"];

async function viewHistory(params) {
  const v = document.getElementById("view");
  const input = (k, attrs) => el("label", {}, k.replace("_", " "), el("input", Object.assign({ name: k, value: params.get(k) || "" }, attrs || {})));
  const select = (k, options) => el("label", {}, k.replace("_", " "),
    el("select", { name: k }, [""].concat(options).map((o) => el("option", { value: o, selected: (params.get(k) || "") === o }, o || "any"))));
  const form = el("form", { class: "filters", id: "history-filters" },
                  input("name", { size: 16 }), select("status", ["complete", "failed", "stopped", "aborted", "interrupted", "cancelled"]),
                  select("qc_verdict", ["pass", "fail", "undecided"]), input("since", { placeholder: "YYYY-MM-DD", size: 11 }),
                  input("until", { placeholder: "YYYY-MM-DD", size: 11 }), input("limit", { placeholder: "100", size: 5 }),
                  el("button", { type: "submit" }, "Filter"));
  form.addEventListener("submit", (ev) => {
    ev.preventDefault();
    const q = new URLSearchParams();
    for (const k of HISTORY_FILTERS) {
      const val = form.elements[k].value.trim();
      if (val) q.set(k, val);
    }
    location.hash = "#/history" + (q.toString() ? "?" + q : "");
  });
  const table = el("div", { id: "history-body" }, el("p", { class: "muted" }, "loading…"));
  v.replaceChildren(el("section", {}, el("h2", {}, "History"), form, table));
  const q = new URLSearchParams();
  for (const k of HISTORY_FILTERS) if (params.get(k)) q.set(k, params.get(k));
  try {
    const rows = await api("GET", "/history" + (q.toString() ? "?" + q : ""));
    const list = Array.isArray(rows) ? rows : (rows.scans || rows.history || []);
    table.replaceChildren(list.length ? el("table", {},
      el("thead", {}, el("tr", {}, ["scan", "name", "operator", "status", "ended (UTC)", "samples", "mapped RMSE", "QC"].map((h) => el("th", {}, h)))),
      el("tbody", {}, list.map((r) => el("tr", { class: "history-row", "data-scan": r.scan },
        el("td", {}, el("a", { href: "#/scan/" + encodeURIComponent(r.scan) }, r.scan)), el("td", {}, r.name), el("td", {}, r.operator || ""),
        el("td", {}, r.status), el("td", {}, r.ended_at || ""),
        el("td", { class: "num" }, r.qc && r.qc.samples_used !== undefined ? `${r.qc.samples_used} of ${r.n}` : `${r.samples_done} of ${r.n}`),
        el("td", { class: "num" }, fmt(r.mapped_rmse, 4)), el("td", {}, r.qc_verdict ? verdictSpan(r.qc_verdict) : ""))))) :
      el("p", { class: "muted" }, "No scan matches."));
  } catch (e) {
    table.replaceChildren(el("p", { class: "fail", id: "history-error" }, e.message));
  }
}

// ---------- one scan ----------

const FIGURES = [
  ["truth.png", "truth"], ["reconstruction.png", "reconstruction"], ["comparison.png", "truth | reconstruction"],
  ["inplane.png", "in-plane reflectance"], ["qc.png", "QC: part against reference"],
];

async function viewScan(id) {
  const v = document.getElementById("view");
  v.replaceChildren(el("section", { id: "scan-page" }, el("h2", {}, "Scan " + id), el("p", { class: "muted" }, "loading…")));
  let s, files = [];
  try {
    s = await api("GET", "/scans/" + encodeURIComponent(id));
    files = (await api("GET", `/scans/${encodeURIComponent(id)}/files`)).files || [];
  } catch (e) {
    v.replaceChildren(el("section", {}, el("h2", {}, "Scan " + id), el("p", { class: "fail", id: "scan-error" }, e.message)));
    return;
  }
  const rep = s.report || {};
  const truth = rep.truth || {};
  const times = rep.times || {};
  const resumable = ["interrupted", "aborted", "stopped", "failed"].indexOf(s.state) >= 0;
  const facts = el("dl", { class: "facts", id: "scan-facts" },
    el("dt", {}, "name"), el("dd", {}, s.name || ""),
    el("dt", {}, "operator"), el("dd", {}, s.operator || "–"),
    el("dt", {}, "state"), el("dd", { id: "scan-state" }, s.state || s.status),
    el("dt", {}, "material"), el("dd", {}, s.material || "–"),
    el("dt", {}, "samples"), el("dd", {}, `${s.samples_done} of ${s.n}`),
    el("dt", {}, "queued · started · ended"), el("dd", {}, [s.queued_at, s.started_at, s.ended_at].map((t) => t || "–").join(" · ")),
    el("dt", {}, "gantry time"), el("dd", {}, times.total_s !== undefined ?
      `${clock(times.total_s)} (moves ${fmt(times.move_s, 1)} s, exposures ${fmt(times.exposure_s, 1)} s, warm-up ${fmt(times.warmup_s, 0)} s)` : "–"),
    el("dt", {}, "mapped RMSE"), el("dd", { id: "scan-rmse" }, fmt(s.mapped_rmse, 4),
      truth.mapped_rmse_noise_free !== undefined ? el("span", { class: "muted" }, ` (noise-free samples ${fmt(truth.mapped_rmse_noise_free, 4)})`) : ""),
    truth.image ? [el("dt", {}, "rendering error"), el("dd", {}, `${fmt(truth.image.mean_levels, 2)} of 255 levels on average, ${truth.image.max_levels} at most`)] : "",
    rep.reading ? [el("dt", {}, "reading"), el("dd", { id: "scan-reading" }, rep.reading.text)] : "",
    rep.outliers && (rep.outliers.remeasured || []).length ? [el("dt", {}, "measured again"), el("dd", {}, rep.outliers.remeasured.join(", "))] : "",
    rep.outliers && (rep.outliers.rejected || []).length ? [el("dt", {}, "left out"), el("dd", {}, rep.outliers.rejected.map((r) => r.index !== undefined ? r.index : JSON.stringify(r)).join(", "))] : "",
    s.error ? [el("dt", {}, "why it stopped"), el("dd", { class: "fail" }, s.error)] : "");
  const parts = [el("h2", {}, "Scan " + id), facts];
  if (resumable) parts.push(el("div", { class: "controls" }, el("button", { type: "button", id: "resume-scan",
    onclick: () => control("/scans/" + encodeURIComponent(id) + "/resume") }, "Resume this scan")));
  if (rep.qc) parts.push(qcSection(rep.qc));
  const figs = el("div", { class: "figures", id: "scan-figures" });
  parts.push(el("h2", {}, "Figures"), figs);
  parts.push(el("h2", {}, "Files"), el("ul", { id: "scan-files" }, files.map((f) => el("li", {}, el("a", { href: "#", "data-file": f, onclick: (ev) => {
    ev.preventDefault();
    download(id, f);
  } }, f)))));
  v.replaceChildren(el("section", { id: "scan-page" }, parts));
  for (const [name, label] of FIGURES) {
    if (files.indexOf(name) < 0) continue;
    const img = el("img", { alt: label, "data-file": name });
    figs.append(el("figure", {}, img, el("figcaption", {}, label)));
    fileUrl(id, name).then((u) => { img.src = u; }).catch((e) => { img.replaceWith(el("p", { class: "fail" }, e.message)); });
  }
}

function qcSection(q) {
  const rows = (q.criteria || []).map((c) => el("tr", { class: "qc-row" }, el("td", {}, c.name), el("td", { class: "num" }, fmt(c.value, 3)),
    el("td", { class: "num" }, `[${fmt(c.low, 3)}, ${fmt(c.high, 3)}]`), el("td", { class: "num" }, fmt(c.tolerance, 3)),
    el("td", { class: "num" }, fmt(c.margin, 3)), el("td", {}, verdictSpan(c.state))));
  return el("div", { id: "qc-section" },
    el("h2", {}, "QC"),
    el("p", {}, "Verdict ", verdictSpan(q.verdict), ` after ${q.samples_used} of ${q.samples_planned} samples`,
       q.stopped_early ? " (stopped early)" : "", ` · reference ${q.reference || ""}`),
    el("table", {}, el("thead", {}, el("tr", {}, ["criterion", "value", "interval", "tolerance", "margin", "state"].map((h) => el("th", {}, h)))),
       el("tbody", {}, rows)));
}

async function download(id, name) {
  try {
    const u = await fileUrl(id, name);
    const a = el("a", { href: u, download: name.split("/").pop() });
    document.body.append(a);
    a.click();
    a.remove();
  } catch (e) {
    showError(e.message);
  }
}

// ---------- routing ----------

function render() {
  for (const u of console_.objectUrls) URL.revokeObjectURL(u);
  console_.objectUrls = [];
  const hash = location.hash.replace(/^#/, "") || "/";
  const [path, query] = hash.split("?");
  const params = new URLSearchParams(query || "");
  document.getElementById("nav-live").classList.toggle("current", path === "/");
  document.getElementById("nav-history").classList.toggle("current", path.startsWith("/history"));
  if (path.startsWith("/scan/")) {
    console_.route = "scan";
    viewScan(decodeURIComponent(path.slice(6)));
  } else if (path.startsWith("/history")) {
    console_.route = "history";
    viewHistory(params);
  } else {
    console_.route = "live";
    viewLive();
  }
}

window.addEventListener("hashchange", render);
render();
refreshStatus();
setInterval(refreshStatus, 1000);
followEvents();
