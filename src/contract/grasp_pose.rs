//! Grasp poses from the head outputs, Gram–Schmidt (`shaders/grasp_pose.wgsl`).
//!
//! The contract of `shaders/grasp_pose.wgsl`, shared by its launch ([`crate::kernels::grasp_pose`])
//! and its CPU twin ([`crate::cpu::grasp_pose`]).
use super::{f, groups_1d, Bindings, Contract, Work};
use crate::shaders::Shader;

/// `contacts [m][3]`, `heads [m][8]` → `out [m][16]` (R row-major, t, p_g, offset, logit, 0).
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct GraspPoseParams {
    /// Contacts.
    pub m: u32,
    /// Gripper depth d (m).
    pub depth: f32,
    /// Padding.
    pub _p: [u32; 2],
}

impl Contract for GraspPoseParams {
    const SHADER: Shader = Shader::GraspPose;
    const BINDINGS: Bindings = Bindings { read: &["contacts", "heads"], write: &["out"] };
    fn groups(&self) -> [u32; 3] {
        groups_1d(self.m as usize, 256)
    }
    fn work(&self) -> Work {
        Work::new(60.0 * f(self.m), f(self.m) * (3.0 + 8.0 + 16.0))
    }
}

impl GraspPoseParams {
    /// Elements of `out` (`[m][16]`).
    pub fn out_len(&self) -> usize {
        16 * self.m as usize
    }
}
