//! Max-pool 2×2 stride 2 (`shaders/max_pool.wgsl`).
pub use crate::contract::max_pool::*;
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};

/// Record the pooling.
pub fn record(s: &Stream, p: &MaxPoolParams, x: &GpuTensor, y: &GpuTensor) -> Result<(), GpuError> {
    s.launch(p, &[x, y])
}
