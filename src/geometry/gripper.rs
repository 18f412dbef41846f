//! SPEC §6 parallel-jaw gripper model: boxes for a body stem, a palm and two
//! fingers, in the SPEC §1 gripper frame (x = baseline, y = approach,
//! z = x × y, origin at the palm/wrist, grasp centre at `(0, depth, 0)`).
//!
//! Layout along the approach axis y (defaults in brackets):
//! - fingers span `y ∈ [depth − finger_length/2, depth + finger_length/2]`
//!   ([0.11, 0.15]); their inner faces sit at `x = ±opening/2`;
//! - the palm spans `y ∈ [finger_base − palm_depth, finger_base]`, as wide in x
//!   as the open fingers' outer faces;
//! - the stem (wrist/body) spans `y ∈ [0, palm back]`, a square of `stem_width`.
//!
//! Entry points: [`GripperConfig::collision_boxes`], [`GripperConfig::collision_shape`],
//! [`GripperConfig::control_points`], [`GripperConfig::outer_points`],
//! [`GripperConfig::inner_points`].

use glam::{Mat3, Mat4, Quat, Vec3};
use parry3d::math::Pose;
use parry3d::shape::{Compound, Cuboid, SharedShape};
use serde::{Deserialize, Serialize};

/// Parallel-jaw gripper parameters (metres). Defaults follow DG16M's
/// Robotiq-2F-85 (max opening 0.085 m) with SPEC §6's depth 0.13 m.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default)]
pub struct GripperConfig {
    /// Maximum opening between the finger pads.
    pub max_width: f32,
    /// Distance from the frame origin (palm) to the grasp centre along the approach axis.
    pub depth: f32,
    /// Finger extent along the approach axis (y).
    pub finger_length: f32,
    /// Finger extent along the baseline (x).
    pub finger_thickness: f32,
    /// Finger extent along z (= baseline × approach).
    pub finger_width: f32,
    /// Palm extent along the approach axis.
    pub palm_depth: f32,
    /// Palm extent along z.
    pub palm_height: f32,
    /// Side of the square stem (wrist/body) behind the palm; 0 removes it.
    pub stem_width: f32,
}

impl Default for GripperConfig {
    fn default() -> Self {
        Self {
            max_width: 0.085,
            depth: 0.13,
            finger_length: 0.04,
            finger_thickness: 0.01,
            finger_width: 0.02,
            palm_depth: 0.02,
            palm_height: 0.04,
            stem_width: 0.05,
        }
    }
}

/// Rigid transform (glam `Mat4`, rotation + translation) → parry pose.
pub fn mat4_to_pose(m: Mat4) -> Pose {
    let r = Mat3::from_mat4(m);
    Pose::from_parts(m.w_axis.truncate(), Quat::from_mat3(&r).normalize())
}

/// Parry pose → glam `Mat4`.
pub fn pose_to_mat4(p: &Pose) -> Mat4 {
    Mat4::from_rotation_translation(p.rotation, p.translation)
}

impl GripperConfig {
    /// y of the finger bases (palm front face).
    pub fn finger_base(&self) -> f32 {
        self.depth - 0.5 * self.finger_length
    }

    /// y of the finger tips.
    pub fn finger_tip(&self) -> f32 {
        self.depth + 0.5 * self.finger_length
    }

