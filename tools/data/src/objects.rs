//! Procedural large objects of the paper's real-world categories (SPEC §7),
//! built as unions of [`PrimSpec`]s, resting on the floor (`z = 0`), centred
//! on the z axis, z up, metres. Thin graspable parts (rims, lips, edges,
//! legs, bars, handles) are 4–40 mm; bodies, solid boxes and thick table legs
//! are wider than the gripper's 85 mm opening.
//!
//! Entry point: [`build`] (category + RNG → primitives); [`CATEGORIES`]
//! (all categories) and [`V1_CATEGORIES`] (the frozen recipe-v1 prefix).

use crate::rng::Rng;
use crate::solid::PrimSpec;
use glam::{Quat, Vec3};
use std::f32::consts::{PI, TAU};

/// Category list of dataset recipe v1 (the dataset the shipped weights were
/// trained on). It must never change: v1 datasets are regenerated from it, and
/// [`CATEGORIES`] starts with exactly these names in this order.
pub const V1_CATEGORIES: &[&str] =
    &["box", "crate", "tray", "bucket", "bucket_handle", "stool", "chair", "table", "monitor", "toolbox", "basket"];

/// Every procedural category, in the order `generate` cycles through them:
/// [`V1_CATEGORIES`] first, then the categories added after v1 (appended only).
pub const CATEGORIES: &[&str] = &[
    "box",
    "crate",
    "tray",
    "bucket",
    "bucket_handle",
    "stool",
    "chair",
    "table",
    "monitor",
    "toolbox",
    "basket",
    // added after recipe v1
    "cabinet",
    "drawer_unit",
    "microwave",
    "shelf",
    "bin_handles",
    "open_box",
];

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

/// Moves primitives rigidly: `p ↦ pivot + q·(p − pivot) + shift`.
fn transform(prims: &mut [PrimSpec], pivot: Vec3, q: Quat, shift: Vec3) {
    let tf = |p: [f32; 3]| -> [f32; 3] { (pivot + q * (Vec3::from(p) - pivot) + shift).into() };
    for p in prims {
        match p {
            PrimSpec::Cuboid { center, rotation, .. } => {
                *center = tf(*center);
                *rotation = (q * Quat::from_array(*rotation)).normalize().to_array();
            }
            PrimSpec::Cylinder { center, axis, .. } => {
                *center = tf(*center);
                *axis = (q * Vec3::from(*axis)).into();
            }
            PrimSpec::Capsule { a, b, .. } => {
                *a = tf(*a);
                *b = tf(*b);
            }
        }
    }
}

/// Bar handle on a plate face through `p` with outward normal `n`: a capsule
/// of radius `r` from `p − half·along` to `p + half·along`, its surface `gap`
/// off the face, on two cylinder posts rooted 4 mm inside the plate.
fn bar_handle(out: &mut Vec<PrimSpec>, p: Vec3, n: Vec3, along: Vec3, half: f32, r: f32, gap: f32) {
    let (off, embed) = (gap + r, 0.004);
    out.push(cap(p + n * off - along * half, p + n * off + along * half, r));
    for s in [-1.0, 1.0] {
        let base = p + along * (s * half);
        out.push(cyl(base + n * (0.5 * (off - embed)), n, 0.7 * r, 0.5 * (off + embed)));
    }
}

/// Knob on a plate face through `p` (outward normal `n`): a stem 20–30 mm
/// long carrying a disc head of radius 12–20 mm.
fn knob(out: &mut Vec<PrimSpec>, p: Vec3, n: Vec3, rng: &mut Rng) {
    let (rs, ls) = (rng.range(0.005, 0.008), rng.range(0.02, 0.03));
    let (rk, tk) = (rng.range(0.012, 0.02), rng.range(0.01, 0.015));
    let (embed, lap) = (0.004, 0.002);
    out.push(cyl(p + n * (0.5 * (ls + lap - embed)), n, rs, 0.5 * (ls + lap + embed)));
    out.push(cyl(p + n * (ls + 0.5 * tk), n, rk, 0.5 * tk));
}

