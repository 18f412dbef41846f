//! The network's inputs built from views, shared by the trainer and the
//! metrics: the normalized clouds of a batch and their splat, the frozen
//! global encoder's planes (per batch or cached for a whole split), and the
//! local encoder's crops.

use burn::tensor::{Device, Tensor, TensorData};
use glam::Vec3;
use partialbigrasp::model::config::Config;

use crate::data::View;
use crate::geom::{crop_points, Pose};
use crate::model::{Crop, Family, Splat};
use crate::rng::{resample_indices, Rng};

fn to_vec<const D: usize>(t: Tensor<D>) -> Vec<f32> {
    t.into_data().convert::<f32>().try_to_vec::<f32>().expect("f32")
}

/// Normalized clouds of a batch of views and their splat.
pub fn batch_points(cfg: &Config, views: &[&View]) -> (Vec<[f32; 3]>, Splat, Vec<Vec3>) {
    let n = cfg.inference.n_points;
    let mut pts = Vec::with_capacity(views.len() * n);
    let mut centers = Vec::new();
    for v in views {
        assert_eq!(v.cloud.len(), n);
        pts.extend(v.cloud.iter().map(|p| ((*p - v.center) / cfg.scene_size).to_array()));
        centers.push(v.center);
    }
    let s = Splat::new(&pts, views.len(), n, cfg.plane_res, &vec![true; views.len()]);
    (pts, s, centers)
}

/// Post-U-Net planes of the frozen global encoder (a `valid()` copy, no
/// autodiff graph), as a constant leaf on the training device. (A detached
/// autodiff forward would keep its never-backwarded graph alive.)
pub fn frozen_planes(frozen: &Family, cfg: &Config, views: &[&View], dev: &Device) -> Tensor<4> {
    let (pts, s, _) = batch_points(cfg, views);
    let p = frozen.encode(&pts, &s, &dev.clone().without_autodiff());
    Tensor::from_data(p.into_data(), dev)
}

/// The frozen global planes of every view of a split, computed once
/// (`TrainConfig::cache_planes`): view `i`'s block is `[3, c, r, r]`.
pub struct PlaneCache {
    dims: [usize; 3],
    data: Vec<f32>,
}

impl PlaneCache {
    /// Encodes every view, `chunk` views per forward, on `dev` (without autodiff).
    pub fn build(frozen: &Family, cfg: &Config, views: &[View], chunk: usize, dev: &Device) -> Self {
        let dev = dev.clone().without_autodiff();
        let mut data = Vec::new();
        let mut dims = [0; 3];
        for c in views.chunks(chunk.max(1)) {
            let refs: Vec<&View> = c.iter().collect();
            let (pts, s, _) = batch_points(cfg, &refs);
            let p = frozen.encode(&pts, &s, &dev);
            let [_, ch, r, _] = p.dims();
            dims = [ch, r, r];
            data.extend(to_vec(p));
        }
        Self { dims, data }
    }
    /// The planes `[3·len, c, r, r]` of views `idx`, on `dev`.
    pub fn planes(&self, idx: &[usize], dev: &Device) -> Tensor<4> {
        let per = 3 * self.dims.iter().product::<usize>();
        let mut v = Vec::with_capacity(per * idx.len());
        for &i in idx {
            v.extend_from_slice(&self.data[i * per..(i + 1) * per]);
        }
        Tensor::from_data(TensorData::new(v, [3 * idx.len(), self.dims[0], self.dims[1], self.dims[2]]), dev)
    }
    /// Bytes held.
    pub fn bytes(&self) -> usize {
        4 * self.data.len()
    }
}

/// Crops of a view for the local encoder: points of the resampled cloud in
/// the crop, resampled to `n_local` (or empty).
pub fn make_crop(cfg: &Config, v: &View, pose: &Pose, batch: usize, rng: &mut Rng) -> Crop {
    let inside = crop_points(&v.cloud, pose, cfg.local.d_crop, cfg.local.crop_size);
    let idx = resample_indices(inside.len(), cfg.local.n_local, rng);
    Crop { pose: *pose, batch, pts: idx.iter().map(|&i| inside[i].to_array()).collect() }
}
