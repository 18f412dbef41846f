//! Canonical points placed by poses, normalized to a scene (`shaders/pose_points.wgsl`).
use super::{f, groups_1d, Bindings, Kernel, Work};
use super::Shader;

/// Poses are full (R, t) records of 12 floats.
pub const MODE_POSE: u32 = 0;

/// Poses are translations (3 floats), R = I.
pub const MODE_TRANSLATE: u32 = 1;

/// `poses [m][12 or 3]`, `pts [nq][3]`, `scene [4]` → `out [m][nq][3]`.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct PosePointsParams {
    /// Poses.
    pub m: u32,
    /// Canonical points.
    pub nq: u32,
    /// [`MODE_POSE`] or [`MODE_TRANSLATE`].
    pub mode: u32,
    /// Floats per pose record in mode 0 (12 or 16).
    pub stride: u32,
}

impl Kernel for PosePointsParams {
    type Params = Self;
    fn params(&self) -> Self {
        *self
    }
    const SHADER: Shader = Shader::PosePoints;
    const BINDINGS: Bindings = Bindings { read: &["poses", "pts", "scene"], write: &["out"] };
    fn groups(&self) -> [u32; 3] {
        groups_1d((self.m * self.nq) as usize, 256)
    }
    fn work(&self) -> Work {
        let poses = if self.mode == MODE_TRANSLATE { 3 } else { self.stride };
        Work::new(21.0 * f(self.m * self.nq), f(self.m * poses) + f(3 * self.nq) + self.out_len() as f64)
    }
    fn twin(&self, r: &[&[f32]], w: &mut [&mut [f32]]) {
        let (&[poses, pts, scene], [out]) = (r, w) else { return };
        forward(self, poses, pts, scene, out);
    }
}

impl PosePointsParams {
    /// Elements of `out` (`[m][nq][3]`).
    pub fn out_len(&self) -> usize {
        (self.m * self.nq * 3) as usize
    }
}

// ---- CPU twin ----

use crate::kernels::layout::pose;

/// `out[i][j] = (R_i q_j + t_i − centre) / scene_size`.
pub fn forward(p: &PosePointsParams, poses: &[f32], pts: &[f32], scene: &[f32], out: &mut [f32]) {
    let nq = p.nq as usize;
    for i in 0..p.m as usize {
        for j in 0..nq {
            let q = [pts[3 * j], pts[3 * j + 1], pts[3 * j + 2]];
            let w: [f32; 3] = if p.mode == MODE_POSE {
                let st = p.stride as usize;
                let b = &poses[st * i..st * i + pose::LEN];
                std::array::from_fn(|r| b[3 * r] * q[0] + b[3 * r + 1] * q[1] + b[3 * r + 2] * q[2] + b[pose::T + r])
            } else {
                std::array::from_fn(|r| q[r] + poses[3 * i + r])
            };
            for r in 0..3 {
                out[3 * (i * nq + j) + r] = (w[r] - scene[r]) / scene[3];
            }
        }
    }
}
