//! MPPI sampling of SE(3) perturbations (`shaders/mppi_sample.wgsl`; see the shader for buffer layouts).
pub use crate::contract::mppi_sample::*;
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};

/// Record one launch with `bufs` in binding order (`BINDINGS` of its contract).
pub fn record(s: &Stream, p: &MppiSampleParams, bufs: &[&GpuTensor]) -> Result<(), GpuError> {
    s.launch(p, bufs)
}
