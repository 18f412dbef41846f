//! Max-pool 2×2 stride 2 (`shaders/max_pool.wgsl`).
use super::{f, groups_1d, Bindings, Kernel, Work};
use super::Shader;

/// `x [planes][h][w]` → `y [planes][h/2][w/2]`.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct MaxPoolParams {
    /// Images × channels.
    pub planes: u32,
    /// Input height.
    pub h: u32,
    /// Input width.
    pub w: u32,
    /// Padding.
    pub _pad: u32,
}

impl Kernel for MaxPoolParams {
    type Params = Self;
    fn params(&self) -> Self {
        *self
    }
    const SHADER: Shader = Shader::MaxPool;
    const BINDINGS: Bindings = Bindings { read: &["x"], write: &["y"] };
    fn groups(&self) -> [u32; 3] {
        groups_1d(self.out_len(), 256)
    }
    fn work(&self) -> Work {
        Work::new(3.0 * self.out_len() as f64, f(self.planes * self.h * self.w) + self.out_len() as f64)
    }
    fn twin(&self, r: &[&[f32]], w: &mut [&mut [f32]]) {
        let (&[x], [y]) = (r, w) else { return };
        forward(self, x, y);
    }
}

impl MaxPoolParams {
    /// Elements of `y` (`[planes][h/2][w/2]`).
    pub fn out_len(&self) -> usize {
        (self.planes * (self.h / 2) * (self.w / 2)) as usize
    }
}

// ---- CPU twin ----

/// 2×2 stride-2 max-pool (floor of odd sizes).
pub fn forward(p: &MaxPoolParams, x: &[f32], y: &mut [f32]) {
    let (h, w) = (p.h as usize, p.w as usize);
    let (ho, wo) = (h / 2, w / 2);
    for pl in 0..p.planes as usize {
        for oy in 0..ho {
            for ox in 0..wo {
                let b = (pl * h + 2 * oy) * w + 2 * ox;
                y[(pl * ho + oy) * wo + ox] = x[b].max(x[b + 1]).max(x[b + w]).max(x[b + w + 1]);
            }
        }
    }
}
