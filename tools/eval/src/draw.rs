//! Pictures of a view's predicted pairs coloured by outcome on the true
//! object (like the paper's qualitative figure). The view's shaded image,
//! cropped around the object and magnified; the partial cloud as white dots;
//! each pair's two grippers (open, wireframe) and the line joining their
//! grasp centres: green = passes the force test and collision-free, yellow =
//! passes but a gripper intersects the object, red = fails, collision-free,
//! magenta = fails and collides. A filled square at the line's midpoint:
//! white = the simulated lift succeeded, black = it failed (none: not simulated).

use crate::data::{f32s, mats, Object};
use crate::run::ViewRecord;
use anyhow::{Context, Result};
use glam::{Mat4, Vec3};
use partialbigrasp::geometry::camera::Intrinsics;
use partialbigrasp::geometry::se3::{from_row_major, grasp_centre, rigid_inverse};
use safetensors::SafeTensors;
use std::path::Path;

struct Canvas {
    w: i32,
    h: i32,
    px: Vec<u8>,
}

impl Canvas {
    fn put(&mut self, x: i32, y: i32, c: [u8; 3]) {
        if x >= 0 && y >= 0 && x < self.w && y < self.h {
            let i = 3 * (y * self.w + x) as usize;
            self.px[i..i + 3].copy_from_slice(&c);
        }
    }
    fn square(&mut self, x: f32, y: f32, r: i32, c: [u8; 3]) {
        for dy in -r..=r {
            for dx in -r..=r {
                self.put(x as i32 + dx, y as i32 + dy, c);
            }
        }
    }
    fn line(&mut self, a: (f32, f32), b: (f32, f32), c: [u8; 3]) {
        let n = ((b.0 - a.0).abs().max((b.1 - a.1).abs()) as i32).clamp(1, 4000);
        for k in 0..=n {
            let t = k as f32 / n as f32;
            self.put((a.0 + (b.0 - a.0) * t) as i32, (a.1 + (b.1 - a.1) * t) as i32, c);
        }
    }
}

/// Draws `rec`'s first `n_pairs` pairs over view `rec.view` of the object in `dir`.
pub fn draw(dir: &Path, obj: &Object, rec: &ViewRecord, n_pairs: usize, out: &Path) -> Result<()> {
    let name = format!("view_{:03}", rec.view);
    let vb = std::fs::read(dir.join("views").join(format!("{name}.safetensors")))?;
    let vst = SafeTensors::deserialize(&vb)?;
    let cam: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("views").join(format!("{name}_camera.json")))?)?;
    let k: Intrinsics = serde_json::from_value(cam)?;
    let c2w = mats(&f32s(&vst, "camera_pose")?)[0];
    let w2c = rigid_inverse(c2w);
    let mask = vst.tensor("mask").context("mask")?.data().to_vec();
    let (mut u0, mut v0, mut u1, mut v1) = (k.width as f32, k.height as f32, 0.0f32, 0.0f32);
    for (i, &m) in mask.iter().enumerate() {
        if m > 0 {
            let (u, v) = ((i as u32 % k.width) as f32, (i as u32 / k.width) as f32);
            (u0, v0, u1, v1) = (u0.min(u), v0.min(v), u1.max(u + 1.0), v1.max(v + 1.0));
        }
    }
    if u1 <= u0 {
        (u0, v0, u1, v1) = (0.0, 0.0, k.width as f32, k.height as f32);
    }
    let margin = 0.3 * (u1 - u0).max(v1 - v0) + 8.0;
    let (u0, v0, u1, v1) = (u0 - margin, v0 - margin, u1 + margin, v1 + margin);
    let s = (640.0 / (u1 - u0)).min(480.0 / (v1 - v0)).max(1.0);
    let proj = |p: Vec3| k.project(w2c.transform_point3(p)).map(|(u, v)| ((u - u0) * s, (v - v0) * s));
    let rgb = image::open(dir.join("views").join(format!("{name}_rgb.png")))?.to_rgb8();
    let (w, h) = (((u1 - u0) * s) as i32, ((v1 - v0) * s) as i32);
    let mut cv = Canvas { w, h, px: vec![0; (3 * w * h) as usize] };
    for y in 0..h {
        for x in 0..w {
            let (u, v) = (u0 + x as f32 / s, v0 + y as f32 / s);
            if u >= 0.0 && v >= 0.0 && (u as u32) < k.width && (v as u32) < k.height {
                let p = rgb.get_pixel(u as u32, v as u32).0;
                cv.put(x, y, [p[0] / 2, p[1] / 2, p[2] / 2]);
            }
        }
    }
    for c in f32s(&vst, "cloud")?.chunks_exact(3) {
        if let Some((u, v)) = proj(Vec3::new(c[0], c[1], c[2])) {
            cv.put(u as i32, v as i32, [200, 200, 200]);
        }
    }
    let g = &obj.gripper;
    let boxes = g.collision_boxes(g.max_width);
    // worst first so good pairs are drawn on top
    let mut pairs: Vec<_> = rec.pairs.iter().take(n_pairs).collect();
    pairs.sort_by_key(|p| (p.outcome.fc && !p.outcome.pc) as u8);
    for p in pairs {
        let col = match (p.outcome.fc, p.outcome.pc) {
            (true, false) => [0, 230, 60],
            (true, true) => [250, 220, 0],
            (false, false) => [240, 40, 40],
            (false, true) => [230, 0, 230],
        };
        let poses: [Mat4; 2] = [from_row_major(p.a), from_row_major(p.b)];
        for pose in poses {
            for (bp, c) in &boxes {
                let hx = c.half_extents;
                let corner = |m: usize| {
                    let l = Vec3::new(
                        if m & 1 == 0 { -hx.x } else { hx.x },
                        if m & 2 == 0 { -hx.y } else { hx.y },
                        if m & 4 == 0 { -hx.z } else { hx.z },
                    );
                    pose.transform_point3(bp.transform_point(l))
                };
                for a in 0..8usize {
                    for bit in [1usize, 2, 4] {
                        if a & bit == 0 {
                            if let (Some(pa), Some(pb)) = (proj(corner(a)), proj(corner(a | bit))) {
                                cv.line(pa, pb, col);
                            }
                        }
                    }
                }
            }
        }
        let (ca, cb) = (grasp_centre(poses[0], g.depth), grasp_centre(poses[1], g.depth));
        if let (Some(a), Some(b)) = (proj(ca), proj(cb)) {
            cv.line(a, b, col);
        }
        if let (Some(gs), Some(m)) = (p.gs, proj(0.5 * (ca + cb))) {
            cv.square(m.0, m.1, 3, if gs { [255, 255, 255] } else { [0, 0, 0] });
        }
    }
    image::RgbImage::from_raw(w as u32, h as u32, cv.px)
        .context("canvas")?
        .save(out)
        .with_context(|| format!("writing {}", out.display()))?;
    Ok(())
}
