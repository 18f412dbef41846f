//! Stage 3: the local encoder and decoder's occupancy BCE in crops around
//! true and perturbed grasps.

use burn::tensor::{Device, Tensor};
use glam::Vec3;
use partialbigrasp::model::config::Config;

use super::config::TrainConfig;
use super::loss::bce_logits;
use crate::data::View;
use crate::inputs::make_crop;
use crate::model::{local_encode, Model};
use crate::rng::Rng;

/// Stage 3 loss (local occupancy BCE) on a batch with its frozen global `planes`.
pub fn stage3_loss(
    model: &Model,
    planes: Tensor<4>,
    cfg: &Config,
    tc: &TrainConfig,
    views: &[&View],
    rng: &mut Rng,
    dev: &Device,
) -> Option<Tensor<1>> {
    let centers: Vec<Vec3> = views.iter().map(|v| v.center).collect();
    let mut crops = Vec::new();
    let (mut q, mut qb, mut y) = (Vec::new(), Vec::new(), Vec::new());
    for (bi, v) in views.iter().enumerate() {
        for ci in rng.choose(v.crops.len(), tc.n_crops) {
            let c = &v.crops[ci];
            let k = crops.len();
            crops.push(make_crop(cfg, v, &c.pose, bi, rng));
            for qi in rng.choose(c.query.len(), tc.n_local_q) {
                q.push(c.query[qi]);
                qb.push(k);
                y.push(c.labels[qi] as u8 as f32);
            }
        }
    }
    if crops.is_empty() {
        return None;
    }
    let lp = local_encode(&model.local, cfg, &crops, &planes, &centers, cfg.local.residual, dev);
    Some(bce_logits(model.local.decode(&lp, &q, &qb), &y))
}
