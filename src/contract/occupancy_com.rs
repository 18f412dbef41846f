//! Centre-of-mass estimate from the decoded global occupancy on a grid, and
//! the centres the physics pair score tests (`shaders/occupancy_com.wgsl`).
//!
//! The contract of `shaders/occupancy_com.wgsl`, shared by its launch ([`crate::kernels::occupancy_com`])
//! and its CPU twin ([`crate::cpu::occupancy_com`]).
use super::{f, Bindings, Contract, Work};
use crate::shaders::Shader;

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

impl Contract for OccupancyComParams {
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
}
