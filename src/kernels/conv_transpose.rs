//! Transposed convolution 2×2 stride 2 (`shaders/conv_transpose.wgsl`).
use super::{f, Bindings, Kernel, Work};
use super::Shader;

/// `x [batch][cin][h][w]`, `w [cin][cout][2][2]`, `b [cout]`, `y [batch][cout][2h][2w]`.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ConvTransposeParams {
    /// Images.
    pub batch: u32,
    /// Input channels.
    pub cin: u32,
    /// Output channels.
    pub cout: u32,
    /// Input height.
    pub h: u32,
    /// Input width.
    pub w: u32,
    /// Padding.
    pub _p: [u32; 3],
}

impl ConvTransposeParams {
    /// FLOPs of one call.
    pub fn flops(&self) -> f64 {
        super::gemm_flops(4 * self.cout as usize, (self.batch * self.h * self.w) as usize, self.cin as usize)
    }
}

impl Kernel for ConvTransposeParams {
    type Params = Self;
    fn params(&self) -> Self {
        *self
    }
    const SHADER: Shader = Shader::ConvTranspose;
    const BINDINGS: Bindings = Bindings { read: &["x", "w", "b"], write: &["y"] };
    fn groups(&self) -> [u32; 3] {
        super::gemm_groups(4 * self.cout as usize, (self.batch * self.h * self.w) as usize)
    }
    fn work(&self) -> Work {
        let (x, w) = (f(self.batch * self.cin * self.h * self.w), f(self.cin * self.cout * 4));
        Work::new(self.flops(), x + w + f(self.cout) + self.out_len() as f64)
    }
    fn twin(&self, r: &[&[f32]], w: &mut [&mut [f32]]) {
        let (&[x, wt, b], [y]) = (r, w) else { return };
        forward(self, x, wt, b, y);
    }
}

impl ConvTransposeParams {
    /// Elements of `y` (`[batch][cout][2h][2w]`).
    pub fn out_len(&self) -> usize {
        (self.batch * self.cout * 4 * self.h * self.w) as usize
    }
}

// ---- CPU twin ----

use rayon::prelude::*;

use super::hostmm::{matmul, View};

/// `y[b,o,2i+dy,2j+dx] = bias[o] + Σ_c x[b,c,i,j] w[c,o,dy,dx]`: per image, one
/// matrix product `[cout·4, cin] × x_b [cin, h·w]` ([`super::hostmm`]), then
/// each of the four taps written to its pixels.
pub fn forward(p: &ConvTransposeParams, x: &[f32], w: &[f32], bias: &[f32], y: &mut [f32]) {
    let (ci_n, co_n, h, wd) = (p.cin as usize, p.cout as usize, p.h as usize, p.w as usize);
    let (h2, w2, hw) = (2 * h, 2 * wd, h * wd);
    if p.batch == 0 || co_n == 0 || hw == 0 {
        return;
    }
    let images = y[..p.batch as usize * co_n * h2 * w2].par_chunks_mut(co_n * h2 * w2).enumerate();
    images.for_each_init(Vec::new, |z: &mut Vec<f32>, (bi, yb)| {
        z.resize(co_n * 4 * hw, 0.0);
        let xb = &x[bi * ci_n * hw..][..ci_n * hw];
        matmul(z, hw, false, View::transposed(w, ci_n, co_n * 4), View::rows(xb, ci_n, hw));
        for (o, yp) in yb.chunks_exact_mut(h2 * w2).enumerate() {
            for q in 0..4 {
                let (dy, dx) = (q / 2, q % 2);
                let zq = &z[(o * 4 + q) * hw..][..hw];
                for i in 0..h {
                    let row = &mut yp[(2 * i + dy) * w2..][..w2];
                    for j in 0..wd {
                        row[2 * j + dx] = zq[i * wd + j] + bias[o];
                    }
                }
            }
        }
    });
}
