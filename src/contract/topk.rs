//! Top-k selection (`shaders/topk.wgsl`; see the shader for buffer layouts).
//!
//! The contract of `shaders/topk.wgsl`, shared by its launch ([`crate::kernels::topk`])
//! and its CPU twin ([`crate::cpu::topk`]).
use super::{f, Bindings, Contract, Work};
use crate::shaders::Shader;

/// Params of `shaders/topk.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct TopKParams {
    /// Scores.
    pub n: u32,
    /// Selections wanted.
    pub k: u32,
    /// Index in `stats` for the count.
    pub slot: u32,
    /// First selection this launch makes (the launcher sets it; callers pass 0).
    /// The CPU twin makes all k at once.
    pub start: u32,
}

impl Contract for TopKParams {
    const SHADER: Shader = Shader::TopK;
    const BINDINGS: Bindings = Bindings { read: &["scores"], write: &["sel", "stats", "work"] };
    fn groups(&self) -> [u32; 3] {
        [1, 1, 1]
    }
    fn work(&self) -> Work {
        let nk = f(self.n) * f(self.k);
        Work::new(nk, nk)
    }
}
