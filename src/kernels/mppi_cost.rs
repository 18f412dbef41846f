//! MPPI sample cost (`shaders/mppi_cost.wgsl`; see the shader for buffer layouts).
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};
use crate::shaders::Shader;

/// Params of `shaders/mppi_cost.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct MppiCostParams {
    /// Crops in this chunk.
    pub crops: u32,
    /// First crop of this chunk.
    pub first: u32,
    /// Outer points.
    pub n_outer: u32,
    /// Inner points.
    pub n_inner: u32,
    /// K of TopK(o_inner).
    pub k_top: u32,
    /// Weight of the free-space term.
    pub w_free: f32,
    /// Weight of the contact term.
    pub w_contact: f32,
    /// Weight of |xi|^2.
    pub w_reg: f32,
}

/// Record one dispatch over `groups` workgroups with `bufs` in shader order.
pub fn record(s: &Stream, p: &MppiCostParams, bufs: &[&GpuTensor], groups: [u32; 3]) -> Result<(), GpuError> {
    s.dispatch(Shader::MppiCost, "main", p, bufs, groups)
}
