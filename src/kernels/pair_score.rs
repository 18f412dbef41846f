//! Symmetric critic pair score (`shaders/pair_score.wgsl`; see the shader for buffer layouts).
pub use crate::contract::pair_score::*;
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};

/// Record one launch with `bufs` in binding order (`BINDINGS` of its contract).
pub fn record(s: &Stream, p: &PairScoreParams, bufs: &[&GpuTensor]) -> Result<(), GpuError> {
    s.launch(p, bufs)
}