/// Carcass of outer size `w` (x) × `d` (y) × `h` (z) standing at `z0`, plates
/// of thickness `t`: two sides, top, bottom, back (+y); the front (−y) is open.
fn carcass(out: &mut Vec<PrimSpec>, w: f32, d: f32, h: f32, z0: f32, t: f32) {
    for s in [-1.0, 1.0] {
        out.push(bx(v(s * (0.5 * w - 0.5 * t), 0.0, z0 + 0.5 * h), v(0.5 * t, 0.5 * d, 0.5 * h)));
    }
    for z in [z0 + 0.5 * t, z0 + h - 0.5 * t] {
        out.push(bx(v(0.0, 0.0, z), v(0.5 * w - t, 0.5 * d, 0.5 * t)));
    }
    out.push(bx(v(0.0, 0.5 * d - 0.5 * t, z0 + 0.5 * h), v(0.5 * w - t, 0.5 * t, 0.5 * h - t)));
}

/// Optional base under a `w × d` carcass: four short cylinder feet (30 %), a
/// plinth set back from the front and sides (25 %), or nothing. Returns its height.
fn carcass_base(out: &mut Vec<PrimSpec>, w: f32, d: f32, rng: &mut Rng) -> f32 {
    if rng.chance(0.3) {
        let fh = rng.range(0.02, 0.08);
        let fr = rng.range(0.012, 0.025);
        let inset = fr + rng.range(0.005, 0.03);
        for (sx, sy) in [(-1.0, -1.0), (1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)] {
            out.push(cyl(v(sx * (0.5 * w - inset), sy * (0.5 * d - inset), 0.5 * fh), Vec3::Z, fr, 0.5 * fh));
        }
        fh
    } else if rng.chance(0.35) {
        let ph = rng.range(0.04, 0.1);
        let (front, side) = (rng.range(0.02, 0.05), rng.range(0.0, 0.02));
        out.push(bx(v(0.0, 0.5 * front, 0.5 * ph), v(0.5 * w - side, 0.5 * (d - front), 0.5 * ph)));
        ph
    } else {
        0.0
    }
}

/// Worktop plate of thickness `tt` on a `w × d` carcass whose top is at `z`,
/// overhanging the sides by `side` and the front (−y) by `front`.
fn worktop(out: &mut Vec<PrimSpec>, w: f32, d: f32, z: f32, tt: f32, side: f32, front: f32) {
    out.push(bx(v(0.0, -0.5 * front, z + 0.5 * tt), v(0.5 * w + side, 0.5 * (d + front), 0.5 * tt)));
}

