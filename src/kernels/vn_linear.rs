//! VN linear layer (`shaders/vn_linear.wgsl`).
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};
use crate::shaders::Shader;

/// Shapes: `x [n][cin][3]`, `w [cout][cin]`, `y [n][cout][3]`; `add != 0` adds a
/// tensor shaped like `y`.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct VnLinearParams {
    /// Points.
    pub n: u32,
    /// Input vector channels.
    pub cin: u32,
    /// Output vector channels.
    pub cout: u32,
    /// 1 to add `addend` to the output.
    pub add: u32,
}

impl VnLinearParams {
    /// FLOPs of one call.
    pub fn flops(&self) -> f64 {
        super::gemm_flops(self.cout as usize, 3 * self.n as usize, self.cin as usize)
    }
}

/// Record `y = W x (+ addend)`. Pass any buffer as `addend` when `p.add == 0`.
pub fn record(s: &Stream, p: &VnLinearParams, x: &GpuTensor, w: &GpuTensor, addend: &GpuTensor, y: &GpuTensor) -> Result<(), GpuError> {
    let g = super::gemm_groups(p.cout as usize, p.n as usize);
    s.dispatch(Shader::VnLinear, "main", p, &[x, w, addend, y], g)
}
