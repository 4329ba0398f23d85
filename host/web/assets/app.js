// The operator's page: reads the live stream (GET /events) and the session model it carries,
// sends the commands as POSTs with the page's token (docs/daemon.md). No framework; the charts are
// Debian's dygraphs, served by cibd.
"use strict";

const token = document.querySelector('meta[name="cib-token"]').content;
const query = new URLSearchParams(location.search).get("token");
const tokenQuery = query ? "?token=" + encodeURIComponent(query) : "";
const $ = (id) => document.getElementById(id);
// What the browser test and the benchmarks read: when each trigger was shown (ms after the bus).
window.cib = { latenciesMs: [], events: 0, session: null, solutionsShown: [] };

let session = null, station = null, targetsChart = null;
const targetsSeries = [];  // [stop index in the session, targets found]

function show(answer, ok) {
  const a = $("answer");
  a.hidden = false;
  a.className = "answer " + (ok ? "ok" : "bad");
  a.textContent = answer;
}

async function command(name, body) {
  try {
    const r = await fetch("/api/" + name, {
      method: "POST",
      headers: { "X-CIB-Token": query || token, "Content-Type": "application/json" },
      body: JSON.stringify(body || {}),
    });
    const j = await r.json();
    show(name + ": " + (j.message || j.error || r.status), r.ok && j.ok !== false);
    return j;
  } catch (e) {
    show(name + ": no answer (" + e + ")", false);
  }
}

const blockName = (b) => (b === 0 ? "Block I" : b === 1 ? "Block II" : "—");

function seconds(s) {
  if (s < 0) return "";
  const m = Math.floor(s / 60), r = Math.round(s % 60);
  return "about " + (m ? m + " min " : "") + r + " s left";
}

function renderSession(s) {
  session = s;
  window.cib.session = s;
  const running = s && !["ended", "done", "aborted", "fault"].includes(s.phase);
  $("phase").textContent = s ? s.phase : "idle";
  $("phase").className = "pill " + (!s ? "" : s.phase === "fault" ? "bad" : running ? "on" : "");
  $("message").textContent = s ? s.message : "No session is running.";
  if (s) {
    $("blockname").textContent = blockName(s.block);
    $("stops").textContent = s.stops_done + " / " + s.stops_total;
    $("progress").max = Math.max(1, s.stops_total);
    $("progress").value = s.stops_done;
    $("eta").textContent = running ? seconds(s.eta_s) : "";
    $("frames").textContent = s.frames;
    $("reshoots").textContent = s.reshoots;
    $("flagged").textContent = s.flagged;
    $("turn").hidden = s.phase !== "turn";
    const f = s.fault || {};
    $("fault").hidden = !f.code;
    $("fault-name").textContent = f.name || "";
    $("fault-text").textContent = f.text || "";
    $("fault-advice").textContent = f.advice ? "What to do: " + f.advice : "";
    const lf = s.last_frame || {};
    if (lf.thumbnail) {
      const src = "/sessions/" + encodeURIComponent(sessionId(s)) + "/" + lf.thumbnail + tokenQuery;
      if ($("thumb").dataset.src !== src) {
        $("thumb").dataset.src = src;
        $("thumb").src = src + (tokenQuery ? "&" : "?") + "t=" + s.frames;
      }
      $("frame-quality").textContent = lf.image + ": " + lf.targets + " targets" + (lf.usable ? "" : ", UNUSABLE") +
        (lf.reshot ? ", re-shot" : "");
    }
    renderSolutions(s);
  }
  renderControls();
}

function sessionId(s) {
  const parts = (s.session || "").split("/");
  return parts[parts.length - 1];
}

function renderControls() {
  const running = session && !["ended", "done", "aborted", "fault"].includes(session.phase);
  const paused = session && (session.phase === "paused" || session.phase === "pausing");
  document.querySelectorAll("#run-controls button").forEach((b) => (b.disabled = !running));
  document.querySelector('#run-controls [data-cmd="pause"]').disabled = !running || paused;
  document.querySelector('#run-controls [data-cmd="continue"]').disabled = !paused;
  const idle = !running && !(station && station.session_running);
  document.querySelectorAll("#idle-controls button").forEach((b) => (b.disabled = !idle));
}

function renderStation(st) {
  station = st;
  $("station-line").textContent = st.line || "";
  renderControls();
}

function pointSigmaChart(el, result) {
  const rows = result.points.filter((p) => p.sigma).map((p) => {
    const d = Math.hypot(p.X, p.Y, p.Z);
    const s = Math.sqrt(p.sigma[0] ** 2 + p.sigma[1] ** 2 + p.sigma[2] ** 2) * 1000;
    return [d, s];
  }).sort((a, b) => a[0] - b[0]);
  new Dygraph(el, rows, { labels: ["distance (m)", "point σ (mm)"], drawPoints: true, strokeWidth: 0, pointSize: 3,
    xlabel: "distance from the centre (m)", ylabel: "σ (mm)", title: "point σ against distance" });
}

function residualChart(el, result) {
  // RMS of the image residuals per image, in the order of the images.
  const per = new Map();
  for (const o of result.observations) {
    if (o.rejected) continue;
    const e = per.get(o.image) || { n: 0, s: 0 };
    e.n += 1;
    e.s += o.vx * o.vx + o.vy * o.vy;
    per.set(o.image, e);
  }
  const rows = [...per.entries()].map(([id, e], i) => [i, Math.sqrt(e.s / e.n)]);
  const ids = [...per.keys()];
  new Dygraph(el, rows, { labels: ["image", "RMS residual (px)"], drawPoints: true, pointSize: 3,
    xlabel: "image", ylabel: "RMS residual (px)", title: "image residuals",
    axes: { x: { valueFormatter: (i) => ids[i] || i } } });
}

