//! 2D convolution 3×3 or 1×1, stride 1, zero padding, optional ReLU (`shaders/conv2d.wgsl`).
pub use crate::contract::conv2d::*;
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};

/// Record the convolution.
pub fn record(s: &Stream, p: &Conv2dParams, x: &GpuTensor, w: &GpuTensor, b: &GpuTensor, y: &GpuTensor) -> Result<(), GpuError> {
    s.launch(p, &[x, w, b, y])
}
