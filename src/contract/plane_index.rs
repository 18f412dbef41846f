//! Plane cell indices and per-cell counts (`shaders/plane_index.wgsl`).
//!
//! The contract of `shaders/plane_index.wgsl`, shared by its launch ([`crate::kernels::plane_index`])
//! and its CPU twin ([`crate::cpu::plane_index`]).
use super::{f, groups_1d, Bindings, Contract, Work};
use crate::shaders::Shader;

/// `pts [batch][n][3]` normalized → `idx [batch][3][n]` global cell ids
/// `(b·3 + plane)·R² + cell`; `counts [batch·3·R²]` incremented (must start at 0).
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct PlaneIndexParams {
    /// Points per batch element.
    pub n: u32,
    /// Batch elements (scenes or crops).
    pub batch: u32,
    /// Plane resolution R.
    pub res: u32,
    /// Padding.
    pub _pad: u32,
}

impl Contract for PlaneIndexParams {
    const SHADER: Shader = Shader::PlaneIndex;
    const BINDINGS: Bindings = Bindings { read: &["pts"], write: &["idx", "counts"] };
    fn groups(&self) -> [u32; 3] {
        groups_1d((self.n * self.batch) as usize, 256)
    }
    fn work(&self) -> Work {
        let e = f(self.batch * 3 * self.n);
        Work::new(12.0 * e, 5.0 * e)
    }
}
