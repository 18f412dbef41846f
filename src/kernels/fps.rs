//! Graspability threshold + farthest-point sampling (`shaders/fps.wgsl`; see the shader for buffer layouts).
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};
use crate::shaders::Shader;

/// Params of `shaders/fps.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct FpsParams {
    /// Contacts.
    pub n: u32,
    /// Candidates wanted.
    pub k: u32,
    /// Graspability threshold.
    pub thr: f32,
    /// Padding.
    pub _pad: u32,
}

/// Record one dispatch over `groups` workgroups with `bufs` in shader order.
pub fn record(s: &Stream, p: &FpsParams, bufs: &[&GpuTensor], groups: [u32; 3]) -> Result<(), GpuError> {
    s.dispatch(Shader::Fps, "main", p, bufs, groups)
}
