//! Scatter-mean splatting onto the three planes (`shaders/scatter_mean.wgsl`),
//! over the cell lists of [`super::csr`]; same params as [`super::scatter_max`].
use super::scatter_max::ScatterParams;
use super::{as_u32, Bindings, Kernel, Shader, Work};

/// `feat [batch][n][f]` → `planes [batch][3][f][R][R]`: the mean of each
/// feature over the points of each cell, 0 where a cell is empty.
#[derive(Clone, Copy, Debug)]
pub struct ScatterMean(pub ScatterParams);

impl Kernel for ScatterMean {
    type Params = ScatterParams;
    const SHADER: Shader = Shader::ScatterMean;
    const BINDINGS: Bindings = Bindings { read: &["feat", "offsets", "list"], write: &["planes"] };
    fn params(&self) -> ScatterParams {
        self.0
    }
    fn groups(&self) -> [u32; 3] {
        self.0.groups().2
    }
    fn work(&self) -> Work {
        self.0.mean_work()
    }
    fn twin(&self, r: &[&[f32]], w: &mut [&mut [f32]]) {
        let (&[feat, offsets, list], [planes]) = (r, w) else { return };
        forward(&self.0, feat, as_u32(offsets), as_u32(list), planes);
    }
}

// ---- CPU twin ----

/// Each cell's mean, summed in list (= point) order.
pub fn forward(p: &ScatterParams, feat: &[f32], offsets: &[u32], list: &[u32], planes: &mut [f32]) {
    let (n, f, rr) = (p.n as usize, p.f as usize, (p.res * p.res) as usize);
    for g in 0..p.cells() {
        let (bp, cell) = (g / rr, g % rr);
        let pts = &list[offsets[g] as usize..offsets[g + 1] as usize];
        for c in 0..f {
            let mut s = 0.0f32;
            for &i in pts {
                s += feat[((bp / 3) * n + i as usize) * f + c];
            }
            let o = &mut planes[(bp * f + c) * rr + cell];
            *o = if pts.is_empty() { 0.0 } else { s / pts.len() as f32 };
        }
    }
}
