//! CPU reference of `shaders/scatter_max.wgsl`.
pub use crate::contract::scatter_max::ScatterParams;

/// Per plane cell max of each feature over its points, gathered back to the
/// points and summed over the three planes. `idx` from [`super::plane_index`].
pub fn forward(p: &ScatterParams, feat: &[f32], idx: &[u32], pooled: &mut [f32]) {
    let (n, f) = (p.n as usize, p.f as usize);
    let total = p.batch as usize * 3 * (p.res * p.res) as usize;
    let mut cells = vec![f32::NEG_INFINITY; total * f];
    for b in 0..p.batch as usize {
        for pl in 0..3 {
            for i in 0..n {
                let g = idx[(b * 3 + pl) * n + i] as usize;
                for c in 0..f {
                    let v = feat[(b * n + i) * f + c];
                    let m = &mut cells[g * f + c];
                    *m = m.max(v);
                }
            }
        }
    }
    for b in 0..p.batch as usize {
        for i in 0..n {
            for c in 0..f {
                let mut s = 0.0;
                for pl in 0..3 {
                    s += cells[idx[(b * 3 + pl) * n + i] as usize * f + c];
                }
                pooled[(b * n + i) * f + c] = s;
            }
        }
    }
}
