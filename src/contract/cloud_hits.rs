//! Observed points inside each gripper (`shaders/cloud_hits.wgsl`): the cloud's
//! own collision check, beside the occupancy validation and, optionally, as a
//! term of the MPPI cost.
//!
//! The contract of `shaders/cloud_hits.wgsl`, shared by its launch ([`crate::kernels::cloud_hits`])
//! and its CPU twin ([`crate::cpu::cloud_hits`]).
use super::{f, split_groups, Bindings, Contract, Work};
use crate::geometry::gripper::GripperConfig;
use crate::shaders::Shader;

/// Floats per box in `boxes`: centre (3), half extents (3), gripper frame.
pub const BOX: usize = 6;

/// `poses [M][stride]` (R row-major, then t, world), `cloud [N][3]` (world),
/// `boxes [nb + 1][6]` (the gripper's body boxes, then its closing region) →
/// `hits [M][2]`: (cloud points inside any body box, cloud points inside the
/// closing region); with `w ≠ 0` also `cost[4 m] += w · hits` (`cost [M][4]`,
/// the MPPI cost records).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct CloudHitsParams {
    /// Poses.
    pub m: u32,
    /// Cloud points tested (the distinct ones: the resampled cloud repeats a short input).
    pub n: u32,
    /// Body boxes (the closing region follows them in `boxes`).
    pub nb: u32,
    /// Floats per pose record (12 for MPPI poses, 16 for grasp records).
    pub stride: u32,
    /// Cost weight per point inside the body (0 leaves `cost` untouched).
    pub w: f32,
    /// Padding.
    pub _p0: u32,
    /// Padding.
    pub _p1: u32,
    /// Padding.
    pub _p2: u32,
}

impl CloudHitsParams {
    /// The boxes of `g` opened to its maximum width (the evaluator's PC test
    /// uses the same), each grown by `margin` per side (negative shrinks,
    /// never below zero), the palm's front face (toward the fingers) moved a
    /// further `palm` forward, then the closing region (`|x| ≤ w/2`, `y` along
    /// the fingers, `|z| ≤ finger_width/2`) unchanged. Returns `(nb, boxes)`.
    pub fn boxes(g: &GripperConfig, margin: f32, palm: f32) -> (u32, Vec<f32>) {
        let body = g.collision_boxes(g.max_width);
        let mut out = Vec::with_capacity(BOX * (body.len() + 1));
        for (i, (pose, c)) in body.iter().enumerate() {
            let mut h = [c.half_extents.x, c.half_extents.y, c.half_extents.z].map(|v| (v + margin).max(0.0));
            let mut t = pose.translation;
            if i == GripperConfig::PALM_BOX {
                h[1] += 0.5 * palm;
                t.y += 0.5 * palm;
            }
            out.extend(t.to_array());
            out.extend(h);
        }
        let (b, t) = (g.finger_base(), g.finger_tip());
        out.extend([0.0, 0.5 * (b + t), 0.0, 0.5 * g.max_width, 0.5 * (t - b), 0.5 * g.finger_width]);
        (body.len() as u32, out)
    }
}

impl Contract for CloudHitsParams {
    const SHADER: Shader = Shader::CloudHits;
    const BINDINGS: Bindings = Bindings { read: &["poses", "cloud", "boxes"], write: &["hits", "cost"] };
    fn groups(&self) -> [u32; 3] {
        split_groups(self.m)
    }
    fn work(&self) -> Work {
        // per pose and point: the transform (9 multiply-adds) and 6 comparisons per box
        let per = 21.0 + 6.0 * f(self.nb + 1);
        Work::new(f(self.m) * f(self.n) * per, f(self.m) * (f(self.stride) + 2.0) + 3.0 * f(self.n))
    }
}
