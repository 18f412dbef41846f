//! Critic first layer per ordered pair from per-grasp halves (`shaders/critic_pairs.wgsl`).
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};
use crate::shaders::Shader;

/// `pairs [P][2]` (f32 indices), `u, v [m][hid]` → `h [P][hid] = relu(u[a] + v[b])`.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct CriticPairsParams {
    /// Ordered pairs.
    pub pairs: u32,
    /// Hidden width of the first layer.
    pub hid: u32,
    /// Padding.
    pub _p: [u32; 2],
}

/// Record the pair layer.
pub fn record(s: &Stream, p: &CriticPairsParams, pairs: &GpuTensor, u: &GpuTensor, v: &GpuTensor, h: &GpuTensor) -> Result<(), GpuError> {
    s.dispatch(Shader::CriticPairs, "main", p, &[pairs, u, v, h], super::groups_1d((p.pairs * p.hid) as usize, 256))
}
