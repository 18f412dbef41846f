//! CPU reference of `shaders/conv_transpose.wgsl`.
pub use crate::contract::conv_transpose::ConvTransposeParams;

/// `y[b,o,2i+dy,2j+dx] = bias[o] + Σ_c x[b,c,i,j] w[c,o,dy,dx]`.
pub fn forward(p: &ConvTransposeParams, x: &[f32], w: &[f32], bias: &[f32], y: &mut [f32]) {
    let (ci_n, co_n, h, wd) = (p.cin as usize, p.cout as usize, p.h as usize, p.w as usize);
    let (h2, w2) = (2 * h, 2 * wd);
    for bi in 0..p.batch as usize {
        for o in 0..co_n {
            for i in 0..h2 {
                for j in 0..w2 {
                    let q = (i % 2) * 2 + j % 2;
                    let mut acc = bias[o];
                    for c in 0..ci_n {
                        acc += x[((bi * ci_n + c) * h + i / 2) * wd + j / 2] * w[(c * co_n + o) * 4 + q];
                    }
                    y[((bi * co_n + o) * h2 + i) * w2 + j] = acc;
                }
            }
        }
    }
}
