//! Transposed convolution 2×2 stride 2 (`shaders/conv_transpose.wgsl`).
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};
use crate::shaders::Shader;

/// `x [batch][cin][h][w]`, `w [cin][cout][2][2]`, `b [cout]`, `y [batch][cout][2h][2w]`.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ConvTransposeParams {
    /// Images.
    pub batch: u32,
    /// Input channels.
    pub cin: u32,
    /// Output channels.
    pub cout: u32,
    /// Input height.
    pub h: u32,
    /// Input width.
    pub w: u32,
    /// Padding.
    pub _p: [u32; 3],
}

impl ConvTransposeParams {
    /// FLOPs of one call.
    pub fn flops(&self) -> f64 {
        super::gemm_flops(4 * self.cout as usize, (self.batch * self.h * self.w) as usize, self.cin as usize)
    }
}

/// Record the transposed convolution.
pub fn record(s: &Stream, p: &ConvTransposeParams, x: &GpuTensor, w: &GpuTensor, b: &GpuTensor, y: &GpuTensor) -> Result<(), GpuError> {
    let g = super::gemm_groups(4 * p.cout as usize, (p.batch * p.h * p.w) as usize);
    s.dispatch(Shader::ConvTranspose, "main", p, &[x, w, b, y], g)
}
