//! Symmetric critic pair score (`shaders/pair_score.wgsl`; see the shader for buffer layouts).
//!
//! The contract of `shaders/pair_score.wgsl`, shared by its launch ([`crate::kernels::pair_score`])
//! and its CPU twin ([`crate::cpu::pair_score`]).
use super::{f, groups_1d, Bindings, Contract, Work};
use crate::shaders::Shader;

/// Params of `shaders/pair_score.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct PairScoreParams {
    /// Unordered pairs.
    pub pairs: u32,
    /// Gripper depth (m).
    pub depth: f32,
    /// Minimum centre distance (m).
    pub min_dist: f32,
    /// Padding.
    pub _pad: u32,
}

impl Contract for PairScoreParams {
    const SHADER: Shader = Shader::PairScore;
    const BINDINGS: Bindings = Bindings { read: &["logits", "pairs", "rec", "stats"], write: &["score"] };
    fn groups(&self) -> [u32; 3] {
        groups_1d(self.pairs as usize, 256)
    }
    fn work(&self) -> Work {
        Work::new(40.0 * f(self.pairs), 40.0 * f(self.pairs))
    }
}
