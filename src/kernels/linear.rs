//! Fully connected layer (`shaders/linear.wgsl`), the building block of
//! ResnetBlockFC, the decoders and the grasp / critic MLPs.
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};
use crate::shaders::Shader;

/// ReLU on the input.
pub const RELU_IN: u32 = 1;
/// ReLU on the output.
pub const RELU_OUT: u32 = 2;
/// Add a tensor shaped like the output.
pub const ADD: u32 = 4;

/// `x [rows][fin]`, `w [fout][fin]`, `b [fout]`, `y [rows][fout]`.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct LinearParams {
    /// Rows (points / queries).
    pub rows: u32,
    /// Input features.
    pub fin: u32,
    /// Output features.
    pub fout: u32,
    /// [`RELU_IN`] | [`RELU_OUT`] | [`ADD`].
    pub flags: u32,
}

impl LinearParams {
    /// FLOPs of one call.
    pub fn flops(&self) -> f64 {
        super::gemm_flops(self.fout as usize, self.rows as usize, self.fin as usize)
    }
}

/// Record `y = act(W act(x) + b) (+ addend)`.
pub fn record(
    s: &Stream,
    p: &LinearParams,
    x: &GpuTensor,
    w: &GpuTensor,
    b: &GpuTensor,
    addend: &GpuTensor,
    y: &GpuTensor,
) -> Result<(), GpuError> {
    let g = super::gemm_groups(p.fout as usize, p.rows as usize);
    s.dispatch(Shader::Linear, "main", p, &[x, w, b, addend, y], g)
}
