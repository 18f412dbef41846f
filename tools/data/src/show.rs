//! `show`: draws a view with its partial cloud and a few visible pairs, for a
//! person to check the labels. Picture (cropped around the object's mask, magnified to ~800 × 600): the shaded
//! view; cloud points coloured by graspability label (yellow positive, blue
//! negative, grey ignored); force-test-positive pairs as green gripper
//! wireframes (open at max width), negative pairs red, each pair's two grasp
//! centres joined by a line of its colour, contacts as white dots.

use anyhow::{bail, Context, Result};
use glam::Vec3;
use partialbigrasp::geometry::camera::Intrinsics;
use partialbigrasp::geometry::gripper::GripperConfig;
use partialbigrasp::geometry::se3::{grasp_centre, rigid_inverse};
use safetensors::SafeTensors;
use std::path::Path;

use crate::io::{f32s, i64s, mats, u8s};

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
    fn dot(&mut self, x: f32, y: f32, r: i32, c: [u8; 3]) {
        for dy in -r..=r {
            for dx in -r..=r {
                if dx * dx + dy * dy <= r * r {
                    self.put(x as i32 + dx, y as i32 + dy, c);
                }
            }
        }
    }
    fn line(&mut self, a: (f32, f32), b: (f32, f32), c: [u8; 3]) {
        let n = ((b.0 - a.0).abs().max((b.1 - a.1).abs()) as i32).clamp(1, 4000);
        for k in 0..=n {
            let t = k as f32 / n as f32;
            let (x, y) = (a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t);
            self.put(x as i32, y as i32, c);
            self.put(x as i32 + 1, y as i32, c);
        }
    }
}

/// Draws view `view` of the object in `dir` into `out` (PNG).
pub fn show(dir: &Path, view: usize, out: &Path, n_pairs: usize) -> Result<()> {
    let obj: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("object.json")).with_context(|| format!("no object.json in {}", dir.display()))?,
    )?;
    let gripper: GripperConfig = serde_json::from_value(obj["gripper"].clone()).unwrap_or_default();
    let gbytes = std::fs::read(dir.join("grasps.safetensors")).context("reading grasps.safetensors")?;
    let gst = SafeTensors::deserialize(&gbytes)?;
    let name = format!("view_{view:03}");
    let vpath = dir.join("views").join(format!("{name}.safetensors"));
    if !vpath.exists() {
        bail!("{} has no view {view} ({} missing)", dir.display(), vpath.display());
    }
    let vbytes = std::fs::read(&vpath)?;
    let vst = SafeTensors::deserialize(&vbytes)?;
    let cam: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("views").join(format!("{name}_camera.json")))?)?;
    let k: Intrinsics = serde_json::from_value(cam.clone())?;
    let cam_to_world = mats(&f32s(&vst, "camera_pose")?)[0];
    let w2c = rigid_inverse(cam_to_world);
    let cloud = f32s(&vst, "cloud")?;
    // crop around the object's mask, magnified to about 800 × 600
    let mask = u8s(&vst, "mask")?;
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
    let margin = 0.35 * (u1 - u0).max(v1 - v0) + 8.0;
    let (u0, v0, u1, v1) = (u0 - margin, v0 - margin, u1 + margin, v1 + margin);
    let s = (800.0 / (u1 - u0)).min(600.0 / (v1 - v0)).max(1.0);
    let proj = |p: Vec3| k.project(w2c.transform_point3(p)).map(|(u, v)| ((u - u0) * s, (v - v0) * s));
    let rgb = image::open(dir.join("views").join(format!("{name}_rgb.png")))?.to_rgb8();
    let (w, h) = (((u1 - u0) * s) as i32, ((v1 - v0) * s) as i32);
    let mut cv = Canvas { w, h, px: vec![0; (3 * w * h) as usize] };
    for y in 0..h {
        for x in 0..w {
            let (u, v) = (u0 + x as f32 / s, v0 + y as f32 / s);
            if u >= 0.0 && v >= 0.0 && (u as u32) < k.width && (v as u32) < k.height {
                cv.put(x, y, rgb.get_pixel(u as u32, v as u32).0);
            }
        }
    }
    let labels = u8s(&vst, "gsp_labels")?;
    for (i, c) in cloud.chunks_exact(3).enumerate() {
        let col = match labels[i] {
            1 => [255, 220, 0],
            0 => [40, 90, 255],
            _ => [150, 150, 150],
        };
        if let Some((u, v)) = proj(Vec3::new(c[0], c[1], c[2])) {
            cv.dot(u, v, 1, col);
        }
    }
    let poses = mats(&f32s(&gst, "grasps")?);
    let contacts = f32s(&gst, "contacts")?;
    let pairs = i64s(&gst, "pairs")?;
    let fc = u8s(&gst, "pair_fc")?;
    let vis = u8s(&vst, "pair_visible")?;
    let boxes = gripper.collision_boxes(gripper.max_width);
    let draw = |want: u8, col: [u8; 3], cv: &mut Canvas| {
        let mut drawn = 0;
        for (p, pr) in pairs.chunks_exact(2).enumerate() {
            if drawn >= n_pairs || fc[p] != want || vis[p] != 1 {
                continue;
            }
            drawn += 1;
            let mut centres = Vec::new();
            for &g in pr {
                let pose = poses[g as usize];
                for (bp, c) in &boxes {
                    let hx = c.half_extents;
                    let corner = |k: usize| {
                        let l = Vec3::new(
                            if k & 1 == 0 { -hx.x } else { hx.x },
                            if k & 2 == 0 { -hx.y } else { hx.y },
                            if k & 4 == 0 { -hx.z } else { hx.z },
                        );
                        pose.transform_point3(bp.transform_point(l))
                    };
                    for a in 0..8usize {
                        for bit in [1usize, 2, 4] {
                            let b = a | bit;
                            if b != a {
                                if let (Some(pa), Some(pb)) = (proj(corner(a)), proj(corner(b))) {
                                    cv.line(pa, pb, col);
                                }
                            }
                        }
                    }
                }
                for kk in 0..2 {
                    let o = 6 * g as usize + 3 * kk;
                    if let Some((u, v)) = proj(Vec3::new(contacts[o], contacts[o + 1], contacts[o + 2])) {
                        cv.dot(u, v, 2, [255, 255, 255]);
                    }
                }
                centres.push(grasp_centre(pose, gripper.depth));
            }
            if let (Some(a), Some(b)) = (proj(centres[0]), proj(centres[1])) {
                cv.line(a, b, col);
            }
        }
        drawn
    };
    let np = draw(1, [0, 230, 60], &mut cv);
    let nn = draw(0, [240, 30, 30], &mut cv);
    image::RgbImage::from_raw(w as u32, h as u32, cv.px)
        .context("canvas")?
        .save(out)
        .with_context(|| format!("writing {}", out.display()))?;
    println!("{}: {} cloud points, {np} positive and {nn} negative visible pairs drawn", out.display(), cloud.len() / 3);
    Ok(())
}
