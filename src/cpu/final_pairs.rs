//! CPU reference of `shaders/final_pairs.wgsl`.
pub use crate::contract::final_pairs::FinalPairsParams;
use crate::contract::layout::pair::{CANDIDATE, CLOUD, COST, GRASPABILITY, LEN, OCCUPANCY, POSE, SCORE, WIDTH};
use crate::contract::layout::{grasp, pose};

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
