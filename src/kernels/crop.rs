//! Grasp-aligned crops with resampling (`shaders/crop.wgsl`; see the shader for buffer layouts).
pub use crate::contract::crop::*;
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};
use crate::shaders::Shader;

/// Record `crops` crops with `bufs` in binding order ([`BINDINGS`]).
pub fn record(s: &Stream, p: &CropParams, crops: usize, bufs: &[&GpuTensor]) -> Result<(), GpuError> {
    s.dispatch(Shader::Crop, "main", p, bufs, p.groups(crops))
}
