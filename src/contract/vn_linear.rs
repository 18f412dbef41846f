//! VN linear layer (`shaders/vn_linear.wgsl`).
//!
//! The contract of `shaders/vn_linear.wgsl`, shared by its launch ([`crate::kernels::vn_linear`])
//! and its CPU twin ([`crate::cpu::vn_linear`]).
use super::{f, Bindings, Contract, Work};
use crate::shaders::Shader;

/// Shapes: `x [n][cin][3]`, `w [cout][cin]`, `y [n][cout][3]`; `add != 0` adds a
/// tensor shaped like `y`.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct VnLinearParams {
    /// Points.
    pub n: u32,
    /// Input vector channels.
    pub cin: u32,
    /// Output vector channels.
    pub cout: u32,
    /// 1 to add `addend` to the output.
    pub add: u32,
}

impl VnLinearParams {
    /// FLOPs of one call.
    pub fn flops(&self) -> f64 {
        super::gemm_flops(self.cout as usize, 3 * self.n as usize, self.cin as usize)
    }
}

impl Contract for VnLinearParams {
    const SHADER: Shader = Shader::VnLinear;
    const BINDINGS: Bindings = Bindings { read: &["x", "w", "addend"], write: &["y"] };
    fn groups(&self) -> [u32; 3] {
        super::gemm_groups(self.cout as usize, self.n as usize)
    }
    fn work(&self) -> Work {
        let add = if self.add != 0 { self.out_len() as f64 } else { 0.0 };
        Work::new(self.flops(), f(self.n * self.cin * 3) + f(self.cout * self.cin) + self.out_len() as f64 + add)
    }
}

impl VnLinearParams {
    /// Elements of `y` (`[n][cout][3]`).
    pub fn out_len(&self) -> usize {
        (self.n * self.cout * 3) as usize
    }
}
