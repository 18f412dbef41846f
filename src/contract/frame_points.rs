//! Sample gripper points in their grasp's mean-crop frame (`shaders/frame_points.wgsl`),
//! for the per-iteration local field of the refinement.
//!
//! The contract of `shaders/frame_points.wgsl`, shared by its launch ([`crate::kernels::frame_points`])
//! and its CPU twin ([`crate::cpu::frame_points`]).
use super::{f, groups_1d, Bindings, Contract, Work};
use crate::shaders::Shader;

/// `poses [grasps·samples][12]`, `crops [grasps][16]`, `pts [nq][3]` → `out [grasps·samples][nq][3]`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct FramePointsParams {
    /// Grasps (one crop each).
    pub grasps: u32,
    /// Samples per grasp.
    pub samples: u32,
    /// Gripper points.
    pub nq: u32,
    /// Padding.
    pub _pad: u32,
}

impl FramePointsParams {
    /// Elements of `out`.
    pub fn out_len(&self) -> usize {
        (self.grasps * self.samples * self.nq * 3) as usize
    }
}

impl Contract for FramePointsParams {
    const SHADER: Shader = Shader::FramePoints;
    const BINDINGS: Bindings = Bindings { read: &["poses", "crops", "pts"], write: &["out"] };
    fn groups(&self) -> [u32; 3] {
        groups_1d((self.grasps * self.samples * self.nq) as usize, 256)
    }
    fn work(&self) -> Work {
        let points = f(self.grasps * self.samples * self.nq);
        Work::new(40.0 * points, 12.0 * f(self.grasps * self.samples) + 16.0 * f(self.grasps) + 3.0 * f(self.nq) + 3.0 * points)
    }
}
