//! Fully connected layer (`shaders/linear.wgsl`), the building block of
//! ResnetBlockFC, the decoders and the grasp / critic MLPs.
pub use crate::contract::linear::*;
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};

/// Record `y = act(W act(x) + b) (+ addend)`.
pub fn record(
    s: &Stream,
    p: &LinearParams,
    x: &GpuTensor,
    w: &GpuTensor,
    b: &GpuTensor,
    addend: &GpuTensor,
    y: &GpuTensor,
) -> Result<(), GpuError> {
    s.launch(p, &[x, w, b, addend, y])
}