function renderSolutions(s) {
  const box = $("solutions");
  if (!s.solutions || !s.solutions.length) return;
  const id = sessionId(s);
  for (const b of s.solutions) {
    const key = id + "/" + b.blocks;
    if (window.cib.solutionsShown.includes(key)) continue;
    if (!window.cib.solutionsShown.length) box.innerHTML = "";
    window.cib.solutionsShown.push(key);
    const div = document.createElement("div");
    div.className = "solution";
    div.dataset.blocks = b.blocks;
    div.innerHTML = "<h3>" + b.blocks + ": " + (b.converged ? "converged" : "NOT converged") + "</h3>" +
      "<table><tr><th>σ̂0</th><td>" + b.sigma0.toFixed(3) + "</td></tr>" +
      "<tr><th>points</th><td>" + b.points + "</td></tr>" +
      "<tr><th>mean point σ</th><td>" + b.mean_point_sigma_mm.toFixed(2) + " mm</td></tr>" +
      "<tr><th>worst point σ</th><td>" + b.max_point_sigma_mm.toFixed(2) + " mm</td></tr>" +
      "<tr><th>observations</th><td>" + b.observations + " (" + b.rejected + " rejected)</td></tr></table>" +
      '<div class="chart sigma"></div><div class="chart residuals"></div>' +
      (b.plots ? '<p><a href="/sessions/' + id + "/" + b.plots + "/point_sigma.svg" + tokenQuery + '">point σ plot</a> · ' +
        '<a href="/sessions/' + id + "/" + b.plots + "/residuals.svg" + tokenQuery + '">residual plot</a> · ' +
        '<a href="/sessions/' + id + "/" + b.result + tokenQuery + '">result</a></p>' : "");
    box.appendChild(div);
    fetch("/sessions/" + id + "/" + b.result + tokenQuery).then((r) => r.json()).then((result) => {
      pointSigmaChart(div.querySelector(".sigma"), result);
      residualChart(div.querySelector(".residuals"), result);
    }).catch(() => {});
  }
}

function onTrigger(t) {
  targetsSeries.push([targetsSeries.length, null]);
  // Latency from the trigger on the bus to the page shown (benchmarks, docs/benchmarks.md).
  requestAnimationFrame(() => window.cib.latenciesMs.push(Date.now() - t.bus_utime / 1000));
}

function onFrame(s) {
  if (!s || !s.last_frame) return;
  targetsSeries.push([targetsSeries.length, s.last_frame.targets]);
  const rows = targetsSeries.filter((r) => r[1] !== null).map((r, i) => [i + 1, r[1]]);
  if (rows.length < 2) return;
  if (!targetsChart)
    targetsChart = new Dygraph($("targets-chart"), rows, { labels: ["frame", "targets found"], drawPoints: true,
      pointSize: 3, xlabel: "frame of the session", ylabel: "targets", title: "targets found per frame" });
  else targetsChart.updateOptions({ file: rows });
}

async function loadSessions() {
  const r = await fetch("/api/sessions" + tokenQuery);
  const j = await r.json();
  const box = $("sessions");
  box.innerHTML = "";
  for (const s of j.sessions) {
    const div = document.createElement("div");
    div.className = "session";
    const links = s.files.map((f) => '<a href="/sessions/' + s.id + "/" + f + tokenQuery + '">' + f + "</a>").join("");
    div.innerHTML = "<b>" + s.id + "</b> " + (s.state || "") + ", " + s.frames + " frames<br>" + links;
    if (s.state === "aborted" || s.state === "fault") {
      const b = document.createElement("button");
      b.className = "big go";
      b.textContent = "Resume " + s.id;
      b.dataset.session = s.id;
      b.onclick = () => command("resume", { session: s.id });
      div.appendChild(b);
    }
    box.appendChild(div);
  }
  if (!j.sessions.length) box.innerHTML = '<p class="muted">No session yet.</p>';
}

function connect() {
  const es = new EventSource("/events" + tokenQuery);
  es.onopen = () => { $("conn").textContent = "live"; $("conn").className = "pill on"; };
  es.onerror = () => { $("conn").textContent = "reconnecting"; $("conn").className = "pill off"; };
  es.addEventListener("status", (e) => {
    const j = JSON.parse(e.data);
    renderStation(j.station);
    if (j.session) renderSession(j.session);
    $("plan").textContent = "Start takes the station's plan: " + j.plan.stops_per_block + " stops per block.";
  });
  es.addEventListener("session", (e) => {
    window.cib.events++;
    const s = JSON.parse(e.data);
    const newFrame = !session || s.frames !== session.frames;
    renderSession(s);
    if (newFrame) onFrame(s);
    if (["ended", "done", "aborted", "fault"].includes(s.phase)) loadSessions();
  });
  es.addEventListener("station", (e) => renderStation(JSON.parse(e.data)));
  es.addEventListener("trigger", (e) => { window.cib.events++; onTrigger(JSON.parse(e.data)); });
  es.addEventListener("fault", (e) => {
    const f = JSON.parse(e.data);
    show(f.name + ": " + f.text + (f.advice ? " — " + f.advice : ""), false);
  });
}

document.addEventListener("click", (e) => {
  const b = e.target.closest("button[data-cmd]");
  if (!b || b.disabled) return;
  const name = b.dataset.cmd;
  if (name === "jog") command("jog", { angle_deg: parseFloat($("jog-angle").value), relative: $("jog-relative").checked });
  else command(name);
});

connect();
loadSessions();
