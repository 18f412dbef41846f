//! Centre of mass from the decoded global occupancy (`shaders/occupancy_com.wgsl`; see the shader for buffer layouts).
pub use crate::contract::occupancy_com::*;
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};

/// Record one launch with `bufs` in binding order (`BINDINGS` of its contract).
pub fn record(s: &Stream, p: &OccupancyComParams, bufs: &[&GpuTensor]) -> Result<(), GpuError> {
    s.launch(p, bufs)
}
