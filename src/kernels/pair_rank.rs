//! Learned pair ranker (`shaders/pair_rank.wgsl`; see the shader for buffer layouts).
pub use crate::contract::pair_rank::*;
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};

/// Record one launch with `bufs` in binding order (`BINDINGS` of its contract).
pub fn record(s: &Stream, p: &PairRankParams, bufs: &[&GpuTensor]) -> Result<(), GpuError> {
    s.launch(p, bufs)
}
