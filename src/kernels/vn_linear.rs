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

use super::hostmm::{matmul_strided, View};

/// Points per task of the twin (fixed, so the result does not depend on the thread count).
const POINTS_PER_TASK: usize = 256;

/// `y[p,o,a] = Σ_k w[o,k] x[p,k,a] (+ add[p,o,a])`: per chunk of points and
/// per axis `a`, one matrix product `[points, cin] × wᵀ` on strided views of
/// `x` and `y` ([`super::hostmm`]).
pub fn forward(p: &VnLinearParams, x: &[f32], w: &[f32], add: Option<&[f32]>, y: &mut [f32]) {
    let (cin, cout) = (p.cin as usize, p.cout as usize);
    if cout == 0 {
        return;
    }
    let chunks = y[..p.n as usize * cout * 3].par_chunks_mut(POINTS_PER_TASK * cout * 3).enumerate();
    chunks.for_each(|(c, yc)| {
        let (p0, n) = (c * POINTS_PER_TASK, yc.len() / (cout * 3));
        if let Some(t) = add {
            yc.copy_from_slice(&t[p0 * cout * 3..][..yc.len()]);
        }
        if cin == 0 {
            if add.is_none() {
                yc.fill(0.0);
            }
            return;
        }
        let xc = &x[p0 * cin * 3..][..n * cin * 3];
        for a in 0..3 {
            // rows: points, columns: input channels of axis a
            let xa = View { data: &xc[a..], rows: n, cols: cin, rs: 3 * cin, cs: 3 };
            matmul_strided(&mut yc[a..], 3 * cout, 3, add.is_some(), xa, View::transposed(w, cout, cin));
        }
    });
}
