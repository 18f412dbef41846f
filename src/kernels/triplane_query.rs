//! Bilinear triplane query (`shaders/triplane_query.wgsl`).
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};
use crate::shaders::Shader;

/// `planes [batch][3][c][R][R]`, `pts [batch][q][3]` normalized → `out [batch][q][c]`.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct TriplaneQueryParams {
    /// Queries per batch element.
    pub q: u32,
    /// Batch elements.
    pub batch: u32,
    /// Plane resolution.
    pub res: u32,
    /// Channels.
    pub c: u32,
}

/// Record the query.
pub fn record(s: &Stream, p: &TriplaneQueryParams, planes: &GpuTensor, pts: &GpuTensor, out: &GpuTensor) -> Result<(), GpuError> {
    s.dispatch(Shader::TriplaneQuery, "main", p, &[planes, pts, out], super::groups_1d((p.q * p.batch) as usize, 128))
}
