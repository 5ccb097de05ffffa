// The live view: one model (frames, state changes, outcome) drawn at a time `now`.
// Live: frames arrive over /events and `now` is the latest. Recording: every frame from /recording,
// and `now` is the player's. Nothing is loaded from anywhere but this server.
"use strict";

const COLORS = { F_H: "#1f77b4", F_R: "#d62728", F_str: "#9467bd", F_act: "#2ca02c", F_ref: "#ff7f0e" };
const WINDOW = 10; // s of force trace on screen
const P = window.proactive = { scene: null, frames: [], changes: [], outcome: null, shown: [], now: 0,
                               playing: false, speed: 1, dropped: 0, generation: 0 };
const $ = (id) => document.getElementById(id);
let F = {}; // field name -> index in a frame
let svgNodes = {}; // state path -> its <g> in the chart's SVG

let shownIndex = -1; // the state change the chart shows

function reset() {
  P.scene = null; P.frames = []; P.changes = []; P.outcome = null; P.shown = []; P.now = 0; P.playing = false;
  shownIndex = -1;
  $("outcome").hidden = true; $("outcome").dataset.ended = "0"; $("outcome").className = "";
}

async function loadScene() {
  const scene = await (await fetch("scene")).json();
  P.scene = scene;
  F = {}; scene.fields.forEach((name, i) => { F[name] = i; });
  const c = scene.config;
  $("title").textContent = `${c.trial} (${c.behaviour})`;
  $("mode").textContent = scene.mode === "recording" ? "recording" : "live";
  $("chart-name").textContent = scene.chart;
  const dl = $("config"); dl.innerHTML = "";
  const rows = [["trial", c.trial], ["behaviour", c.behaviour], ["robot goal", c.robot_goal], ["partner", c.partner],
                ["plant", c.plant], ["seed", c.seed]];
  if (scene.file) rows.push(["file", scene.file]);
  for (const [k, v] of rows) { dl.insertAdjacentHTML("beforeend", `<dt>${esc(k)}</dt><dd>${esc(String(v))}</dd>`); }
  $("chart").innerHTML = scene.svg || `<p class="small">${esc(scene.svg_missing || "no diagram")}</p>`;
  svgNodes = {};
  const byId = {};
  for (const g of $("chart").querySelectorAll("g.node, g.cluster")) {
    const title = g.querySelector("title");
    if (title) byId[title.textContent.replace(/^cluster_/, "")] = g;
  }
  for (const [path, id] of Object.entries(scene.states)) { if (byId[id]) svgNodes[path] = byId[id]; }
  $("robot-controls").hidden = !scene.robot;
  $("safety-note").textContent = scene.safety_note || "";
  $("stop").disabled = false; $("stop").textContent = "Stop the trial";
  $("player").hidden = scene.mode !== "recording";
  $("legend").innerHTML = Object.entries(COLORS).map(([k, col]) => `<span style="color:${col}">&#9632; ${k}</span>`).join(" &nbsp; ")
    + Object.keys(scene.lines).map((k) => ` &nbsp; <span>- - ${k} = ${scene.lines[k]} N</span>`).join("");
}

function esc(text) {
  return text.replace(/[&<>"]/g, (ch) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;" }[ch]));
}

// ---- the model at time `now` ----
function lastAtOrBefore(list, t, key) { // binary search: the last index whose time is <= t, -1 if none
  let lo = 0, hi = list.length - 1, found = -1;
  while (lo <= hi) {
    const mid = (lo + hi) >> 1;
    if (key(list[mid]) <= t + 1e-9) { found = mid; lo = mid + 1; } else { hi = mid - 1; }
  }
  return found;
}

function ancestors(path) {
  if (!path) return [];
  const parts = path.split(".");
  return parts.map((_, i) => parts.slice(0, i + 1).join("."));
}

