#include "web/pages.hpp"

namespace sg::web {

const std::string& index_html() {
  static const std::string page = R"html(<!doctype html>
<html lang="en"><head><meta charset="utf-8"><meta name="viewport" content="width=device-width">
<title>StereoGrasp cell</title>
<style>
body{font:14px system-ui,sans-serif;margin:0;background:#f4f5f7;color:#222}
header{display:flex;flex-wrap:wrap;gap:12px;align-items:center;padding:8px 14px;background:#223;color:#eee}
header h1{font-size:18px;margin:0 8px 0 0}
header a{color:#9cf}
.badge{padding:3px 10px;border-radius:10px;background:#555;font-weight:bold}
.badge.search,.badge.locate,.badge.check{background:#2a6}.badge.grasp,.badge.monitor{background:#c80}
.badge.stopped,.badge.idle,.badge.done,.badge.starting{background:#667}.badge.estop{background:#c22}
button{font-size:14px;padding:5px 12px;border-radius:4px;border:1px solid #888;cursor:pointer}
button.danger{background:#c22;color:#fff;border-color:#900;font-weight:bold}
#cmd-reply.ok{color:#8e8}#cmd-reply.bad{color:#f99}
main{display:grid;grid-template-columns:minmax(320px,660px) minmax(300px,1fr);gap:12px;padding:12px}
section{background:#fff;border-radius:6px;padding:8px 12px;box-shadow:0 1px 2px #0002}
section h2{font-size:15px;margin:4px 0 8px}
#live{width:100%;background:#000;min-height:200px;display:block}
table{border-collapse:collapse;width:100%}td{padding:2px 6px;border-bottom:1px solid #eee;vertical-align:top}
td:first-child{color:#666;white-space:nowrap;width:1%}
.num{font-family:ui-monospace,monospace}
#log{font:12px ui-monospace,monospace;max-height:260px;overflow:auto;white-space:pre-wrap;margin:0}
.warn{color:#a60}.error{color:#c00}.ev{color:#05a}
.wide{grid-column:1/-1}
svg text{font-size:10px;fill:#666}
</style></head>
<body>
<header>
 <h1>StereoGrasp</h1><span id="state" class="badge">starting</span><span id="conn">connecting</span>
 <span><button id="btn-start">start</button> <button id="btn-stop">stop</button>
 <button id="btn-estop" class="danger">E-STOP</button> <button id="btn-reset">reset</button></span>
 <input id="token" type="password" placeholder="token for commands" hidden>
 <span id="cmd-reply"></span>
 <span style="margin-left:auto"><a href="/calibration">calibration</a> · <a href="/metrics">metrics</a> · <a href="/api/status">status JSON</a></span>
</header>
<main>
<section><h2>Left camera</h2><img id="live" src="/stream.mjpg" alt="left camera, detection drawn"><div id="frame-info" class="num"></div></section>
<div>
<section><h2>Cell</h2><table>
 <tr><td>state</td><td id="cell-state"></td></tr><tr><td>model</td><td id="model"></td></tr>
 <tr><td>frames</td><td id="frames" class="num"></td></tr><tr><td>fps</td><td id="fps" class="num"></td></tr>
 <tr><td>dropped</td><td id="dropped" class="num"></td></tr><tr><td>camera</td><td id="camera"></td></tr>
 <tr><td>grasps</td><td id="grasps" class="num"></td></tr></table></section>
<section><h2>Pose</h2><table>
 <tr><td>frame</td><td id="pose-frame" class="num"></td></tr>
 <tr><td>camera (mm)</td><td id="pose-cam" class="num"></td></tr><tr><td>camera q (wxyz)</td><td id="pose-cam-q" class="num"></td></tr>
 <tr><td>base (mm)</td><td id="pose-base" class="num"></td></tr><tr><td>base q (wxyz)</td><td id="pose-base-q" class="num"></td></tr>
 <tr><td>σ position (mm)</td><td id="pose-sigma-p" class="num"></td></tr><tr><td>σ rotation (°)</td><td id="pose-sigma-r" class="num"></td></tr>
 <tr><td>inliers / stereo</td><td id="pose-inliers" class="num"></td></tr><tr><td>reprojection</td><td id="pose-reproj" class="num"></td></tr>
 <tr><td>source</td><td id="pose-source"></td></tr></table></section>
</div>
<section><h2>Stage timings (ms: last / mean / max)</h2><table id="stages"></table></section>
<section><h2>Link and arm</h2><table>
 <tr><td>link</td><td id="link"></td></tr><tr><td>counters</td><td id="link-counters" class="num"></td></tr>
 <tr><td>arm state</td><td id="arm-state"></td></tr><tr><td>phase</td><td id="arm-phase"></td></tr>
 <tr><td>gripper</td><td id="arm-gripper"></td></tr><tr><td>fault</td><td id="arm-fault"></td></tr>
 <tr><td>q (rad)</td><td id="arm-q" class="num"></td></tr></table>
 <svg id="plot" viewBox="0 0 480 170" width="100%"></svg></section>
<section class="wide"><h2>Log</h2><pre id="log"></pre></section>
</main>
<script>
"use strict";
const $ = id => document.getElementById(id);
const qs = new URLSearchParams(location.search);
if (qs.get("token")) { sessionStorage.setItem("sg_token", qs.get("token")); history.replaceState(null, "", location.pathname); }
const f = (v, d) => v == null ? "–" : Number(v).toFixed(d);
const list = (a, s, d) => a ? a.map(x => (x * s).toFixed(d)).join("  ") : "–";
function text(id, v) { const e = $(id); if (e.textContent !== String(v)) e.textContent = v; }

function showStatus(s) {
  const st = $("state"); st.textContent = s.state; st.className = "badge " + s.state;
  text("cell-state", s.state + (s.running ? "" : " (not running)"));
  text("model", s.model || "–"); text("frames", s.frames + " processed, " + s.frames_captured + " captured");
  text("fps", f(s.fps, 1)); text("dropped", s.frames_dropped);
  text("camera", s.camera.ok ? "delivering" : "down");
  text("grasps", s.grasps.succeeded + " succeeded, " + s.grasps.failed + " failed");
  text("link", s.link.up ? "up" : "down");
  text("link-counters", "rx " + s.link.frames_rx + "  tx " + s.link.frames_tx + "  retransmits " + s.link.retransmits + "  rx errors " + s.link.rx_errors);
  if (s.arm) showArm(s.arm);
  const rows = Object.keys(s.stages).map(k => { const g = s.stages[k];
    return "<tr><td>" + k + "</td><td class=num>" + f(g.last_ms, 2) + " / " + f(g.mean_ms, 2) + " / " + f(g.max_ms, 1) + "  (n " + g.n + ")</td></tr>"; });
  $("stages").innerHTML = rows.join("");
  if (s.web && s.web.token_required_for_commands && !sessionStorage.getItem("sg_token")) $("token").hidden = false;
}
function showPose(p) {
  text("pose-frame", p.frame);
  text("pose-cam", list(p.camera.position, 1000, 1)); text("pose-cam-q", list(p.camera.quaternion, 1, 4));
  text("pose-base", list(p.base.position, 1000, 1)); text("pose-base-q", list(p.base.quaternion, 1, 4));
  text("pose-sigma-p", list(p.sigma_position_m, 1000, 2)); text("pose-sigma-r", list(p.sigma_rotation_deg, 1, 2));
  text("pose-inliers", p.inliers + " / " + p.stereo_points); text("pose-reproj", f(p.reprojection_px, 2) + " px");
  text("pose-source", p.pose_source);
}
function showArm(a) {
  text("arm-state", a.state); text("arm-phase", a.phase);
  text("arm-gripper", a.gripper_closed ? "closed" : "open"); text("arm-fault", a.fault);
  text("arm-q", list(a.q, 1, 3));
}

// Joint positions over the last seconds: one polyline per joint.
let samples = [], windowS = 10;
const colours = ["#d33", "#e90", "#2a2", "#29c", "#73c", "#555"];
function addSample(t, q, g) { samples.push([t].concat(q.slice(0, 6))); const t0 = t - windowS; while (samples.length && samples[0][0] < t0) samples.shift(); }
function draw() {
  const W = 480, H = 150, x0 = 30, top = 5;
  if (!samples.length) return;
  const tn = samples[samples.length - 1][0];
  const X = t => x0 + (W - x0 - 5) * (1 - (tn - t) / windowS), Y = q => top + H / 2 - q / Math.PI * (H / 2);
  let s = "<line x1=" + x0 + " y1=" + Y(0) + " x2=" + W + " y2=" + Y(0) + " stroke=#ccc />";
  s += "<text x=2 y=" + (Y(Math.PI) + 8) + ">+π</text><text x=2 y=" + (Y(0) + 3) + ">0</text><text x=2 y=" + Y(-Math.PI) + ">−π</text>";
  s += "<text x=" + x0 + " y=168>−" + windowS + " s</text><text x=" + (W - 25) + " y=168>now</text>";
  for (let j = 0; j < 6; ++j) {
    const pts = samples.filter(r => r.length > j + 1).map(r => X(r[0]).toFixed(1) + "," + Y(r[j + 1]).toFixed(1)).join(" ");
    s += "<polyline fill=none stroke-width=1.5 stroke=" + colours[j] + " points='" + pts + "'/>";
    s += "<text x=" + (x0 + 8 + j * 40) + " y=12 style='fill:" + colours[j] + "'>q" + (j + 1) + "</text>";
  }
  $("plot").innerHTML = s;
}

const logLines = [];
function addLog(j, isEvent) {
  const t = j.t != null ? f(j.t, 2) : "";
  const rest = Object.assign({}, j); delete rest.t; delete rest.level; delete rest.event;
  logLines.push({cls: isEvent ? "ev" : (j.level || "info"), s: t + " " + (isEvent ? "EVENT " : (j.level || "") + " ") + j.event + " " + JSON.stringify(rest)});
  while (logLines.length > 30) logLines.shift();
  const el = $("log"); el.innerHTML = "";
  for (const l of logLines) { const d = document.createElement("div"); d.className = l.cls; d.textContent = l.s; el.appendChild(d); }
  el.scrollTop = el.scrollHeight;
}

async function cmd(c) {
  const h = {"Content-Type": "application/json"};
  const tok = $("token").value || sessionStorage.getItem("sg_token");
  if (tok) h["Authorization"] = "Bearer " + tok;
  const out = $("cmd-reply");
  try {
    const r = await fetch("/api/cmd", {method: "POST", headers: h, body: JSON.stringify({cmd: c})});
    const j = await r.json();
    out.textContent = c + ": " + j.message; out.className = j.ok ? "ok" : "bad";
    if (r.status === 401) $("token").hidden = false;
    else if ($("token").value) sessionStorage.setItem("sg_token", $("token").value);
  } catch (e) { out.textContent = c + ": " + e; out.className = "bad"; }
}
for (const c of ["start", "stop", "estop", "reset"]) $("btn-" + c).addEventListener("click", () => cmd(c));

const es = new EventSource("/events");
es.onopen = () => text("conn", "live");
es.onerror = () => text("conn", "reconnecting…");
es.addEventListener("status", e => showStatus(JSON.parse(e.data)));
es.addEventListener("pose", e => showPose(JSON.parse(e.data)));
es.addEventListener("arm", e => { const a = JSON.parse(e.data); showArm(a); addSample(a.t, a.q); draw(); });
es.addEventListener("history", e => { const h = JSON.parse(e.data); windowS = h.window_s; samples = h.samples.map(r => r.slice(0, 7)); draw(); });
es.addEventListener("log", e => addLog(JSON.parse(e.data), false));
es.addEventListener("event", e => addLog(JSON.parse(e.data), true));
es.addEventListener("frame", e => { const x = JSON.parse(e.data); const el = $("frame-info");
  el.textContent = "frame " + x.frame + (x.found ? " · part found" : " · no part"); el.dataset.jpeg = x.jpeg; });
</script>
</body></html>
)html";
  return page;
}

}  // namespace sg::web
