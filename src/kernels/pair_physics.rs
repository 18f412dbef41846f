//! Physics pair score (`shaders/pair_physics.wgsl`; see the shader for buffer layouts).
pub use crate::contract::pair_physics::*;
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};

/// Record one launch with `bufs` in binding order (`BINDINGS` of its contract).
pub fn record(s: &Stream, p: &PairPhysicsParams, bufs: &[&GpuTensor]) -> Result<(), GpuError> {
    s.launch(p, bufs)
}
