//! Global residual added to the local planes (`shaders/local_residual.wgsl`, SPEC §3.6).
use super::{f, groups_1d, Bindings, Kernel, Work};
use super::Shader;

/// `crops [crops][16]` (R row-major, crop centre, crop size, scene index, pad),
/// `scenes [S][4]` (centre, scene size), `global [S][3][c][Rg][Rg]`,
/// `local [crops][3][c][Rl][Rl]` updated in place.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct LocalResidualParams {
    /// Crops.
    pub crops: u32,
    /// Local plane resolution.
    pub res_l: u32,
    /// Channels.
    pub c: u32,
    /// Global plane resolution.
    pub res_g: u32,
}

impl Kernel for LocalResidualParams {
    type Params = Self;
    fn params(&self) -> Self {
        *self
    }
    const SHADER: Shader = Shader::LocalResidual;
    const BINDINGS: Bindings = Bindings { read: &["crops", "scenes", "global"], write: &["local"] };
    fn groups(&self) -> [u32; 3] {
        groups_1d((self.crops * 3 * self.res_l * self.res_l) as usize, 128)
    }
    fn work(&self) -> Work {
        let local = f(self.crops * 3 * self.c * self.res_l * self.res_l);
        Work::new(f(self.crops * 3 * self.res_l * self.res_l) * (f(self.c) * 24.0 + 40.0), 14.0 * local)
    }
    fn twin(&self, r: &[&[f32]], w: &mut [&mut [f32]]) {
        let (&[crops, scenes, global], [local]) = (r, w) else { return };
        forward(self, crops, scenes, global, local);
    }
}

// ---- CPU twin ----

use super::plane_index::PLANE_PAD;
use crate::kernels::layout;
use super::triplane_query::{sample3, taps3};

/// World point of the centre of cell `(i, j)` of local plane `pl` of a crop
/// (`crop` = the 16-float record: R row-major, centre, size, scene index, pad).
pub fn cell_world(crop: &[f32], pl: usize, i: usize, j: usize, res_l: usize) -> [f32; 3] {
    let rl = res_l as f32;
    let a = ((i as f32 + 0.5) / rl - 0.5) * PLANE_PAD;
    let b = ((j as f32 + 0.5) / rl - 0.5) * PLANE_PAD;
    let ln = match pl {
        0 => [a, 0.0, b],
        1 => [a, b, 0.0],
        _ => [0.0, a, b],
    };
    let pm = ln.map(|v| v * crop[layout::crop::SIZE]);
    let mut w = [0f32; 3];
    for r in 0..3 {
        w[r] = crop[3 * r] * pm[0] + crop[3 * r + 1] * pm[1] + crop[3 * r + 2] * pm[2] + crop[layout::crop::CENTRE + r];
    }
    w
}

/// Add the global feature field at every local cell centre, in place.
pub fn forward(p: &LocalResidualParams, crops: &[f32], scenes: &[f32], global: &[f32], local: &mut [f32]) {
    let (rl, rg, nc) = (p.res_l as usize, p.res_g as usize, p.c as usize);
    let (rl2, rg2) = (rl * rl, rg * rg);
    for k in 0..p.crops as usize {
        let crop = &crops[layout::crop::LEN * k..layout::crop::LEN * (k + 1)];
        let s = crop[layout::crop::SCENE] as usize;
        let sc = &scenes[4 * s..4 * s + 4];
        let gp = &global[s * 3 * nc * rg2..(s + 1) * 3 * nc * rg2];
        for pl in 0..3 {
            for cell in 0..rl2 {
                let w = cell_world(crop, pl, cell % rl, cell / rl, rl);
                let g = [(w[0] - sc[0]) / sc[3], (w[1] - sc[1]) / sc[3], (w[2] - sc[2]) / sc[3]];
                let t = taps3(g, rg);
                for c in 0..nc {
                    local[((k * 3 + pl) * nc + c) * rl2 + cell] += sample3(gp, &t, nc, rg2, c);
                }
            }
        }
    }
}
