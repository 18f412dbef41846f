//! VN linear layer (`shaders/vn_linear.wgsl`).
use super::{f, Bindings, Kernel, Work};
use super::Shader;

/// Shapes: `x [n][cin][3]`, `w [cout][cin]`, `y [n][cout][3]`; `add != 0` adds a
/// tensor shaped like `y`.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct VnLinearParams {
    /// Points.
    pub n: u32,
    /// Input vector channels.
    pub cin: u32,
    /// Output vector channels.
    pub cout: u32,
    /// 1 to add `addend` to the output.
    pub add: u32,
}

impl VnLinearParams {
    /// FLOPs of one call.
    pub fn flops(&self) -> f64 {
        super::gemm_flops(self.cout as usize, 3 * self.n as usize, self.cin as usize)
    }
}

impl Kernel for VnLinearParams {
    type Params = Self;
    fn params(&self) -> Self {
        *self
    }
    const SHADER: Shader = Shader::VnLinear;
    const BINDINGS: Bindings = Bindings { read: &["x", "w", "addend"], write: &["y"] };
    fn groups(&self) -> [u32; 3] {
        super::gemm_groups(self.cout as usize, self.n as usize)
    }
    fn work(&self) -> Work {
        let add = if self.add != 0 { self.out_len() as f64 } else { 0.0 };
        Work::new(self.flops(), f(self.n * self.cin * 3) + f(self.cout * self.cin) + self.out_len() as f64 + add)
    }
    fn twin(&self, r: &[&[f32]], w: &mut [&mut [f32]]) {
        let (&[x, wt, addend], [y]) = (r, w) else { return };
        forward(self, x, wt, (self.add != 0).then_some(addend), y);
    }
}

impl VnLinearParams {
    /// Elements of `y` (`[n][cout][3]`).
    pub fn out_len(&self) -> usize {
        (self.n * self.cout * 3) as usize
    }
}

// ---- CPU twin ----

use rayon::prelude::*;

/// `y[p,o,a] = Σ_k w[o,k] x[p,k,a] (+ add[p,o,a])`.
pub fn forward(p: &VnLinearParams, x: &[f32], w: &[f32], add: Option<&[f32]>, y: &mut [f32]) {
    let (cin, cout) = (p.cin as usize, p.cout as usize);
    // one task per group of points
    y[..p.n as usize * cout * 3].par_chunks_mut(cout * 3).enumerate().with_min_len(16).for_each(|(pt, yp)| {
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
                yp[o * 3 + a] = acc[a] + add.map_or(0.0, |t| t[i]);
            }
        }
    });
}
