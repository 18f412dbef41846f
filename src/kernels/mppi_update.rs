//! MPPI mean/covariance update (`shaders/mppi_update.wgsl`; see the shader for buffer layouts).
use super::{f, groups_1d, Bindings, Kernel, Work};
use super::Shader;

/// Params of `shaders/mppi_update.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct MppiUpdateParams {
    /// Grasp slots.
    pub grasps: u32,
    /// Samples per grasp.
    pub samples: u32,
    /// Temperature.
    pub lambda: f32,
    /// Covariance decay.
    pub decay: f32,
    /// Diagonal variance floor.
    pub floor: f32,
    /// Samples per grasp in `cost` and `xi` (0: `samples`); the update reads the first `samples` of each grasp.
    pub stride: u32,
    /// Padding.
    pub _p1: u32,
    /// Padding.
    pub _p2: u32,
}

impl Kernel for MppiUpdateParams {
    type Params = Self;
    fn params(&self) -> Self {
        *self
    }
    const SHADER: Shader = Shader::MppiUpdate;
    const BINDINGS: Bindings = Bindings { read: &["cost", "xi", "stats"], write: &["mu", "sigma"] };
    fn groups(&self) -> [u32; 3] {
        groups_1d(self.grasps as usize, 64)
    }
    fn work(&self) -> Work {
        let c = f(self.grasps * self.samples);
        Work::new(120.0 * c, 10.0 * c + 84.0 * f(self.grasps))
    }
    fn twin(&self, r: &[&[f32]], w: &mut [&mut [f32]]) {
        let (&[cost, xi, stats], [mu, sigma]) = (r, w) else { return };
        forward(self, cost, xi, stats, mu, sigma);
    }
}

// ---- CPU twin ----

use crate::kernels::layout::stats;

/// Softmax-weighted mean and covariance per active grasp slot, over the first
/// `samples` of every `stride` (0: `samples`) samples of a grasp.
pub fn forward(p: &MppiUpdateParams, cost: &[f32], xi: &[f32], st: &[f32], mu: &mut [f32], sigma: &mut [f32]) {
    let s_n = p.samples as usize;
    for u in 0..p.grasps as usize {
        if u as f32 >= st[stats::UNIQUE] {
            continue;
        }
        let s0 = u * if p.stride > 0 { p.stride as usize } else { s_n };
        let jmin = (0..s_n).map(|s| cost[4 * (s0 + s)]).fold(3.0e38f32, f32::min);
        let w: Vec<f32> = (0..s_n).map(|s| (-(cost[4 * (s0 + s)] - jmin) / p.lambda).exp()).collect();
        let wsum: f32 = w.iter().sum();
        let mut m = [0f32; 6];
        for s in 0..s_n {
            for d in 0..6 {
                m[d] += w[s] * xi[6 * (s0 + s) + d];
            }
        }
        m.iter_mut().for_each(|v| *v /= wsum);
        let mut c = [0f32; 36];
        for s in 0..s_n {
            let ws = (-(cost[4 * (s0 + s)] - jmin) / p.lambda).exp() / wsum;
            for i in 0..6 {
                let di = xi[6 * (s0 + s) + i] - m[i];
                for j in 0..6 {
                    c[6 * i + j] += ws * di * (xi[6 * (s0 + s) + j] - m[j]);
                }
            }
        }
        mu[6 * u..6 * u + 6].copy_from_slice(&m);
        for i in 0..6 {
            for j in 0..6 {
                sigma[36 * u + 6 * i + j] = p.decay * c[6 * i + j] + if i == j { p.floor } else { 0.0 };
            }
        }
    }
}
