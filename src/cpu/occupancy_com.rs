//! CPU reference of `shaders/occupancy_com.wgsl`.
use crate::contract::layout::stats as slot;
pub use crate::contract::occupancy_com::{centres, mode, OccupancyComParams, WG};

/// The mean of the occupied grid points (logit > `thr`) in world coordinates, or
/// the cloud's mean when none is occupied; then the centres around it ([`centres`]). `stats[COM..COM + 4]` = (occupied, fallback, x, y).
/// Sums run in the shader's order (per-thread strided partial sums, then a
/// tree), so the two agree to rounding. With [`mode::BOX`] the estimate is the
/// scene's centre and the stats read (0, 0, x, y).
pub fn forward(p: &OccupancyComParams, logits: &[f32], pts: &[f32], cloud: &[f32], scene: &[f32], coms: &mut [f32], stats: &mut [f32]) {
    if p.mode == mode::BOX {
        let est = [scene[0], scene[1], scene[2]];
        let c = centres(est, p.ncom as usize, p.offset, p.weight);
        coms[..c.len()].copy_from_slice(&c);
        stats[slot::COM..slot::COM + 4].copy_from_slice(&[0.0, 0.0, est[0], est[1]]);
        return;
    }
    let wg = WG as usize;
    let mut part = vec![[0.0f32; 4]; wg];
    let mut cpart = vec![[0.0f32; 3]; wg];
    for (t, (acc, cacc)) in part.iter_mut().zip(cpart.iter_mut()).enumerate() {
        let mut i = t;
        while i < p.q as usize {
            if logits[i] > p.thr {
                for a in 0..3 {
                    acc[a] += pts[3 * i + a];
                }
                acc[3] += 1.0;
            }
            i += wg;
        }
        let mut i = t;
        while i < p.n as usize {
            for a in 0..3 {
                cacc[a] += cloud[3 * i + a];
            }
            i += wg;
        }
    }
    let mut w = wg / 2;
    while w > 0 {
        for t in 0..w {
            for a in 0..4 {
                part[t][a] += part[t + w][a];
            }
            for a in 0..3 {
                cpart[t][a] += cpart[t + w][a];
            }
        }
        w /= 2;
    }
    let (sum, cnt) = ([part[0][0], part[0][1], part[0][2]], part[0][3]);
    let est: [f32; 3] = if cnt > 0.0 {
        std::array::from_fn(|a| scene[a] + scene[3] * sum[a] / cnt)
    } else {
        std::array::from_fn(|a| cpart[0][a] / (p.n.max(1) as f32))
    };
    let c = centres(est, p.ncom as usize, p.offset, p.weight);
    coms[..c.len()].copy_from_slice(&c);
    stats[slot::COM..slot::COM + 4].copy_from_slice(&[cnt, (cnt == 0.0) as u32 as f32, est[0], est[1]]);
}
