//! The learned pair ranker (`shaders/pair_rank.wgsl`; see the shader for buffer layouts).
//!
//! The contract of `shaders/pair_rank.wgsl`, shared by its launch ([`crate::kernels::pair_rank`])
//! and its CPU twin ([`crate::cpu::pair_rank`]).
//!
//! `pairing = learned` ranks the candidate pairs by a small MLP on each pair's
//! geometry, expressed relative to the estimated centre of mass in a frame that
//! turns with the pair about gravity, and on its physics score (the
//! `pair_physics` output). It is trained (`tools/train/ranker.py`) on
//! pairs of the engine's own *predicted* candidates, labelled by DG16M's force
//! test on the true object (`partialbigrasp-eval ceiling --dump`).
use super::{f, groups_1d, Bindings, Contract, Work};
use crate::shaders::Shader;

/// Inputs per ordered pair (A, B): grasp centres `t + d·a` relative to the
/// centre of mass (2 × 3), baselines with their sign fixed (2 × 3), approaches
/// (2 × 3), widths (2), graspabilities (2), the physics score s, ln(s + 10⁻³),
/// the centre distance. Vectors are in the frame x = the horizontal direction
/// from A to B, z = up, y = z × x; the centre of mass has the pair midpoint's
/// height (the force test does not depend on it).
pub const FEATURES: usize = 25;

/// Params of `shaders/pair_rank.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct PairRankParams {
    /// Unordered pairs.
    pub pairs: u32,
    /// Hidden width of both hidden layers (≤ [`MAX_HIDDEN`]).
    pub hidden: u32,
    /// Gripper depth (m).
    pub depth: f32,
    /// Gripper maximum opening (m): widths are `min(2 |offset|, max_width)`.
    pub max_width: f32,
}

/// Largest hidden width the shader's private arrays hold.
pub const MAX_HIDDEN: usize = 64;

impl PairRankParams {
    /// Length of the flat weights buffer for hidden width `h`: input mean and
    /// std (2 D), W1 [h][D], b1 [h], W2 [h][h], b2 [h], w3 [h], b3.
    pub fn weights_len(h: usize) -> usize {
        2 * FEATURES + h * FEATURES + h + h * h + h + h + 1
    }
}

impl Contract for PairRankParams {
    const SHADER: Shader = Shader::PairRank;
    const BINDINGS: Bindings = Bindings { read: &["pairs", "rec", "phys", "coms", "weights"], write: &["score"] };
    fn groups(&self) -> [u32; 3] {
        groups_1d(self.pairs as usize, 64)
    }
    fn work(&self) -> Work {
        let h = f(self.hidden);
        let d = FEATURES as f64;
        // two orders, each: features (~150) + three layers
        let flop = 2.0 * (150.0 + 2.0 * h * d + 2.0 * h * h + 2.0 * h + 30.0);
        Work::new(flop * f(self.pairs), 40.0 * f(self.pairs))
    }
}
