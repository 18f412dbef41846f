//! Convex primitives of procedural objects: the serialisable [`PrimSpec`]
//! and the exact, analytic per-primitive queries the [`crate::solid::Solid`]
//! union is built from — ray entry/exit intervals (slabs for cuboids, a
//! quadratic plus slabs for cylinders, cylinder ∪ two spheres for capsules),
//! containment, and uniform surface samples. Cylinders and capsules use
//! their local y axis (parry's convention).

use crate::rng::Rng;
use glam::{Quat, Vec3};
use parry3d::bounding_volume::Aabb;
use parry3d::math::Pose;
use parry3d::shape::{Capsule, Cuboid, Cylinder, SharedShape};
use serde::{Deserialize, Serialize};

/// One convex primitive, as written in `object.json` (world frame, metres).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum PrimSpec {
    /// Box with centre, half extents and rotation (quaternion x, y, z, w).
    Cuboid {
        /// Centre.
        center: [f32; 3],
        /// Half extents along the box's own axes.
        half_extents: [f32; 3],
        /// Rotation, quaternion `[x, y, z, w]`.
        rotation: [f32; 4],
    },
    /// Solid cylinder with centre, unit axis, radius and half height.
    Cylinder {
        /// Centre.
        center: [f32; 3],
        /// Unit axis direction.
        axis: [f32; 3],
        /// Radius.
        radius: f32,
        /// Half of the height along the axis.
        half_height: f32,
    },
    /// Capsule: all points within `radius` of the segment `a`–`b`.
    Capsule {
        /// Segment start.
        a: [f32; 3],
        /// Segment end.
        b: [f32; 3],
        /// Radius.
        radius: f32,
    },
}

#[derive(Clone, Copy, Debug)]
pub(crate) enum Local {
    Cuboid(Vec3),
    /// Along local y: half height, radius.
    Cylinder(f32, f32),
    /// Along local y: half height, radius.
    Capsule(f32, f32),
}

/// A primitive ready for queries.
#[derive(Clone)]
pub(crate) struct Prim {
    pub(crate) pose: Pose,
    pub(crate) shape: SharedShape,
    pub(crate) local: Local,
    pub(crate) aabb: Aabb,
}

fn axis_rotation(axis: Vec3) -> Quat {
    Quat::from_rotation_arc(Vec3::Y, axis.normalize())
}

impl PrimSpec {
    pub(crate) fn build(&self) -> Prim {
        let (pose, shape, local) = match *self {
            PrimSpec::Cuboid { center, half_extents, rotation } => {
                let h = Vec3::from(half_extents);
                let q = Quat::from_array(rotation).normalize();
                (Pose::from_parts(center.into(), q), SharedShape::new(Cuboid::new(h)), Local::Cuboid(h))
            }
            PrimSpec::Cylinder { center, axis, radius, half_height } => (
                Pose::from_parts(center.into(), axis_rotation(axis.into())),
                SharedShape::new(Cylinder::new(half_height, radius)),
                Local::Cylinder(half_height, radius),
            ),
            PrimSpec::Capsule { a, b, radius } => {
                let (a, b) = (Vec3::from(a), Vec3::from(b));
                let hh = 0.5 * (b - a).length();
                let q = if hh > 1e-9 { axis_rotation(b - a) } else { Quat::IDENTITY };
                (Pose::from_parts(0.5 * (a + b), q), SharedShape::new(Capsule::new_y(hh, radius)), Local::Capsule(hh, radius))
            }
        };
        let aabb = shape.compute_aabb(&pose);
        Prim { pose, shape, local, aabb }
    }

    /// Checks that all sizes are finite and positive.
    pub fn validate(&self) -> Result<(), String> {
        let ok = |v: f32| v.is_finite() && v > 0.0;
        match self {
            PrimSpec::Cuboid { half_extents, .. } if half_extents.iter().all(|&v| ok(v)) => Ok(()),
            PrimSpec::Cylinder { radius, half_height, axis, .. }
                if ok(*radius) && ok(*half_height) && Vec3::from(*axis).length() > 1e-6 =>
            {
                Ok(())
            }
            PrimSpec::Capsule { radius, .. } if ok(*radius) => Ok(()),
            other => Err(format!("degenerate primitive {other:?}")),
        }
    }
}

