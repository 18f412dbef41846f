//! MPPI sample cost (`shaders/mppi_cost.wgsl`; see the shader for buffer layouts).
//!
//! The contract of `shaders/mppi_cost.wgsl`, shared by its launch ([`crate::kernels::mppi_cost`])
//! and its CPU twin ([`crate::cpu::mppi_cost`]).
use super::{f, groups_1d, Bindings, Contract, Work};
use crate::shaders::Shader;

/// Params of `shaders/mppi_cost.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct MppiCostParams {
    /// Crops in this chunk.
    pub crops: u32,
    /// First crop of this chunk.
    pub first: u32,
    /// Outer points.
    pub n_outer: u32,
    /// Inner points.
    pub n_inner: u32,
    /// K of TopK(o_inner).
    pub k_top: u32,
    /// Weight of the free-space term.
    pub w_free: f32,
    /// Weight of the contact term.
    pub w_contact: f32,
    /// Weight of |xi|^2.
    pub w_reg: f32,
    /// Outer points in the collision term (the mean of the `k_outer` largest; 1 = the max).
    pub k_outer: u32,
    /// Weight of the collision term (0: the paper's cost).
    pub w_collide: f32,
    /// Padding.
    pub _p0: u32,
    /// Padding.
    pub _p1: u32,
}

impl Contract for MppiCostParams {
    const SHADER: Shader = Shader::MppiCost;
    const BINDINGS: Bindings = Bindings { read: &["logits", "xi"], write: &["cost"] };
    fn groups(&self) -> [u32; 3] {
        groups_1d(self.crops as usize, 64)
    }
    fn work(&self) -> Work {
        Work::new(
            f(self.crops) * f(self.n_inner * self.n_inner + self.n_outer * self.n_outer + 10 * (self.n_outer + self.n_inner)),
            f(self.crops * (self.n_outer + self.n_inner + 10)),
        )
    }
}
