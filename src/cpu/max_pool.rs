//! CPU reference of `shaders/max_pool.wgsl`.
pub use crate::contract::max_pool::MaxPoolParams;

/// 2×2 stride-2 max-pool (floor of odd sizes).
pub fn forward(p: &MaxPoolParams, x: &[f32], y: &mut [f32]) {
    let (h, w) = (p.h as usize, p.w as usize);
    let (ho, wo) = (h / 2, w / 2);
    for pl in 0..p.planes as usize {
        for oy in 0..ho {
            for ox in 0..wo {
                let b = (pl * h + 2 * oy) * w + 2 * ox;
                y[(pl * ho + oy) * wo + ox] = x[b].max(x[b + 1]).max(x[b + w]).max(x[b + w + 1]);
            }
        }
    }
}
