//! Fully connected layer (`shaders/linear.wgsl`), the building block of
//! ResnetBlockFC, the decoders and the grasp / critic MLPs.
//!
//! The contract of `shaders/linear.wgsl`, shared by its launch ([`crate::kernels::linear`])
//! and its CPU twin ([`crate::cpu::linear`]).
use super::{f, Bindings, Contract, Work};
use crate::shaders::Shader;

/// ReLU on the input.
pub const RELU_IN: u32 = 1;

/// ReLU on the output.
pub const RELU_OUT: u32 = 2;

/// Add a tensor shaped like the output.
pub const ADD: u32 = 4;

/// `x [rows][fin]`, `w [fout][fin]`, `b [fout]`, `y [rows][fout]`.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct LinearParams {
    /// Rows (points / queries).
    pub rows: u32,
    /// Input features.
    pub fin: u32,
    /// Output features.
    pub fout: u32,
    /// [`RELU_IN`] | [`RELU_OUT`] | [`ADD`].
    pub flags: u32,
}

impl LinearParams {
    /// FLOPs of one call.
    pub fn flops(&self) -> f64 {
        super::gemm_flops(self.fout as usize, self.rows as usize, self.fin as usize)
    }
}

impl Contract for LinearParams {
    const SHADER: Shader = Shader::Linear;
    const BINDINGS: Bindings = Bindings { read: &["x", "w", "b", "addend"], write: &["y"] };
    fn groups(&self) -> [u32; 3] {
        super::gemm_groups(self.fout as usize, self.rows as usize)
    }
    fn work(&self) -> Work {
        let add = if self.flags & ADD != 0 { self.out_len() as f64 } else { 0.0 };
        Work::new(self.flops(), f(self.rows * self.fin) + f(self.fout * self.fin) + f(self.fout) + self.out_len() as f64 + add)
    }
}

impl LinearParams {
    /// Elements of `y` (`[rows][fout]`).
    pub fn out_len(&self) -> usize {
        (self.rows * self.fout) as usize
    }
}
