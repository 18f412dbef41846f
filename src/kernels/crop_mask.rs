//! Zero the planes of empty crops (`shaders/crop_mask.wgsl`; see the shader for buffer layouts).
pub use crate::contract::crop_mask::*;
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};

/// Record one launch with `bufs` in binding order (`BINDINGS` of its contract).
pub fn record(s: &Stream, p: &CropMaskParams, bufs: &[&GpuTensor]) -> Result<(), GpuError> {
    s.launch(p, bufs)
}
