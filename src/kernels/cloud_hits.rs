//! Observed points inside each gripper (`shaders/cloud_hits.wgsl`; see the shader for buffer layouts).
pub use crate::contract::cloud_hits::*;
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};

/// Record one launch with `bufs` in binding order (`BINDINGS` of its contract).
pub fn record(s: &Stream, p: &CloudHitsParams, bufs: &[&GpuTensor]) -> Result<(), GpuError> {
    s.launch(p, bufs)
}
