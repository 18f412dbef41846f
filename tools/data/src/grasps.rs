//! DG16M-style antipodal single-grasp sampling and dual-grasp candidate pairs.
//!
//! For each area-weighted surface sample `(c₁, n₁)`: cast a ray from `c₁`
//! along `−n₁` tilted by a random angle inside `jitter · atan μ`, through the
//! solid, to where it leaves (`c₂`, `n₂`); keep it if the width
//! `|c₂ − c₁| ∈ [min_width, max_width − width_margin]` and both contact
//! normals pass the friction-cone test `angle(b, −n₁) ≤ atan μ`,
//! `angle(−b, −n₂) ≤ atan μ` (b = baseline from c₁ to c₂). Then `n_rolls`
//! approach directions about b (evenly spaced, random phase); a pose is kept
//! when the gripper body, open at `max_width` and swept back 0.05 m along its
//! approach (each box lengthened backwards, which is the exact swept volume),
//! misses the object and, with `floor`, stays above `z = 0`.
//!
//! Grasp frame: SPEC §1, `R = [b, a, b×a]`, grasp centre = midpoint of the
//! contacts, so contact 0 has offset `o = −width/2`, contact 1 `o = +width/2`.

use crate::rng::Rng;
use crate::solid::Solid;
use glam::{Mat4, Vec3};
use parry3d::math::Pose;
use parry3d::query::intersection_test;
use parry3d::shape::Cuboid;
use partialbigrasp::geometry::gripper::{mat4_to_pose, GripperConfig};
use partialbigrasp::geometry::se3::{grasp_centre, grasp_pose};
use serde::{Deserialize, Serialize};

/// Sampling parameters.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(default)]
pub struct GraspConfig {
    /// Coulomb friction coefficient μ of the cone test.
    pub friction: f32,
    /// Surface samples tried per object.
    pub n_surface: usize,
    /// Approach directions tried about each baseline.
    pub n_rolls: usize,
    /// Fraction of the friction angle used to tilt the sampling ray.
    pub jitter: f32,
    /// Smallest accepted width (m).
    pub min_width: f32,
    /// Accepted widths stop this far below the gripper's `max_width` (m).
    pub width_margin: f32,
    /// Length of the approach path checked for collisions (m).
    pub approach_clearance: f32,
    /// Reject grasps whose swept gripper goes below the floor `z = 0`.
    pub floor: bool,
    /// At most this many grasps kept per object (random subset).
    pub max_grasps: usize,
    /// Candidate pairs drawn per object.
    pub n_pairs: usize,
    /// Minimum distance between the two grasp centres of a pair (m).
    pub min_pair_distance: f32,
}

impl Default for GraspConfig {
    fn default() -> Self {
        Self {
            friction: 0.4,
            n_surface: 5000,
            n_rolls: 8,
            jitter: 0.5,
            min_width: 0.002,
            width_margin: 0.005,
            approach_clearance: 0.05,
            floor: true,
            max_grasps: 500,
            n_pairs: 1000,
            min_pair_distance: 0.1,
        }
    }
}

/// One collision-free antipodal grasp (world frame).
#[derive(Clone, Copy, Debug)]
pub struct Grasp {
    /// SPEC §1 pose (gripper frame → world).
    pub pose: Mat4,
    /// Contact points: 0 = sampled point, 1 = where the ray left the solid.
    pub contacts: [Vec3; 2],
    /// Outward surface normals at the contacts.
    pub normals: [Vec3; 2],
    /// Distance between the contacts (m).
    pub width: f32,
}

impl Grasp {
    /// Grasp centre (midpoint of the contacts).
    pub fn centre(&self, gripper: &GripperConfig) -> Vec3 {
        grasp_centre(self.pose, gripper.depth)
    }
}

/// Gripper boxes (gripper frame) lengthened backwards by `sweep` along −y.
pub fn swept_boxes(gripper: &GripperConfig, sweep: f32) -> Vec<(Pose, Cuboid)> {
    gripper
        .collision_boxes(gripper.max_width)
        .into_iter()
        .map(|(p, c)| {
            let mut h = c.half_extents;
            h.y += 0.5 * sweep;
            (Pose::from_translation(p.translation - Vec3::Y * 0.5 * sweep), Cuboid::new(h))
        })
        .collect()
}

/// True when any of `boxes` placed at `pose` (world) intersects the solid, or
/// (with `floor`) reaches below `z = 0`.
pub fn gripper_collides(solid: &Solid, boxes: &[(Pose, Cuboid)], pose: Mat4, floor: bool) -> bool {
    let g = mat4_to_pose(pose);
    let id = Pose::IDENTITY;
    for (p, c) in boxes {
        let wp = g * *p;
        if floor {
            let h = c.half_extents;
            for k in 0..8 {
                let corner = Vec3::new(
                    if k & 1 == 0 { -h.x } else { h.x },
                    if k & 2 == 0 { -h.y } else { h.y },
                    if k & 4 == 0 { -h.z } else { h.z },
                );
                if wp.transform_point(corner).z < 0.0 {
                    return true;
                }
            }
        }
        match intersection_test(&wp, c, &id, solid.shape()) {
            Ok(hit) if !hit.intersecting => {}
            _ => return true,
        }
    }
    false
}

