//! Finger contacts of each candidate grasp from the occupancy along its
//! closing line (`shaders/grasp_contacts.wgsl`), for the physics pair score.
//!
//! The contract of `shaders/grasp_contacts.wgsl`, shared by its launch ([`crate::kernels::grasp_contacts`])
//! and its CPU twin ([`crate::cpu::grasp_contacts`]).
use super::{f, groups_1d, Bindings, Contract, Work};
use crate::shaders::Shader;

/// `cand [K][16]` grasp records, `occ [K][S]` occupancy logits at the line
/// points, `stats` → `contacts [K][16]` ([`super::pair_physics::CONTACT_RECORD`]).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct GraspContactsParams {
    /// Candidate slots.
    pub k: u32,
    /// Samples along each closing line.
    pub samples: u32,
    /// 1: a line with no occupied sample takes the predicted width's contacts
    /// (`centre ∓ ½w·b`) instead of `valid = 0`; 2: always the width's.
    pub fallback: u32,
    /// Padding.
    pub _pad: u32,
    /// Gripper depth d (m): the grasp centre is `t + d·a`.
    pub depth: f32,
    /// Half the gripper's maximum opening (m): the line spans `centre ± half·b`.
    pub half: f32,
    /// Occupied above this logit.
    pub thr: f32,
    /// Padding.
    pub _pad2: f32,
}

impl GraspContactsParams {
    /// Gripper-frame points of the closing line: `(x_s, d, 0)`, `x_s` from
    /// `−half` to `+half` in `samples` even steps.
    pub fn line(&self) -> Vec<f32> {
        let s = self.samples.max(2) as usize;
        (0..self.samples as usize).flat_map(|i| [self.x(i as f32 / (s - 1) as f32), self.depth, 0.0]).collect()
    }
    /// Line coordinate at fraction `u ∈ [0, 1]`.
    pub fn x(&self, u: f32) -> f32 {
        -self.half + 2.0 * self.half * u
    }
}

impl Contract for GraspContactsParams {
    const SHADER: Shader = Shader::GraspContacts;
    const BINDINGS: Bindings = Bindings { read: &["cand", "occ", "stats"], write: &["contacts"] };
    fn groups(&self) -> [u32; 3] {
        groups_1d(self.k as usize, 64)
    }
    fn work(&self) -> Work {
        Work::new(f(self.k) * (4.0 * f(self.samples) + 40.0), f(self.k) * (32.0 + f(self.samples)))
    }
}
