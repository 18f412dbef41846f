//! Zero the planes of empty crops (`shaders/crop_mask.wgsl`; see the shader for buffer layouts).
//!
//! The contract of `shaders/crop_mask.wgsl`, shared by its launch ([`crate::kernels::crop_mask`])
//! and its CPU twin ([`crate::cpu::crop_mask`]).
use super::{f, groups_1d, Bindings, Contract, Work};
use crate::shaders::Shader;

/// Params of `shaders/crop_mask.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct CropMaskParams {
    /// Crops.
    pub crops: u32,
    /// Floats per crop.
    pub per: u32,
    /// Padding.
    pub _p0: u32,
    /// Padding.
    pub _p1: u32,
}

impl Contract for CropMaskParams {
    const SHADER: Shader = Shader::CropMask;
    const BINDINGS: Bindings = Bindings { read: &["counts"], write: &["planes"] };
    fn groups(&self) -> [u32; 3] {
        groups_1d((self.crops * self.per) as usize, 256)
    }
    fn work(&self) -> Work {
        Work::new(0.0, 2.0 * f(self.crops * self.per))
    }
}
