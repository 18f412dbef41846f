//! Top-k selection (`shaders/topk.wgsl`; see the shader for buffer layouts).
use super::{f, Bindings, Kernel, Launch, Work};
use crate::kernels::layout::TOPK_CHUNK;
use super::Shader;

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

impl Kernel for TopKParams {
    type Params = Self;
    fn params(&self) -> Self {
        *self
    }
    const SHADER: Shader = Shader::TopK;
    const BINDINGS: Bindings = Bindings { read: &["scores"], write: &["sel", "stats", "work"] };
    /// ⌈k / [`TOPK_CHUNK`]⌉ launches, each going on from the last.
    fn launches(&self) -> Vec<Launch<Self>> {
        (0..self.k.max(1)).step_by(TOPK_CHUNK as usize).map(|start| Launch { entry: "main", params: TopKParams { start, ..*self }, groups: self.groups() }).collect()
    }
    fn groups(&self) -> [u32; 3] {
        [1, 1, 1]
    }
    fn work(&self) -> Work {
        let nk = f(self.n) * f(self.k);
        Work::new(nk, nk)
    }
    fn twin(&self, r: &[&[f32]], w: &mut [&mut [f32]]) {
        let (&[scores], [sel, stats, _work]) = (r, w) else { return };
        forward(self, scores, sel, stats);
    }
}

// ---- CPU twin ----

/// The k largest non-negative scores, descending, lowest index on ties: all k
/// selections at once (the device splits them into launches of `TOPK_CHUNK`; `p.start`
/// is ignored here).
pub fn forward(p: &TopKParams, scores: &[f32], sel: &mut [f32], stats: &mut [f32]) {
    let mut work = scores[..p.n as usize].to_vec();
    sel[..p.k as usize].fill(-1.0);
    let mut count = 0;
    for c in 0..p.k as usize {
        let (mut bv, mut bi) = (-1f32, usize::MAX);
        for (i, &v) in work.iter().enumerate() {
            if v > bv {
                bv = v;
                bi = i;
            }
        }
        if bv < 0.0 {
            break;
        }
        sel[c] = bi as f32;
        work[bi] = -2.0;
        count = c + 1;
    }
    stats[p.slot as usize] = count as f32;
}
