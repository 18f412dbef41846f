//! Fully connected layer (`shaders/linear.wgsl`), the building block of
//! ResnetBlockFC, the decoders and the grasp / critic MLPs.
use super::{f, Bindings, Kernel, Work};
use super::Shader;

/// ReLU on the input.
pub const RELU_IN: u32 = 1;

/// ReLU on the output.
pub const RELU_OUT: u32 = 2;

/// Add a tensor shaped like the output.
pub const ADD: u32 = 4;

/// `x [rows][fin]`, `w [fout][fin]`, `b [fout]`, `y [rows][fout]`.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct LinearParams {
    /// Rows (points / queries).
    pub rows: u32,
    /// Input features.
    pub fin: u32,
    /// Output features.
    pub fout: u32,
    /// [`RELU_IN`] | [`RELU_OUT`] | [`ADD`].
    pub flags: u32,
}

impl LinearParams {
    /// FLOPs of one call.
    pub fn flops(&self) -> f64 {
        super::gemm_flops(self.fout as usize, self.rows as usize, self.fin as usize)
    }
}

impl Kernel for LinearParams {
    type Params = Self;
    fn params(&self) -> Self {
        *self
    }
    const SHADER: Shader = Shader::Linear;
    const BINDINGS: Bindings = Bindings { read: &["x", "w", "b", "addend"], write: &["y"] };
    fn groups(&self) -> [u32; 3] {
        super::gemm_groups(self.fout as usize, self.rows as usize)
    }
    fn work(&self) -> Work {
        let add = if self.flags & ADD != 0 { self.out_len() as f64 } else { 0.0 };
        Work::new(self.flops(), f(self.rows * self.fin) + f(self.fout * self.fin) + f(self.fout) + self.out_len() as f64 + add)
    }
    fn twin(&self, r: &[&[f32]], w: &mut [&mut [f32]]) {
        let (&[x, wt, b, addend], [y]) = (r, w) else { return };
        forward(self, x, wt, b, (self.flags & ADD != 0).then_some(addend), y);
    }
}

impl LinearParams {
    /// Elements of `y` (`[rows][fout]`).
    pub fn out_len(&self) -> usize {
        (self.rows * self.fout) as usize
    }
}

// ---- CPU twin ----

use rayon::prelude::*;

/// `y = act(W act(x) + b) (+ add)`, row-major `x [rows][fin]`, `w [fout][fin]`.
pub fn forward(p: &LinearParams, x: &[f32], w: &[f32], b: &[f32], add: Option<&[f32]>, y: &mut [f32]) {
    let fout = p.fout as usize;
    // one task per group of rows, like a workgroup
    let rows = y[..p.rows as usize * fout].par_chunks_mut(fout).enumerate().with_min_len(16);
    rows.for_each_init(|| vec![0f32; p.fin as usize], |xr, (r, yr)| linear_row(p, x, w, b, add, r, xr, yr));
}

/// Row `r` of `y`; `xr` is scratch of `fin` floats.
#[allow(clippy::too_many_arguments)]
fn linear_row(p: &LinearParams, x: &[f32], w: &[f32], b: &[f32], add: Option<&[f32]>, r: usize, xr: &mut [f32], yr: &mut [f32]) {
    let (fin, fout) = (p.fin as usize, p.fout as usize);
    for (v, &t) in xr.iter_mut().zip(&x[r * fin..(r + 1) * fin]) {
        *v = if p.flags & RELU_IN != 0 { t.max(0.0) } else { t };
    }
    let add = if p.flags & ADD != 0 { add.map(|a| &a[r * fout..(r + 1) * fout]) } else { None };
    for (o, yo) in yr.iter_mut().enumerate() {
        let wr = &w[o * fin..(o + 1) * fin];
        let mut acc = 0f32;
        for (&wk, &xk) in wr.iter().zip(xr.iter()) {
            acc += wk * xk;
        }
        let mut v = acc + b[o];
        if p.flags & RELU_OUT != 0 {
            v = v.max(0.0);
        }
        if let Some(a) = add {
            v += a[o];
        }
        *yo = v;
    }
}
