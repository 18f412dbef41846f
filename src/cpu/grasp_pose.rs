//! CPU reference of `shaders/grasp_pose.wgsl`.
pub use crate::contract::grasp_pose::GraspPoseParams;
use crate::contract::layout::grasp;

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
