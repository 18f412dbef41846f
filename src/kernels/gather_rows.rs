//! Row gather by f32 indices (`shaders/gather_rows.wgsl`; see the shader for buffer layouts).
pub use crate::contract::gather_rows::*;
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};

/// Record one launch with `bufs` in binding order (`BINDINGS` of its contract).
pub fn record(s: &Stream, p: &GatherRowsParams, bufs: &[&GpuTensor]) -> Result<(), GpuError> {
    s.launch(p, bufs)
}
