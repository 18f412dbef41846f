//! Centre-of-mass estimate from the decoded global occupancy on a grid, and
//! the centres the physics pair score tests (`shaders/occupancy_com.wgsl`).
use super::{f, Bindings, Kernel, Work};
use super::Shader;

/// Threads of the one workgroup.
pub const WG: u32 = 256;

/// Where the estimate comes from (`OccupancyComParams::mode`).
pub mod mode {
    /// The mean of the occupied grid points (the cloud's mean when none is).
    pub const OCCUPANCY: u32 = 0;
    /// The centre of the cloud's bounding box (the scene's centre, `scene[0..3]`).
    pub const BOX: u32 = 1;
}

/// `logits [Q]` occupancy at `pts [Q][3]` (global normalized), `cloud [N][3]`
/// (world, the fallback when nothing is occupied), `scene [4]` → `coms [C][4]`
/// — or, with [`mode::BOX`], the scene's centre (the cloud's bounding-box
/// centre) as the estimate, reading neither logits nor points —
/// (x, y, z, weight; C = 5 with an offset, else 1) and the stats slots from
/// [`super::layout::stats::COM`]: occupied points, fallback (0/1), estimate x, y.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct OccupancyComParams {
    /// Grid points.
    pub q: u32,
    /// Cloud points.
    pub n: u32,
    /// Centres written (1 or 5).
    pub ncom: u32,
    /// [`mode::OCCUPANCY`] or [`mode::BOX`].
    pub mode: u32,
    /// Horizontal offset of the extra centres (m).
    pub offset: f32,
    /// Weight of the estimate (the others share the rest).
    pub weight: f32,
    /// Occupied above this logit.
    pub thr: f32,
    /// Padding.
    pub _pad2: f32,
}

impl OccupancyComParams {
    /// Normalized grid points: `g³` cell centres of the cube [−½, ½]³, x fastest.
    pub fn grid(g: usize) -> Vec<f32> {
        let c = |i: usize| (i as f32 + 0.5) / g as f32 - 0.5;
        let mut v = Vec::with_capacity(3 * g * g * g);
        for z in 0..g {
            for y in 0..g {
                for x in 0..g {
                    v.extend([c(x), c(y), c(z)]);
                }
            }
        }
        v
    }
}

/// The centres the physics pair score tests around a centre-of-mass estimate
/// `est`, as `coms [ncom][4]` (x, y, z, weight): the estimate (weight `weight`,
/// 1 when alone) and, with `ncom = 5`, the estimate +x, −x, +y, −y by `offset`
/// (weight `(1 − weight)/4` each). `shaders/occupancy_com.wgsl` writes the same.
pub fn centres(est: [f32; 3], ncom: usize, offset: f32, weight: f32) -> Vec<f32> {
    let mut v = vec![est[0], est[1], est[2], if ncom > 1 { weight } else { 1.0 }];
    for k in 1..ncom.min(5) {
        let mut c = [est[0], est[1], est[2], (1.0 - weight) / 4.0];
        c[(k - 1) / 2] += if k % 2 == 1 { offset } else { -offset };
        v.extend(c);
    }
    v
}

impl Kernel for OccupancyComParams {
    type Params = Self;
    fn params(&self) -> Self {
        *self
    }
    const SHADER: Shader = Shader::OccupancyCom;
    const BINDINGS: Bindings = Bindings { read: &["logits", "pts", "cloud", "scene"], write: &["coms", "stats"] };
    fn groups(&self) -> [u32; 3] {
        [1, 1, 1]
    }
    fn work(&self) -> Work {
        if self.mode == mode::BOX {
            return Work::new(4.0 * f(self.ncom), 4.0 * f(self.ncom) + 8.0);
        }
        Work::new(5.0 * f(self.q) + 4.0 * f(self.n), 4.0 * f(self.q) + 3.0 * f(self.n) + 4.0 * f(self.ncom) + 8.0)
    }
    fn twin(&self, r: &[&[f32]], w: &mut [&mut [f32]]) {
        let (&[logits, pts, cloud, scene], [coms, stats]) = (r, w) else { return };
        forward(self, logits, pts, cloud, scene, coms, stats);
    }
}

// ---- CPU twin ----

use crate::kernels::layout::stats as slot;

/// The mean of the occupied grid points (logit > `thr`) in world coordinates, or
/// the cloud's mean when none is occupied; then the centres around it ([`centres`]). `stats[COM..COM + 4]` = (occupied, fallback, x, y).
/// Sums run in the shader's order (per-thread strided partial sums, then a
/// tree), so the two agree to rounding. With [`mode::BOX`] the estimate is the
/// scene's centre and the stats read (0, 0, x, y).
pub fn forward(p: &OccupancyComParams, logits: &[f32], pts: &[f32], cloud: &[f32], scene: &[f32], coms: &mut [f32], stats: &mut [f32]) {
    if p.mode == mode::BOX {
        let est = [scene[0], scene[1], scene[2]];
        let c = centres(est, p.ncom as usize, p.offset, p.weight);
        coms[..c.len()].copy_from_slice(&c);
        stats[slot::COM..slot::COM + 4].copy_from_slice(&[0.0, 0.0, est[0], est[1]]);
        return;
    }
    let wg = WG as usize;
    let mut part = vec![[0.0f32; 4]; wg];
    let mut cpart = vec![[0.0f32; 3]; wg];
    for (t, (acc, cacc)) in part.iter_mut().zip(cpart.iter_mut()).enumerate() {
        let mut i = t;
        while i < p.q as usize {
            if logits[i] > p.thr {
                for a in 0..3 {
                    acc[a] += pts[3 * i + a];
                }
                acc[3] += 1.0;
            }
            i += wg;
        }
        let mut i = t;
        while i < p.n as usize {
            for a in 0..3 {
                cacc[a] += cloud[3 * i + a];
            }
            i += wg;
        }
    }
    let mut w = wg / 2;
    while w > 0 {
        for t in 0..w {
            for a in 0..4 {
                part[t][a] += part[t + w][a];
            }
            for a in 0..3 {
                cpart[t][a] += cpart[t + w][a];
            }
        }
        w /= 2;
    }
    let (sum, cnt) = ([part[0][0], part[0][1], part[0][2]], part[0][3]);
    let est: [f32; 3] = if cnt > 0.0 {
        std::array::from_fn(|a| scene[a] + scene[3] * sum[a] / cnt)
    } else {
        std::array::from_fn(|a| cpart[0][a] / (p.n.max(1) as f32))
    };
    let c = centres(est, p.ncom as usize, p.offset, p.weight);
    coms[..c.len()].copy_from_slice(&c);
    stats[slot::COM..slot::COM + 4].copy_from_slice(&[cnt, (cnt == 0.0) as u32 as f32, est[0], est[1]]);
}
