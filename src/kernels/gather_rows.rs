//! Row gather by f32 indices (`shaders/gather_rows.wgsl`; see the shader for buffer layouts).
use super::{f, groups_1d, Bindings, Kernel, Work};
use super::Shader;

/// Params of `shaders/gather_rows.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct GatherRowsParams {
    /// Output rows.
    pub rows: u32,
    /// Floats per row.
    pub width: u32,
    /// Padding.
    pub _p0: u32,
    /// Padding.
    pub _p1: u32,
}

impl Kernel for GatherRowsParams {
    type Params = Self;
    fn params(&self) -> Self {
        *self
    }
    const SHADER: Shader = Shader::GatherRows;
    const BINDINGS: Bindings = Bindings { read: &["src", "idx"], write: &["out"] };
    fn groups(&self) -> [u32; 3] {
        groups_1d((self.rows * self.width) as usize, 256)
    }
    fn work(&self) -> Work {
        Work::new(0.0, 2.0 * f(self.rows * self.width))
    }
    fn twin(&self, r: &[&[f32]], w: &mut [&mut [f32]]) {
        let (&[src, idx], [out]) = (r, w) else { return };
        forward(self, src, idx, out);
    }
}

// ---- CPU twin ----

/// `out[i] = src[idx[i]]` (zero row for a negative index).
pub fn forward(p: &GatherRowsParams, src: &[f32], idx: &[f32], out: &mut [f32]) {
    let w = p.width as usize;
    for r in 0..p.rows as usize {
        let o = &mut out[r * w..(r + 1) * w];
        if idx[r] < 0.0 {
            o.fill(0.0);
        } else {
            let s = idx[r] as usize;
            o.copy_from_slice(&src[s * w..(s + 1) * w]);
        }
    }
}
