//! Grasp-aligned crops with resampling (`shaders/crop.wgsl`; see the shader for buffer layouts).
use super::{f, split_groups, Bindings, Kernel, Shader, Work};

/// Params of `shaders/crop.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct CropParams {
    /// Cloud points.
    pub n: u32,
    /// Points per crop.
    pub n_local: u32,
    /// First crop of this chunk.
    pub first: u32,
    /// RNG seed.
    pub seed: u32,
}

/// `crops` crops from record `p.first` on: the kernel (one workgroup per crop).
#[derive(Clone, Copy, Debug)]
pub struct Crop {
    /// The uniform.
    pub p: CropParams,
    /// Crops of this run.
    pub crops: usize,
}

impl Kernel for Crop {
    type Params = CropParams;
    const SHADER: Shader = Shader::Crop;
    /// `scratch` is the device's per-workgroup workspace; the twin does not use it.
    const BINDINGS: Bindings = Bindings { read: &["cloud", "rec"], write: &["scratch", "pts", "counts", "rec_out"] };
    fn params(&self) -> CropParams {
        self.p
    }
    fn groups(&self) -> [u32; 3] {
        split_groups(self.crops as u32)
    }
    fn work(&self) -> Work {
        let c = self.crops as f64;
        Work::new(c * f(self.p.n) * 30.0, c * (6.0 * f(self.p.n) + 3.0 * f(self.p.n_local)))
    }
    fn twin(&self, r: &[&[f32]], w: &mut [&mut [f32]]) {
        let (&[cloud, rec], [_scratch, pts, counts, rec_out]) = (r, w) else { return };
        forward(&self.p, self.crops, cloud, rec, pts, counts, rec_out);
    }
}

// ---- CPU twin ----

use super::mppi_sample::pose_of;
use crate::kernels::layout::crop;
use crate::kernels::rng::{rng_u32, rng_unit};

/// Crops `crops` records from `first`; writes points, counts and the records.
pub fn forward(p: &CropParams, crops: usize, cloud: &[f32], rec: &[f32], pts: &mut [f32], counts: &mut [f32], rec_out: &mut [f32]) {
    let (n, nl) = (p.n as usize, p.n_local as usize);
    for k in 0..crops {
        let g = p.first as usize + k;
        let rb = &rec[crop::LEN * g..crop::LEN * (g + 1)];
        let (r, c) = pose_of(rb);
        let size = rb[crop::SIZE];
        let rt = r.transpose();
        let local = |i: usize| rt * (glam::Vec3::new(cloud[3 * i], cloud[3 * i + 1], cloud[3 * i + 2]) - c);
        let inside: Vec<usize> = (0..n).filter(|&i| local(i).abs().max_element() <= 0.5 * size).collect();
        let total = inside.len();
        let off = rng_unit(rng_u32(p.seed, rb[crop::KEY] as u32, 0x5eed, 0));
        for j in 0..nl {
            let q = if total == 0 {
                glam::Vec3::ZERO
            } else {
                let src =
                    if total > nl { (((j as f32 + off) * total as f32 / nl as f32).floor() as usize).min(total - 1) } else { j % total };
                local(inside[src]) / size
            };
            pts[3 * (k * nl + j)..3 * (k * nl + j) + 3].copy_from_slice(&q.to_array());
        }
        counts[k] = total as f32;
        rec_out[crop::LEN * k..crop::LEN * (k + 1)].copy_from_slice(rb);
    }
}
