//! CPU reference of `shaders/crop.wgsl`.
use super::mppi_sample::pose_of;
use crate::contract::layout::crop;
pub use crate::contract::crop::CropParams;
use crate::contract::rng::{rng_u32, rng_unit};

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
