//! VN leaky ReLU (`shaders/vn_leaky_relu.wgsl`), applied given `d = W_d x`.
use super::{f, groups_1d, Bindings, Kernel, Work};
use super::Shader;

/// `count` = number of vector channels (points × channels); tensors `[count][3]`.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct VnLeakyReluParams {
    /// Vector channels in total.
    pub count: u32,
    /// Padding.
    pub _p: [u32; 3],
}

impl Kernel for VnLeakyReluParams {
    type Params = Self;
    fn params(&self) -> Self {
        *self
    }
    const SHADER: Shader = Shader::VnLeakyRelu;
    const BINDINGS: Bindings = Bindings { read: &["x", "d"], write: &["y"] };
    fn groups(&self) -> [u32; 3] {
        groups_1d(self.count as usize, 256)
    }
    fn work(&self) -> Work {
        Work::new(14.0 * f(self.count), 9.0 * f(self.count))
    }
    fn twin(&self, r: &[&[f32]], w: &mut [&mut [f32]]) {
        let (&[x, d], [y]) = (r, w) else { return };
        forward(x, d, y);
    }
}

// ---- CPU twin ----

/// Per vector channel: `q = x` if `<x,d> ≥ 0` else `x − <x,d>/(|d|²+1e-6)·d`; `y = 0.2x + 0.8q`.
pub fn forward(x: &[f32], d: &[f32], y: &mut [f32]) {
    use rayon::prelude::*;
    // tasks of 4096 vectors; each vector on its own
    const VECTORS_PER_TASK: usize = 4096;
    y[..x.len() / 3 * 3].par_chunks_mut(3 * VECTORS_PER_TASK).enumerate().for_each(|(t, yc)| {
        let base = 3 * VECTORS_PER_TASK * t;
        for (v, yv) in yc.chunks_exact_mut(3).enumerate() {
            let i = base / 3 + v;
            let xv = [x[3 * i], x[3 * i + 1], x[3 * i + 2]];
            let dv = [d[3 * i], d[3 * i + 1], d[3 * i + 2]];
            let dot = xv[0] * dv[0] + xv[1] * dv[1] + xv[2] * dv[2];
            let dd = dv[0] * dv[0] + dv[1] * dv[1] + dv[2] * dv[2];
            for a in 0..3 {
                let q = if dot >= 0.0 { xv[a] } else { xv[a] - dot / (dd + 1e-6) * dv[a] };
                yv[a] = 0.2 * xv[a] + 0.8 * q;
            }
        }
    });
}
