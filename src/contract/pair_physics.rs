//! Physics pair score (`shaders/pair_physics.wgsl`): DG16M's dual-grasp force
//! test on every candidate pair, solved by a fixed-iteration accelerated
//! projected gradient, under a few centres of mass.
//!
//! The contract of `shaders/pair_physics.wgsl`, shared by its launch ([`crate::kernels::pair_physics`])
//! and its CPU twin ([`crate::cpu::pair_physics`]).
use super::{f, groups_1d, Bindings, Contract, Work};
use crate::shaders::Shader;

/// Pairing modes (`mode`): how the physics share and the critic's score combine.
pub mod mode {
    /// `share + 1e-3 · critic` (the critic only breaks ties).
    pub const PHYSICS: u32 = 1;
    /// `share · critic`.
    pub const BOTH: u32 = 2;
}

/// Floats per candidate in `contacts`: p₀ (3), n₀ (3), p₁ (3), n₁ (3), valid, 3 pad.
pub const CONTACT_RECORD: usize = 16;

/// `pairs [P][2]`, `contacts [K][16]`, `coms [C][4]` (x, y, z, weight; weights
/// sum to 1), `critic [P]` (−1 = not a pair) → `score [P]`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct PairPhysicsParams {
    /// Unordered pairs.
    pub pairs: u32,
    /// Centres of mass in `coms`.
    pub ncom: u32,
    /// Solver iterations.
    pub iters: u32,
    /// [`mode`].
    pub mode: u32,
    /// Friction coefficient μ.
    pub mu: f32,
    /// Bound on each contact force (N).
    pub fmax: f32,
    /// Object weight m·g (N).
    pub weight: f32,
    /// Pass threshold on the residual, relative to the weight.
    pub tau: f32,
    /// Softness: a centre where the pair fails still counts
    /// `exp(−(‖r‖ − τw) / (soft·w))` (0 = pass or fail only).
    pub soft: f32,
    /// Padding.
    pub _pad: [u32; 3],
}

impl Contract for PairPhysicsParams {
    const SHADER: Shader = Shader::PairPhysics;
    const BINDINGS: Bindings = Bindings { read: &["pairs", "contacts", "coms", "critic"], write: &["score"] };
    fn groups(&self) -> [u32; 3] {
        groups_1d(self.pairs as usize, 64)
    }
    fn work(&self) -> Work {
        // per iteration: residual (4 crosses + sums ≈ 60), gradients (4 × 12),
        // step, 4 cone-and-ball projections (≈ 30 each), momentum (24 × 3)
        let per = 300.0 * f(self.iters) + 400.0;
        Work::new(per * f(self.pairs) * f(self.ncom), f(self.pairs) * 4.0 + 4.0 * f(self.ncom) + 32.0 * f(self.pairs))
    }
}
