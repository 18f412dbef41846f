//! Global residual added to the local planes (`shaders/local_residual.wgsl`, SPEC §3.6).
//!
//! The contract of `shaders/local_residual.wgsl`, shared by its launch ([`crate::kernels::local_residual`])
//! and its CPU twin ([`crate::cpu::local_residual`]).
use super::{f, groups_1d, Bindings, Contract, Work};
use crate::shaders::Shader;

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

impl Contract for LocalResidualParams {
    const SHADER: Shader = Shader::LocalResidual;
    const BINDINGS: Bindings = Bindings { read: &["crops", "scenes", "global"], write: &["local"] };
    fn groups(&self) -> [u32; 3] {
        groups_1d((self.crops * 3 * self.res_l * self.res_l) as usize, 128)
    }
    fn work(&self) -> Work {
        let local = f(self.crops * 3 * self.c * self.res_l * self.res_l);
        Work::new(f(self.crops * 3 * self.res_l * self.res_l) * (f(self.c) * 24.0 + 40.0), 14.0 * local)
    }
}
