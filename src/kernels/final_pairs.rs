//! Validation and output pair records (`shaders/final_pairs.wgsl`; see the shader for buffer layouts).
pub use crate::contract::final_pairs::*;
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};

/// Record one launch with `bufs` in binding order (`BINDINGS` of its contract).
pub fn record(s: &Stream, p: &FinalPairsParams, bufs: &[&GpuTensor]) -> Result<(), GpuError> {
    s.launch(p, bufs)
}
