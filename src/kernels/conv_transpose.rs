//! Transposed convolution 2×2 stride 2 (`shaders/conv_transpose.wgsl`).
pub use crate::contract::conv_transpose::*;
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};

/// Record the transposed convolution.
pub fn record(s: &Stream, p: &ConvTransposeParams, x: &GpuTensor, w: &GpuTensor, b: &GpuTensor, y: &GpuTensor) -> Result<(), GpuError> {
    s.launch(p, &[x, w, b, y])
}
