//! Sample gripper points in their grasp's mean-crop frame (`shaders/frame_points.wgsl`),
//! for the per-iteration local field of the refinement.
use super::{f, groups_1d, Bindings, Kernel, Work};
use super::Shader;

/// `poses [grasps·samples][12]`, `crops [grasps][16]`, `pts [nq][3]` → `out [grasps·samples][nq][3]`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct FramePointsParams {
    /// Grasps (one crop each).
    pub grasps: u32,
    /// Samples per grasp.
    pub samples: u32,
    /// Gripper points.
    pub nq: u32,
    /// Padding.
    pub _pad: u32,
}

impl FramePointsParams {
    /// Elements of `out`.
    pub fn out_len(&self) -> usize {
        (self.grasps * self.samples * self.nq * 3) as usize
    }
}

impl Kernel for FramePointsParams {
    type Params = Self;
    fn params(&self) -> Self {
        *self
    }
    const SHADER: Shader = Shader::FramePoints;
    const BINDINGS: Bindings = Bindings { read: &["poses", "crops", "pts"], write: &["out"] };
    fn groups(&self) -> [u32; 3] {
        groups_1d((self.grasps * self.samples * self.nq) as usize, 256)
    }
    fn work(&self) -> Work {
        let points = f(self.grasps * self.samples * self.nq);
        Work::new(40.0 * points, 12.0 * f(self.grasps * self.samples) + 16.0 * f(self.grasps) + 3.0 * f(self.nq) + 3.0 * points)
    }
    fn twin(&self, r: &[&[f32]], w: &mut [&mut [f32]]) {
        let (&[poses, crops, pts], [out]) = (r, w) else { return };
        forward(self, poses, crops, pts, out);
    }
}

// ---- CPU twin ----

use crate::kernels::layout::{crop, pose};

/// `out[e][j] = R_uᵀ (R_e q_j + t_e − c_u) / size_u` for sample `e = u·S + s`.
pub fn forward(p: &FramePointsParams, poses: &[f32], crops: &[f32], pts: &[f32], out: &mut [f32]) {
    let (s_n, nq) = (p.samples as usize, p.nq as usize);
    for e in 0..p.grasps as usize * s_n {
        let u = e / s_n;
        let b = &poses[pose::LEN * e..pose::LEN * (e + 1)];
        let c = &crops[crop::LEN * u..crop::LEN * (u + 1)];
        for j in 0..nq {
            let q = &pts[3 * j..3 * j + 3];
            let w: [f32; 3] = std::array::from_fn(|r| b[3 * r] * q[0] + b[3 * r + 1] * q[1] + b[3 * r + 2] * q[2] + b[pose::T + r]);
            let d = [w[0] - c[crop::CENTRE], w[1] - c[crop::CENTRE + 1], w[2] - c[crop::CENTRE + 2]];
            let o = &mut out[3 * (e * nq + j)..3 * (e * nq + j) + 3];
            for (k, v) in o.iter_mut().enumerate() {
                *v = (c[k] * d[0] + c[3 + k] * d[1] + c[6 + k] * d[2]) / c[crop::SIZE];
            }
        }
    }
}
