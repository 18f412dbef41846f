//! MPPI sample cost (`shaders/mppi_cost.wgsl`; see the shader for buffer layouts).
pub use crate::contract::mppi_cost::*;
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};

/// Record one launch with `bufs` in binding order (`BINDINGS` of its contract).
pub fn record(s: &Stream, p: &MppiCostParams, bufs: &[&GpuTensor]) -> Result<(), GpuError> {
    s.launch(p, bufs)
}
