//! Concatenation along the inner axis (`shaders/concat.wgsl`).
pub use crate::contract::concat::*;
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};

/// Record the concatenation.
pub fn record(s: &Stream, p: &ConcatParams, a: &GpuTensor, b: &GpuTensor, y: &GpuTensor) -> Result<(), GpuError> {
    s.launch(p, &[a, b, y])
}
