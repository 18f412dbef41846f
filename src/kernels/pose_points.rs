//! Canonical points placed by poses, normalized to a scene (`shaders/pose_points.wgsl`).
pub use crate::contract::pose_points::*;
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};

/// Record the transform.
pub fn record(
    s: &Stream,
    p: &PosePointsParams,
    poses: &GpuTensor,
    pts: &GpuTensor,
    scene: &GpuTensor,
    out: &GpuTensor,
) -> Result<(), GpuError> {
    s.launch(p, &[poses, pts, scene, out])
}