function guardOf(from, to) { // the arrows that may have taken the chart from `from` to `to`
  if (!P.scene) return "";
  const src = new Set(ancestors(from)), dst = new Set(ancestors(to));
  return P.scene.edges.filter((e) => src.has(e.source) && dst.has(e.target) && e.label).map((e) => e.label).join(" | ");
}

function highlight(state) {
  for (const g of Object.values(svgNodes)) g.classList.remove("active", "leaf");
  const chain = ancestors(state);
  chain.forEach((path, i) => {
    const g = svgNodes[path];
    if (g) { g.classList.add("active"); if (i === chain.length - 1) g.classList.add("leaf"); }
  });
  $("state").textContent = state || "-";
  $("state").dataset.state = state || "";
  if (P.shown[P.shown.length - 1] !== state) P.shown.push(state);
}

function follow(c) {
  // Forward, every state change up to `c` is shown in order (a slow frame or a backlog skips none);
  // back (a seek), the state at that time.
  if (c > shownIndex) for (let i = shownIndex + 1; i <= c; i++) highlight(P.changes[i][1]);
  else if (c < shownIndex) highlight(c >= 0 ? P.changes[c][1] : null);
  shownIndex = c;
}

function render() {
  if (!P.scene) return;
  const n = lastAtOrBefore(P.frames, P.now, (f) => f[F.t]) + 1;
  const c = lastAtOrBefore(P.changes, P.now, (ch) => ch[0]);
  follow(c);
  $("time").textContent = `t = ${P.now.toFixed(2)} s`;
  const last = n > 0 ? P.frames[n - 1] : null;
  $("intent").textContent = `recognised intent: ${last ? last[F.intent] : "-"}` + (P.dropped ? ` · frames dropped: ${P.dropped}` : "");
  drawTraces(n);
  drawTray(n, last);
  listTransitions(c);
  const ended = P.outcome && (P.scene.mode === "live" || P.now >= duration() - 1e-9);
  showOutcome(ended ? P.outcome : null);
  if (P.scene.mode === "recording") {
    const d = duration();
    $("seek").value = d > 0 ? Math.round(1000 * P.now / d) : 0;
    $("position").textContent = `${P.now.toFixed(2)} / ${d.toFixed(2)} s`;
  }
}

function duration() { return P.frames.length ? P.frames[P.frames.length - 1][F.t] : 0; }

function drawTraces(n) {
  const cv = $("traces"), ctx = cv.getContext("2d");
  const W = cv.width, H = cv.height, left = 40, bottom = 20;
  ctx.clearRect(0, 0, W, H);
  const t1 = Math.max(P.now, WINDOW), t0 = t1 - WINDOW;
  let top = 10;
  for (const v of Object.values(P.scene.lines)) top = Math.max(top, v * 1.15);
  const first = Math.max(0, lastAtOrBefore(P.frames, t0, (f) => f[F.t]));
  for (let i = first; i < n; i++) for (const k in COLORS) { const v = P.frames[i][F[k]]; if (v !== null && v > top) top = v * 1.05; }
  const x = (t) => left + (W - left - 5) * (t - t0) / WINDOW;
  const y = (v) => (H - bottom) - (H - bottom - 5) * v / top;
  ctx.strokeStyle = "#ccc"; ctx.fillStyle = "#666"; ctx.font = "11px sans-serif"; ctx.lineWidth = 1;
  for (let v = 0; v <= top; v += top > 60 ? 20 : 10) {
    ctx.beginPath(); ctx.moveTo(left, y(v)); ctx.lineTo(W, y(v)); ctx.stroke(); ctx.fillText(String(v), 4, y(v) + 4);
  }
  for (let s = Math.ceil(t0); s <= t1; s += 1) ctx.fillText(`${s}s`, x(s) - 6, H - 5);
  ctx.setLineDash([6, 4]);
  for (const [name, v] of Object.entries(P.scene.lines)) {
    ctx.strokeStyle = name === "F_abort" ? "#b00" : "#555";
    ctx.beginPath(); ctx.moveTo(left, y(v)); ctx.lineTo(W, y(v)); ctx.stroke(); ctx.fillText(name, W - 50, y(v) - 3);
  }
  ctx.setLineDash([]); ctx.lineWidth = 1.5;
  for (const [k, col] of Object.entries(COLORS)) {
    ctx.strokeStyle = col; ctx.beginPath();
    let pen = false;
    for (let i = first; i < n; i++) {
      const f = P.frames[i], v = f[F[k]];
      if (v === null) { pen = false; continue; }
      if (pen) ctx.lineTo(x(f[F.t]), y(v)); else { ctx.moveTo(x(f[F.t]), y(v)); pen = true; }
    }
    ctx.stroke();
  }
  cv.dataset.points = String(n);
}

