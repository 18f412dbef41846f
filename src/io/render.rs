//! A picture of the cloud and the best grasp pairs that a person can read:
//! two views side by side (the camera's when its position is known, else a
//! three-quarter view from above and to the side; and one straight from
//! above), the top `k` pairs each in its own colour by rank, both grippers of
//! a pair drawn at their predicted opening and joined by a line from centre to
//! centre with the rank written beside it, the other pairs as faint lines,
//! and a legend of rank → score. Framed to fit the cloud.
use std::path::Path;

use glam::Vec3;
use image::{Rgb, RgbImage};

use super::output::gripper_boxes_open;
use super::IoError;
use crate::geometry::gripper::GripperConfig;
use crate::pipeline::{Grasp, GraspResult};

const EDGES: [[usize; 2]; 12] = [[0, 1], [2, 3], [4, 5], [6, 7], [0, 2], [1, 3], [4, 6], [5, 7], [0, 4], [1, 5], [2, 6], [3, 7]];

/// Rank colours (rank 1 first), a qualitative palette that stays apart on white.
pub const RANK_COLOURS: [[u8; 3]; 10] = [
    [31, 119, 180],
    [214, 39, 40],
    [44, 160, 44],
    [255, 127, 14],
    [148, 103, 189],
    [140, 86, 75],
    [227, 119, 194],
    [23, 190, 207],
    [188, 189, 34],
    [80, 80, 80],
];

/// Height of the legend strip below the views (pixels).
const LEGEND_H: u32 = 64;

/// 5 × 7 glyphs (rows top to bottom, bit 4 = left column) of the characters the labels use.
fn glyph(c: char) -> [u8; 7] {
    match c {
        '0' => [14, 17, 19, 21, 25, 17, 14],
        '1' => [4, 12, 4, 4, 4, 4, 14],
        '2' => [14, 17, 1, 2, 4, 8, 31],
        '3' => [31, 2, 4, 2, 1, 17, 14],
        '4' => [2, 6, 10, 18, 31, 2, 2],
        '5' => [31, 16, 30, 1, 1, 17, 14],
        '6' => [6, 8, 16, 30, 17, 17, 14],
        '7' => [31, 1, 2, 4, 8, 8, 8],
        '8' => [14, 17, 17, 14, 17, 17, 14],
        '9' => [14, 17, 17, 15, 1, 2, 12],
        '.' => [0, 0, 0, 0, 0, 12, 12],
        '#' => [10, 10, 31, 10, 31, 10, 10],
        ':' => [0, 12, 12, 0, 12, 12, 0],
        '-' => [0, 0, 0, 31, 0, 0, 0],
        'a' => [0, 0, 14, 1, 15, 17, 15],
        'b' => [16, 16, 22, 25, 17, 17, 30],
        'c' => [0, 0, 14, 16, 16, 17, 14],
        'd' => [1, 1, 13, 19, 17, 17, 15],
        'e' => [0, 0, 14, 17, 31, 16, 14],
        'f' => [6, 9, 8, 28, 8, 8, 8],
        'g' => [0, 15, 17, 17, 15, 1, 14],
        'h' => [16, 16, 22, 25, 17, 17, 17],
        'i' => [4, 0, 12, 4, 4, 4, 14],
        'k' => [16, 16, 18, 20, 24, 20, 18],
        'l' => [12, 4, 4, 4, 4, 4, 14],
        'm' => [0, 0, 26, 21, 21, 17, 17],
        'n' => [0, 0, 22, 25, 17, 17, 17],
        'o' => [0, 0, 14, 17, 17, 17, 14],
        'p' => [0, 0, 30, 17, 30, 16, 16],
        'r' => [0, 0, 22, 25, 16, 16, 16],
        's' => [0, 0, 14, 16, 14, 1, 30],
        't' => [8, 8, 28, 8, 8, 9, 6],
        'u' => [0, 0, 17, 17, 17, 19, 13],
        'v' => [0, 0, 17, 17, 17, 10, 4],
        'w' => [0, 0, 17, 17, 21, 21, 10],
        'x' => [0, 0, 17, 10, 4, 10, 17],
        'y' => [0, 0, 17, 17, 15, 1, 14],
        '(' => [2, 4, 8, 8, 8, 4, 2],
        ')' => [8, 4, 2, 2, 2, 4, 8],
        ',' => [0, 0, 0, 0, 12, 4, 8],
        _ => [0; 7],
    }
}

