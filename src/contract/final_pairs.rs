//! Validation and output pair records (`shaders/final_pairs.wgsl`; see the shader for buffer layouts).
//!
//! The contract of `shaders/final_pairs.wgsl`, shared by its launch ([`crate::kernels::final_pairs`])
//! and its CPU twin ([`crate::cpu::final_pairs`]).
use super::{f, groups_1d, Bindings, Contract, Work};
use crate::shaders::Shader;

/// Params of `shaders/final_pairs.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct FinalPairsParams {
    /// Selected pairs.
    pub k: u32,
    /// 1 to apply the occupancy validation at the final poses; 2 to apply it
    /// at the final and at the unrefined poses (`evals`' before half, and
    /// `hits` `[2][U][2]`: final, then unrefined); 0 keeps every pair.
    pub validate: u32,
    /// Max outer occupancy.
    pub max_outer: f32,
    /// Min inner occupancy.
    pub min_inner: f32,
    /// Gripper max opening (m).
    pub max_width: f32,
    /// Grasp slots U.
    pub grasps: u32,
    /// Keep a grasp only if at most this many observed points lie inside its
    /// body (`hits`, from `shaders/cloud_hits.wgsl`); negative: no cloud check.
    pub max_hits: f32,
    /// Padding.
    pub _p0: u32,
}

impl Contract for FinalPairsParams {
    const SHADER: Shader = Shader::FinalPairs;
    const BINDINGS: Bindings = Bindings { read: &["slots", "scores", "poses", "cand", "uniq", "evals", "hits"], write: &["out", "fscore"] };
    fn groups(&self) -> [u32; 3] {
        groups_1d(self.k as usize, 64)
    }
    fn work(&self) -> Work {
        Work::new(f(self.k) * 22.0, f(self.k) * 88.0)
    }
}
