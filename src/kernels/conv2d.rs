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

use super::hostmm::ConvShape;

/// Stride-1 convolution with zero padding `k/2`, optional ReLU: per image, a
/// matrix product `[cout, cin·k²] × im2col` over tiles of output rows
/// ([`super::hostmm`]).
pub fn forward(p: &Conv2dParams, x: &[f32], w: &[f32], b: &[f32], y: &mut [f32]) {
    let (k, h, wd) = (p.ksize as usize, p.h as usize, p.w as usize);
    if p.batch == 0 || p.cout == 0 || h * wd == 0 {
        return;
    }
    let shape = ConvShape::new(&[p.batch as usize, p.cin as usize, h, wd], &[p.cout as usize, p.cin as usize, k, k], k / 2)
        .expect("conv2d: checked shapes");
    let hw = h * wd;
    // one task per image
    y[..p.batch as usize * p.cout as usize * hw].par_chunks_mut(p.cout as usize * hw).enumerate().for_each_init(Vec::new, |cols, (bi, out)| {
        shape.forward_image(x, w, b, bi, out, cols);
        if p.relu != 0 {
            out.iter_mut().for_each(|v| *v = v.max(0.0));
        }
    });
}
