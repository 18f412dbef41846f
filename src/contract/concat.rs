//! Concatenation along the inner axis (`shaders/concat.wgsl`).
//!
//! The contract of `shaders/concat.wgsl`, shared by its launch ([`crate::kernels::concat`])
//! and its CPU twin ([`crate::cpu::concat`]).
use super::{groups_1d, Bindings, Contract, Work};
use crate::shaders::Shader;

/// `a [outer][na]`, `b [outer][nb]` → `y [outer][na + nb]`.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ConcatParams {
    /// Outer count.
    pub outer: u32,
    /// Inner length of `a`.
    pub na: u32,
    /// Inner length of `b`.
    pub nb: u32,
    /// Padding.
    pub _pad: u32,
}

impl Contract for ConcatParams {
    const SHADER: Shader = Shader::Concat;
    const BINDINGS: Bindings = Bindings { read: &["a", "b"], write: &["y"] };
    fn groups(&self) -> [u32; 3] {
        groups_1d(self.out_len(), 256)
    }
    fn work(&self) -> Work {
        Work::new(0.0, 2.0 * self.out_len() as f64)
    }
}

impl ConcatParams {
    /// Elements of `y`.
    pub fn out_len(&self) -> usize {
        (self.outer * (self.na + self.nb)) as usize
    }
}
