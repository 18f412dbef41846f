//! Grasp-aligned crops with resampling (`shaders/crop.wgsl`; see the shader for buffer layouts).
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};
use crate::shaders::Shader;

/// Params of `shaders/crop.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct CropParams {
    /// Cloud points.
    pub n: u32,
    /// Points per crop.
    pub n_local: u32,
    /// First crop of this chunk.
    pub first: u32,
    /// RNG seed.
    pub seed: u32,
}

/// Record one dispatch over `groups` workgroups with `bufs` in shader order.
pub fn record(s: &Stream, p: &CropParams, bufs: &[&GpuTensor], groups: [u32; 3]) -> Result<(), GpuError> {
    s.dispatch(Shader::Crop, "main", p, bufs, groups)
}
