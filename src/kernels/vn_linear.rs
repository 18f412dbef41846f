//! VN linear layer (`shaders/vn_linear.wgsl`).
pub use crate::contract::vn_linear::*;
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};

/// Record `y = W x (+ addend)`. Pass any buffer as `addend` when `p.add == 0`.
pub fn record(s: &Stream, p: &VnLinearParams, x: &GpuTensor, w: &GpuTensor, addend: &GpuTensor, y: &GpuTensor) -> Result<(), GpuError> {
    s.launch(p, &[x, w, addend, y])
}
