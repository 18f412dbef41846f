//! CPU reference of `shaders/vn_linear.wgsl`.
pub use crate::contract::vn_linear::VnLinearParams;

/// `y[p,o,a] = Σ_k w[o,k] x[p,k,a] (+ add[p,o,a])`.
pub fn forward(p: &VnLinearParams, x: &[f32], w: &[f32], add: Option<&[f32]>, y: &mut [f32]) {
    let (cin, cout) = (p.cin as usize, p.cout as usize);
    for pt in 0..p.n as usize {
        let xs = &x[pt * cin * 3..(pt + 1) * cin * 3];
        for o in 0..cout {
            let wr = &w[o * cin..(o + 1) * cin];
            let mut acc = [0f32; 3];
            for k in 0..cin {
                for a in 0..3 {
                    acc[a] += wr[k] * xs[k * 3 + a];
                }
            }
            for a in 0..3 {
                let i = (pt * cout + o) * 3 + a;
                y[i] = acc[a] + add.map_or(0.0, |t| t[i]);
            }
        }
    }
}
