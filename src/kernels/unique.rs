//! Unique grasps of the selected pairs (`shaders/unique.wgsl`; see the shader for buffer layouts).
pub use crate::contract::unique::*;
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};

/// Record one launch with `bufs` in binding order (`BINDINGS` of its contract).
pub fn record(s: &Stream, p: &UniqueParams, bufs: &[&GpuTensor]) -> Result<(), GpuError> {
    s.launch(p, bufs)
}
