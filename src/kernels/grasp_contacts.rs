//! Finger contacts of each candidate grasp from the occupancy along its
//! closing line (`shaders/grasp_contacts.wgsl`), for the physics pair score.
use super::{f, groups_1d, Bindings, Kernel, Work};
use super::Shader;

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

impl Kernel for GraspContactsParams {
    type Params = Self;
    fn params(&self) -> Self {
        *self
    }
    const SHADER: Shader = Shader::GraspContacts;
    const BINDINGS: Bindings = Bindings { read: &["cand", "occ", "stats"], write: &["contacts"] };
    fn groups(&self) -> [u32; 3] {
        groups_1d(self.k as usize, 64)
    }
    fn work(&self) -> Work {
        Work::new(f(self.k) * (4.0 * f(self.samples) + 40.0), f(self.k) * (32.0 + f(self.samples)))
    }
    fn twin(&self, r: &[&[f32]], w: &mut [&mut [f32]]) {
        let (&[cand, occ, stats], [contacts]) = (r, w) else { return };
        forward(self, cand, occ, stats, contacts);
    }
}

// ---- CPU twin ----

use crate::kernels::layout::{contact, grasp};
use crate::kernels::layout::stats as slot;

/// Where each finger, closing from `centre ∓ half·b`, first meets occupancy
/// (logit > `thr`) along the sampled line, at the threshold crossing between
/// samples; normals ∓b. No occupied sample: the predicted width's contacts
/// `centre ∓ min(|o|, half)·b` with `fallback = 1`, `valid = 0` with 0
/// (`fallback = 2`: always the width's). A slot past the candidates: `valid = 0`.
pub fn forward(p: &GraspContactsParams, cand: &[f32], occ: &[f32], stats: &[f32], contacts: &mut [f32]) {
    let (k, s) = (p.k as usize, p.samples as usize);
    let nc = stats[slot::CANDIDATES] as usize;
    let step = 1.0 / (s.max(2) - 1) as f32;
    for i in 0..k {
        let out = &mut contacts[contact::LEN * i..contact::LEN * (i + 1)];
        out.fill(0.0);
        if i >= nc {
            continue;
        }
        let r = &cand[grasp::LEN * i..grasp::LEN * (i + 1)];
        let o = &occ[s * i..s * i + s];
        let b = [r[0], r[3], r[6]];
        let t = grasp::T;
        let c = [r[t] + p.depth * r[1], r[t + 1] + p.depth * r[4], r[t + 2] + p.depth * r[7]];
        let hw = (r[grasp::OFFSET].abs()).min(p.half);
        let s0 = if p.fallback == 2 { None } else { (0..s).find(|&j| o[j] > p.thr) };
        let (x0, x1) = match s0 {
            None if p.fallback == 0 => continue,
            None => (-hw, hw),
            Some(s0) => {
                let s1 = (0..s).rev().find(|&j| o[j] > p.thr).unwrap();
                // threshold crossing between the last free sample and the first occupied one
                let cross = |free: usize, hit: usize| -> f32 {
                    let (lf, lh) = (o[free] - p.thr, o[hit] - p.thr);
                    let u = lf / (lf - lh);
                    p.x((free as f32 + u * (hit as f32 - free as f32)) * step)
                };
                (if s0 == 0 { p.x(0.0) } else { cross(s0 - 1, s0) }, if s1 == s - 1 { p.x(1.0) } else { cross(s1 + 1, s1) })
            }
        };
        for a in 0..3 {
            out[contact::P0 + a] = c[a] + x0 * b[a];
            out[contact::N0 + a] = -b[a];
            out[contact::P1 + a] = c[a] + x1 * b[a];
            out[contact::N1 + a] = b[a];
        }
        out[contact::VALID] = 1.0;
    }
}