    /// Checks that every size is finite and positive and that the palm lies in front of the origin.
    pub fn validate(&self) -> Result<(), String> {
        let all = [
            ("max_width", self.max_width),
            ("depth", self.depth),
            ("finger_length", self.finger_length),
            ("finger_thickness", self.finger_thickness),
            ("finger_width", self.finger_width),
            ("palm_depth", self.palm_depth),
            ("palm_height", self.palm_height),
        ];
        for (name, v) in all {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("gripper.{name} must be a positive number, got {v}"));
            }
        }
        if !(self.stem_width.is_finite() && self.stem_width >= 0.0) {
            return Err(format!("gripper.stem_width must be ≥ 0, got {}", self.stem_width));
        }
        if self.finger_base() - self.palm_depth < 0.0 {
            return Err(format!(
                "gripper.depth {} is too small for finger_length {} + palm_depth {}",
                self.depth, self.finger_length, self.palm_depth
            ));
        }
        Ok(())
    }

    /// Index of the palm in [`Self::collision_boxes`] (the two fingers come first).
    pub const PALM_BOX: usize = 2;

    /// Number of [`Self::inner_points`] (a 5 × 4 × 3 grid, whatever the dimensions).
    pub const N_INNER: usize = 60;

    /// Collision boxes `(pose in the gripper frame, cuboid)` with the fingers
    /// opened to `opening` (inner faces at `x = ±opening/2`): fingers, palm, stem.
    pub fn collision_boxes(&self, opening: f32) -> Vec<(Pose, Cuboid)> {
        let half = 0.5 * opening;
        let t = self.finger_thickness;
        let fy = self.depth;
        let mut out = Vec::with_capacity(4);
        let finger = Cuboid::new(Vec3::new(0.5 * t, 0.5 * self.finger_length, 0.5 * self.finger_width));
        for s in [-1.0f32, 1.0] {
            out.push((Pose::from_translation(Vec3::new(s * (half + 0.5 * t), fy, 0.0)), finger));
        }
        let palm_w = 0.5 * self.max_width.max(opening) + t;
        let palm_y = self.finger_base() - 0.5 * self.palm_depth;
        out.push((
            Pose::from_translation(Vec3::new(0.0, palm_y, 0.0)),
            Cuboid::new(Vec3::new(palm_w, 0.5 * self.palm_depth, 0.5 * self.palm_height)),
        ));
        let stem_len = self.finger_base() - self.palm_depth;
        if self.stem_width > 0.0 && stem_len > 1e-4 {
            out.push((
                Pose::from_translation(Vec3::new(0.0, 0.5 * stem_len, 0.0)),
                Cuboid::new(Vec3::new(0.5 * self.stem_width, 0.5 * stem_len, 0.5 * self.stem_width)),
            ));
        }
        out
    }

    /// Parry compound of [`Self::collision_boxes`] (gripper frame).
    pub fn collision_shape(&self, opening: f32) -> Compound {
        let shapes = self.collision_boxes(opening).into_iter().map(|(p, c)| (p, SharedShape::new(c))).collect();
        Compound::new(shapes)
    }

    /// Contact-GraspNet-style control points (gripper frame, 5 points):
    /// palm centre `(0, base, 0)`, finger bases `(±w/2, base, 0)`, finger tips
    /// `(±w/2, tip, 0)`, with `w = max_width`.
    pub fn control_points(&self) -> Vec<Vec3> {
        let h = 0.5 * self.max_width;
        let (b, t) = (self.finger_base(), self.finger_tip());
        vec![Vec3::new(0.0, b, 0.0), Vec3::new(h, b, 0.0), Vec3::new(-h, b, 0.0), Vec3::new(h, t, 0.0), Vec3::new(-h, t, 0.0)]
    }

    /// Collision-evidence points on the gripper surface (gripper frame, 45 points):
    /// the palm front face between the fingers (5 × 3), each finger's outer
    /// side (4 × 3 each) and each finger tip (3 each), fingers at `max_width`.
    pub fn outer_points(&self) -> Vec<Vec3> {
        let h = 0.5 * self.max_width;
        let t = self.finger_thickness;
        let zs = lin(-0.5 * self.finger_width, 0.5 * self.finger_width, 3);
        let mut out = Vec::with_capacity(45);
        for x in lin(-h, h, 5) {
            for &z in &zs {
                out.push(Vec3::new(x, self.finger_base(), z));
            }
        }
        for s in [-1.0f32, 1.0] {
            for y in lin(self.finger_base(), self.finger_tip(), 4) {
                for &z in &zs {
                    out.push(Vec3::new(s * (h + t), y, z));
                }
            }
            for &z in &zs {
                out.push(Vec3::new(s * (h + 0.5 * t), self.finger_tip(), z));
            }
        }
        out
    }

    /// Contact-evidence points: a 5 × 4 × 3 grid (x × y × z, 60 points) inside
    /// the closing region between the open fingers (gripper frame), inset 5 mm
    /// from the finger pads and palm.
    pub fn inner_points(&self) -> Vec<Vec3> {
        let h = 0.5 * self.max_width - 0.005;
        let mut out = Vec::with_capacity(Self::N_INNER);
        for x in lin(-h, h, 5) {
            for y in lin(self.finger_base() + 0.005, self.finger_tip(), 4) {
                for z in lin(-0.5 * self.finger_width, 0.5 * self.finger_width, 3) {
                    out.push(Vec3::new(x, y, z));
                }
            }
        }
        out
    }

    /// True when the gripper-frame point `p` lies in the closing region of a
    /// gripper opened to `opening`: between the pads, within the finger span.
    pub fn in_closing_region(&self, p: Vec3, opening: f32) -> bool {
        p.x.abs() <= 0.5 * opening && p.y >= self.finger_base() && p.y <= self.finger_tip() && p.z.abs() <= 0.5 * self.finger_width
    }
}

fn lin(a: f32, b: f32, n: usize) -> Vec<f32> {
    if n == 1 {
        return vec![0.5 * (a + b)];
    }
    (0..n).map(|i| a + (b - a) * i as f32 / (n - 1) as f32).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use parry3d::query::PointQuery;

    #[test]
    fn point_sets_against_the_body() {
        let g = GripperConfig::default();
        g.validate().unwrap();
        let body = g.collision_shape(g.max_width);
        let id = Pose::IDENTITY;
        assert_eq!(g.control_points().len(), 5);
        assert_eq!(g.outer_points().len(), 45);
        assert_eq!(g.inner_points().len(), 60);
        assert_eq!(GripperConfig::N_INNER, 60);
        for p in g.inner_points() {
            assert!(!body.contains_point(&id, p), "inner point {p} inside the body");
            assert!(g.in_closing_region(p, g.max_width));
        }
        for p in g.outer_points() {
            let d = body.distance_to_point(&id, p, true);
            assert!(d < 1e-5, "outer point {p} is {d} m off the body surface");
        }
        // grasp centre is free and between the pads
        assert!(!body.contains_point(&id, Vec3::new(0.0, g.depth, 0.0)));
        assert!(body.contains_point(&id, Vec3::new(0.5 * g.max_width + 0.005, g.depth, 0.0)));
    }

    #[test]
    fn serde_defaults() {
        let g: GripperConfig = serde_json::from_str(r#"{"depth": 0.1}"#).unwrap();
        assert_eq!(g.depth, 0.1);
        assert_eq!(g.max_width, 0.085);
    }
}
