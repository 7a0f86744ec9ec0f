#include "web/pages.hpp"

namespace sg::web {

const std::string& calibration_html() {
  static const std::string page = R"html(<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>StereoGrasp calibration</title>
<style>
body{font:14px system-ui,sans-serif;margin:0;background:#f4f5f7;color:#222}
header{padding:8px 14px;background:#223;color:#eee}header a{color:#9cf}header h1{font-size:18px;margin:0}
section{background:#fff;border-radius:6px;padding:8px 12px;margin:12px;box-shadow:0 1px 2px #0002}
table{border-collapse:collapse}td{padding:2px 8px;border-bottom:1px solid #eee;vertical-align:top}
td:first-child{color:#666}.num{font-family:ui-monospace,monospace;white-space:pre}
.error{color:#c00}svg text{font-size:10px;fill:#555}
</style></head><body>
<header><h1>Calibration report</h1><a href="/">live view</a></header>
<section><h2>Summary</h2><div id="error" class="error"></div><table id="summary"></table></section>
<section><h2>Per-view reprojection error (px)</h2><p id="views-note"></p>
<svg id="views" viewBox="0 0 900 260" width="100%"></svg>
<table id="views-table"></table></section>
<script>
"use strict";
const $ = id => document.getElementById(id);
const f = (v, d) => v == null ? "–" : Number(v).toFixed(d);
const mat = m => (m && m.length) ? m.map(r => r.map(x => f(x, 5).padStart(12)).join(" ")).join("\n") : "–";
const colours = ["#29c", "#e90", "#2a2"], names = ["left", "right", "stereo"];
function plot(rows) {
  const W = 900, H = 220, x0 = 40, top = 10;
  const ymax = Math.max(0.6, ...rows.flat()) * 1.1;
  const Y = v => top + H - v / ymax * H, bw = (W - x0 - 10) / rows.length;
  let s = "";
  for (let k = 0; k <= 4; ++k) { const v = ymax * k / 4; s += "<line x1=" + x0 + " x2=" + W + " y1=" + Y(v) + " y2=" + Y(v) + " stroke=#eee />" +
    "<text x=2 y=" + (Y(v) + 3) + ">" + v.toFixed(2) + "</text>"; }
  rows.forEach((r, i) => {
    r.slice(0, 3).forEach((v, c) => {
      const w = bw / 3.6, x = x0 + i * bw + bw * 0.1 + c * w;
      s += "<rect class=bar x=" + x.toFixed(1) + " width=" + w.toFixed(1) + " y=" + Y(v).toFixed(1) + " height=" + (top + H - Y(v)).toFixed(1) +
        " fill=" + colours[c] + "><title>view " + (i + 1) + " " + names[c] + " " + v.toFixed(3) + " px</title></rect>";
    });
    s += "<text x=" + (x0 + i * bw + bw / 2 - 4).toFixed(1) + " y=" + (top + H + 12) + ">" + (i + 1) + "</text>";
  });
  s += "<line x1=" + x0 + " x2=" + W + " y1=" + Y(0.5) + " y2=" + Y(0.5) + " stroke=#c22 stroke-dasharray=6,4 />" +
    "<text x=" + (W - 90) + " y=" + (Y(0.5) - 3) + " style=fill:#c22>0.5 px target</text>";
  names.forEach((n, c) => s += "<rect x=" + (x0 + c * 70) + " y=" + (top + H + 22) + " width=10 height=10 fill=" + colours[c] + " /><text x=" + (x0 + 14 + c * 70) + " y=" + (top + H + 31) + ">" + n + "</text>");
  $("views").innerHTML = s;
  $("views-table").innerHTML = "<tr><td>view</td><td>left</td><td>right</td><td>stereo</td></tr>" +
    rows.map((r, i) => "<tr><td>" + (i + 1) + "</td>" + r.map(v => "<td class=num>" + f(v, 3) + "</td>").join("") + "</tr>").join("");
}
fetch("/api/calibration").then(r => r.json()).then(c => {
  if (c.error) { $("error").textContent = c.file + ": " + c.error; return; }
  const row = (k, v, cls) => "<tr><td>" + k + "</td><td" + (cls ? " class=" + cls : "") + ">" + v + "</td></tr>";
  $("summary").innerHTML = row("file", c.file) + row("board", c.board || "–") +
    row("image", c.image_size[0] + " × " + c.image_size[1] + " px") +
    row("RMS left / right / stereo", f(c.rms_left, 3) + " / " + f(c.rms_right, 3) + " / " + f(c.rms_stereo, 3) + " px") +
    row("baseline", c.baseline_m == null ? "–" : f(c.baseline_m * 1000, 2) + " mm") +
    row("rectified focal", c.focal_px == null ? "–" : f(c.focal_px, 1) + " px") +
    row("K1", mat(c.K1), "num") + row("D1", mat(c.D1), "num") + row("K2", mat(c.K2), "num") + row("D2", mat(c.D2), "num") +
    row("R", mat(c.R), "num") + row("T (m)", mat(c.T), "num");
  const v = c.per_view_errors || [];
  $("views-note").textContent = v.length ? v.length + " views used" : "This calibration file holds no per-view errors (it was not made by stereograsp calibrate).";
  if (v.length) plot(v);
}).catch(e => { $("error").textContent = String(e); });
</script></body></html>
)html";
  return page;
}

}  // namespace sg::web
