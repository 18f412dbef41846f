//! CPU reference of `shaders/frame_points.wgsl`.
pub use crate::contract::frame_points::FramePointsParams;
use crate::contract::layout::{crop, pose};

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