pub(crate) fn prim_area(l: Local) -> f32 {
    use std::f32::consts::PI;
    match l {
        Local::Cuboid(h) => 8.0 * (h.x * h.y + h.y * h.z + h.x * h.z),
        Local::Cylinder(hh, r) => 2.0 * PI * r * 2.0 * hh + 2.0 * PI * r * r,
        Local::Capsule(hh, r) => 2.0 * PI * r * 2.0 * hh + 4.0 * PI * r * r,
    }
}

/// Uniform sample on a primitive's surface, in its local frame: (point, outward normal).
pub(crate) fn sample_local(l: Local, rng: &mut Rng) -> (Vec3, Vec3) {
    use std::f32::consts::{PI, TAU};
    match l {
        Local::Cuboid(h) => {
            let a = [4.0 * h.y * h.z, 4.0 * h.x * h.z, 4.0 * h.x * h.y];
            let mut u = rng.f32() * (a[0] + a[1] + a[2]);
            let mut axis = 2;
            for (k, ak) in a.iter().enumerate() {
                if u < *ak {
                    axis = k;
                    break;
                }
                u -= ak;
            }
            let s = if rng.chance(0.5) { 1.0 } else { -1.0 };
            let mut p = Vec3::new(rng.range(-h.x, h.x), rng.range(-h.y, h.y), rng.range(-h.z, h.z));
            let mut n = Vec3::ZERO;
            p[axis] = s * h[axis];
            n[axis] = s;
            (p, n)
        }
        Local::Cylinder(hh, r) => {
            let side = 4.0 * PI * r * hh;
            let cap = PI * r * r;
            let phi = rng.range(0.0, TAU);
            if rng.f32() * (side + 2.0 * cap) < side {
                let n = Vec3::new(phi.cos(), 0.0, phi.sin());
                (n * r + Vec3::Y * rng.range(-hh, hh), n)
            } else {
                let s = if rng.chance(0.5) { 1.0 } else { -1.0 };
                let rr = r * rng.f32().sqrt();
                (Vec3::new(rr * phi.cos(), s * hh, rr * phi.sin()), Vec3::Y * s)
            }
        }
        Local::Capsule(hh, r) => {
            let side = 4.0 * PI * r * hh;
            let sph = 4.0 * PI * r * r;
            if rng.f32() * (side + sph) < side {
                let phi = rng.range(0.0, TAU);
                let n = Vec3::new(phi.cos(), 0.0, phi.sin());
                (n * r + Vec3::Y * rng.range(-hh, hh), n)
            } else {
                let n = rng.unit_vec();
                let c = Vec3::Y * if n.y >= 0.0 { hh } else { -hh };
                (c + n * r, n)
            }
        }
    }
}

/// Slab interval of `o + t d` with `|x_axis| ≤ h`: `(t0, t1)` or `None`.
fn slab(o: f32, d: f32, h: f32) -> Option<(f32, f32, f32, f32)> {
    // returns (t0, sign at t0, t1, sign at t1)
    if d.abs() < 1e-12 {
        return (o.abs() <= h).then_some((f32::NEG_INFINITY, 0.0, f32::INFINITY, 0.0));
    }
    let (a, b) = ((-h - o) / d, (h - o) / d);
    if a < b {
        Some((a, -1.0, b, 1.0))
    } else {
        Some((b, 1.0, a, -1.0))
    }
}

/// Interval of the ray with the infinite cylinder `x² + z² ≤ r²` (local y axis).
fn tube(o: Vec3, d: Vec3, r: f32) -> Option<(f32, f32)> {
    let a = d.x * d.x + d.z * d.z;
    let b = o.x * d.x + o.z * d.z;
    let c = o.x * o.x + o.z * o.z - r * r;
    if a < 1e-12 {
        return (c <= 0.0).then_some((f32::NEG_INFINITY, f32::INFINITY));
    }
    let disc = b * b - a * c;
    if disc < 0.0 {
        return None;
    }
    let sq = disc.sqrt();
    Some(((-b - sq) / a, (-b + sq) / a))
}

