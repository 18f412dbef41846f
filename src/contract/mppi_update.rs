//! MPPI mean/covariance update (`shaders/mppi_update.wgsl`; see the shader for buffer layouts).
//!
//! The contract of `shaders/mppi_update.wgsl`, shared by its launch ([`crate::kernels::mppi_update`])
//! and its CPU twin ([`crate::cpu::mppi_update`]).
use super::{f, groups_1d, Bindings, Contract, Work};
use crate::shaders::Shader;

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

impl Contract for MppiUpdateParams {
    const SHADER: Shader = Shader::MppiUpdate;
    const BINDINGS: Bindings = Bindings { read: &["cost", "xi", "stats"], write: &["mu", "sigma"] };
    fn groups(&self) -> [u32; 3] {
        groups_1d(self.grasps as usize, 64)
    }
    fn work(&self) -> Work {
        let c = f(self.grasps * self.samples);
        Work::new(120.0 * c, 10.0 * c + 84.0 * f(self.grasps))
    }
}
