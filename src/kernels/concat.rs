//! Concatenation along the inner axis (`shaders/concat.wgsl`).
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};
use crate::shaders::Shader;

/// `a [outer][na]`, `b [outer][nb]` → `y [outer][na + nb]`.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ConcatParams {
    /// Outer count.
    pub outer: u32,
    /// Inner length of `a`.
    pub na: u32,
    /// Inner length of `b`.
    pub nb: u32,
    /// Padding.
    pub _pad: u32,
}

/// Record the concatenation.
pub fn record(s: &Stream, p: &ConcatParams, a: &GpuTensor, b: &GpuTensor, y: &GpuTensor) -> Result<(), GpuError> {
    let n = p.outer as usize * (p.na + p.nb).div_ceil(4) as usize;
    s.dispatch(Shader::Concat, "main", p, &[a, b, y], super::groups_1d(n, 256))
}
