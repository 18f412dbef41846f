//! VN leaky ReLU (`shaders/vn_leaky_relu.wgsl`), applied given `d = W_d x`.
//!
//! The contract of `shaders/vn_leaky_relu.wgsl`, shared by its launch ([`crate::kernels::vn_leaky_relu`])
//! and its CPU twin ([`crate::cpu::vn_leaky_relu`]).
use super::{f, groups_1d, Bindings, Contract, Work};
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

impl Contract for VnLeakyReluParams {
    const SHADER: Shader = Shader::VnLeakyRelu;
    const BINDINGS: Bindings = Bindings { read: &["x", "d"], write: &["y"] };
    fn groups(&self) -> [u32; 3] {
        groups_1d(self.count as usize, 256)
    }
    fn work(&self) -> Work {
        Work::new(14.0 * f(self.count), 9.0 * f(self.count))
    }
}
