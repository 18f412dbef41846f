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

/// `y[b,o,2i+dy,2j+dx] = bias[o] + Σ_c x[b,c,i,j] w[c,o,dy,dx]`.
pub fn forward(p: &ConvTransposeParams, x: &[f32], w: &[f32], bias: &[f32], y: &mut [f32]) {
    let (ci_n, co_n, h, wd) = (p.cin as usize, p.cout as usize, p.h as usize, p.w as usize);
    let (h2, w2) = (2 * h, 2 * wd);
    y[..p.batch as usize * co_n * h2 * w2].par_chunks_mut(h2 * w2).enumerate().for_each(|(plane, yp)| {
        let (bi, o) = (plane / co_n, plane % co_n);
        {
            for i in 0..h2 {
                for j in 0..w2 {
                    let q = (i % 2) * 2 + j % 2;
                    let mut acc = bias[o];
                    for c in 0..ci_n {
                        acc += x[((bi * ci_n + c) * h + i / 2) * wd + j / 2] * w[(c * co_n + o) * 4 + q];
                    }
                    yp[i * w2 + j] = acc;
                }
            }
        }
    });
}
