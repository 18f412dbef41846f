//! Critic first layer per ordered pair from per-grasp halves (`shaders/critic_pairs.wgsl`).
pub use crate::contract::critic_pairs::*;
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};

/// Record the pair layer.
pub fn record(s: &Stream, p: &CriticPairsParams, pairs: &GpuTensor, u: &GpuTensor, v: &GpuTensor, h: &GpuTensor) -> Result<(), GpuError> {
    s.launch(p, &[pairs, u, v, h])
}
