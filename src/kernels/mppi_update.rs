//! MPPI mean/covariance update (`shaders/mppi_update.wgsl`; see the shader for buffer layouts).
pub use crate::contract::mppi_update::*;
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};

/// Record one launch with `bufs` in binding order (`BINDINGS` of its contract).
pub fn record(s: &Stream, p: &MppiUpdateParams, bufs: &[&GpuTensor]) -> Result<(), GpuError> {
    s.launch(p, bufs)
}
