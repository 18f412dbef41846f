//! CPU reference of `shaders/gather_rows.wgsl`.
pub use crate::contract::gather_rows::GatherRowsParams;

/// `out[i] = src[idx[i]]` (zero row for a negative index).
pub fn forward(p: &GatherRowsParams, src: &[f32], idx: &[f32], out: &mut [f32]) {
    let w = p.width as usize;
    for r in 0..p.rows as usize {
        let o = &mut out[r * w..(r + 1) * w];
        if idx[r] < 0.0 {
            o.fill(0.0);
        } else {
            let s = idx[r] as usize;
            o.copy_from_slice(&src[s * w..(s + 1) * w]);
        }
    }
}
