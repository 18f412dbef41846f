//! Procedural large objects of the paper's real-world categories (SPEC §7),
//! built as unions of [`PrimSpec`]s, resting on the floor (`z = 0`), centred
//! on the z axis, z up, metres. Thin graspable parts (rims, lips, edges,
//! legs, bars, handles) are 4–40 mm; bodies, solid boxes and thick table legs
//! are wider than the gripper's 85 mm opening.
//!
//! Entry point: [`build`] (category + RNG → primitives); [`CATEGORIES`].

use crate::rng::Rng;
use crate::solid::PrimSpec;
use glam::{Quat, Vec3};
use std::f32::consts::{PI, TAU};

/// Every procedural category, in the order `generate` cycles through them.
pub const CATEGORIES: &[&str] =
    &["box", "crate", "tray", "bucket", "bucket_handle", "stool", "chair", "table", "monitor", "toolbox", "basket"];

fn bx(c: Vec3, h: Vec3) -> PrimSpec {
    PrimSpec::Cuboid { center: c.into(), half_extents: h.into(), rotation: [0.0, 0.0, 0.0, 1.0] }
}

fn bx_rot(c: Vec3, h: Vec3, q: Quat) -> PrimSpec {
    PrimSpec::Cuboid { center: c.into(), half_extents: h.into(), rotation: q.to_array() }
}

fn cyl(c: Vec3, axis: Vec3, r: f32, hh: f32) -> PrimSpec {
    PrimSpec::Cylinder { center: c.into(), axis: axis.into(), radius: r, half_height: hh }
}

fn cap(a: Vec3, b: Vec3, r: f32) -> PrimSpec {
    PrimSpec::Capsule { a: a.into(), b: b.into(), radius: r }
}

fn v(x: f32, y: f32, z: f32) -> Vec3 {
    Vec3::new(x, y, z)
}

/// Open box: floor plate + four walls of thickness `t`, outer size `l × w × h`.
fn open_box(out: &mut Vec<PrimSpec>, l: f32, w: f32, h: f32, t: f32) {
    out.push(bx(v(0.0, 0.0, 0.5 * t), v(0.5 * l, 0.5 * w, 0.5 * t)));
    for s in [-1.0, 1.0] {
        out.push(bx(v(s * (0.5 * l - 0.5 * t), 0.0, 0.5 * h), v(0.5 * t, 0.5 * w, 0.5 * h)));
        out.push(bx(v(0.0, s * (0.5 * w - 0.5 * t), 0.5 * h), v(0.5 * l - t, 0.5 * t, 0.5 * h)));
    }
}

/// Outward flange of width `fw`, thickness `ft` around the top of an `l × w × h` box.
fn flange(out: &mut Vec<PrimSpec>, l: f32, w: f32, h: f32, fw: f32, ft: f32) {
    let z = h - 0.5 * ft;
    for s in [-1.0, 1.0] {
        out.push(bx(v(s * (0.5 * l + 0.5 * fw), 0.0, z), v(0.5 * fw, 0.5 * w + fw, 0.5 * ft)));
        out.push(bx(v(0.0, s * (0.5 * w + 0.5 * fw), z), v(0.5 * l, 0.5 * fw, 0.5 * ft)));
    }
}

/// Closed ring of `n` capsules of radius `r` on a circle of radius `rad` at height `z`.
fn ring(out: &mut Vec<PrimSpec>, rad: f32, z: f32, r: f32, n: usize) {
    for k in 0..n {
        let (a0, a1) = (TAU * k as f32 / n as f32, TAU * (k + 1) as f32 / n as f32);
        out.push(cap(v(rad * a0.cos(), rad * a0.sin(), z), v(rad * a1.cos(), rad * a1.sin(), z), r));
    }
}

