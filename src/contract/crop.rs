//! Grasp-aligned crops with resampling (`shaders/crop.wgsl`; see the shader for buffer layouts).
//!
//! The contract of `shaders/crop.wgsl`, shared by its launch ([`crate::kernels::crop`])
//! and its CPU twin ([`crate::cpu::crop`]).
use super::{f, split_groups, Bindings, Work};

/// Params of `shaders/crop.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct CropParams {
    /// Cloud points.
    pub n: u32,
    /// Points per crop.
    pub n_local: u32,
    /// First crop of this chunk.
    pub first: u32,
    /// RNG seed.
    pub seed: u32,
}

/// Buffers of `shaders/crop.wgsl`, in binding order.
pub const BINDINGS: Bindings = Bindings { read: &["cloud", "rec"], write: &["scratch", "pts", "counts", "rec_out"] };

impl CropParams {
    /// One workgroup per crop.
    pub fn groups(&self, crops: usize) -> [u32; 3] {
        split_groups(crops as u32)
    }
    /// Work of `crops` crops.
    pub fn work(&self, crops: usize) -> Work {
        let c = crops as f64;
        Work::new(c * f(self.n) * 30.0, c * (6.0 * f(self.n) + 3.0 * f(self.n_local)))
    }
}
