//! Symmetric critic pair score (`shaders/pair_score.wgsl`; see the shader for buffer layouts).
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};
use crate::shaders::Shader;

/// Params of `shaders/pair_score.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct PairScoreParams {
    /// Unordered pairs.
    pub pairs: u32,
    /// Gripper depth (m).
    pub depth: f32,
    /// Minimum centre distance (m).
    pub min_dist: f32,
    /// Padding.
    pub _pad: u32,
}

/// Record one dispatch over `groups` workgroups with `bufs` in shader order.
pub fn record(s: &Stream, p: &PairScoreParams, bufs: &[&GpuTensor], groups: [u32; 3]) -> Result<(), GpuError> {
    s.dispatch(Shader::PairScore, "main", p, bufs, groups)
}
