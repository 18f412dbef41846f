//! Canonical points placed by poses, normalized to a scene (`shaders/pose_points.wgsl`).
//!
//! The contract of `shaders/pose_points.wgsl`, shared by its launch ([`crate::kernels::pose_points`])
//! and its CPU twin ([`crate::cpu::pose_points`]).
use super::{f, groups_1d, Bindings, Contract, Work};
use crate::shaders::Shader;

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

impl Contract for PosePointsParams {
    const SHADER: Shader = Shader::PosePoints;
    const BINDINGS: Bindings = Bindings { read: &["poses", "pts", "scene"], write: &["out"] };
    fn groups(&self) -> [u32; 3] {
        groups_1d((self.m * self.nq) as usize, 256)
    }
    fn work(&self) -> Work {
        let poses = if self.mode == MODE_TRANSLATE { 3 } else { self.stride };
        Work::new(21.0 * f(self.m * self.nq), f(self.m * poses) + f(3 * self.nq) + self.out_len() as f64)
    }
}

impl PosePointsParams {
    /// Elements of `out` (`[m][nq][3]`).
    pub fn out_len(&self) -> usize {
        (self.m * self.nq * 3) as usize
    }
}
