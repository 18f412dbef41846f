//! An interactive 3D view as one self-contained HTML file (`grasp --html`):
//! the cloud, the top pairs' grippers at their predicted opening in their
//! rank colours (the same [`drawn_pairs`] as the PNG), the joining line of
//! each pair, the other pairs as faint lines, and a legend. Drag to orbit,
//! wheel to zoom, shift-drag to pan; no network access, no library: the data
//! sit in the page as JSON and a short script draws them on a 2D canvas, so
//! it opens in any browser, offline, without WebGL.
use std::path::Path;

use serde::Serialize;

use super::render::drawn_pairs;
use super::IoError;
use crate::geometry::gripper::GripperConfig;
use crate::pipeline::GraspResult;

/// At most this many cloud points go into the page (evenly strided).
pub const MAX_POINTS: usize = 40_000;

#[derive(Serialize)]
struct PagePair {
    rank: usize,
    score: f32,
    colour: String,
    /// Flat `[x0, y0, z0, x1, y1, z1, …]` segment ends of both grippers.
    edges: Vec<f32>,
    /// `[a, b]` grasp centres.
    tcps: [[f32; 3]; 2],
    width_a: f32,
    width_b: f32,
}

/// What the page's script reads (the `<script id="scene">` block).
#[derive(Serialize)]
struct Page {
    title: String,
    frame_id: String,
    pairing: String,
    total_pairs: usize,
    /// Flat `[x, y, z, …]`.
    points: Vec<f32>,
    pairs: Vec<PagePair>,
    /// Flat centre-to-centre segments of the pairs below the top k.
    faint: Vec<f32>,
}

