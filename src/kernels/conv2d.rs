//! 2D convolution 3×3 or 1×1, stride 1, zero padding, optional ReLU (`shaders/conv2d.wgsl`).
//!
//! The contract of `shaders/conv2d.wgsl`, shared by its launch ([`crate::kernels::conv2d`])
use super::{f, Bindings, Kernel, Work};
use super::Shader;

/// `x [batch][cin][h][w]`, `w [cout][cin][k][k]`, `b [cout]`, `y [batch][cout][h][w]`.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Conv2dParams {
    /// Images.
    pub batch: u32,
    /// Input channels.
    pub cin: u32,
    /// Output channels.
    pub cout: u32,
    /// Height.
    pub h: u32,
    /// Width.
    pub w: u32,
    /// Kernel size (3 or 1).
    pub ksize: u32,
    /// 1 for ReLU on the output.
    pub relu: u32,
    /// Padding.
    pub _pad: u32,
}

impl Conv2dParams {
    /// FLOPs of one call.
    pub fn flops(&self) -> f64 {
        let k = (self.cin * self.ksize * self.ksize) as usize;
        super::gemm_flops(self.cout as usize, (self.batch * self.h * self.w) as usize, k)
    }
}

impl Kernel for Conv2dParams {
    type Params = Self;
    fn params(&self) -> Self {
        *self
    }
    const SHADER: Shader = Shader::Conv2d;
    const BINDINGS: Bindings = Bindings { read: &["x", "w", "b"], write: &["y"] };
    fn groups(&self) -> [u32; 3] {
        super::gemm_groups(self.cout as usize, (self.batch * self.h * self.w) as usize)
    }
    fn work(&self) -> Work {
        let (x, w) = (f(self.batch * self.cin * self.h * self.w), f(self.cout * self.cin * self.ksize * self.ksize));
        Work::new(self.flops(), x + w + f(self.cout) + self.out_len() as f64)
    }
    fn twin(&self, r: &[&[f32]], w: &mut [&mut [f32]]) {
        let (&[x, wt, b], [y]) = (r, w) else { return };
        forward(self, x, wt, b, y);
    }
}

impl Conv2dParams {
    /// Elements of `y`.
    pub fn out_len(&self) -> usize {
        (self.batch * self.cout * self.h * self.w) as usize
    }
}

// ---- CPU twin ----

use rayon::prelude::*;


/// Stride-1 convolution with zero padding `k/2`, optional ReLU.
pub fn forward(p: &Conv2dParams, x: &[f32], w: &[f32], b: &[f32], y: &mut [f32]) {
    let hw = (p.h * p.w) as usize;
    // one task per output plane (image, channel), like a workgroup
    y[..p.batch as usize * p.cout as usize * hw].par_chunks_mut(hw).enumerate().for_each(|(plane, out)| conv_plane(p, x, w, b, plane, out));
}

/// Output plane `plane = image · cout + channel`.
fn conv_plane(p: &Conv2dParams, x: &[f32], w: &[f32], b: &[f32], plane: usize, out: &mut [f32]) {
    let (ci_n, co_n, h, wd, k) = (p.cin as usize, p.cout as usize, p.h as usize, p.w as usize, p.ksize as usize);
    let pad = (k / 2) as isize;
    let hw = h * wd;
    let (bi, co) = (plane / co_n, plane % co_n);
    out.fill(b[co]);
    for ci in 0..ci_n {
        let inp = &x[(bi * ci_n + ci) * hw..(bi * ci_n + ci + 1) * hw];
        for ky in 0..k {
            for kx in 0..k {
                let wv = w[((co * ci_n + ci) * k + ky) * k + kx];
                let dy = ky as isize - pad;
                let dx = kx as isize - pad;
                let x0 = (-dx).max(0) as usize;
                let x1 = (wd as isize - dx).min(wd as isize).max(0) as usize;
                if x1 <= x0 {
                    continue;
                }
                for yy in 0..h {
                    let iy = yy as isize + dy;
                    if iy < 0 || iy >= h as isize {
                        continue;
                    }
                    let row = &inp[iy as usize * wd..(iy as usize + 1) * wd];
                    let orow = &mut out[yy * wd + x0..yy * wd + x1];
                    let src = &row[(x0 as isize + dx) as usize..(x1 as isize + dx) as usize];
                    for (o, &v) in orow.iter_mut().zip(src) {
                        *o += wv * v;
                    }
                }
            }
        }
    }
    if p.relu != 0 {
        out.iter_mut().for_each(|v| *v = v.max(0.0));
    }
}
