//! MPPI sampling of SE(3) perturbations (`shaders/mppi_sample.wgsl`; see the shader for buffer layouts).
use super::{f, groups_1d, Bindings, Kernel, Work};
use super::Shader;

/// Params of `shaders/mppi_sample.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct MppiSampleParams {
    /// Grasp slots U.
    pub grasps: u32,
    /// Samples per grasp S.
    pub samples: u32,
    /// Iteration (RNG counter).
    pub iter: u32,
    /// RNG seed.
    pub seed: u32,
    /// 0 sample, 1 xi = mu, 2 xi = 0.
    pub mode: u32,
    /// Crop centre along the approach (m).
    pub d_crop: f32,
    /// Crop side (m).
    pub crop_size: f32,
    /// Back the pose off this far along its approach after `exp` (m): pose
    /// `G exp(ξ) T(−standoff · y)`; 0 except in the final evaluation.
    pub standoff: f32,
}

impl Kernel for MppiSampleParams {
    type Params = Self;
    fn params(&self) -> Self {
        *self
    }
    const SHADER: Shader = Shader::MppiSample;
    const BINDINGS: Bindings = Bindings { read: &["base", "mu", "sigma", "stats"], write: &["xi", "pose", "crop"] };
    fn groups(&self) -> [u32; 3] {
        groups_1d((self.grasps * self.samples) as usize, 64)
    }
    fn work(&self) -> Work {
        let c = f(self.grasps * self.samples);
        Work::new(400.0 * c, 100.0 * c)
    }
    fn twin(&self, r: &[&[f32]], w: &mut [&mut [f32]]) {
        let (&[base, mu, sigma, stats], [xi, pose, crop]) = (r, w) else { return };
        forward(self, base, mu, sigma, stats, xi, pose, crop);
    }
}

// ---- CPU twin ----

use crate::kernels::layout::{self, sample_mode};
use crate::kernels::layout::{crop, grasp, pose};
use crate::kernels::rng::rng_normal;
use glam::{Mat3, Vec3};

/// SE(3) exponential of ξ = [ρ; φ], as `se3_exp` in WGSL (same Taylor switch).
pub fn se3_exp(rho: Vec3, phi: Vec3) -> (Mat3, Vec3) {
    let th2 = phi.dot(phi);
    let th = th2.sqrt();
    let k = Mat3::from_cols(Vec3::new(0.0, phi.z, -phi.y), Vec3::new(-phi.z, 0.0, phi.x), Vec3::new(phi.y, -phi.x, 0.0));
    let k2 = k * k;
    let (a, b, c) = if th > 1e-3 {
        (th.sin() / th, (1.0 - th.cos()) / th2, (th - th.sin()) / (th2 * th))
    } else {
        (1.0 - th2 / 6.0, 0.5 - th2 / 24.0, 1.0 / 6.0 - th2 / 120.0)
    };
    let r = Mat3::IDENTITY + k * a + k2 * b;
    let v = Mat3::IDENTITY + k * b + k2 * c;
    (r, v * rho)
}

/// Row-major 3×3 + t record → (R, t).
pub fn pose_of(b: &[f32]) -> (Mat3, Vec3) {
    (Mat3::from_cols_array(&[b[0], b[3], b[6], b[1], b[4], b[7], b[2], b[5], b[8]]), Vec3::from_slice(&b[pose::T..pose::T + 3]))
}

/// Samples, poses and crop records; see the shader.
pub fn forward(
    p: &MppiSampleParams,
    base: &[f32],
    mu: &[f32],
    sigma: &[f32],
    stats: &[f32],
    xi_out: &mut [f32],
    pose_out: &mut [f32],
    crop_out: &mut [f32],
) {
    let s_n = p.samples as usize;
    for e in 0..(p.grasps as usize * s_n) {
        let (u, s) = (e / s_n, e % s_n);
        let mut xi = [0f32; 6];
        let zero_last = p.mode == sample_mode::SAMPLE_THEN_ZERO && s + 1 == s_n;
        let key = match (p.mode, zero_last) {
            (sample_mode::SAMPLE_THEN_ZERO, true) => u,
            (sample_mode::SAMPLE_THEN_ZERO, false) => u * (s_n - 1) + s,
            _ => e,
        };
        if (p.mode == sample_mode::SAMPLE || p.mode == sample_mode::SAMPLE_THEN_ZERO) && !zero_last {
            let sg = &sigma[36 * u..36 * u + 36];
            let mut l = [0f32; 36];
            for i in 0..6 {
                for j in 0..=i {
                    let mut acc = sg[6 * i + j];
                    for k in 0..j {
                        acc -= l[6 * i + k] * l[6 * j + k];
                    }
                    if i == j {
                        l[6 * i + i] = acc.max(1e-12).sqrt();
                    } else {
                        l[6 * i + j] = acc / l[6 * j + j];
                    }
                }
            }
            let z: [f32; 6] = std::array::from_fn(|d| rng_normal(p.seed, u as u32, p.iter, (6 * s + d) as u32));
            for i in 0..6 {
                let mut acc = mu[6 * u + i];
                for k in 0..=i {
                    acc += l[6 * i + k] * z[k];
                }
                xi[i] = acc;
            }
        } else if p.mode == sample_mode::MEAN {
            xi.copy_from_slice(&mu[6 * u..6 * u + 6]);
        }
        let (mut rg, mut tg) = pose_of(&base[grasp::LEN * u..grasp::LEN * u + pose::LEN]);
        if u as f32 >= stats[layout::stats::UNIQUE] {
            rg = Mat3::IDENTITY;
            tg = Vec3::splat(1.0e4);
        }
        let (rx, tx) = se3_exp(Vec3::new(xi[0], xi[1], xi[2]), Vec3::new(xi[3], xi[4], xi[5]));
        let r = rg * rx;
        let t = rg * tx + tg - r.y_axis * p.standoff;
        xi_out[6 * e..6 * e + 6].copy_from_slice(&xi);
        let rm = r.transpose().to_cols_array(); // row-major
        pose_out[pose::LEN * e..pose::LEN * e + pose::T].copy_from_slice(&rm);
        pose_out[pose::LEN * e + pose::T..pose::LEN * (e + 1)].copy_from_slice(&t.to_array());
        let c = &mut crop_out[crop::LEN * e..crop::LEN * (e + 1)];
        c[crop::R..crop::CENTRE].copy_from_slice(&rm);
        let cc = t + r.y_axis * p.d_crop;
        c[crop::CENTRE..crop::CENTRE + 3].copy_from_slice(&cc.to_array());
        c[crop::SIZE] = p.crop_size;
        c[crop::SCENE..crop::KEY].fill(0.0);
        c[crop::KEY] = key as f32;
    }
}
