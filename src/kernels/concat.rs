//! Concatenation along the inner axis (`shaders/concat.wgsl`).
use super::{groups_1d, Bindings, Kernel, Work};
use super::Shader;

/// `a [outer][na]`, `b [outer][nb]` → `y [outer][na + nb]`.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ConcatParams {
    /// Outer count.
    pub outer: u32,
    /// Inner length of `a`.
    pub na: u32,
    /// Inner length of `b`.
    pub nb: u32,
    /// Padding.
    pub _pad: u32,
}

impl Kernel for ConcatParams {
    type Params = Self;
    fn params(&self) -> Self {
        *self
    }
    const SHADER: Shader = Shader::Concat;
    const BINDINGS: Bindings = Bindings { read: &["a", "b"], write: &["y"] };
    fn groups(&self) -> [u32; 3] {
        groups_1d(self.out_len(), 256)
    }
    fn work(&self) -> Work {
        Work::new(0.0, 2.0 * self.out_len() as f64)
    }
    fn twin(&self, r: &[&[f32]], w: &mut [&mut [f32]]) {
        let (&[a, b], [y]) = (r, w) else { return };
        forward(self, a, b, y);
    }
}

impl ConcatParams {
    /// Elements of `y`.
    pub fn out_len(&self) -> usize {
        (self.outer * (self.na + self.nb)) as usize
    }
}

// ---- CPU twin ----

/// `y[o] = [a[o], b[o]]` along the inner axis.
pub fn forward(p: &ConcatParams, a: &[f32], b: &[f32], y: &mut [f32]) {
    let (na, nb) = (p.na as usize, p.nb as usize);
    for o in 0..p.outer as usize {
        y[o * (na + nb)..o * (na + nb) + na].copy_from_slice(&a[o * na..(o + 1) * na]);
        y[o * (na + nb) + na..(o + 1) * (na + nb)].copy_from_slice(&b[o * nb..(o + 1) * nb]);
    }
}
