//! Bilinear triplane query (`shaders/triplane_query.wgsl`).
use super::{f, groups_1d, Bindings, Kernel, Work};
use super::Shader;

/// `planes [batch][3][c][R][R]`, `pts [batch][q][3]` normalized → `out [batch][q][c]`.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct TriplaneQueryParams {
    /// Queries per batch element.
    pub q: u32,
    /// Batch elements.
    pub batch: u32,
    /// Plane resolution.
    pub res: u32,
    /// Channels.
    pub c: u32,
}

impl Kernel for TriplaneQueryParams {
    type Params = Self;
    fn params(&self) -> Self {
        *self
    }
    const SHADER: Shader = Shader::TriplaneQuery;
    const BINDINGS: Bindings = Bindings { read: &["planes", "pts"], write: &["out"] };
    fn groups(&self) -> [u32; 3] {
        groups_1d((self.q * self.batch) as usize, 128)
    }
    fn work(&self) -> Work {
        let out = self.out_len() as f64;
        Work::new(24.0 * out, f(self.q * self.batch * 3) + 13.0 * out)
    }
    fn twin(&self, r: &[&[f32]], w: &mut [&mut [f32]]) {
        let (&[planes, pts], [out]) = (r, w) else { return };
        forward(self, planes, pts, out);
    }
}

impl TriplaneQueryParams {
    /// Elements of `out` (`[q][batch][c]`).
    pub fn out_len(&self) -> usize {
        (self.q * self.batch * self.c) as usize
    }
}

// ---- CPU twin ----

use super::plane_index::plane_uv;

/// Bilinear taps (align-corners, border clamp) of a plane coordinate: four
/// offsets into an `R×R` plane and their weights.
pub fn taps(uv: [f32; 2], res: usize) -> ([usize; 4], [f32; 4]) {
    let s = (res - 1) as f32;
    let (xf, yf) = (uv[0] * s, uv[1] * s);
    let x0f = xf.floor().clamp(0.0, s);
    let y0f = yf.floor().clamp(0.0, s);
    let (fx, fy) = (xf - x0f, yf - y0f);
    let (x0, y0) = (x0f as usize, y0f as usize);
    let (x1, y1) = ((x0 + 1).min(res - 1), (y0 + 1).min(res - 1));
    ([y0 * res + x0, y0 * res + x1, y1 * res + x0, y1 * res + x1], [(1.0 - fx) * (1.0 - fy), fx * (1.0 - fy), (1.0 - fx) * fy, fx * fy])
}

/// Feature of normalized point `q` from one scene's planes `[3][c][R][R]`, channel `c`,
/// summed over the three planes; `t` are the point's taps on each plane.
#[inline]
pub fn sample3(planes: &[f32], t: &[([usize; 4], [f32; 4]); 3], nc: usize, rr: usize, c: usize) -> f32 {
    let mut v = 0.0;
    for (pl, (o, w)) in t.iter().enumerate() {
        let b = (pl * nc + c) * rr;
        v += planes[b + o[0]] * w[0] + planes[b + o[1]] * w[1] + planes[b + o[2]] * w[2] + planes[b + o[3]] * w[3];
    }
    v
}

/// The taps of a normalized point on all three planes.
pub fn taps3(q: [f32; 3], res: usize) -> [([usize; 4], [f32; 4]); 3] {
    [taps(plane_uv(q, 0), res), taps(plane_uv(q, 1), res), taps(plane_uv(q, 2), res)]
}

use rayon::prelude::*;

/// `planes [batch][3][c][R][R]`, `pts [batch][q][3]` → `out [batch][q][c]`.
pub fn forward(p: &TriplaneQueryParams, planes: &[f32], pts: &[f32], out: &mut [f32]) {
    let (q, r, nc) = (p.q as usize, p.res as usize, p.c as usize);
    let rr = r * r;
    // one task per group of query points
    out[..p.batch as usize * q * nc].par_chunks_mut(nc).enumerate().with_min_len(64).for_each(|(e, o)| {
        let b = e / q;
        let pl = &planes[b * 3 * nc * rr..(b + 1) * 3 * nc * rr];
        let t = taps3([pts[3 * e], pts[3 * e + 1], pts[3 * e + 2]], r);
        for (c, v) in o.iter_mut().enumerate() {
            *v = sample3(pl, &t, nc, rr, c);
        }
    });
}
