//! Unique grasps of the selected pairs (`shaders/unique.wgsl`; see the shader for buffer layouts).
//!
//! The contract of `shaders/unique.wgsl`, shared by its launch ([`crate::kernels::unique`])
//! and its CPU twin ([`crate::cpu::unique`]).
use super::{f, Bindings, Contract, Work};
use crate::shaders::Shader;

/// Params of `shaders/unique.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct UniqueParams {
    /// Selected pairs.
    pub k: u32,
    /// Candidate slots.
    pub kc: u32,
    /// Padding.
    pub _p0: u32,
    /// Padding.
    pub _p1: u32,
}

impl Contract for UniqueParams {
    const SHADER: Shader = Shader::Unique;
    const BINDINGS: Bindings = Bindings { read: &["sel", "pairs"], write: &["slots", "uniq", "stats", "map"] };
    fn groups(&self) -> [u32; 3] {
        [1, 1, 1]
    }
    fn work(&self) -> Work {
        Work::new(0.0, 6.0 * f(self.k))
    }
}
