//! Global residual added to the local planes (`shaders/local_residual.wgsl`, SPEC §3.6).
pub use crate::contract::local_residual::*;
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};

/// Record the residual add.
pub fn record(
    s: &Stream,
    p: &LocalResidualParams,
    crops: &GpuTensor,
    scenes: &GpuTensor,
    global: &GpuTensor,
    local: &GpuTensor,
) -> Result<(), GpuError> {
    s.launch(p, &[crops, scenes, global, local])
}
