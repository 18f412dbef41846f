//! Max-pool 2×2 stride 2 (`shaders/max_pool.wgsl`).
//!
//! The contract of `shaders/max_pool.wgsl`, shared by its launch ([`crate::kernels::max_pool`])
//! and its CPU twin ([`crate::cpu::max_pool`]).
use super::{f, groups_1d, Bindings, Contract, Work};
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

impl Contract for MaxPoolParams {
    const SHADER: Shader = Shader::MaxPool;
    const BINDINGS: Bindings = Bindings { read: &["x"], write: &["y"] };
    fn groups(&self) -> [u32; 3] {
        groups_1d(self.out_len(), 256)
    }
    fn work(&self) -> Work {
        Work::new(3.0 * self.out_len() as f64, f(self.planes * self.h * self.w) + self.out_len() as f64)
    }
}

impl MaxPoolParams {
    /// Elements of `y` (`[planes][h/2][w/2]`).
    pub fn out_len(&self) -> usize {
        (self.planes * (self.h / 2) * (self.w / 2)) as usize
    }
}
