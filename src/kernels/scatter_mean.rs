//! Scatter-mean splatting onto the three planes (`shaders/scatter_mean.wgsl`).
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};
use crate::shaders::Shader;

use super::csr::Cells;
use crate::contract::scatter_max::ScatterParams;

/// Record splatting: `feat [batch][n][f]` → `planes [batch][3][f][R][R]`.
pub fn record(s: &Stream, cells: &Cells, f: u32, feat: &GpuTensor, planes: &GpuTensor) -> Result<(), GpuError> {
    let p = ScatterParams::on(&cells.p, f as usize);
    s.dispatch(Shader::ScatterMean, "main", &p, &[feat, &cells.offsets, &cells.list, planes], p.groups().2)
}
