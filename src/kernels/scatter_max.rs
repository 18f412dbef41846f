//! Scatter-max local pooling with gather-back (`shaders/scatter_max.wgsl`).
pub use crate::contract::scatter_max::*;
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};
use crate::shaders::Shader;

use super::csr::Cells;

/// Record pooling: per-cell max, then gather back summed over the planes.
pub fn record(s: &Stream, cells: &Cells, f: u32, feat: &GpuTensor, pooled: &GpuTensor) -> Result<(), GpuError> {
    let p = ScatterParams::on(&cells.p, f as usize);
    let scratch = s.scratch(p.planes_len())?;
    let (cell_max, gather, _) = p.groups();
    let b: [&GpuTensor; 6] = [feat, &cells.idx, &cells.offsets, &cells.list, &scratch, pooled];
    s.dispatch(Shader::ScatterMax, "cell_max", &p, &b, cell_max)?;
    s.dispatch(Shader::ScatterMax, "gather", &p, &b, gather)
}
