//! Validation and output pair records (`shaders/final_pairs.wgsl`; see the shader for buffer layouts).
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};
use crate::shaders::Shader;

/// Params of `shaders/final_pairs.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct FinalPairsParams {
    /// Selected pairs.
    pub k: u32,
    /// 1 to apply the occupancy validation.
    pub validate: u32,
    /// Max outer occupancy.
    pub max_outer: f32,
    /// Min inner occupancy.
    pub min_inner: f32,
    /// Gripper max opening (m).
    pub max_width: f32,
    /// Grasp slots U.
    pub grasps: u32,
    /// Padding.
    pub _p0: u32,
    /// Padding.
    pub _p1: u32,
}

/// Record one dispatch over `groups` workgroups with `bufs` in shader order.
pub fn record(s: &Stream, p: &FinalPairsParams, bufs: &[&GpuTensor], groups: [u32; 3]) -> Result<(), GpuError> {
    s.dispatch(Shader::FinalPairs, "main", p, bufs, groups)
}
