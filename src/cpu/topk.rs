//! CPU reference of `shaders/topk.wgsl`.
pub use crate::contract::topk::TopKParams;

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
