//! CPU reference of `shaders/scatter_mean.wgsl`.
pub use crate::contract::scatter_max::ScatterParams;

/// Mean of each feature over the points of each cell (0 where empty):
/// `feat [batch][n][f]` → `planes [batch][3][f][R][R]`. Sums in point order.
pub fn forward(p: &ScatterParams, feat: &[f32], idx: &[u32], planes: &mut [f32]) {
    let (n, f, rr) = (p.n as usize, p.f as usize, (p.res * p.res) as usize);
    planes.fill(0.0);
    let mut count = vec![0u32; p.batch as usize * 3 * rr];
    for b in 0..p.batch as usize {
        for pl in 0..3 {
            for i in 0..n {
                let g = idx[(b * 3 + pl) * n + i] as usize;
                let cell = g % rr;
                count[g] += 1;
                for c in 0..f {
                    planes[((b * 3 + pl) * f + c) * rr + cell] += feat[(b * n + i) * f + c];
                }
            }
        }
    }
    for (g, &k) in count.iter().enumerate() {
        if k > 0 {
            let (bp, cell) = (g / rr, g % rr);
            for c in 0..f {
                planes[(bp * f + c) * rr + cell] /= k as f32;
            }
        }
    }
}
