//! Plane cell indices and per-cell counts (`shaders/plane_index.wgsl`).
pub use crate::contract::plane_index::*;
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};

/// Record the index computation.
pub fn record(s: &Stream, p: &PlaneIndexParams, pts: &GpuTensor, idx: &GpuTensor, counts: &GpuTensor) -> Result<(), GpuError> {
    s.launch(p, &[pts, idx, counts])
}
