//! Scatter-max local pooling with gather-back (`shaders/scatter_max.wgsl`).
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};
use crate::shaders::Shader;

use super::csr::Cells;

/// `feat [batch][n][f]` → `pooled [batch][n][f]`.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ScatterParams {
    /// Points per batch element.
    pub n: u32,
    /// Batch elements.
    pub batch: u32,
    /// Plane resolution.
    pub res: u32,
    /// Scalar features per point.
    pub f: u32,
}

/// Record pooling: per-cell max, then gather back summed over the planes.
pub fn record(s: &Stream, cells: &Cells, f: u32, feat: &GpuTensor, pooled: &GpuTensor) -> Result<(), GpuError> {
    let c = &cells.p;
    let p = ScatterParams { n: c.n, batch: c.batch, res: c.res, f };
    let total = (c.batch * 3 * c.res * c.res) as usize;
    let scratch = s.scratch(total * f as usize)?;
    let b: [&GpuTensor; 6] = [feat, &cells.idx, &cells.offsets, &cells.list, &scratch, pooled];
    s.dispatch(Shader::ScatterMax, "cell_max", &p, &b, super::groups_1d(total * f as usize, 256))?;
    s.dispatch(Shader::ScatterMax, "gather", &p, &b, super::groups_1d((c.batch * c.n * f) as usize, 256))
}
