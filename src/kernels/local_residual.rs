//! Global residual added to the local planes (`shaders/local_residual.wgsl`, SPEC §3.6).
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};
use crate::shaders::Shader;

/// `crops [crops][16]` (R row-major, crop centre, crop size, scene index, pad),
/// `scenes [S][4]` (centre, scene size), `global [S][3][c][Rg][Rg]`,
/// `local [crops][3][c][Rl][Rl]` updated in place.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct LocalResidualParams {
    /// Crops.
    pub crops: u32,
    /// Local plane resolution.
    pub res_l: u32,
    /// Channels.
    pub c: u32,
    /// Global plane resolution.
    pub res_g: u32,
}

/// Record the residual add.
pub fn record(
    s: &Stream,
    p: &LocalResidualParams,
    crops: &GpuTensor,
    scenes: &GpuTensor,
    global: &GpuTensor,
    local: &GpuTensor,
) -> Result<(), GpuError> {
    let n = (p.crops * 3 * p.res_l * p.res_l) as usize;
    s.dispatch(Shader::LocalResidual, "main", p, &[crops, scenes, global, local], super::groups_1d(n, 128))
}