fn hex(c: [u8; 3]) -> String {
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

/// The page for `cloud` and the top `top_k` pairs of `r`.
pub fn page(cloud: &[[f32; 3]], r: &GraspResult, gripper: &GripperConfig, top_k: usize, input: &str, frame_id: &str) -> String {
    let stride = cloud.len().div_ceil(MAX_POINTS).max(1);
    let round = |v: f32| (v * 1e4).round() / 1e4;
    let points: Vec<f32> = cloud.iter().step_by(stride).flat_map(|p| p.map(round)).collect();
    let drawn = drawn_pairs(r, gripper, top_k);
    let pairs = drawn
        .iter()
        .map(|d| PagePair {
            rank: d.rank + 1,
            score: d.score,
            colour: hex(d.colour),
            edges: d.edges.iter().flat_map(|e| [e[0].to_array(), e[1].to_array()]).flatten().map(round).collect(),
            tcps: [d.tcps[0].to_array().map(round), d.tcps[1].to_array().map(round)],
            width_a: r.pairs[d.rank].a.width,
            width_b: r.pairs[d.rank].b.width,
        })
        .collect();
    let faint: Vec<f32> =
        r.pairs.iter().skip(drawn.len()).flat_map(|p| [p.a.tcp(gripper.depth), p.b.tcp(gripper.depth)]).flatten().map(round).collect();
    let data = Page {
        title: format!("partialbigrasp: {input}"),
        frame_id: frame_id.into(),
        pairing: r.pairing.clone(),
        total_pairs: r.pairs.len(),
        points,
        pairs,
        faint,
    };
    // `</` cannot end the script block early: JSON allows `<\/`
    let json = serde_json::to_string(&data).expect("page data serializes").replace("</", "<\\/");
    let title = html_escape(&data.title);
    TEMPLATE.replace("{{TITLE}}", &title).replace("{{DATA}}", &json)
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// Write [`page`] to `path`.
pub fn write_html(
    path: &Path,
    cloud: &[[f32; 3]],
    r: &GraspResult,
    gripper: &GripperConfig,
    top_k: usize,
    input: &str,
    frame_id: &str,
) -> Result<(), IoError> {
    std::fs::write(path, page(cloud, r, gripper, top_k, input, frame_id)).map_err(|e| IoError::file(path, e))
}

const TEMPLATE: &str = r##"<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>{{TITLE}}</title>
<style>
  body { margin: 0; font: 14px sans-serif; background: #fcfcfc; color: #282828; }
  #view { display: block; width: 100vw; height: 80vh; cursor: grab; }
  #panel { padding: 6px 12px; }
  #legend span.sw { display: inline-block; width: 22px; height: 12px; margin: 0 6px 0 14px; vertical-align: middle; }
</style>
</head>
<body>
<canvas id="view"></canvas>
<div id="panel">
  <div><b id="heading"></b> <span id="status">loading</span></div>
  <div id="legend"></div>
  <div>drag: orbit · shift-drag: pan · wheel: zoom · <label><input type="checkbox" id="faint" checked> other pairs</label></div>
</div>
<script id="scene" type="application/json">{{DATA}}</script>
<script>
"use strict";
const S = JSON.parse(document.getElementById("scene").textContent);
const cv = document.getElementById("view"), ctx = cv.getContext("2d");
let lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
for (let i = 0; i < S.points.length; i += 3)
  for (let k = 0; k < 3; k++) { lo[k] = Math.min(lo[k], S.points[i + k]); hi[k] = Math.max(hi[k], S.points[i + k]); }
if (S.points.length === 0) { lo = [0, 0, 0]; hi = [0, 0, 0]; }
let centre = [0, 1, 2].map(k => (lo[k] + hi[k]) / 2);
const radius = Math.max(0.05, Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]) / 2) + 0.15;
let az = 0.6, el = 0.6, zoom = 1.0;
// camera basis: looking at the centre from direction (az, el), +z up
function basis() {
  const d = [Math.cos(el) * Math.cos(az), Math.cos(el) * Math.sin(az), Math.sin(el)];
  let r = [-Math.sin(az), Math.cos(az), 0];
  const u = [d[1] * r[2] - d[2] * r[1], d[2] * r[0] - d[0] * r[2], d[0] * r[1] - d[1] * r[0]];
  return { d, r, u: u.map(v => -v) };
}
function projector() {
  const b = basis(), w = cv.width, h = cv.height, s = zoom * Math.min(w, h) / (2.2 * radius);
  return (x, y, z) => {
    const p = [x - centre[0], y - centre[1], z - centre[2]];
    const px = p[0] * b.r[0] + p[1] * b.r[1] + p[2] * b.r[2];
    const py = p[0] * b.u[0] + p[1] * b.u[1] + p[2] * b.u[2];
    const depth = p[0] * b.d[0] + p[1] * b.d[1] + p[2] * b.d[2];
    return [w / 2 + s * px, h / 2 - s * py, depth];
  };
}
let drawnSegments = 0;
function draw() {
  cv.width = cv.clientWidth; cv.height = cv.clientHeight;
  const P = projector();
  ctx.fillStyle = "#fcfcfc"; ctx.fillRect(0, 0, cv.width, cv.height);
  // points far to near, shaded by height
  const n = S.points.length / 3, order = new Array(n), depth = new Float32Array(n), xy = new Float32Array(2 * n);
  for (let i = 0; i < n; i++) {
    const q = P(S.points[3 * i], S.points[3 * i + 1], S.points[3 * i + 2]);
    xy[2 * i] = q[0]; xy[2 * i + 1] = q[1]; depth[i] = q[2]; order[i] = i;
  }
  order.sort((a, b) => depth[a] - depth[b]);
  const zr = Math.max(1e-3, hi[2] - lo[2]);
  for (const i of order) {
    const g = Math.round(90 + 110 * (S.points[3 * i + 2] - lo[2]) / zr);
    ctx.fillStyle = `rgb(${g},${g},${g + 15})`;
    ctx.fillRect(xy[2 * i] - 1, xy[2 * i + 1] - 1, 2, 2);
  }
  drawnSegments = 0;
  const seg = (f, i) => { const a = P(f[i], f[i + 1], f[i + 2]), b = P(f[i + 3], f[i + 4], f[i + 5]); ctx.moveTo(a[0], a[1]); ctx.lineTo(b[0], b[1]); drawnSegments++; };
  if (document.getElementById("faint").checked && S.faint.length) {
    ctx.strokeStyle = "rgba(150,150,150,0.35)"; ctx.lineWidth = 1; ctx.beginPath();
    for (let i = 0; i < S.faint.length; i += 6) seg(S.faint, i);
    ctx.stroke();
  }
  for (const p of [...S.pairs].reverse()) {
    ctx.strokeStyle = p.colour; ctx.lineWidth = 2; ctx.beginPath();
    for (let i = 0; i < p.edges.length; i += 6) seg(p.edges, i);
    const a = P(...p.tcps[0]), b = P(...p.tcps[1]);
    ctx.moveTo(a[0], a[1]); ctx.lineTo(b[0], b[1]); drawnSegments++;
    ctx.stroke();
    ctx.fillStyle = p.colour; ctx.font = "bold 15px sans-serif";
    const t = 0.18 + 0.065 * (p.rank - 1);
    ctx.fillText(String(p.rank), a[0] + t * (b[0] - a[0]) + 5, a[1] + t * (b[1] - a[1]) - 6);
  }
  document.getElementById("status").textContent =
    `drew ${n} points, ${S.pairs.length} pairs in colour (${drawnSegments} segments) of ${S.total_pairs}`;
}
document.getElementById("heading").textContent = `${S.title} (frame ${S.frame_id}, pairing ${S.pairing}):`;
const legend = document.getElementById("legend");
if (S.pairs.length === 0) legend.textContent = "no pairs";
for (const p of S.pairs) {
  const item = document.createElement("span");
  item.className = "pair";
  item.innerHTML = `<span class="sw" style="background:${p.colour}"></span>${p.rank}: ${p.score.toFixed(3)} (${(1000 * p.width_a).toFixed(0)} / ${(1000 * p.width_b).toFixed(0)} mm)`;
  legend.appendChild(item);
}
let drag = null;
cv.addEventListener("mousedown", e => { drag = [e.clientX, e.clientY, e.shiftKey]; });
window.addEventListener("mouseup", () => { drag = null; });
window.addEventListener("mousemove", e => {
  if (!drag) return;
  const dx = e.clientX - drag[0], dy = e.clientY - drag[1];
  if (drag[2]) {
    const b = basis(), s = 2.2 * radius / (zoom * Math.min(cv.width, cv.height));
    centre = centre.map((c, k) => c - s * (dx * b.r[k] - dy * b.u[k]));
  } else { az -= 0.01 * dx; el = Math.max(-1.55, Math.min(1.55, el + 0.01 * dy)); }
  drag = [e.clientX, e.clientY, drag[2]]; draw();
});
cv.addEventListener("wheel", e => { e.preventDefault(); zoom *= Math.exp(-0.001 * e.deltaY); draw(); }, { passive: false });
document.getElementById("faint").addEventListener("change", draw);
window.addEventListener("resize", draw);
draw();
</script>
</body>
</html>
"##;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_page_embeds_its_data_safely() {
        let r = GraspResult {
            settings: None,
            pairs: Vec::new(),
            counts: Default::default(),
            reason: Some("none".into()),
            fallback: false,
            timings: Vec::new(),
            dispatch: None,
            device_times: None,
            device: "cpu".into(),
            input_points: 2,
            mppi_samples: 0,
            refine: "none".into(),
            pairing: "critic".into(),
            com: None,
        };
        let html = page(&[[0.0, 0.0, 0.0], [0.1, 0.2, 0.3]], &r, &GripperConfig::default(), 10, "a</script><b>.ply", "world");
        let start = html.find(r#"<script id="scene" type="application/json">"#).unwrap();
        let body = &html[start..];
        let end = body.find("</script>").unwrap();
        let json = &body[body.find('>').unwrap() + 1..end];
        let v: serde_json::Value = serde_json::from_str(json).unwrap();
        assert_eq!(v["title"], "partialbigrasp: a</script><b>.ply", "the name survives, escaped");
        assert_eq!(v["points"].as_array().unwrap().len(), 6);
        assert!(html.contains("<title>partialbigrasp: a&lt;/script&gt;&lt;b&gt;.ply</title>"));
    }
}
