//! 2D convolution 3×3 or 1×1, stride 1, zero padding, optional ReLU (`shaders/conv2d.wgsl`).
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};
use crate::shaders::Shader;

/// `x [batch][cin][h][w]`, `w [cout][cin][k][k]`, `b [cout]`, `y [batch][cout][h][w]`.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Conv2dParams {
    /// Images.
    pub batch: u32,
    /// Input channels.
    pub cin: u32,
    /// Output channels.
    pub cout: u32,
    /// Height.
    pub h: u32,
    /// Width.
    pub w: u32,
    /// Kernel size (3 or 1).
    pub ksize: u32,
    /// 1 for ReLU on the output.
    pub relu: u32,
    /// Padding.
    pub _pad: u32,
}

impl Conv2dParams {
    /// FLOPs of one call.
    pub fn flops(&self) -> f64 {
        let k = (self.cin * self.ksize * self.ksize) as usize;
        super::gemm_flops(self.cout as usize, (self.batch * self.h * self.w) as usize, k)
    }
}

/// Record the convolution.
pub fn record(s: &Stream, p: &Conv2dParams, x: &GpuTensor, w: &GpuTensor, b: &GpuTensor, y: &GpuTensor) -> Result<(), GpuError> {
    let g = super::gemm_groups(p.cout as usize, (p.batch * p.h * p.w) as usize);
    s.dispatch(Shader::Conv2d, "main", p, &[x, w, b, y], g)
}
