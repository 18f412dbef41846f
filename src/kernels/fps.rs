//! Graspability threshold + farthest-point sampling (`shaders/fps.wgsl`; see the shader for buffer layouts).
use super::{f, Bindings, Kernel, Work};
use super::Shader;

/// Params of `shaders/fps.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct FpsParams {
    /// Contacts.
    pub n: u32,
    /// Candidates wanted.
    pub k: u32,
    /// Graspability threshold.
    pub thr: f32,
    /// Padding.
    pub _pad: u32,
}

impl Kernel for FpsParams {
    type Params = Self;
    fn params(&self) -> Self {
        *self
    }
    const SHADER: Shader = Shader::Fps;
    const BINDINGS: Bindings = Bindings { read: &["records", "contacts"], write: &["cand", "stats", "dist"] };
    fn groups(&self) -> [u32; 3] {
        [1, 1, 1]
    }
    fn work(&self) -> Work {
        let nk = f(self.n) * f(self.k);
        Work::new(8.0 * nk, 19.0 * f(self.n) + 4.0 * nk)
    }
    fn twin(&self, r: &[&[f32]], w: &mut [&mut [f32]]) {
        let (&[records, contacts], [cand, stats, _dist]) = (r, w) else { return };
        forward(self, records, contacts, cand, stats);
    }
}

// ---- CPU twin ----

use crate::kernels::layout::grasp;

/// Threshold + farthest-point sampling; writes `cand [k]`, `stats[0..2]`.
pub fn forward(p: &FpsParams, records: &[f32], contacts: &[f32], cand: &mut [f32], stats: &mut [f32]) {
    let n = p.n as usize;
    let mut dist = vec![-1f32; n];
    let (mut bv, mut bi) = (-1f32, usize::MAX);
    let mut valid = 0usize;
    for i in 0..n {
        let pg = records[grasp::LEN * i + grasp::GRASPABILITY];
        if pg > p.thr {
            dist[i] = 3.0e38;
            valid += 1;
            if pg > bv {
                bv = pg;
                bi = i;
            }
        }
    }
    cand[..p.k as usize].fill(-1.0);
    stats[0] = valid as f32;
    let mut taken = 0;
    if valid > 0 {
        let mut pick = bi;
        for c in 0..p.k as usize {
            cand[c] = pick as f32;
            taken = c + 1;
            let q = &contacts[3 * pick..3 * pick + 3];
            let (mut mv, mut mi) = (-1f32, usize::MAX);
            for i in 0..n {
                if dist[i] >= 0.0 {
                    let x = [contacts[3 * i] - q[0], contacts[3 * i + 1] - q[1], contacts[3 * i + 2] - q[2]];
                    let d = dist[i].min(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
                    dist[i] = d;
                    if d > mv {
                        mv = d;
                        mi = i;
                    }
                }
            }
            if mv <= 0.0 {
                break;
            }
            pick = mi;
        }
    }
    stats[1] = taken as f32;
}
