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

use super::hostmm::{matmul, View};

/// Rows per task of the twin (fixed, so the result does not depend on the thread count).
const ROWS_PER_TASK: usize = 64;

/// `y = act(W act(x) + b) (+ add)`, row-major `x [rows][fin]`, `w [fout][fin]`:
/// a matrix product per chunk of rows ([`super::hostmm`]).
pub fn forward(p: &LinearParams, x: &[f32], w: &[f32], b: &[f32], add: Option<&[f32]>, y: &mut [f32]) {
    let (fin, fout) = (p.fin as usize, p.fout as usize);
    if fout == 0 {
        return;
    }
    let add = if p.flags & ADD != 0 { add } else { None };
    let chunks = y[..p.rows as usize * fout].par_chunks_mut(ROWS_PER_TASK * fout).enumerate();
    chunks.for_each_init(Vec::new, |xr: &mut Vec<f32>, (c, yc)| {
        let (r0, n) = (c * ROWS_PER_TASK, yc.len() / fout);
        let xc = &x[r0 * fin..(r0 + n) * fin];
        let xc = if p.flags & RELU_IN != 0 {
            xr.clear();
            xr.extend(xc.iter().map(|&t| t.max(0.0)));
            &xr[..]
        } else {
            xc
        };
        matmul(yc, fout, false, View::rows(xc, n, fin), View::transposed(w, fout, fin));
        for (i, yr) in yc.chunks_exact_mut(fout).enumerate() {
            let ar = add.map(|a| &a[(r0 + i) * fout..(r0 + i + 1) * fout]);
            for (o, v) in yr.iter_mut().enumerate() {
                *v += b[o];
                if p.flags & RELU_OUT != 0 {
                    *v = v.max(0.0);
                }
                if let Some(a) = ar {
                    *v += a[o];
                }
            }
        }
    });
}
