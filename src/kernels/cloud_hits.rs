//! Observed points inside each gripper (`shaders/cloud_hits.wgsl`): the cloud's
//! own collision check, beside the occupancy validation and, optionally, as a
//! term of the MPPI cost.
use super::{f, split_groups, Bindings, Kernel, Work};
use crate::geometry::gripper::GripperConfig;
use super::Shader;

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

impl Kernel for CloudHitsParams {
    type Params = Self;
    fn params(&self) -> Self {
        *self
    }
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
    fn twin(&self, r: &[&[f32]], w: &mut [&mut [f32]]) {
        let (&[poses, cloud, boxes], [hits, cost]) = (r, w) else { return };
        forward(self, poses, cloud, boxes, hits, cost);
    }
}

// ---- CPU twin ----

use crate::kernels::layout::pose;

/// Floats per MPPI cost record (`cost [M][4]`; the shader writes `cost[4u * m]`).
const COST_STRIDE: usize = 4;

/// Points of `cloud` inside each pose's body boxes and closing region; see the shader.

pub fn forward(p: &CloudHitsParams, poses: &[f32], cloud: &[f32], boxes: &[f32], hits: &mut [f32], cost: &mut [f32]) {
    let s = p.stride as usize;
    let inside = |b: usize, q: [f32; 3]| {
        let c = &boxes[BOX * b..BOX * (b + 1)];
        (0..3).all(|a| (q[a] - c[a]).abs() <= c[3 + a])
    };
    use rayon::prelude::*;
    let m_n = p.m as usize;
    // one task per pose; `cost` is touched only where there is a weight
    let per_pose = |m: usize, h: &mut [f32]| -> u32 {
        let r = &poses[s * m..s * m + pose::LEN];
        let (mut body, mut seen) = (0u32, 0u32);
        for pt in cloud[..3 * p.n as usize].chunks_exact(3) {
            let d = [pt[0] - r[pose::T], pt[1] - r[pose::T + 1], pt[2] - r[pose::T + 2]];
            let q: [f32; 3] = std::array::from_fn(|a| r[a] * d[0] + r[3 + a] * d[1] + r[6 + a] * d[2]);
            body += (0..p.nb as usize).any(|b| inside(b, q)) as u32;
            seen += inside(p.nb as usize, q) as u32;
        }
        h[0] = body as f32;
        h[1] = seen as f32;
        body
    };
    let hits = &mut hits[..2 * m_n];
    if p.w != 0.0 {
        let cost = &mut cost[..COST_STRIDE * m_n];
        hits.par_chunks_mut(2).zip(cost.par_chunks_mut(COST_STRIDE)).enumerate().for_each(|(m, (h, c))| {
            c[0] += p.w * per_pose(m, h) as f32;
        });
    } else {
        hits.par_chunks_mut(2).enumerate().for_each(|(m, h)| {
            per_pose(m, h);
        });
    }
}
