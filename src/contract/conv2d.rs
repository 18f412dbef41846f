//! 2D convolution 3×3 or 1×1, stride 1, zero padding, optional ReLU (`shaders/conv2d.wgsl`).
//!
//! The contract of `shaders/conv2d.wgsl`, shared by its launch ([`crate::kernels::conv2d`])
//! and its CPU twin ([`crate::cpu::conv2d`]).
use super::{f, Bindings, Contract, Work};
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

impl Contract for Conv2dParams {
    const SHADER: Shader = Shader::Conv2d;
    const BINDINGS: Bindings = Bindings { read: &["x", "w", "b"], write: &["y"] };
    fn groups(&self) -> [u32; 3] {
        super::gemm_groups(self.cout as usize, (self.batch * self.h * self.w) as usize)
    }
    fn work(&self) -> Work {
        let (x, w) = (f(self.batch * self.cin * self.h * self.w), f(self.cout * self.cin * self.ksize * self.ksize));
        Work::new(self.flops(), x + w + f(self.cout) + self.out_len() as f64)
    }
}

impl Conv2dParams {
    /// Elements of `y`.
    pub fn out_len(&self) -> usize {
        (self.batch * self.cout * self.h * self.w) as usize
    }
}