/// Primitives of one object of `category`. Unknown categories are an error.
pub fn build(category: &str, rng: &mut Rng) -> Result<Vec<PrimSpec>, String> {
    let mut o = Vec::new();
    match category {
        "box" => {
            // Storage box with an overhanging lid (thin lip) and optional side bars.
            let l = rng.range(0.25, 0.6);
            let w = rng.range(0.2, l.min(0.45));
            let h = rng.range(0.15, 0.4);
            let ov = rng.range(0.012, 0.03);
            let tl = rng.range(0.006, 0.02);
            o.push(bx(v(0.0, 0.0, 0.5 * (h - tl)), v(0.5 * l - ov, 0.5 * w - ov, 0.5 * (h - tl))));
            o.push(bx(v(0.0, 0.0, h - 0.5 * tl), v(0.5 * l, 0.5 * w, 0.5 * tl)));
            if rng.chance(0.5) {
                let r = rng.range(0.006, 0.012);
                let (x0, x1) = (0.5 * l - ov, 0.5 * l - ov + 0.035);
                let z = 0.6 * (h - tl);
                for s in [-1.0, 1.0] {
                    o.push(cap(v(s * x1, -0.06, z), v(s * x1, 0.06, z), r));
                    for y in [-0.06, 0.06] {
                        o.push(cap(v(s * (x0 - 0.005), y, z), v(s * x1, y, z), r));
                    }
                }
            }
        }
        "crate" => {
            let l = rng.range(0.35, 0.7);
            let w = rng.range(0.25, l.min(0.5));
            let h = rng.range(0.15, 0.4);
            let t = rng.range(0.004, 0.015);
            open_box(&mut o, l, w, h, t);
            if rng.chance(0.5) {
                flange(&mut o, l, w, h, rng.range(0.01, 0.02), rng.range(0.004, 0.01));
            }
        }
        "tray" => {
            let l = rng.range(0.3, 0.65);
            let w = rng.range(0.22, l.min(0.45));
            let h = rng.range(0.03, 0.08);
            let t = rng.range(0.004, 0.012);
            open_box(&mut o, l, w, h, t);
            if rng.chance(0.4) {
                let r = rng.range(0.006, 0.01);
                let z = 0.6 * h;
                for s in [-1.0, 1.0] {
                    let x = s * (0.5 * l + 0.03);
                    o.push(cap(v(x, -0.07, z), v(x, 0.07, z), r));
                    for y in [-0.07, 0.07] {
                        o.push(cap(v(s * (0.5 * l - 0.003), y, z), v(x, y, z), r));
                    }
                }
            }
        }
        "bucket" | "bucket_handle" => {
            let rad = rng.range(0.12, 0.22);
            let h = rng.range(0.22, 0.42);
            let t = rng.range(0.004, 0.01);
            let n = 24;
            let half_w = rad * (PI / n as f32).tan() + 0.5 * t;
            for k in 0..n {
                let a = TAU * k as f32 / n as f32;
                let c = (rad - 0.5 * t) * v(a.cos(), a.sin(), 0.0) + v(0.0, 0.0, 0.5 * h);
                o.push(bx_rot(c, v(0.5 * t, half_w, 0.5 * h), Quat::from_rotation_z(a)));
            }
            o.push(cyl(v(0.0, 0.0, 0.5 * t), Vec3::Z, rad - 0.5 * t, 0.5 * t));
            let bead = rng.range(0.004, 0.008);
            if rng.chance(0.6) {
                ring(&mut o, rad, h - bead, bead, 24);
            }
            if category == "bucket_handle" {
                let r = rng.range(0.004, 0.008);
                let rise = rng.range(0.6, 0.9) * rad;
                let seg = 10;
                let pt = |k: usize| {
                    let phi = PI * k as f32 / seg as f32;
                    v(rad * phi.cos(), 0.0, h - 0.03 + rise * phi.sin())
                };
                for k in 0..seg {
                    o.push(cap(pt(k), pt(k + 1), r));
                }
            }
        }
        "stool" => {
            let rs = rng.range(0.14, 0.22);
            let ts = rng.range(0.02, 0.04);
            let hs = rng.range(0.4, 0.7);
            o.push(cyl(v(0.0, 0.0, hs - 0.5 * ts), Vec3::Z, rs, 0.5 * ts));
            let n = if rng.chance(0.5) { 3 } else { 4 };
            let lr = rng.range(0.012, 0.022);
            let spread = rng.range(0.85, 1.15);
            let a0 = rng.range(0.0, TAU);
            let mut feet = Vec::new();
            for k in 0..n {
                let a = a0 + TAU * k as f32 / n as f32;
                let d = v(a.cos(), a.sin(), 0.0);
                let top = d * 0.7 * rs + v(0.0, 0.0, hs - ts);
                let foot = d * spread * rs + v(0.0, 0.0, lr);
                o.push(cap(foot, top, lr));
                feet.push((foot, top));
            }
            if rng.chance(0.6) {
                let f = 0.35;
                let rr = rng.range(0.008, 0.014);
                for k in 0..n {
                    let (a, b) = (feet[k], feet[(k + 1) % n]);
                    o.push(cap(a.0.lerp(a.1, f), b.0.lerp(b.1, f), rr));
                }
            }
        }
        "chair" => {
            let s = rng.range(0.38, 0.5);
            let ts = rng.range(0.02, 0.04);
            let hs = rng.range(0.42, 0.5);
            let lh = rng.range(0.012, 0.022);
            let hb = rng.range(0.35, 0.5);
            o.push(bx(v(0.0, 0.0, hs - 0.5 * ts), v(0.5 * s, 0.5 * s, 0.5 * ts)));
            for (sx, sy) in [(-1.0, -1.0), (1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)] {
                let (x, y) = (sx * (0.5 * s - lh), sy * (0.5 * s - lh));
                let top = if sy > 0.0 { hs + hb } else { hs - ts };
                o.push(bx(v(x, y, 0.5 * top), v(lh, lh, 0.5 * top)));
            }
            let rt = rng.range(0.015, 0.03);
            let rh = rng.range(0.06, 0.12);
            o.push(bx(v(0.0, 0.5 * s - lh, hs + hb - 0.5 * rh), v(0.5 * s - 2.0 * lh, 0.5 * rt, 0.5 * rh)));
            if rng.chance(0.5) {
                let z = rng.range(0.12, 0.25);
                for sx in [-1.0, 1.0] {
                    o.push(bx(v(sx * (0.5 * s - lh), 0.0, z), v(0.6 * lh, 0.5 * s - 2.0 * lh, 0.6 * lh)));
                }
            }
        }
        "table" => {
            let l = rng.range(0.5, 1.2);
            let w = rng.range(0.4, l.min(0.8));
            let tt = rng.range(0.015, 0.04);
            let h = rng.range(0.4, 0.75);
            let lh = if rng.chance(0.3) { rng.range(0.045, 0.06) } else { rng.range(0.015, 0.03) };
            let inset = rng.range(0.02, 0.06);
            o.push(bx(v(0.0, 0.0, h - 0.5 * tt), v(0.5 * l, 0.5 * w, 0.5 * tt)));
            for (sx, sy) in [(-1.0, -1.0), (1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)] {
                let c = v(sx * (0.5 * l - inset - lh), sy * (0.5 * w - inset - lh), 0.5 * (h - tt));
                o.push(bx(c, v(lh, lh, 0.5 * (h - tt))));
            }
            if rng.chance(0.6) {
                let ah = rng.range(0.05, 0.1);
                let at = rng.range(0.015, 0.025);
                let (xa, ya) = (0.5 * l - inset - lh, 0.5 * w - inset - lh);
                let z = h - tt - 0.5 * ah;
                for s in [-1.0, 1.0] {
                    o.push(bx(v(s * xa, 0.0, z), v(0.5 * at, ya, 0.5 * ah)));
                    o.push(bx(v(0.0, s * ya, z), v(xa, 0.5 * at, 0.5 * ah)));
                }
            }
        }
        "monitor" => {
            let w = rng.range(0.45, 0.7);
            let hp = rng.range(0.28, 0.45);
            let tp = rng.range(0.015, 0.04);
            let z0 = rng.range(0.08, 0.15);
            let bt = rng.range(0.008, 0.02);
            let (bl, bw) = (rng.range(0.2, 0.28), rng.range(0.16, 0.24));
            o.push(bx(v(0.0, 0.0, z0 + 0.5 * hp), v(0.5 * w, 0.5 * tp, 0.5 * hp)));
            if rng.chance(0.7) {
                let bd = rng.range(0.03, 0.06);
                o.push(bx(v(0.0, 0.5 * tp + 0.5 * bd, z0 + 0.45 * hp), v(0.3 * w, 0.5 * bd, 0.3 * hp)));
            }
            o.push(bx(v(0.0, 0.0, 0.5 * bt), v(0.5 * bl, 0.5 * bw, 0.5 * bt)));
            let nw = rng.range(0.03, 0.05);
            let nz = z0 + 0.4 * hp;
            o.push(bx(v(0.0, 0.5 * tp + 0.012, 0.5 * nz), v(nw, 0.012, 0.5 * nz)));
        }
        "toolbox" => {
            let l = rng.range(0.35, 0.6);
            let w = rng.range(0.18, 0.3);
            let h = rng.range(0.15, 0.3);
            o.push(bx(v(0.0, 0.0, 0.5 * h), v(0.5 * l, 0.5 * w, 0.5 * h)));
            let lip = rng.range(0.005, 0.012);
            let ov = rng.range(0.008, 0.015);
            o.push(bx(v(0.0, 0.0, 0.7 * h), v(0.5 * l + ov, 0.5 * w + ov, 0.5 * lip)));
            let r = rng.range(0.01, 0.016);
            let hx = rng.range(0.08, 0.14);
            let hz = rng.range(0.04, 0.07);
            for s in [-1.0, 1.0] {
                o.push(bx(v(s * hx, 0.0, h + 0.5 * hz), v(0.012, 0.012, 0.5 * hz)));
            }
            o.push(cap(v(-hx, 0.0, h + hz), v(hx, 0.0, h + hz), r));
        }
        "basket" => {
            let l = rng.range(0.3, 0.55);
            let w = rng.range(0.22, l.min(0.4));
            let h = rng.range(0.15, 0.3);
            let tb = rng.range(0.005, 0.012);
            o.push(bx(v(0.0, 0.0, 0.5 * tb), v(0.5 * l, 0.5 * w, 0.5 * tb)));
            let rb = rng.range(0.004, 0.008);
            let rr = rng.range(0.006, 0.012);
            let gap = rng.range(0.04, 0.07);
            let (hx, hy) = (0.5 * l - rr, 0.5 * w - rr);
            let corners = [v(-hx, -hy, 0.0), v(hx, -hy, 0.0), v(hx, hy, 0.0), v(-hx, hy, 0.0)];
            for k in 0..4 {
                let (a, b) = (corners[k], corners[(k + 1) % 4]);
                let top = v(0.0, 0.0, h - rr);
                o.push(cap(a + top, b + top, rr));
                o.push(cap(a + 0.5 * top, b + 0.5 * top, rb));
                let n = ((b - a).length() / gap).ceil().max(1.0) as usize;
                for i in 0..n {
                    let p = a.lerp(b, i as f32 / n as f32);
                    o.push(cap(p + v(0.0, 0.0, tb), p + top, rb));
                }
            }
        }
        other => {
            return Err(format!("unknown object category {other:?}; known: {}", CATEGORIES.join(", ")));
        }
    }
    Ok(o)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solid::Solid;

    #[test]
    fn every_category_is_large_and_on_the_floor() {
        for (i, c) in CATEGORIES.iter().enumerate() {
            for k in 0..3 {
                let mut rng = Rng::new(7, (i * 10 + k) as u64);
                let s = Solid::from_prims(&build(c, &mut rng).unwrap()).unwrap();
                let bb = s.aabb();
                let ext = bb.maxs - bb.mins;
                assert!(ext.max_element() >= 0.25 && ext.max_element() <= 1.2, "{c}: extent {ext}");
                assert!(bb.mins.z.abs() < 1e-3, "{c}: bottom at {}", bb.mins.z);
            }
        }
        assert!(build("sofa", &mut Rng::new(0, 0)).is_err());
    }
}