function drawTray(n, last) {
  const cv = $("tray"), ctx = cv.getContext("2d"), s = P.scene;
  const W = cv.width, H = cv.height;
  ctx.clearRect(0, 0, W, H);
  const xs = [0, ...s.goals.map((g) => g.x)], ys = [0, ...s.goals.map((g) => g.y)];
  const pad = s.tray.length * 0.75;
  const x0 = Math.min(...xs) - pad, x1 = Math.max(...xs) + pad, y0 = Math.min(...ys) - pad, y1 = Math.max(...ys) + pad;
  const k = Math.min(W / (x1 - x0), H / (y1 - y0));
  const X = (x) => W / 2 + k * (x - (x0 + x1) / 2), Y = (y) => H / 2 - k * (y - (y0 + y1) / 2);
  const intent = last ? last[F.intent] : null;
  ctx.font = "12px sans-serif";
  for (const g of s.goals) {
    ctx.beginPath(); ctx.arc(X(g.x), Y(g.y), k * s.site_radius, 0, 2 * Math.PI);
    ctx.fillStyle = g.name === intent ? "#ffc94a" : "#e8eef5"; ctx.fill();
    ctx.strokeStyle = g.name === s.config.robot_goal ? "#d62728" : "#6a7f95"; ctx.lineWidth = 2; ctx.stroke();
    ctx.fillStyle = "#223"; ctx.fillText(g.name, X(g.x) + k * s.site_radius + 3, Y(g.y) + 4);
  }
  ctx.strokeStyle = "#1f77b4"; ctx.lineWidth = 1.5; ctx.beginPath();
  for (let i = 0; i < n; i++) {
    const f = P.frames[i];
    if (i === 0) ctx.moveTo(X(f[F.x]), Y(f[F.y])); else ctx.lineTo(X(f[F.x]), Y(f[F.y]));
  }
  ctx.stroke();
  if (!last) return;
  ctx.save();
  ctx.translate(X(last[F.x]), Y(last[F.y])); ctx.rotate(-last[F.yaw]);
  const L = k * s.tray.length, Wd = k * s.tray.width;
  ctx.fillStyle = "rgba(120,90,60,0.35)"; ctx.strokeStyle = "#5a4632"; ctx.lineWidth = 2;
  ctx.fillRect(-L / 2, -Wd / 2, L, Wd); ctx.strokeRect(-L / 2, -Wd / 2, L, Wd);
  ctx.fillStyle = "#d62728"; ctx.beginPath(); ctx.arc(L * 0.373, 0, 5, 0, 2 * Math.PI); ctx.fill();
  ctx.fillStyle = "#1f77b4"; ctx.beginPath(); ctx.arc(-L * 0.373, 0, 5, 0, 2 * Math.PI); ctx.fill();
  ctx.restore();
  ctx.fillStyle = "#555"; ctx.fillText("red: robot's grip and goal; blue: the person's handle; yellow: recognised intent", 6, H - 6);
}

