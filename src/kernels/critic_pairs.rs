//! Critic first layer per ordered pair from per-grasp halves (`shaders/critic_pairs.wgsl`).
use super::{f, groups_1d, Bindings, Kernel, Work};
use super::Shader;

/// `pairs [P][2]` (f32 indices), `u, v [m][hid]` → `h [P][hid] = relu(u[a] + v[b])`.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct CriticPairsParams {
    /// Ordered pairs.
    pub pairs: u32,
    /// Hidden width of the first layer.
    pub hid: u32,
    /// Padding.
    pub _p: [u32; 2],
}

impl Kernel for CriticPairsParams {
    type Params = Self;
    fn params(&self) -> Self {
        *self
    }
    const SHADER: Shader = Shader::CriticPairs;
    const BINDINGS: Bindings = Bindings { read: &["pairs", "u", "v"], write: &["h"] };
    fn groups(&self) -> [u32; 3] {
        groups_1d(self.out_len(), 256)
    }
    fn work(&self) -> Work {
        Work::new(2.0 * self.out_len() as f64, 2.0 * f(self.pairs) + 3.0 * self.out_len() as f64)
    }
    fn twin(&self, r: &[&[f32]], w: &mut [&mut [f32]]) {
        let (&[pairs, u, v], [h]) = (r, w) else { return };
        forward(self, pairs, u, v, h);
    }
}

impl CriticPairsParams {
    /// Elements of `h` (`[pairs][hid]`).
    pub fn out_len(&self) -> usize {
        (self.pairs * self.hid) as usize
    }
}

// ---- CPU twin ----

/// `h[p] = relu(u[a_p] + v[b_p])`.
pub fn forward(p: &CriticPairsParams, pairs: &[f32], u: &[f32], v: &[f32], h: &mut [f32]) {
    let hid = p.hid as usize;
    for q in 0..p.pairs as usize {
        let (a, b) = (pairs[2 * q] as usize, pairs[2 * q + 1] as usize);
        for k in 0..hid {
            h[q * hid + k] = (u[a * hid + k] + v[b * hid + k]).max(0.0);
        }
    }
}