/// Pair of side handles on opposite walls (directions `a_c = 0` and `π` about
/// z) of a bin, at height `z`: a bar of radius `r` along the wall's tangent,
/// `±half` either side of the centre line, its axis at `reach` from the z axis,
/// held by two legs from the wall's mid-surface (at `anchor` along the
/// outward direction): cylinders (U handle) or, with `ribs = Some((thickness,
/// height))`, vertical plates hanging below the bar (cut-out style).
fn side_handles(out: &mut Vec<PrimSpec>, anchor: f32, reach: f32, half: f32, z: f32, r: f32, ribs: Option<(f32, f32)>) {
    for a_c in [0.0, PI] {
        let q = Quat::from_rotation_z(a_c);
        let (n, tau) = (q * Vec3::X, q * Vec3::Y);
        let up = v(0.0, 0.0, z);
        out.push(cap(n * reach - tau * half + up, n * reach + tau * half + up, r));
        for s in [-1.0, 1.0] {
            let mid = n * (0.5 * (anchor + reach)) + tau * (s * half);
            match ribs {
                None => out.push(cyl(mid + up, n, 0.7 * r, 0.5 * (reach - anchor))),
                Some((rt, rh)) => {
                    out.push(bx_rot(mid + v(0.0, 0.0, z - 0.5 * rh), v(0.5 * (reach - anchor), 0.5 * rt, 0.5 * rh), q));
                }
            }
        }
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
        "cabinet" => {
            // Closed carcass with one or two overlay doors (one sometimes open
            // about its hinge edge on two barrel hinges, showing an inner
            // shelf sometimes), a bar or knob on each door, sometimes an
            // overhanging worktop, feet or a plinth.
            let w = rng.range(0.35, 0.8);
            let d = rng.range(0.3, 0.5);
            let h = rng.range(0.4, 0.9);
            let t = rng.range(0.012, 0.025);
            let td = rng.range(0.015, 0.025);
            let z0 = carcass_base(&mut o, w, d, rng);
            carcass(&mut o, w, d, h, z0, t);
            if rng.chance(0.6) {
                worktop(&mut o, w, d, z0 + h, rng.range(0.015, 0.035), rng.range(0.02, 0.05), td + rng.range(0.02, 0.04));
            }
            let nd = if w > 0.6 || (w > 0.45 && rng.chance(0.5)) { 2 } else { 1 };
            let dw = if nd == 2 { 0.5 * (w - 0.003) } else { w };
            let hinge_right = rng.chance(0.5);
            let open = if rng.chance(0.5) { Some(rng.below(nd)) } else { None };
            if open.is_some() && rng.chance(0.6) {
                let zs = z0 + rng.range(0.35, 0.65) * h;
                let set = rng.range(0.0, 0.03);
                o.push(bx(v(0.0, 0.5 * (set - t), zs), v(0.5 * w - t, 0.5 * (d - t - set), 0.5 * t)));
            }
            let bar = rng.chance(0.7);
            let (r, standoff) = (rng.range(0.01, 0.015), rng.range(0.02, 0.03));
            let hl = rng.range(0.06, 0.16).min(0.3 * h);
            let zh = z0 + rng.range(0.4, 0.6) * h;
            // handle axis this far from the door's free edge (two doors: handles ≥ 14 cm apart)
            let edge = if nd == 2 { rng.range(0.07, 0.1) } else { rng.range(0.03, 0.06) };
            for k in 0..nd {
                // s: side of the hinge edge (x = s·w/2)
                let s = if nd == 2 {
                    if k == 0 {
                        -1.0
                    } else {
                        1.0
                    }
                } else if hinge_right {
                    1.0
                } else {
                    -1.0
                };
                let mut door = vec![bx(v(s * (0.5 * w - 0.5 * dw), -0.5 * d - 0.5 * td, z0 + 0.5 * h), v(0.5 * dw, 0.5 * td, 0.5 * h))];
                let p = v(s * (0.5 * w - dw + edge), -0.5 * d - td, zh);
                if bar {
                    bar_handle(&mut door, p, -Vec3::Y, Vec3::Z, hl, r, standoff);
                } else {
                    knob(&mut door, p, -Vec3::Y, rng);
                }
                if open == Some(k) {
                    let ang = rng.range(20.0f32, 100.0).to_radians();
                    let hinge = v(s * 0.5 * w, -0.5 * d, 0.0);
                    transform(&mut door, hinge, Quat::from_rotation_z(s * ang), Vec3::ZERO);
                    let rb = rng.range(0.005, 0.008);
                    for f in [0.12, 0.88] {
                        door.push(cyl(hinge + v(0.0, 0.0, z0 + f * h), Vec3::Z, rb, 0.025));
                    }
                }
                o.extend(door);
            }
        }
        "drawer_unit" => {
            // Carcass with 2–4 stacked drawer fronts, each with a bar or a
            // recessed lip (top of the front set back, a thin lip sticking out
            // above the recess); sometimes one drawer pulled out 5–25 cm,
            // showing its box (sides, bottom, back) sliding along the carcass
            // sides; sometimes an overhanging top.
            let w = rng.range(0.35, 0.8);
            let d = rng.range(0.3, 0.5);
            let h = rng.range(0.4, 0.9);
            let t = rng.range(0.012, 0.025);
            let z0 = carcass_base(&mut o, w, d, rng);
            carcass(&mut o, w, d, h, z0, t);
            let tf = rng.range(0.015, 0.025);
            if rng.chance(0.6) {
                worktop(&mut o, w, d, z0 + h, rng.range(0.015, 0.035), rng.range(0.02, 0.05), tf + rng.range(0.02, 0.04));
            }
            let n = 2 + rng.below(3);
            let gap = 0.003;
            let fh = (h - (n - 1) as f32 * gap) / n as f32;
            let bar = rng.chance(0.65);
            let (r, standoff) = (rng.range(0.01, 0.015), rng.range(0.025, 0.04));
            let hl = rng.range(0.06, 0.16).min(0.35 * w);
            let (gh, lt, ext) = (rng.range(0.02, 0.035), rng.range(0.008, 0.014), rng.range(0.03, 0.045));
            let lw = rng.range(0.25, 0.48) * w;
            let pulled = if rng.chance(0.5) { Some(rng.below(n)) } else { None };
            let dd = d - t - 0.02;
            let pull = rng.range(0.05, 0.25).min(dd - 0.05);
            let tb = rng.range(0.008, 0.015);
            let yf = -0.5 * d;
            for k in 0..n {
                let zb = z0 + k as f32 * (fh + gap);
                let zt = zb + fh;
                let mut dr = Vec::new();
                if bar {
                    dr.push(bx(v(0.0, yf - 0.5 * tf, zb + 0.5 * fh), v(0.5 * w, 0.5 * tf, 0.5 * fh)));
                    bar_handle(&mut dr, v(0.0, yf - tf, zb + 0.5 * fh), -Vec3::Y, Vec3::X, hl, r, standoff);
                } else {
                    let tr = 0.4 * tf;
                    dr.push(bx(v(0.0, yf - 0.5 * tf, zb + 0.5 * (fh - gh)), v(0.5 * w, 0.5 * tf, 0.5 * (fh - gh))));
                    dr.push(bx(v(0.0, yf - 0.5 * tr, zt - 0.5 * gh), v(0.5 * w, 0.5 * tr, 0.5 * gh)));
                    let depth = tf - tr + ext;
                    dr.push(bx(v(0.0, yf - tr - 0.5 * depth, zt - 0.5 * lt), v(lw, 0.5 * depth, 0.5 * lt)));
                }
                if pulled == Some(k) {
                    transform(&mut dr, Vec3::ZERO, Quat::IDENTITY, v(0.0, -pull, 0.0));
                    let y0 = yf - pull;
                    let (bot, top) = ((zb + 0.005).max(z0 + t + 0.002), (zt - 0.015).min(z0 + h - t - 0.005));
                    let (hb, yc) = (top - bot, y0 + 0.5 * dd);
                    for s in [-1.0, 1.0] {
                        dr.push(bx(v(s * (0.5 * w - t - 0.5 * tb), yc, bot + 0.5 * hb), v(0.5 * tb, 0.5 * dd, 0.5 * hb)));
                    }
                    dr.push(bx(v(0.0, yc, bot + 0.5 * tb), v(0.5 * w - t - tb, 0.5 * dd, 0.5 * tb)));
                    dr.push(bx(v(0.0, y0 + dd - 0.5 * tb, bot + 0.5 * hb), v(0.5 * w - t - tb, 0.5 * tb, 0.5 * hb)));
                }
                o.extend(dr);
            }
        }
        "microwave" => {
            // Closed box on four small feet, door plate on the front with a
            // vertical bar or a grip ridge on its free edge, control panel
            // strip beside it; 30 %: an oven (taller and wider, full-width door
            // with a horizontal bar near its top, panel strip with knobs above).
            let oven = rng.chance(0.3);
            let (w, d, h) = if oven {
                (rng.range(0.55, 0.8), rng.range(0.45, 0.6), rng.range(0.5, 0.9))
            } else {
                (rng.range(0.4, 0.6), rng.range(0.3, 0.45), rng.range(0.25, 0.35))
            };
            let fh = rng.range(0.008, 0.02);
            let fr = rng.range(0.01, 0.02);
            let inset = fr + rng.range(0.01, 0.03);
            for (sx, sy) in [(-1.0, -1.0), (1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)] {
                o.push(cyl(v(sx * (0.5 * w - inset), sy * (0.5 * d - inset), 0.5 * fh), Vec3::Z, fr, 0.5 * fh));
            }
            let z0 = fh;
            o.push(bx(v(0.0, 0.0, z0 + 0.5 * h), v(0.5 * w, 0.5 * d, 0.5 * h)));
            let td = rng.range(0.01, 0.02);
            let tp = rng.range(0.004, 0.012);
            let m = rng.range(0.008, 0.02);
            let yf = -0.5 * d;
            let (r, standoff) = (rng.range(0.01, 0.015), rng.range(0.025, 0.04));
            if oven {
                let ph = rng.range(0.06, 0.1);
                let zp = z0 + h - ph;
                let zd = zp - 0.004;
                o.push(bx(v(0.0, yf - 0.5 * tp, zp + 0.5 * (ph - m)), v(0.5 * w - m, 0.5 * tp, 0.5 * (ph - m))));
                o.push(bx(v(0.0, yf - 0.5 * td, 0.5 * (z0 + m + zd)), v(0.5 * w - m, 0.5 * td, 0.5 * (zd - z0 - m))));
                let hl = rng.range(0.3, 0.42) * w;
                let zb = zd - rng.range(0.03, 0.05);
                bar_handle(&mut o, v(0.0, yf - td, zb), -Vec3::Y, Vec3::X, hl, r, standoff);
                let nk = 2 + rng.below(4);
                for i in 0..nk {
                    let x = (-0.5 + (i as f32 + 0.5) / nk as f32) * 0.8 * (w - 2.0 * m);
                    knob(&mut o, v(x, yf - tp, zp + 0.5 * (ph - m)), -Vec3::Y, rng);
                }
            } else {
                let pw = rng.range(0.08, 0.13);
                let (xl, xr) = (-0.5 * w + m, 0.5 * w - pw - 0.004);
                let (zlo, zhi) = (z0 + m, z0 + h - m);
                let zc = 0.5 * (zlo + zhi);
                o.push(bx(v(0.5 * (xl + xr), yf - 0.5 * td, zc), v(0.5 * (xr - xl), 0.5 * td, 0.5 * (zhi - zlo))));
                o.push(bx(v(0.5 * (w - pw - m), yf - 0.5 * tp, zc), v(0.5 * (pw - m), 0.5 * tp, 0.5 * (zhi - zlo))));
                if rng.chance(0.5) {
                    let hl = (rng.range(0.35, 0.45) * (zhi - zlo)).min(0.5 * (zhi - zlo) - r - 0.004);
                    bar_handle(&mut o, v(xr - rng.range(0.025, 0.04), yf - td, zc), -Vec3::Y, Vec3::Z, hl, r, standoff);
                } else {
                    let (rt, pr, hr) = (rng.range(0.008, 0.015), rng.range(0.035, 0.05), rng.range(0.6, 0.9) * (zhi - zlo));
                    o.push(bx(v(xr - 0.5 * rt, yf - td - 0.5 * pr + 0.001, zc), v(0.5 * rt, 0.5 * pr + 0.001, 0.5 * hr)));
                }
            }
        }
        "shelf" => {
            // Open-front frame: two sides, top, bottom (sometimes raised on a
            // kick board), 1–3 intermediate shelves, optional thin back panel.
            let w = rng.range(0.4, 0.9);
            let d = rng.range(0.2, 0.4);
            let h = rng.range(0.4, 1.0);
            let t = rng.range(0.012, 0.025);
            for s in [-1.0, 1.0] {
                o.push(bx(v(s * (0.5 * w - 0.5 * t), 0.0, 0.5 * h), v(0.5 * t, 0.5 * d, 0.5 * h)));
            }
            o.push(bx(v(0.0, 0.0, h - 0.5 * t), v(0.5 * w - t, 0.5 * d, 0.5 * t)));
            let kick = if rng.chance(0.4) { rng.range(0.03, 0.08) } else { 0.0 };
            o.push(bx(v(0.0, 0.0, kick + 0.5 * t), v(0.5 * w - t, 0.5 * d, 0.5 * t)));
            if kick > 0.0 {
                let ki = rng.range(0.0, 0.02);
                o.push(bx(v(0.0, -0.5 * d + ki + 0.5 * t, 0.5 * kick), v(0.5 * w - t, 0.5 * t, 0.5 * kick)));
            }
            let tb = if rng.chance(0.5) { rng.range(0.004, 0.01) } else { 0.0 };
            if tb > 0.0 {
                o.push(bx(v(0.0, 0.5 * d - 0.5 * tb, 0.5 * (kick + h)), v(0.5 * w - t, 0.5 * tb, 0.5 * (h - kick))));
            }
            let ns = 1 + rng.below(3);
            let (zlo, zhi) = (kick + t, h - t);
            let pitch = (zhi - zlo) / (ns + 1) as f32;
            for k in 0..ns {
                let zc = zlo + pitch * ((k + 1) as f32 + rng.range(-0.15, 0.15));
                let si = rng.range(0.0, 0.02);
                o.push(bx(v(0.0, 0.5 * (si - tb), zc), v(0.5 * w - t, 0.5 * (d - si - tb), 0.5 * t)));
            }
        }
        "bin_handles" => {
            // Open bin with a side handle on each of two opposite walls: a U
            // bar on cylinder legs, or a cut-out-style bar on vertical ribs.
            // 60 % a rectangular bin (rim flange sometimes), else a tapered
            // round bin of 24 wall segments (bead rim sometimes).
            let hr = rng.range(0.007, 0.012);
            let ribs = if rng.chance(0.5) { Some((rng.range(0.006, 0.012), rng.range(0.03, 0.05))) } else { None };
            let gap = if ribs.is_some() { rng.range(0.02, 0.035) } else { rng.range(0.025, 0.04) };
            let drop = rng.range(0.03, 0.06);
            if rng.chance(0.6) {
                let l = rng.range(0.3, 0.6);
                let w = rng.range(0.22, l.min(0.45));
                let h = rng.range(0.2, 0.45);
                let t = rng.range(0.004, 0.012);
                open_box(&mut o, l, w, h, t);
                if rng.chance(0.5) {
                    flange(&mut o, l, w, h, rng.range(0.008, 0.02), rng.range(0.004, 0.01));
                }
                let half = rng.range(0.05, 0.09).min(0.5 * w - t - 0.02);
                side_handles(&mut o, 0.5 * l - 0.5 * t, 0.5 * l + gap + hr, half, h - drop, hr, ribs);
            } else {
                let rb = rng.range(0.12, 0.2);
                let rt = rb * rng.range(1.05, 1.25);
                let h = rng.range(0.22, 0.45);
                let t = rng.range(0.004, 0.01);
                let n = 24;
                // wall plates tilted outward by `alpha`, lifted by `dz` so their lowest edge is at z = 0
                let alpha = ((rt - rb) / h).atan();
                let len = (h * h + (rt - rb) * (rt - rb)).sqrt();
                let dz = 0.5 * t * alpha.sin();
                let half_w = rt * (PI / n as f32).tan() + 0.5 * t;
                let rmid = 0.5 * (rb + rt) - 0.5 * t;
                for k in 0..n {
                    let a = TAU * k as f32 / n as f32;
                    let q = Quat::from_rotation_z(a) * Quat::from_rotation_y(alpha);
                    let c = rmid * v(a.cos(), a.sin(), 0.0) + v(0.0, 0.0, 0.5 * h + dz);
                    o.push(bx_rot(c, v(0.5 * t, half_w, 0.5 * len), q));
                }
                o.push(cyl(v(0.0, 0.0, 0.5 * t), Vec3::Z, rb - 0.5 * t, 0.5 * t));
                if rng.chance(0.5) {
                    let bead = rng.range(0.004, 0.008);
                    ring(&mut o, rt, h - bead, bead, n);
                }
                let z = h - drop;
                let rm = (rb - 0.5 * t) + (rt - rb) * z / h;
                let half = rng.range(0.05, 0.08);
                // the legs start on the wall's mid-surface polygon at tangent offset ±half
                let anchor = (0..n)
                    .map(|k| TAU * k as f32 / n as f32)
                    .filter(|a| a.cos() > 0.1)
                    .map(|a| (rm - half * a.sin()) / a.cos())
                    .fold(f32::INFINITY, f32::min);
                side_handles(&mut o, anchor, rm + 0.5 * t + gap + hr, half, z, hr, ribs);
            }
        }
        "open_box" => {
            // Cardboard box: thin walls, 1–4 top flaps folded outward about
            // their hinge edges at random angles (kept above the floor), the
            // other flaps upright (±10°) or missing.
            let l = rng.range(0.25, 0.6);
            let w = rng.range(0.2, l);
            let h = rng.range(0.15, 0.45);
            let t = rng.range(0.003, 0.008);
            open_box(&mut o, l, w, h, t);
            let fl = rng.range(0.3, 0.45) * w;
            let nf = 1 + rng.below(4);
            let mut order = [0usize, 1, 2, 3];
            rng.shuffle(&mut order);
            let max_out = (-(h - 0.02) / fl).max(-1.0).acos().min(150.0f32.to_radians());
            for (i, &k) in order.iter().enumerate() {
                let ang = if i < nf {
                    rng.range(20.0f32.to_radians(), max_out)
                } else if rng.chance(0.3) {
                    continue;
                } else {
                    rng.range(-10.0f32, 10.0).to_radians()
                };
                let (n, half, reach) = match k {
                    0 => (Vec3::X, v(0.5 * t, 0.5 * w - 0.001, 0.5 * fl), 0.5 * l),
                    1 => (-Vec3::X, v(0.5 * t, 0.5 * w - 0.001, 0.5 * fl), 0.5 * l),
                    2 => (Vec3::Y, v(0.5 * l - t - 0.001, 0.5 * t, 0.5 * fl), 0.5 * w),
                    _ => (-Vec3::Y, v(0.5 * l - t - 0.001, 0.5 * t, 0.5 * fl), 0.5 * w),
                };
                // hinge on the wall's mid-surface at its top edge; rotating about Z × n tips the flap towards n
                let hinge = n * (reach - 0.5 * t) + v(0.0, 0.0, h);
                let q = Quat::from_axis_angle(Vec3::Z.cross(n), ang);
                o.push(bx_rot(hinge + q * v(0.0, 0.0, 0.5 * fl), half, q));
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

    /// Categories added after recipe v1, in `CATEGORIES` order.
    const NEW: &[&str] = &["cabinet", "drawer_unit", "microwave", "shelf", "bin_handles", "open_box"];

    #[test]
    fn v1_categories_are_a_frozen_prefix() {
        assert_eq!(V1_CATEGORIES.len(), 11);
        assert_eq!(&CATEGORIES[..V1_CATEGORIES.len()], V1_CATEGORIES);
        assert_eq!(&CATEGORIES[V1_CATEGORIES.len()..], NEW);
    }

    /// True when the primitives form one connected union (touching within 0.1 mm).
    fn connected(specs: &[PrimSpec]) -> bool {
        let prims: Vec<_> = specs.iter().map(PrimSpec::build).collect();
        let touch = |i: usize, j: usize| {
            parry3d::query::distance(&prims[i].pose, &*prims[i].shape, &prims[j].pose, &*prims[j].shape).is_ok_and(|d| d.distance <= 1e-4)
        };
        let mut seen = vec![false; prims.len()];
        let mut stack = vec![0];
        seen[0] = true;
        while let Some(i) = stack.pop() {
            let next: Vec<usize> = (0..prims.len()).filter(|&j| !seen[j] && touch(i, j)).collect();
            for j in next {
                seen[j] = true;
                stack.push(j);
            }
        }
        seen.iter().all(|&s| s)
    }

    #[test]
    fn new_categories_are_valid_connected_and_deterministic() {
        let unit = v(0.05, 0.05, 0.05);
        assert!(connected(&[bx(v(0.0, 0.0, 0.05), unit), bx(v(0.1, 0.0, 0.05), unit)]));
        assert!(!connected(&[bx(v(0.0, 0.0, 0.05), unit), bx(v(0.11, 0.0, 0.05), unit)]));
        for c in NEW {
            for seed in 0..20u64 {
                let a = build(c, &mut Rng::new(seed, 5)).unwrap();
                let b = build(c, &mut Rng::new(seed, 5)).unwrap();
                assert_eq!(format!("{a:?}"), format!("{b:?}"), "{c} seed {seed}: build is not deterministic");
                let s = Solid::from_prims(&a).unwrap();
                let (vol, _) = s.volume_and_centroid(&mut Rng::new(seed, 99), 10000);
                assert!(vol > 0.0, "{c} seed {seed}: volume {vol}");
                let bb = s.aabb();
                let ext = bb.maxs - bb.mins;
                assert!(ext.max_element() >= 0.25 && ext.max_element() <= 1.2, "{c} seed {seed}: extent {ext}");
                assert!(bb.mins.z.abs() < 1e-3, "{c} seed {seed}: bottom at {}", bb.mins.z);
                assert!(connected(&a), "{c} seed {seed}: a primitive floats unconnected");
            }
        }
    }

    #[test]
    fn new_categories_have_grasps() {
        use crate::grasps::{sample_grasps, GraspConfig};
        use partialbigrasp::geometry::gripper::GripperConfig;
        let (gripper, cfg) = (GripperConfig::default(), GraspConfig::default());
        for c in NEW {
            let mut counts: Vec<usize> = (0..6u64)
                .map(|seed| {
                    let s = Solid::from_prims(&build(c, &mut Rng::new(seed, 5)).unwrap()).unwrap();
                    sample_grasps(&s, &gripper, &cfg, &mut Rng::new(seed, 11)).len()
                })
                .collect();
            counts.sort_unstable();
            assert!(counts[0] > 0 && counts[3] >= 20, "{c}: grasp counts {counts:?}");
        }
    }
}
