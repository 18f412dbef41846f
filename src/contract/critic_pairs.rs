//! Critic first layer per ordered pair from per-grasp halves (`shaders/critic_pairs.wgsl`).
//!
//! The contract of `shaders/critic_pairs.wgsl`, shared by its launch ([`crate::kernels::critic_pairs`])
//! and its CPU twin ([`crate::cpu::critic_pairs`]).
use super::{f, groups_1d, Bindings, Contract, Work};
use crate::shaders::Shader;

/// `pairs [P][2]` (f32 indices), `u, v [m][hid]` → `h [P][hid] = relu(u[a] + v[b])`.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct CriticPairsParams {
    /// Ordered pairs.
    pub pairs: u32,
    /// Hidden width of the first layer.
    pub hid: u32,
    /// Padding.
    pub _p: [u32; 2],
}

impl Contract for CriticPairsParams {
    const SHADER: Shader = Shader::CriticPairs;
    const BINDINGS: Bindings = Bindings { read: &["pairs", "u", "v"], write: &["h"] };
    fn groups(&self) -> [u32; 3] {
        groups_1d(self.out_len(), 256)
    }
    fn work(&self) -> Work {
        Work::new(2.0 * self.out_len() as f64, 2.0 * f(self.pairs) + 3.0 * self.out_len() as f64)
    }
}

impl CriticPairsParams {
    /// Elements of `h` (`[pairs][hid]`).
    pub fn out_len(&self) -> usize {
        (self.pairs * self.hid) as usize
    }
}
