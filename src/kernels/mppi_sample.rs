//! MPPI sampling of SE(3) perturbations (`shaders/mppi_sample.wgsl`; see the shader for buffer layouts).
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};
use crate::shaders::Shader;

/// Params of `shaders/mppi_sample.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct MppiSampleParams {
    /// Grasp slots U.
    pub grasps: u32,
    /// Samples per grasp S.
    pub samples: u32,
    /// Iteration (RNG counter).
    pub iter: u32,
    /// RNG seed.
    pub seed: u32,
    /// 0 sample, 1 xi = mu, 2 xi = 0.
    pub mode: u32,
    /// Crop centre along the approach (m).
    pub d_crop: f32,
    /// Crop side (m).
    pub crop_size: f32,
    /// Padding.
    pub _pad: u32,
}

/// Record one dispatch over `groups` workgroups with `bufs` in shader order.
pub fn record(s: &Stream, p: &MppiSampleParams, bufs: &[&GpuTensor], groups: [u32; 3]) -> Result<(), GpuError> {
    s.dispatch(Shader::MppiSample, "main", p, bufs, groups)
}
