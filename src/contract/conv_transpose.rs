//! Transposed convolution 2×2 stride 2 (`shaders/conv_transpose.wgsl`).
//!
//! The contract of `shaders/conv_transpose.wgsl`, shared by its launch ([`crate::kernels::conv_transpose`])
//! and its CPU twin ([`crate::cpu::conv_transpose`]).
use super::{f, Bindings, Contract, Work};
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

impl Contract for ConvTransposeParams {
    const SHADER: Shader = Shader::ConvTranspose;
    const BINDINGS: Bindings = Bindings { read: &["x", "w", "b"], write: &["y"] };
    fn groups(&self) -> [u32; 3] {
        super::gemm_groups(4 * self.cout as usize, (self.batch * self.h * self.w) as usize)
    }
    fn work(&self) -> Work {
        let (x, w) = (f(self.batch * self.cin * self.h * self.w), f(self.cin * self.cout * 4));
        Work::new(self.flops(), x + w + f(self.cout) + self.out_len() as f64)
    }
}

impl ConvTransposeParams {
    /// Elements of `y` (`[batch][cout][2h][2w]`).
    pub fn out_len(&self) -> usize {
        (self.batch * self.cout * 4 * self.h * self.w) as usize
    }
}
