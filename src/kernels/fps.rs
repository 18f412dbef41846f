//! Graspability threshold + farthest-point sampling (`shaders/fps.wgsl`; see the shader for buffer layouts).
pub use crate::contract::fps::*;
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};

/// Record one launch with `bufs` in binding order (`BINDINGS` of its contract).
pub fn record(s: &Stream, p: &FpsParams, bufs: &[&GpuTensor]) -> Result<(), GpuError> {
    s.launch(p, bufs)
}
