//! CPU reference of `shaders/critic_pairs.wgsl`.
pub use crate::contract::critic_pairs::CriticPairsParams;

/// `h[p] = relu(u[a_p] + v[b_p])`.
pub fn forward(p: &CriticPairsParams, pairs: &[f32], u: &[f32], v: &[f32], h: &mut [f32]) {
    let hid = p.hid as usize;
    for q in 0..p.pairs as usize {
        let (a, b) = (pairs[2 * q] as usize, pairs[2 * q + 1] as usize);
        for k in 0..hid {
            h[q * hid + k] = (u[a * hid + k] + v[b * hid + k]).max(0.0);
        }
    }
}