fn any_perpendicular(b: Vec3) -> Vec3 {
    let t = if b.x.abs() < 0.9 { Vec3::X } else { Vec3::Y };
    (t - t.dot(b) * b).normalize()
}

/// Samples antipodal, collision-free grasps on `solid`.
pub fn sample_grasps(solid: &Solid, gripper: &GripperConfig, cfg: &GraspConfig, rng: &mut Rng) -> Vec<Grasp> {
    let cone = cfg.friction.atan();
    let cos_cone = cone.cos();
    let max_w = gripper.max_width - cfg.width_margin;
    let boxes = swept_boxes(gripper, cfg.approach_clearance);
    let mut out = Vec::new();
    for (c1, n1) in solid.sample_surface(rng, cfg.n_surface) {
        // ray direction: -n1 tilted inside the cone
        let tilt = rng.f32().sqrt() * cfg.jitter * cone;
        let u = any_perpendicular(n1);
        let w = n1.cross(u);
        let phi = rng.range(0.0, std::f32::consts::TAU);
        let dir = (-n1 * tilt.cos() + (u * phi.cos() + w * phi.sin()) * tilt.sin()).normalize();
        let Some((t_out, n2)) = solid.exit_from(c1, dir, gripper.max_width + 0.05) else {
            continue;
        };
        if t_out < cfg.min_width || t_out > max_w {
            continue;
        }
        let c2 = c1 + dir * t_out;
        if dir.dot(-n1) < cos_cone || dir.dot(n2) < cos_cone {
            continue;
        }
        let u = any_perpendicular(dir);
        let v = dir.cross(u);
        let phase = rng.range(0.0, std::f32::consts::TAU);
        for k in 0..cfg.n_rolls {
            let th = phase + std::f32::consts::TAU * k as f32 / cfg.n_rolls as f32;
            let a = u * th.cos() + v * th.sin();
            let Some(pose) = grasp_pose(c1, dir, a, -0.5 * t_out, gripper.depth) else {
                continue;
            };
            if !gripper_collides(solid, &boxes, pose, cfg.floor) {
                out.push(Grasp { pose, contacts: [c1, c2], normals: [n1, n2], width: t_out });
            }
        }
    }
    if out.len() > cfg.max_grasps {
        rng.shuffle(&mut out);
        out.truncate(cfg.max_grasps);
    }
    out
}

/// Candidate pairs `(i, j)`, `i < j`: random, unique, centres at least
/// `min_pair_distance` apart, and the two gripper bodies (open, at their
/// poses) do not intersect each other.
pub fn sample_pairs(grasps: &[Grasp], gripper: &GripperConfig, cfg: &GraspConfig, rng: &mut Rng) -> Vec<[usize; 2]> {
    let n = grasps.len();
    if n < 2 {
        return Vec::new();
    }
    let centres: Vec<Vec3> = grasps.iter().map(|g| g.centre(gripper)).collect();
    let boxes = gripper.collision_boxes(gripper.max_width);
    let mut seen = std::collections::HashSet::new();
    let mut out = Vec::new();
    let max_possible = n * (n - 1) / 2;
    let mut tries = 0;
    while out.len() < cfg.n_pairs && tries < 30 * cfg.n_pairs && seen.len() < max_possible {
        tries += 1;
        let (a, b) = (rng.below(n), rng.below(n));
        if a == b {
            continue;
        }
        let (i, j) = (a.min(b), a.max(b));
        if !seen.insert((i, j)) {
            continue;
        }
        if centres[i].distance(centres[j]) < cfg.min_pair_distance {
            continue;
        }
        if !grippers_intersect(&boxes, grasps[i].pose, grasps[j].pose) {
            out.push([i, j]);
        }
    }
    out.sort_unstable();
    out
}

/// True when two open grippers (boxes from [`GripperConfig::collision_boxes`])
/// at world poses `a` and `b` intersect (or the test is unsupported).
pub fn grippers_intersect(boxes: &[(Pose, Cuboid)], a: Mat4, b: Mat4) -> bool {
    let (pa, pb) = (mat4_to_pose(a), mat4_to_pose(b));
    boxes
        .iter()
        .any(|(p, c)| boxes.iter().any(|(q, d)| !matches!(intersection_test(&(pa * *p), c, &(pb * *q), d), Ok(h) if !h.intersecting)))
}

/// Closes a gripper at `pose` on the solid (for the evaluator's FC% metric):
/// a ray from each open finger pad (`x = ∓max_width/2` on the baseline
/// through the grasp centre) towards the centre; the first surface hits are
/// the contacts `(points, outward normals)`, contact 0 from the −x finger.
/// `None` when either finger closes on nothing.
pub fn close_on(solid: &Solid, pose: Mat4, gripper: &GripperConfig) -> Option<([Vec3; 2], [Vec3; 2])> {
    let b = pose.x_axis.truncate();
    let centre = grasp_centre(pose, gripper.depth);
    let h = 0.5 * gripper.max_width;
    let (t0, n0) = solid.first_hit(centre - b * h, b, gripper.max_width)?;
    let (t1, n1) = solid.first_hit(centre + b * h, -b, gripper.max_width)?;
    let (c0, c1) = (centre - b * h + b * t0, centre + b * h - b * t1);
    ((c1 - c0).dot(b) >= -1e-6).then_some(([c0, c1], [n0, n1]))
}
