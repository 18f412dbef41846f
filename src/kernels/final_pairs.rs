//! Validation and output pair records (`shaders/final_pairs.wgsl`; see the shader for buffer layouts).
use super::{f, groups_1d, Bindings, Kernel, Work};
use super::Shader;

/// Params of `shaders/final_pairs.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct FinalPairsParams {
    /// Selected pairs.
    pub k: u32,
    /// 1 to apply the occupancy validation at the final poses; 2 to apply it
    /// at the final and at the unrefined poses (`evals`' before half, and
    /// `hits` `[2][U][2]`: final, then unrefined); 0 keeps every pair.
    pub validate: u32,
    /// Max outer occupancy.
    pub max_outer: f32,
    /// Min inner occupancy.
    pub min_inner: f32,
    /// Gripper max opening (m).
    pub max_width: f32,
    /// Grasp slots U.
    pub grasps: u32,
    /// Keep a grasp only if at most this many observed points lie inside its
    /// body (`hits`, from `shaders/cloud_hits.wgsl`); negative: no cloud check.
    pub max_hits: f32,
    /// Padding.
    pub _p0: u32,
}

impl Kernel for FinalPairsParams {
    type Params = Self;
    fn params(&self) -> Self {
        *self
    }
    const SHADER: Shader = Shader::FinalPairs;
    const BINDINGS: Bindings = Bindings { read: &["slots", "scores", "poses", "cand", "uniq", "evals", "hits"], write: &["out", "fscore"] };
    fn groups(&self) -> [u32; 3] {
        groups_1d(self.k as usize, 64)
    }
    fn work(&self) -> Work {
        Work::new(f(self.k) * 22.0, f(self.k) * 88.0)
    }
    fn twin(&self, r: &[&[f32]], w: &mut [&mut [f32]]) {
        let (&[slots, scores, poses, cand, uniq, evals, hits], [out, fscore]) = (r, w) else { return };
        forward(self, slots, scores, poses, cand, uniq, evals, hits, out, fscore);
    }
}

// ---- CPU twin ----

use crate::kernels::layout::pair::{CANDIDATE, CLOUD, COST, GRASPABILITY, LEN, OCCUPANCY, POSE, SCORE, WIDTH};
use crate::kernels::layout::{grasp, pose};

/// Output records and validated scores; see the shader for the layout.
pub fn forward(
    p: &FinalPairsParams,
    slots: &[f32],
    scores: &[f32],
    poses: &[f32],
    cand: &[f32],
    uniq: &[f32],
    evals: &[f32],
    hits: &[f32],
    out: &mut [f32],
    fscore: &mut [f32],
) {
    let ug = p.grasps as usize;
    for q in 0..p.k as usize {
        let o = &mut out[LEN * q..LEN * q + LEN];
        o.fill(0.0);
        let s = slots[3 * q];
        if s < 0.0 {
            fscore[q] = -1.0;
            continue;
        }
        let mut ok = true;
        for e in 0..2 {
            let u = slots[3 * q + 1 + e] as usize;
            let c = uniq[u] as usize;
            o[POSE + pose::LEN * e..POSE + pose::LEN * (e + 1)].copy_from_slice(&poses[pose::LEN * u..pose::LEN * (u + 1)]);
            o[WIDTH + e] = (2.0 * cand[grasp::LEN * c + grasp::OFFSET].abs()).min(p.max_width);
            o[GRASPABILITY + e] = cand[grasp::LEN * c + grasp::GRASPABILITY];
            o[COST + 2 * e] = evals[4 * u];
            let a = &evals[4 * (ug + u)..4 * (ug + u) + 4];
            o[COST + 2 * e + 1] = a[0];
            o[CANDIDATE + e] = c as f32;
            o[OCCUPANCY + 2 * e] = a[1];
            o[OCCUPANCY + 2 * e + 1] = a[2];
            o[CLOUD + 2 * e] = hits[2 * u];
            o[CLOUD + 2 * e + 1] = hits[2 * u + 1];
            if !(a[1] < p.max_outer && a[2] > p.min_inner) {
                ok = false;
            }
            if p.max_hits >= 0.0 && hits[2 * u] > p.max_hits {
                ok = false;
            }
            if p.validate == 2 {
                // also at the unrefined pose: its before evals and its cloud counts (hits [2][U][2])
                let b = &evals[4 * u..4 * u + 4];
                if !(b[1] < p.max_outer && b[2] > p.min_inner) {
                    ok = false;
                }
                if p.max_hits >= 0.0 && hits[2 * (ug + u)] > p.max_hits {
                    ok = false;
                }
            }
        }
        let sc = scores[s as usize];
        o[SCORE] = sc;
        fscore[q] = if ok || p.validate == 0 { sc } else { -1.0 };
    }
}
