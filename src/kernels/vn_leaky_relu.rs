//! VN leaky ReLU (`shaders/vn_leaky_relu.wgsl`), applied given `d = W_d x`.
pub use crate::contract::vn_leaky_relu::*;
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};

/// Record `y = 0.2 x + 0.8 q(x, d)`.
pub fn record(s: &Stream, p: &VnLeakyReluParams, x: &GpuTensor, d: &GpuTensor, y: &GpuTensor) -> Result<(), GpuError> {
    s.launch(p, &[x, d, y])
}
