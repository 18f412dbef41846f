//! MPPI mean/covariance update (`shaders/mppi_update.wgsl`; see the shader for buffer layouts).
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};
use crate::shaders::Shader;

/// Params of `shaders/mppi_update.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct MppiUpdateParams {
    /// Grasp slots.
    pub grasps: u32,
    /// Samples per grasp.
    pub samples: u32,
    /// Temperature.
    pub lambda: f32,
    /// Covariance decay.
    pub decay: f32,
    /// Diagonal variance floor.
    pub floor: f32,
    /// Padding.
    pub _p0: u32,
    /// Padding.
    pub _p1: u32,
    /// Padding.
    pub _p2: u32,
}

/// Record one dispatch over `groups` workgroups with `bufs` in shader order.
pub fn record(s: &Stream, p: &MppiUpdateParams, bufs: &[&GpuTensor], groups: [u32; 3]) -> Result<(), GpuError> {
    s.dispatch(Shader::MppiUpdate, "main", p, bufs, groups)
}
