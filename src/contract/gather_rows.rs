//! Row gather by f32 indices (`shaders/gather_rows.wgsl`; see the shader for buffer layouts).
//!
//! The contract of `shaders/gather_rows.wgsl`, shared by its launch ([`crate::kernels::gather_rows`])
//! and its CPU twin ([`crate::cpu::gather_rows`]).
use super::{f, groups_1d, Bindings, Contract, Work};
use crate::shaders::Shader;

/// Params of `shaders/gather_rows.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct GatherRowsParams {
    /// Output rows.
    pub rows: u32,
    /// Floats per row.
    pub width: u32,
    /// Padding.
    pub _p0: u32,
    /// Padding.
    pub _p1: u32,
}

impl Contract for GatherRowsParams {
    const SHADER: Shader = Shader::GatherRows;
    const BINDINGS: Bindings = Bindings { read: &["src", "idx"], write: &["out"] };
    fn groups(&self) -> [u32; 3] {
        groups_1d((self.rows * self.width) as usize, 256)
    }
    fn work(&self) -> Work {
        Work::new(0.0, 2.0 * f(self.rows * self.width))
    }
}
