//! Top-k selection (`shaders/topk.wgsl`; see the shader for buffer layouts).
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};
use crate::shaders::Shader;

/// Params of `shaders/topk.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct TopKParams {
    /// Scores.
    pub n: u32,
    /// Selections wanted.
    pub k: u32,
    /// Index in `stats` for the count.
    pub slot: u32,
    /// Padding.
    pub _pad: u32,
}

/// Record one dispatch over `groups` workgroups with `bufs` in shader order.
pub fn record(s: &Stream, p: &TopKParams, bufs: &[&GpuTensor], groups: [u32; 3]) -> Result<(), GpuError> {
    s.dispatch(Shader::TopK, "main", p, bufs, groups)
}