/// Writes `text` with its top-left corner at (x, y), each font pixel `s` × `s`.
fn text(img: &mut RgbImage, x: i32, y: i32, s: i32, text: &str, c: [u8; 3]) {
    for (k, ch) in text.chars().enumerate() {
        let g = glyph(ch.to_ascii_lowercase());
        for (row, bits) in g.iter().enumerate() {
            for col in 0..5 {
                if bits >> (4 - col) & 1 == 1 {
                    for dy in 0..s {
                        for dx in 0..s {
                            let (px, py) = (x + (k as i32 * 6 + col) * s + dx, y + row as i32 * s + dy);
                            if px >= 0 && py >= 0 && (px as u32) < img.width() && (py as u32) < img.height() {
                                img.put_pixel(px as u32, py as u32, Rgb(c));
                            }
                        }
                    }
                }
            }
        }
    }
}

/// One view of the scene: a look-at camera framed on a sphere, drawing into
/// the image region `[x0, x0 + w) × [0, h)`.
struct View {
    m: glam::Mat4,
    f: f32,
    x0: f32,
    w: f32,
    h: f32,
}

impl View {
    fn new(eye_dir: Vec3, up: Vec3, centre: Vec3, radius: f32, x0: u32, w: u32, h: u32) -> Self {
        let fov = 40f32.to_radians();
        let eye = centre + eye_dir.normalize() * (radius / (0.5 * fov).tan());
        let m = glam::camera::rh::view::look_at_mat4(eye, centre, up);
        Self { m, f: 0.5 * (h.min(w)) as f32 / (0.5 * fov).tan(), x0: x0 as f32, w: w as f32, h: h as f32 }
    }
    fn project(&self, p: Vec3) -> Option<(f32, f32, f32)> {
        let q = self.m.transform_point3(p);
        (q.z < -1e-3).then(|| (self.x0 + 0.5 * self.w + self.f * q.x / -q.z, 0.5 * self.h - self.f * q.y / -q.z, -q.z))
    }
}

/// A depth-tested line of `thick` pixels inside the view's region; `alpha` < 1 blends.
#[allow(clippy::too_many_arguments)]
fn line(img: &mut RgbImage, zbuf: &mut [f32], v: &View, a: (f32, f32, f32), b: (f32, f32, f32), c: [u8; 3], thick: i32, alpha: f32) {
    let w = img.width() as i32;
    let (xlo, xhi, hmax) = (v.x0 as i32, (v.x0 + v.w) as i32, v.h as i32);
    let n = ((b.0 - a.0).abs().max((b.1 - a.1).abs()).ceil() as i32).clamp(1, 4000);
    for k in 0..=n {
        let t = k as f32 / n as f32;
        let (x, y, z) = (a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t, a.2 + (b.2 - a.2) * t);
        for dy in 0..thick {
            for dx in 0..thick {
                let (px, py) = (x as i32 + dx, y as i32 + dy);
                if px >= xlo && px < xhi && py >= 0 && py < hmax {
                    let i = (py * w + px) as usize;
                    if z <= zbuf[i] + 0.02 {
                        zbuf[i] = zbuf[i].min(z);
                        let p = img.get_pixel_mut(px as u32, py as u32);
                        for ch in 0..3 {
                            p.0[ch] = (p.0[ch] as f32 * (1.0 - alpha) + c[ch] as f32 * alpha) as u8;
                        }
                    }
                }
            }
        }
    }
}

