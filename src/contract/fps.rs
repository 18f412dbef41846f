//! Graspability threshold + farthest-point sampling (`shaders/fps.wgsl`; see the shader for buffer layouts).
//!
//! The contract of `shaders/fps.wgsl`, shared by its launch ([`crate::kernels::fps`])
//! and its CPU twin ([`crate::cpu::fps`]).
use super::{f, Bindings, Contract, Work};
use crate::shaders::Shader;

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

impl Contract for FpsParams {
    const SHADER: Shader = Shader::Fps;
    const BINDINGS: Bindings = Bindings { read: &["records", "contacts"], write: &["cand", "stats", "dist"] };
    fn groups(&self) -> [u32; 3] {
        [1, 1, 1]
    }
    fn work(&self) -> Work {
        let nk = f(self.n) * f(self.k);
        Work::new(8.0 * nk, 19.0 * f(self.n) + 4.0 * nk)
    }
}
