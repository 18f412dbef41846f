//! Sample gripper points in their grasp's mean-crop frame (`shaders/frame_points.wgsl`).
pub use crate::contract::frame_points::*;
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};

/// Record one launch with `bufs` in binding order (`BINDINGS` of its contract).
pub fn record(s: &Stream, p: &FramePointsParams, bufs: &[&GpuTensor]) -> Result<(), GpuError> {
    s.launch(p, bufs)
}