function listTransitions(c) {
  const ol = $("transitions");
  const items = [];
  for (let i = c; i >= 1 && items.length < 10; i--) {
    const [t, to] = P.changes[i], from = P.changes[i - 1][1];
    const guard = guardOf(from, to);
    items.push(`<li data-t="${t}"><b>${t.toFixed(2)} s</b> ${esc(String(from))} &rarr; ${esc(String(to))}`
      + (guard ? ` <span class="guard">${esc(guard)}</span>` : "") + "</li>");
  }
  const html = items.join("");
  if (ol.dataset.html !== html) { ol.innerHTML = html; ol.dataset.html = html; }
}

function showOutcome(o) {
  const box = $("outcome");
  if (!o) { box.hidden = true; box.dataset.ended = "0"; return; }
  box.hidden = false; box.dataset.ended = "1";
  if (P.scene.robot) { $("stop").disabled = true; $("stop").textContent = "Trial ended"; }
  if (o.stopped) { box.className = "stopped"; box.textContent = `Trial stopped: ${o.stopped}`; return; }
  box.className = o.class || "";
  box.textContent = `Outcome: ${o.outcome}` + (o.class ? ` (${o.class}${o.reason ? ": " + o.reason : ""})` : "")
    + `; tray on ${o.goal_reached || "no goal site"}; ${Number(o.duration_s).toFixed(2)} s from the grasp`
    + (o.safety ? `; safety: ${o.safety}` : "");
}

// ---- live: the stream ----
function live() {
  const es = new EventSource("events");
  es.addEventListener("scene", async (e) => {
    reset(); P.generation = JSON.parse(e.data).generation; await loadScene(); render();
  });
  es.onmessage = (e) => {
    const m = JSON.parse(e.data);
    for (const f of m.frames) P.frames.push(f);
    for (const ch of m.changes) { P.changes.push(ch); P.now = Math.max(P.now, ch[0]); }
    if (P.frames.length) P.now = Math.max(P.now, P.frames[P.frames.length - 1][0]); // a frame's time comes first
    if (m.outcome) P.outcome = m.outcome;
    P.dropped = m.dropped;
    $("status").textContent = "connected";
    render();
  };
  es.onerror = () => {
    if (P.outcome) { es.close(); $("status").textContent = "the trial has ended; its server has closed"; }
    else $("status").textContent = "connection lost; retrying";
  };
}

// ---- recording: the player ----
async function player() {
  await loadScene();
  const rec = await (await fetch("recording")).json();
  P.frames = rec.frames; P.changes = rec.changes; P.outcome = rec.outcome;
  P.now = 0; render();
  let wall = performance.now();
  setInterval(() => { // ~30 Hz; a late tick (a hidden tab, a busy machine) moves on by 0.25 s of wall time at most
    const ms = performance.now();
    if (P.playing) {
      P.now = Math.min(duration(), P.now + P.speed * Math.min(0.25, (ms - wall) / 1000));
      if (P.now >= duration()) { P.playing = false; $("play").textContent = "Play"; }
      render();
    }
    wall = ms;
  }, 33);
  $("play").onclick = () => {
    if (!P.playing && P.now >= duration()) P.now = 0;
    P.playing = !P.playing; $("play").textContent = P.playing ? "Pause" : "Play";
  };
  $("seek").oninput = () => { P.now = duration() * Number($("seek").value) / 1000; render(); };
  $("speed").onchange = () => { P.speed = Number($("speed").value); };
}

$("chart").onclick = () => $("chart").classList.toggle("natural"); // a big chart: fit the width, or its own size

$("stop").onclick = async () => {
  $("stop").disabled = true; $("stop").textContent = "Stopping...";
  try {
    const r = await fetch("stop", { method: "POST", headers: { "X-Proactive-Stop": "1" } });
    if (!r.ok) { $("stop").textContent = "Stop refused"; $("stop").disabled = false; }
  } catch (err) { $("stop").textContent = "Stop failed: no server"; }
};

(async () => {
  const scene = await (await fetch("scene")).json();
  if (scene && scene.mode === "recording") player(); else live();
})();
