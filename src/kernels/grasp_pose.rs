//! Grasp poses from the head outputs, Gram–Schmidt (`shaders/grasp_pose.wgsl`).
pub use crate::contract::grasp_pose::*;
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};

/// Record the pose construction.
pub fn record(s: &Stream, p: &GraspPoseParams, contacts: &GpuTensor, heads: &GpuTensor, out: &GpuTensor) -> Result<(), GpuError> {
    s.launch(p, &[contacts, heads, out])
}
