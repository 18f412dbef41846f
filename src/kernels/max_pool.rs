//! Max-pool 2×2 stride 2 (`shaders/max_pool.wgsl`).
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};
use crate::shaders::Shader;

/// `x [planes][h][w]` → `y [planes][h/2][w/2]`.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct MaxPoolParams {
    /// Images × channels.
    pub planes: u32,
    /// Input height.
    pub h: u32,
    /// Input width.
    pub w: u32,
    /// Padding.
    pub _pad: u32,
}

/// Record the pooling.
pub fn record(s: &Stream, p: &MaxPoolParams, x: &GpuTensor, y: &GpuTensor) -> Result<(), GpuError> {
    let n = (p.planes * (p.h / 2) * (p.w / 2)) as usize;
    s.dispatch(Shader::MaxPool, "main", p, &[x, y], super::groups_1d(n, 256))
}