/// The grasp centre (TCP) in the world ([`Grasp::tcp`]).
fn tcp(g: &Grasp, gripper: &GripperConfig) -> Vec3 {
    Vec3::from(g.tcp(gripper.depth))
}

/// One of the top pairs as every picture draws it (the PNG and the HTML
/// page): its rank colour, the edges of both grippers at their predicted
/// opening, and the grasp centres the joining line runs between.
pub struct DrawnPair {
    /// 0 = best.
    pub rank: usize,
    /// The pair's score.
    pub score: f32,
    /// [`RANK_COLOURS`] of the rank.
    pub colour: [u8; 3],
    /// World-frame segments of both grippers' boxes.
    pub edges: Vec<[Vec3; 2]>,
    /// Grasp centres of `a` and `b`.
    pub tcps: [Vec3; 2],
}

/// The top `top_k` pairs of `r` as drawn (best first).
pub fn drawn_pairs(r: &GraspResult, gripper: &GripperConfig, top_k: usize) -> Vec<DrawnPair> {
    r.pairs
        .iter()
        .take(top_k)
        .enumerate()
        .map(|(rank, pair)| {
            let mut edges = Vec::new();
            for g in [&pair.a, &pair.b] {
                let opening = g.width.clamp(0.005, gripper.max_width);
                for corners in gripper_boxes_open(gripper, g, opening) {
                    edges.extend(EDGES.iter().map(|e| [corners[e[0]], corners[e[1]]]));
                }
            }
            DrawnPair {
                rank,
                score: pair.score,
                colour: RANK_COLOURS[rank % RANK_COLOURS.len()],
                edges,
                tcps: [tcp(&pair.a, gripper), tcp(&pair.b, gripper)],
            }
        })
        .collect()
}

/// Render `cloud` and the best `top_k` pairs of `r` (best first) to a PNG of
/// `width × height` pixels: two views side by side and a legend strip.
/// `camera` is the camera's position in the world when it is known (RGB-D
/// input); the left view then looks from it.
#[allow(clippy::too_many_arguments)]
pub fn render_png(
    path: &Path,
    cloud: &[[f32; 3]],
    r: &GraspResult,
    gripper: &GripperConfig,
    width: u32,
    height: u32,
    top_k: usize,
    camera: Option<Vec3>,
) -> Result<(), IoError> {
    let img = render(cloud, r, gripper, width, height, top_k, camera);
    img.save(path).map_err(|e| IoError::format(path, format!("cannot write the PNG: {e}")))
}

