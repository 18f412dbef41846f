//! VN leaky ReLU (`shaders/vn_leaky_relu.wgsl`), applied given `d = W_d x`.
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};
use crate::shaders::Shader;

/// `count` = number of vector channels (points × channels); tensors `[count][3]`.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct VnLeakyReluParams {
    /// Vector channels in total.
    pub count: u32,
    /// Padding.
    pub _p: [u32; 3],
}

/// Record `y = 0.2 x + 0.8 q(x, d)`.
pub fn record(s: &Stream, p: &VnLeakyReluParams, x: &GpuTensor, d: &GpuTensor, y: &GpuTensor) -> Result<(), GpuError> {
    s.dispatch(Shader::VnLeakyRelu, "main", p, &[x, d, y], super::groups_1d(p.count as usize, 256))
}
