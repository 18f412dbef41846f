//! Grasp poses from the head outputs, Gram–Schmidt (`shaders/grasp_pose.wgsl`).
use super::{f, groups_1d, Bindings, Kernel, Work};
use super::Shader;

/// `contacts [m][3]`, `heads [m][8]` → `out [m][16]` (R row-major, t, p_g, offset, logit, 0).
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct GraspPoseParams {
    /// Contacts.
    pub m: u32,
    /// Gripper depth d (m).
    pub depth: f32,
    /// Padding.
    pub _p: [u32; 2],
}

impl Kernel for GraspPoseParams {
    type Params = Self;
    fn params(&self) -> Self {
        *self
    }
    const SHADER: Shader = Shader::GraspPose;
    const BINDINGS: Bindings = Bindings { read: &["contacts", "heads"], write: &["out"] };
    fn groups(&self) -> [u32; 3] {
        groups_1d(self.m as usize, 256)
    }
    fn work(&self) -> Work {
        Work::new(60.0 * f(self.m), f(self.m) * (3.0 + 8.0 + 16.0))
    }
    fn twin(&self, r: &[&[f32]], w: &mut [&mut [f32]]) {
        let (&[contacts, heads], [out]) = (r, w) else { return };
        forward(self, contacts, heads, out);
    }
}

impl GraspPoseParams {
    /// Elements of `out` (`[m][grasp::LEN]`).
    pub fn out_len(&self) -> usize {
        grasp::LEN * self.m as usize
    }
}

// ---- CPU twin ----

use crate::kernels::layout::grasp;

fn norm(v: [f32; 3]) -> [f32; 3] {
    let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt().max(1e-8);
    v.map(|x| x / l)
}

/// Gram–Schmidt poses; see the shader for the record layout.
pub fn forward(p: &GraspPoseParams, contacts: &[f32], heads: &[f32], out: &mut [f32]) {
    for i in 0..p.m as usize {
        let h = &heads[8 * i..8 * i + 8];
        let (ah, bh, o) = ([h[1], h[2], h[3]], [h[4], h[5], h[6]], h[7]);
        let b = norm(bh);
        let d = ah[0] * b[0] + ah[1] * b[1] + ah[2] * b[2];
        let a = norm([ah[0] - d * b[0], ah[1] - d * b[1], ah[2] - d * b[2]]);
        let z = [b[1] * a[2] - b[2] * a[1], b[2] * a[0] - b[0] * a[2], b[0] * a[1] - b[1] * a[0]];
        let r = &mut out[grasp::LEN * i..grasp::LEN * (i + 1)];
        for k in 0..3 {
            r[3 * k] = b[k];
            r[3 * k + 1] = a[k];
            r[3 * k + 2] = z[k];
            r[grasp::T + k] = contacts[3 * i + k] - o * b[k] - p.depth * a[k];
        }
        r[grasp::GRASPABILITY] = 1.0 / (1.0 + (-h[0]).exp());
        r[grasp::OFFSET] = o;
        r[grasp::LOGIT] = h[0];
        r[grasp::LEN - 1] = 0.0;
    }
}
