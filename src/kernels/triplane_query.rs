//! Bilinear triplane query (`shaders/triplane_query.wgsl`).
pub use crate::contract::triplane_query::*;
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};

/// Record the query.
pub fn record(s: &Stream, p: &TriplaneQueryParams, planes: &GpuTensor, pts: &GpuTensor, out: &GpuTensor) -> Result<(), GpuError> {
    s.launch(p, &[planes, pts, out])
}
