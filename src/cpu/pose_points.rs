//! CPU reference of `shaders/pose_points.wgsl`.
pub use crate::contract::pose_points::{PosePointsParams, MODE_POSE, MODE_TRANSLATE};
use crate::contract::layout::pose;

/// `out[i][j] = (R_i q_j + t_i − centre) / scene_size`.
pub fn forward(p: &PosePointsParams, poses: &[f32], pts: &[f32], scene: &[f32], out: &mut [f32]) {
    let nq = p.nq as usize;
    for i in 0..p.m as usize {
        for j in 0..nq {
            let q = [pts[3 * j], pts[3 * j + 1], pts[3 * j + 2]];
            let w: [f32; 3] = if p.mode == MODE_POSE {
                let st = p.stride as usize;
                let b = &poses[st * i..st * i + pose::LEN];
                std::array::from_fn(|r| b[3 * r] * q[0] + b[3 * r + 1] * q[1] + b[3 * r + 2] * q[2] + b[pose::T + r])
            } else {
                std::array::from_fn(|r| q[r] + poses[3 * i + r])
            };
            for r in 0..3 {
                out[3 * (i * nq + j) + r] = (w[r] - scene[r]) / scene[3];
            }
        }
    }
}
