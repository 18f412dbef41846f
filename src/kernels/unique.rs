//! Unique grasps of the selected pairs (`shaders/unique.wgsl`; see the shader for buffer layouts).
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};
use crate::shaders::Shader;

/// Params of `shaders/unique.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct UniqueParams {
    /// Selected pairs.
    pub k: u32,
    /// Candidate slots.
    pub kc: u32,
    /// Padding.
    pub _p0: u32,
    /// Padding.
    pub _p1: u32,
}

/// Record one dispatch over `groups` workgroups with `bufs` in shader order.
pub fn record(s: &Stream, p: &UniqueParams, bufs: &[&GpuTensor], groups: [u32; 3]) -> Result<(), GpuError> {
    s.dispatch(Shader::Unique, "main", p, bufs, groups)
}
