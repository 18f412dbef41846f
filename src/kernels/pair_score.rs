//! Symmetric critic pair score (`shaders/pair_score.wgsl`; see the shader for buffer layouts).
use super::{f, groups_1d, Bindings, Kernel, Work};
use super::Shader;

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

impl Kernel for PairScoreParams {
    type Params = Self;
    fn params(&self) -> Self {
        *self
    }
    const SHADER: Shader = Shader::PairScore;
    const BINDINGS: Bindings = Bindings { read: &["logits", "pairs", "rec", "stats"], write: &["score"] };
    fn groups(&self) -> [u32; 3] {
        groups_1d(self.pairs as usize, 256)
    }
    fn work(&self) -> Work {
        Work::new(40.0 * f(self.pairs), 40.0 * f(self.pairs))
    }
    fn twin(&self, r: &[&[f32]], w: &mut [&mut [f32]]) {
        let (&[logits, pairs, rec, stats], [score]) = (r, w) else { return };
        forward(self, logits, pairs, rec, stats, score);
    }
}

// ---- CPU twin ----

use crate::kernels::layout::grasp;

fn sig(v: f32) -> f32 {
    1.0 / (1.0 + (-v).exp())
}

/// Symmetric scores of unordered pairs, −1 when invalid or too close.
pub fn forward(p: &PairScoreParams, logits: &[f32], pairs: &[f32], rec: &[f32], stats: &[f32], score: &mut [f32]) {
    let centre = |g: usize| -> [f32; 3] {
        let b = &rec[grasp::LEN * g..grasp::LEN * (g + 1)];
        [b[grasp::T] + p.depth * b[1], b[grasp::T + 1] + p.depth * b[4], b[grasp::T + 2] + p.depth * b[7]]
    };
    let nc = stats[crate::kernels::layout::stats::CANDIDATES] as usize;
    for q in 0..p.pairs as usize {
        let (i, j) = (pairs[2 * q] as usize, pairs[2 * q + 1] as usize);
        score[q] = -1.0;
        if i < nc && j < nc {
            let (a, b) = (centre(i), centre(j));
            let d = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt();
            if d >= p.min_dist {
                score[q] = 0.5 * (sig(logits[2 * q]) + sig(logits[2 * q + 1]));
            }
        }
    }
}
