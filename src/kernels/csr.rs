//! Cell → point lists for the scatter kernels (`shaders/csr.wgsl`), built on the
//! device from [`super::plane_index`]'s output. GPU-only plumbing: its result is
//! checked through the scatter kernels' parity with the CPU reference.
pub use crate::contract::csr::*;
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};
use crate::shaders::Shader;

use super::plane_index::{self, PlaneIndexParams};

/// Cell indices of a point set and the per-cell point lists, resident on the device.
pub struct Cells {
    /// `[batch][3][n]` global cell id of each point on each plane.
    pub idx: GpuTensor,
    /// `[T + 1]` start of each cell's list.
    pub offsets: GpuTensor,
    /// `[batch·3·n]` point indices (within their batch element), sorted per cell.
    pub list: GpuTensor,
    /// The shape it was built for.
    pub p: PlaneIndexParams,
}

/// Compute cell indices and build the sorted lists (all recorded on `s`).
pub fn build(s: &Stream, p: &PlaneIndexParams, pts: &GpuTensor) -> Result<Cells, GpuError> {
    let total = (p.batch * 3 * p.res * p.res) as usize;
    let entries = (p.batch * 3 * p.n) as usize;
    // Pooled buffers (undefined content): every one is written before it is read,
    // and `counts` is cleared first.
    let idx = s.scratch(entries)?;
    let counts = s.scratch(total)?;
    let offsets = s.scratch(total + 1)?;
    let nblocks = total.div_ceil(1024);
    let sums = s.scratch(nblocks)?;
    let list = s.scratch(entries)?;
    let cp = CsrParams { total: total as u32, n: p.n, entries: entries as u32, nblocks: nblocks as u32 };
    let b: [&GpuTensor; 5] = [&idx, &counts, &offsets, &sums, &list];
    s.dispatch(Shader::Csr, "clear", &cp, &b, super::groups_1d(total, 256))?;
    plane_index::record(s, p, pts, &idx, &counts)?;
    s.dispatch(Shader::Csr, "scan_blocks", &cp, &b, crate::gpu::split_groups(nblocks as u32))?;
    s.dispatch(Shader::Csr, "scan_totals", &cp, &b, [1, 1, 1])?;
    s.dispatch(Shader::Csr, "scan_add", &cp, &b, super::groups_1d(total, 256))?;
    s.dispatch(Shader::Csr, "clear", &cp, &b, super::groups_1d(total, 256))?;
    s.dispatch(Shader::Csr, "fill", &cp, &b, super::groups_1d(entries, 256))?;
    s.dispatch(Shader::Csr, "sort", &cp, &b, super::groups_1d(total, 256))?;
    Ok(Cells { idx, offsets, list, p: *p })
}
