//! Grasp poses from the head outputs, Gram–Schmidt (`shaders/grasp_pose.wgsl`).
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};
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

/// Record the pose construction.
pub fn record(s: &Stream, p: &GraspPoseParams, contacts: &GpuTensor, heads: &GpuTensor, out: &GpuTensor) -> Result<(), GpuError> {
    s.dispatch(Shader::GraspPose, "main", p, &[contacts, heads, out], super::groups_1d(p.m as usize, 256))
}
