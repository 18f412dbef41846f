//! One shard's batch of a step: its views drawn from the RNG seeded by
//! (seed, shard, stage, step), augmented in stage 1, with the frozen global
//! planes of stages 2–3 ([`Frozen`]), and the loss of its stage.

use std::time::Instant;

use burn::module::Module;
use burn::tensor::{Device, Tensor};
use partialbigrasp::model::config::Config;

use super::config::TrainConfig;
use super::loss::scalar;
use super::stage1::{augmented, stage1_loss};
use super::stage2::stage2_loss;
use super::stage3::stage3_loss;
use crate::data::{Dataset, View};
use crate::geom::Aug;
use crate::inputs::{frozen_planes, PlaneCache};
use crate::model::{Family, Model};
use crate::rng::Rng;
use crate::weights_io::Canon;

/// Where stages 2–3 get the frozen global planes of a batch.
pub enum Frozen {
    /// Re-encode the batch with this copy of the global family (no autodiff).
    Encode(Family),
    /// Read them from the cache of every view.
    Cache(PlaneCache),
}

impl Frozen {
    /// For `stage`: a cache when `tc.cache_planes` (stages 2–3), else the encoder.
    pub fn new(model: &Model, cfg: &Config, tc: &TrainConfig, stage: usize, ds: &Dataset, dev: &Device) -> Self {
        let frozen = model.global.valid();
        if tc.cache_planes && stage >= 2 {
            let t = Instant::now();
            let c = PlaneCache::build(&frozen, cfg, &ds.views, 8, dev);
            eprintln!(
                "stage {stage}: cached the planes of {} views ({:.0} MB) in {:.1} s",
                ds.views.len(),
                c.bytes() as f64 / 1e6,
                t.elapsed().as_secs_f64()
            );
            Self::Cache(c)
        } else {
            Self::Encode(frozen)
        }
    }
    fn planes(&self, cfg: &Config, idx: &[usize], views: &[&View], dev: &Device) -> Tensor<4> {
        match self {
            Self::Encode(f) => frozen_planes(f, cfg, views, dev),
            Self::Cache(c) => c.planes(idx, dev),
        }
    }
}

/// The loss of step `step` of `stage` and its CSV columns (without step and
/// seconds); `None` when the batch has nothing to learn from. The batch is
/// drawn from an RNG seeded by (seed, stage, step).
#[allow(clippy::too_many_arguments)]
pub fn batch_loss(
    stage: usize,
    step: usize,
    shard: usize,
    model: &Model,
    frozen: &Frozen,
    cfg: &Config,
    tc: &TrainConfig,
    canon: &Canon,
    ds: &Dataset,
    dev: &Device,
) -> (Option<Tensor<1>>, Vec<f32>) {
    // shard 0's stream is the one every step used before shards existed
    let mut rng = Rng::new(tc.seed, (shard as u64) << 56 | (stage as u64) << 32 | step as u64);
    let vi: Vec<usize> = (0..tc.batch / tc.threads.max(1)).map(|_| rng.below(ds.views.len())).collect();
    let views: Vec<&View> = vi.iter().map(|&i| &ds.views[i]).collect();
    match stage {
        1 => {
            let moved = tc.yaw_aug || tc.mirror_aug;
            let (owned, aug): (Vec<View>, Vec<Aug>) = if moved {
                views
                    .iter()
                    .map(|v| {
                        // draws in this order, and none that a switched-off option would make
                        let yaw = if tc.yaw_aug { rng.range(0.0, std::f32::consts::TAU) } else { 0.0 };
                        let mirror = tc.mirror_aug && rng.below(2) == 1;
                        let a = Aug::yaw_mirror_about(v.center, yaw, mirror);
                        (augmented(v, &a), a)
                    })
                    .unzip()
            } else {
                (Vec::new(), vec![Aug::IDENTITY; views.len()])
            };
            let views: Vec<&View> = if moved { owned.iter().collect() } else { views };
            let l = stage1_loss(model, cfg, tc, canon, ds, &views, &aug, &mut rng, dev);
            let p = l.parts;
            let v = scalar(&l.total);
            (Some(l.total), vec![v, p[0], p[1], p[2], p[3]])
        }
        2 => {
            let planes = frozen.planes(cfg, &vi, &views, dev);
            match stage2_loss(model, planes, cfg, tc, canon, ds, &views, &mut rng) {
                Some((l, acc)) => {
                    let v = scalar(&l);
                    (Some(l), vec![v, acc])
                }
                None => (None, Vec::new()),
            }
        }
        _ => {
            let planes = frozen.planes(cfg, &vi, &views, dev);
            match stage3_loss(model, planes, cfg, tc, &views, &mut rng, dev) {
                Some(l) => {
                    let v = scalar(&l);
                    (Some(l), vec![v])
                }
                None => (None, Vec::new()),
            }
        }
    }
}
