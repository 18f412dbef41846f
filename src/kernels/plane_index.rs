//! Plane cell indices and per-cell counts (`shaders/plane_index.wgsl`).
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};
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

/// Record the index computation.
pub fn record(s: &Stream, p: &PlaneIndexParams, pts: &GpuTensor, idx: &GpuTensor, counts: &GpuTensor) -> Result<(), GpuError> {
    s.dispatch(Shader::PlaneIndex, "main", p, &[pts, idx, counts], super::groups_1d((p.n * p.batch) as usize, 256))
}