/// Interval of the ray with the sphere of centre `c`, radius `r`.
fn sphere(o: Vec3, d: Vec3, c: Vec3, r: f32) -> Option<(f32, f32)> {
    let oc = o - c;
    let b = oc.dot(d);
    let disc = b * b - (oc.length_squared() - r * r);
    if disc < 0.0 {
        return None;
    }
    let sq = disc.sqrt();
    Some((-b - sq, -b + sq))
}

pub(crate) type Interval = (f32, Vec3, f32, Vec3);

/// Exact entry/exit of the line `o + t d` (`d` unit, local frame) with a
/// primitive: `(t0, outward normal at t0, t1, outward normal at t1)`.
fn local_interval(l: Local, o: Vec3, d: Vec3) -> Option<Interval> {
    let at = |t: f32| o + d * t;
    match l {
        Local::Cuboid(h) => {
            let (mut t0, mut t1) = (f32::NEG_INFINITY, f32::INFINITY);
            let (mut n0, mut n1) = (Vec3::ZERO, Vec3::ZERO);
            for k in 0..3 {
                let (a, sa, b, sb) = slab(o[k], d[k], h[k])?;
                if a > t0 {
                    t0 = a;
                    n0 = Vec3::ZERO;
                    n0[k] = sa;
                }
                if b < t1 {
                    t1 = b;
                    n1 = Vec3::ZERO;
                    n1[k] = sb;
                }
            }
            (t0 <= t1).then_some((t0, n0, t1, n1))
        }
        Local::Cylinder(hh, r) => {
            let (a, b) = tube(o, d, r)?;
            let (ya, sa, yb, sb) = slab(o.y, d.y, hh)?;
            let side = |t: f32| {
                let p = at(t);
                Vec3::new(p.x, 0.0, p.z) / r
            };
            let (t0, n0) = if ya > a { (ya, Vec3::Y * sa) } else { (a, side(a)) };
            let (t1, n1) = if yb < b { (yb, Vec3::Y * sb) } else { (b, side(b)) };
            (t0 <= t1).then_some((t0, n0, t1, n1))
        }
        Local::Capsule(hh, r) => {
            let mut best: Option<Interval> = None;
            let mut add = |iv: Interval| {
                best = Some(match best {
                    None => iv,
                    Some(b) => {
                        let (t0, n0) = if iv.0 < b.0 { (iv.0, iv.1) } else { (b.0, b.1) };
                        let (t1, n1) = if iv.2 > b.2 { (iv.2, iv.3) } else { (b.2, b.3) };
                        (t0, n0, t1, n1)
                    }
                });
            };
            if let (Some((a, b)), Some((ya, _, yb, _))) = (tube(o, d, r), slab(o.y, d.y, hh)) {
                let (t0, t1) = (a.max(ya), b.min(yb));
                if t0 <= t1 {
                    let side = |t: f32| {
                        let p = at(t);
                        Vec3::new(p.x, 0.0, p.z).normalize_or_zero()
                    };
                    add((t0, side(t0), t1, side(t1)));
                }
            }
            for cy in [-hh, hh] {
                let c = Vec3::Y * cy;
                if let Some((a, b)) = sphere(o, d, c, r) {
                    add((a, (at(a) - c) / r, b, (at(b) - c) / r));
                }
            }
            best
        }
    }
}

fn local_contains(l: Local, p: Vec3) -> bool {
    match l {
        Local::Cuboid(h) => p.abs().cmple(h).all(),
        Local::Cylinder(hh, r) => p.y.abs() <= hh && p.x * p.x + p.z * p.z <= r * r,
        Local::Capsule(hh, r) => {
            let y = p.y.clamp(-hh, hh);
            (p - Vec3::Y * y).length_squared() <= r * r
        }
    }
}

impl Prim {
    /// World-frame interval of the ray (`dir` unit).
    pub(crate) fn interval(&self, origin: Vec3, dir: Vec3) -> Option<Interval> {
        let o = self.pose.inverse_transform_point(origin);
        let d = self.pose.rotation.inverse() * dir;
        let (t0, n0, t1, n1) = local_interval(self.local, o, d)?;
        Some((t0, self.pose.rotation * n0, t1, self.pose.rotation * n1))
    }

    pub(crate) fn contains(&self, p: Vec3) -> bool {
        self.aabb.contains_local_point(p) && local_contains(self.local, self.pose.inverse_transform_point(p))
    }
}
