//! Top-k selection (`shaders/topk.wgsl`; see the shader for buffer layouts).
use crate::contract::layout::TOPK_CHUNK;
pub use crate::contract::topk::*;
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};

/// Record the selection with `bufs` in binding order (`BINDINGS` of its
/// contract): ceil(k / [`TOPK_CHUNK`]) launches, each going on from the last.
pub fn record(s: &Stream, p: &TopKParams, bufs: &[&GpuTensor]) -> Result<(), GpuError> {
    for start in (0..p.k.max(1)).step_by(TOPK_CHUNK as usize) {
        s.launch(&TopKParams { start, ..*p }, bufs)?;
    }
    Ok(())
}