/// The picture of [`render_png`], in memory.
pub fn render(
    cloud: &[[f32; 3]],
    r: &GraspResult,
    gripper: &GripperConfig,
    width: u32,
    height: u32,
    top_k: usize,
    camera: Option<Vec3>,
) -> RgbImage {
    let (mut lo, mut hi) = (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN));
    for p in cloud {
        lo = lo.min(Vec3::from(*p));
        hi = hi.max(Vec3::from(*p));
    }
    if cloud.is_empty() {
        (lo, hi) = (Vec3::ZERO, Vec3::ZERO);
    }
    let centre = 0.5 * (lo + hi);
    let radius = (0.5 * (hi - lo).length()).max(0.05) + gripper.depth;
    let vh = height.saturating_sub(LEGEND_H).max(16);
    let half = width / 2;
    let (az, el) = (35f32.to_radians(), 35f32.to_radians());
    let oblique = Vec3::new(el.cos() * az.cos(), el.cos() * az.sin(), el.sin());
    let (first_dir, first_name) = match camera {
        Some(c) if (c - centre).length() > 1e-3 => (c - centre, "camera view"),
        _ => (oblique, "3/4 view"),
    };
    let views = [
        (View::new(first_dir, Vec3::Z, centre, radius, 0, half, vh), first_name),
        (View::new(Vec3::Z, Vec3::X, centre, radius, half, width - half, vh), "top view"),
    ];
    let mut img = RgbImage::from_pixel(width, height, Rgb([252, 252, 252]));
    let mut zbuf = vec![f32::MAX; (width * height) as usize];
    let (zlo, zhi) = (lo.z, hi.z.max(lo.z + 1e-3));
    let k = top_k.min(r.pairs.len());
    let drawn = drawn_pairs(r, gripper, k);
    for (v, name) in &views {
        for p in cloud {
            if let Some((x, y, z)) = v.project(Vec3::from(*p)) {
                let shade = 90 + (110.0 * (p[2] - zlo) / (zhi - zlo)) as u8;
                for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                    let (px, py) = (x as i32 + dx, y as i32 + dy);
                    if px >= v.x0 as i32 && px < (v.x0 + v.w) as i32 && py >= 0 && (py as u32) < vh {
                        let i = (py as u32 * width + px as u32) as usize;
                        if z < zbuf[i] {
                            zbuf[i] = z;
                            img.put_pixel(px as u32, py as u32, Rgb([shade, shade, shade + 15]));
                        }
                    }
                }
            }
        }
        // the other pairs: faint centre-to-centre lines
        for pair in r.pairs.iter().skip(k) {
            if let (Some(a), Some(b)) = (v.project(tcp(&pair.a, gripper)), v.project(tcp(&pair.b, gripper))) {
                line(&mut img, &mut zbuf, v, a, b, [150, 150, 150], 1, 0.25);
            }
        }
        // the top k, worst of them first so the best is drawn on top
        for d in drawn.iter().rev() {
            let (rank, col) = (d.rank, d.colour);
            for e in &d.edges {
                if let (Some(a), Some(b)) = (v.project(e[0]), v.project(e[1])) {
                    line(&mut img, &mut zbuf, v, a, b, col, 2, 1.0);
                }
            }
            if let (Some(a), Some(b)) = (v.project(d.tcps[0]), v.project(d.tcps[1])) {
                // the joining line is drawn over everything (its depth pulled to the front)
                let front = |p: (f32, f32, f32)| (p.0, p.1, 0.0);
                line(&mut img, &mut zbuf, v, front(a), front(b), col, 2, 0.9);
                // the rank beside its line, at a point that moves along the line with the rank, so
                // that pairs sharing a region keep their labels apart
                let t = 0.18 + 0.065 * rank as f32;
                let (mx, my) = (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
                text(&mut img, mx as i32 + 5, my as i32 - 16, 2, &format!("{}", rank + 1), col);
            }
        }
        text(&mut img, v.x0 as i32 + 10, 10, 2, name, [40, 40, 40]);
    }
    // a divider and the legend: rank, colour, score
    for y in 0..vh {
        img.put_pixel(half.min(width - 1), y, Rgb([200, 200, 200]));
    }
    let ly = vh as i32 + 6;
    let title = if r.pairs.is_empty() {
        "no pairs".to_string()
    } else {
        format!("top {k} of {} pairs, rank: score (pair score, {})", r.pairs.len(), r.pairing)
    };
    text(&mut img, 10, ly, 2, &title, [40, 40, 40]);
    for rank in 0..k {
        let (x, y) = (10 + (rank as i32 % 10) * 150, ly + 24 + (rank as i32 / 10) * 20);
        let col = RANK_COLOURS[rank % RANK_COLOURS.len()];
        for dy in 0..14 {
            for dx in 0..22 {
                let (px, py) = (x + dx, y + dy);
                if (px as u32) < width && (py as u32) < height {
                    img.put_pixel(px as u32, py as u32, Rgb(col));
                }
            }
        }
        text(&mut img, x + 28, y, 2, &format!("{}: {:.3}", rank + 1, r.pairs[rank].score), [40, 40, 40]);
    }
    img
}
