//! Plane cell indices and per-cell counts (`shaders/plane_index.wgsl`).
use super::{f, groups_1d, Bindings, Kernel, Work};
use super::Shader;

/// `pts [batch][n][3]` normalized → `idx [batch][3][n]` global cell ids
/// `(b·3 + plane)·R² + cell`; `counts [batch·3·R²]` incremented (must start at 0).
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct PlaneIndexParams {
    /// Points per batch element.
    pub n: u32,
    /// Batch elements (scenes or crops).
    pub batch: u32,
    /// Plane resolution R.
    pub res: u32,
    /// Padding.
    pub _pad: u32,
}

impl Kernel for PlaneIndexParams {
    type Params = Self;
    fn params(&self) -> Self {
        *self
    }
    const SHADER: Shader = Shader::PlaneIndex;
    const BINDINGS: Bindings = Bindings { read: &["pts"], write: &["idx", "counts"] };
    fn groups(&self) -> [u32; 3] {
        groups_1d((self.n * self.batch) as usize, 256)
    }
    fn work(&self) -> Work {
        let e = f(self.batch * 3 * self.n);
        Work::new(12.0 * e, 5.0 * e)
    }
    fn twin(&self, r: &[&[f32]], w: &mut [&mut [f32]]) {
        let (&[pts], [idx, counts]) = (r, w) else { return };
        let idx = super::as_u32_mut(idx);
        forward(self, pts, idx);
        let counts = super::as_u32_mut(counts);
        for &g in idx.iter() {
            counts[g as usize] += 1;
        }
    }
}

// ---- CPU twin ----

/// `1 + padding 0.1 + 1e-5`, as in Convolutional Occupancy Networks.
pub const PLANE_PAD: f32 = 1.10001;

/// Plane coordinate `(u, v) ∈ [0, 1)` of a normalized point on plane `pl`
/// (0 = xz, 1 = xy, 2 = yz).
pub fn plane_uv(p: [f32; 3], pl: usize) -> [f32; 2] {
    let uv = match pl {
        0 => [p[0], p[2]],
        1 => [p[0], p[1]],
        _ => [p[1], p[2]],
    };
    uv.map(|c| {
        let w = c / PLANE_PAD + 0.5;
        if w >= 1.0 {
            1.0 - 1e-5
        } else if w < 0.0 {
            0.0
        } else {
            w
        }
    })
}

/// Cell id `floor(u R) + R floor(v R)` within one plane.
pub fn cell(uv: [f32; 2], res: usize) -> usize {
    let cu = ((uv[0] * res as f32).floor() as usize).min(res - 1);
    let cv = ((uv[1] * res as f32).floor() as usize).min(res - 1);
    cu + res * cv
}

/// `idx [batch][3][n]` global cell ids `(b·3 + plane)·R² + cell`.
pub fn forward(p: &PlaneIndexParams, pts: &[f32], idx: &mut [u32]) {
    let (n, r) = (p.n as usize, p.res as usize);
    for b in 0..p.batch as usize {
        for i in 0..n {
            let e = b * n + i;
            let q = [pts[3 * e], pts[3 * e + 1], pts[3 * e + 2]];
            for pl in 0..3 {
                idx[(b * 3 + pl) * n + i] = ((b * 3 + pl) * r * r + cell(plane_uv(q, pl), r)) as u32;
            }
        }
    }
}
