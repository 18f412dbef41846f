//! CPU reference of `shaders/cloud_hits.wgsl`.
pub use crate::contract::cloud_hits::{CloudHitsParams, BOX};
use crate::contract::layout::pose;

/// Points of `cloud` inside each pose's body boxes and closing region; see the shader.
pub fn forward(p: &CloudHitsParams, poses: &[f32], cloud: &[f32], boxes: &[f32], hits: &mut [f32], cost: &mut [f32]) {
    let s = p.stride as usize;
    let inside = |b: usize, q: [f32; 3]| {
        let c = &boxes[BOX * b..BOX * (b + 1)];
        (0..3).all(|a| (q[a] - c[a]).abs() <= c[3 + a])
    };
    for m in 0..p.m as usize {
        let r = &poses[s * m..s * m + pose::LEN];
        let (mut body, mut seen) = (0u32, 0u32);
        for pt in cloud[..3 * p.n as usize].chunks_exact(3) {
            let d = [pt[0] - r[pose::T], pt[1] - r[pose::T + 1], pt[2] - r[pose::T + 2]];
            let q: [f32; 3] = std::array::from_fn(|a| r[a] * d[0] + r[3 + a] * d[1] + r[6 + a] * d[2]);
            body += (0..p.nb as usize).any(|b| inside(b, q)) as u32;
            seen += inside(p.nb as usize, q) as u32;
        }
        hits[2 * m] = body as f32;
        hits[2 * m + 1] = seen as f32;
        if p.w != 0.0 {
            cost[4 * m] += p.w * body as f32;
        }
    }
}
