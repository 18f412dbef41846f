//! MPPI sampling of SE(3) perturbations (`shaders/mppi_sample.wgsl`; see the shader for buffer layouts).
//!
//! The contract of `shaders/mppi_sample.wgsl`, shared by its launch ([`crate::kernels::mppi_sample`])
//! and its CPU twin ([`crate::cpu::mppi_sample`]).
use super::{f, groups_1d, Bindings, Contract, Work};
use crate::shaders::Shader;

/// Params of `shaders/mppi_sample.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct MppiSampleParams {
    /// Grasp slots U.
    pub grasps: u32,
    /// Samples per grasp S.
    pub samples: u32,
    /// Iteration (RNG counter).
    pub iter: u32,
    /// RNG seed.
    pub seed: u32,
    /// 0 sample, 1 xi = mu, 2 xi = 0.
    pub mode: u32,
    /// Crop centre along the approach (m).
    pub d_crop: f32,
    /// Crop side (m).
    pub crop_size: f32,
    /// Back the pose off this far along its approach after `exp` (m): pose
    /// `G exp(ξ) T(−standoff · y)`; 0 except in the final evaluation.
    pub standoff: f32,
}

impl Contract for MppiSampleParams {
    const SHADER: Shader = Shader::MppiSample;
    const BINDINGS: Bindings = Bindings { read: &["base", "mu", "sigma", "stats"], write: &["xi", "pose", "crop"] };
    fn groups(&self) -> [u32; 3] {
        groups_1d((self.grasps * self.samples) as usize, 64)
    }
    fn work(&self) -> Work {
        let c = f(self.grasps * self.samples);
        Work::new(400.0 * c, 100.0 * c)
    }
}
