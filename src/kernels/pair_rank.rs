//! The learned pair ranker (`shaders/pair_rank.wgsl`; see the shader for buffer layouts).
//!
//! `pairing = learned` ranks the candidate pairs by a small MLP on each pair's
//! geometry, expressed relative to the estimated centre of mass in a frame that
//! turns with the pair about gravity, and on its physics score (the
//! `pair_physics` output). It is trained (`partialbigrasp-train ranker`) on
//! pairs of the engine's own *predicted* candidates, labelled by DG16M's force
//! test on the true object (`partialbigrasp-eval ceiling --dump`).
use super::{f, groups_1d, Bindings, Kernel, Work};
use super::Shader;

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

impl Kernel for PairRankParams {
    type Params = Self;
    fn params(&self) -> Self {
        *self
    }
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
    fn twin(&self, r: &[&[f32]], w: &mut [&mut [f32]]) {
        let (&[pairs, rec, phys, coms, weights], [score]) = (r, w) else { return };
        forward(self, pairs, rec, phys, coms, weights, score);
    }
}

// ---- CPU twin ----

use crate::kernels::layout::grasp;

type V = [f32; 3];

fn sub(a: V, b: V) -> V {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: V, b: V) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// One grasp as the ranker sees it: pose columns and opening.
#[derive(Clone, Copy, Debug)]
pub struct RankGrasp {
    /// Grasp centre `t + d·a` (world, m).
    pub centre: V,
    /// Baseline (closing direction), unit.
    pub baseline: V,
    /// Approach, unit.
    pub approach: V,
    /// Opening width (m).
    pub width: f32,
    /// Graspability p_g.
    pub graspability: f32,
}

impl RankGrasp {
    /// From a 16-float grasp record (R row-major, t, p_g, offset, …).
    pub fn from_record(r: &[f32], depth: f32, max_width: f32) -> Self {
        let rot = [[r[0], r[1], r[2]], [r[3], r[4], r[5]], [r[6], r[7], r[8]]];
        let t = [r[grasp::T], r[grasp::T + 1], r[grasp::T + 2]];
        Self::from_pose(rot, t, (2.0 * r[grasp::OFFSET].abs()).min(max_width), r[grasp::GRASPABILITY], depth)
    }

    /// From a pose (rotation row-major: columns baseline, approach, …; palm
    /// centre `t`, m), its opening and graspability, for a gripper of `depth`.
    /// The trainer's ranker stage reads dumped poses through this too.
    pub fn from_pose(rot: [[f32; 3]; 3], t: V, width: f32, graspability: f32, depth: f32) -> Self {
        let (b, a) = ([rot[0][0], rot[1][0], rot[2][0]], [rot[0][1], rot[1][1], rot[2][1]]);
        RankGrasp { centre: [t[0] + depth * a[0], t[1] + depth * a[1], t[2] + depth * a[2]], baseline: b, approach: a, width, graspability }
    }
}

/// The [`FEATURES`] inputs of the ordered pair (A, B) with physics score `s`
/// and centre-of-mass estimate `com` (x, y; world).
pub fn features(a: &RankGrasp, b: &RankGrasp, s: f32, com: [f32; 2]) -> [f32; FEATURES] {
    let d = sub(b.centre, a.centre);
    let h = (d[0] * d[0] + d[1] * d[1]).sqrt();
    // x: horizontal A → B (any horizontal direction when B is straight above A)
    let x = if h > 1e-9 { [d[0] / h, d[1] / h, 0.0] } else { [1.0, 0.0, 0.0] };
    let y = [-x[1], x[0], 0.0];
    let fr = |v: V| [dot(x, v), dot(y, v), v[2]];
    let canon = |v: V| {
        let f = fr(v);
        if f[0] < 0.0 {
            [-f[0], -f[1], -f[2]]
        } else {
            f
        }
    };
    let c = [com[0], com[1], 0.5 * (a.centre[2] + b.centre[2])];
    let (ra, rb) = (fr(sub(a.centre, c)), fr(sub(b.centre, c)));
    let (ba, bb) = (canon(a.baseline), canon(b.baseline));
    let (aa, ab) = (fr(a.approach), fr(b.approach));
    [
        ra[0],
        ra[1],
        ra[2],
        rb[0],
        rb[1],
        rb[2],
        ba[0],
        ba[1],
        ba[2],
        bb[0],
        bb[1],
        bb[2],
        aa[0],
        aa[1],
        aa[2],
        ab[0],
        ab[1],
        ab[2],
        a.width,
        b.width,
        a.graspability,
        b.graspability,
        s,
        (s + 1e-3).max(1e-6).ln(),
        dot(d, d).sqrt(),
    ]
}

/// The MLP's logit on one input vector; `w` as [`PairRankParams::weights_len`].
pub fn logit(x: &[f32; FEATURES], w: &[f32], h: usize) -> f32 {
    let nd = FEATURES;
    let (mean, std) = (&w[..nd], &w[nd..2 * nd]);
    let o = 2 * nd;
    let (w1, b1) = (&w[o..o + h * nd], &w[o + h * nd..o + h * nd + h]);
    let o = o + h * nd + h;
    let (w2, b2) = (&w[o..o + h * h], &w[o + h * h..o + h * h + h]);
    let o = o + h * h + h;
    let (w3, b3) = (&w[o..o + h], w[o + h]);
    let xn: Vec<f32> = (0..nd).map(|i| (x[i] - mean[i]) / std[i]).collect();
    let h1: Vec<f32> = (0..h).map(|j| (b1[j] + (0..nd).map(|i| w1[j * nd + i] * xn[i]).sum::<f32>()).max(0.0)).collect();
    let h2: Vec<f32> = (0..h).map(|j| (b2[j] + (0..h).map(|i| w2[j * h + i] * h1[i]).sum::<f32>()).max(0.0)).collect();
    b3 + (0..h).map(|j| w3[j] * h2[j]).sum::<f32>()
}

fn sig(v: f32) -> f32 {
    1.0 / (1.0 + (-v).exp())
}

/// Ranker score of every unordered pair: the mean of σ(logit) over both
/// orders; a pair the physics score marks as none (< 0) stays −1.
pub fn forward(p: &PairRankParams, pairs: &[f32], rec: &[f32], phys: &[f32], coms: &[f32], weights: &[f32], score: &mut [f32]) {
    let h = p.hidden as usize;
    let com = [coms[0], coms[1]];
    for q in 0..p.pairs as usize {
        let s = phys[q];
        if s < 0.0 {
            score[q] = -1.0;
            continue;
        }
        let (i, j) = (pairs[2 * q] as usize, pairs[2 * q + 1] as usize);
        let a = RankGrasp::from_record(&rec[grasp::LEN * i..grasp::LEN * (i + 1)], p.depth, p.max_width);
        let b = RankGrasp::from_record(&rec[grasp::LEN * j..grasp::LEN * (j + 1)], p.depth, p.max_width);
        let l0 = logit(&features(&a, &b, s, com), weights, h);
        let l1 = logit(&features(&b, &a, s, com), weights, h);
        score[q] = 0.5 * (sig(l0) + sig(l1));
    }
}
