//! CPU reference of `shaders/grasp_contacts.wgsl`.
pub use crate::contract::grasp_contacts::GraspContactsParams;
use crate::contract::layout::{contact, grasp};
use crate::contract::layout::stats as slot;

/// Where each finger, closing from `centre ∓ half·b`, first meets occupancy
/// (logit > `thr`) along the sampled line, at the threshold crossing between
/// samples; normals ∓b. No occupied sample: the predicted width's contacts
/// `centre ∓ min(|o|, half)·b` with `fallback = 1`, `valid = 0` with 0
/// (`fallback = 2`: always the width's). A slot past the candidates: `valid = 0`.
pub fn forward(p: &GraspContactsParams, cand: &[f32], occ: &[f32], stats: &[f32], contacts: &mut [f32]) {
    let (k, s) = (p.k as usize, p.samples as usize);
    let nc = stats[slot::CANDIDATES] as usize;
    let step = 1.0 / (s.max(2) - 1) as f32;
    for i in 0..k {
        let out = &mut contacts[contact::LEN * i..contact::LEN * (i + 1)];
        out.fill(0.0);
        if i >= nc {
            continue;
        }
        let r = &cand[grasp::LEN * i..grasp::LEN * (i + 1)];
        let o = &occ[s * i..s * i + s];
        let b = [r[0], r[3], r[6]];
        let t = grasp::T;
        let c = [r[t] + p.depth * r[1], r[t + 1] + p.depth * r[4], r[t + 2] + p.depth * r[7]];
        let hw = (r[grasp::OFFSET].abs()).min(p.half);
        let s0 = if p.fallback == 2 { None } else { (0..s).find(|&j| o[j] > p.thr) };
        let (x0, x1) = match s0 {
            None if p.fallback == 0 => continue,
            None => (-hw, hw),
            Some(s0) => {
                let s1 = (0..s).rev().find(|&j| o[j] > p.thr).unwrap();
                // threshold crossing between the last free sample and the first occupied one
                let cross = |free: usize, hit: usize| -> f32 {
                    let (lf, lh) = (o[free] - p.thr, o[hit] - p.thr);
                    let u = lf / (lf - lh);
                    p.x((free as f32 + u * (hit as f32 - free as f32)) * step)
                };
                (if s0 == 0 { p.x(0.0) } else { cross(s0 - 1, s0) }, if s1 == s - 1 { p.x(1.0) } else { cross(s1 + 1, s1) })
            }
        };
        for a in 0..3 {
            out[contact::P0 + a] = c[a] + x0 * b[a];
            out[contact::N0 + a] = -b[a];
            out[contact::P1 + a] = c[a] + x1 * b[a];
            out[contact::N1 + a] = b[a];
        }
        out[contact::VALID] = 1.0;
    }
}
