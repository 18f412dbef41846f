//! Canonical points placed by poses, normalized to a scene (`shaders/pose_points.wgsl`).
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};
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

/// Record the transform.
pub fn record(
    s: &Stream,
    p: &PosePointsParams,
    poses: &GpuTensor,
    pts: &GpuTensor,
    scene: &GpuTensor,
    out: &GpuTensor,
) -> Result<(), GpuError> {
    s.dispatch(Shader::PosePoints, "main", p, &[poses, pts, scene, out], super::groups_1d((p.m * p.nq) as usize, 256))
}
