//! A step's gradients: one batch, or `threads` data-parallel shards, each
//! on its own thread against a fork of the model, their gradients summed in
//! shard order (deterministic whatever the thread timing).

use burn::module::Module;
use burn::optim::GradientsParams;
use burn::tensor::{Device, Tensor};
use partialbigrasp::model::config::Config;

use super::batch::{batch_loss, Frozen};
use super::config::TrainConfig;
use crate::data::Dataset;
use crate::model::Model;
use crate::weights_io::Canon;

/// `model` with fresh autodiff leaves: the same parameter ids and values,
/// but its own graph, so that a shard's forward and backward on another
/// thread neither merges with nor waits for the other shards' graphs.
fn fork(model: &Model) -> Model {
    struct Fork;
    impl burn::module::ModuleMapper for Fork {
        fn map_float<const D: usize>(&mut self, p: burn::module::Param<Tensor<D>>) -> burn::module::Param<Tensor<D>> {
            let id = p.id;
            let v = p.val();
            let grad = v.is_require_grad();
            let v = v.detach();
            burn::module::Param::initialized(id, if grad { v.require_grad() } else { v })
        }
    }
    model.clone().map(&mut Fork)
}

/// The gradients of step `step` and its CSV columns (loss first; `None`
/// when no shard had anything to learn from). With `tc.threads` = 1 this is
/// `batch_loss` and its backward; with more, each shard runs on its own
/// thread against a [`fork`] of the model, its loss divided by the number of
/// shards, and the gradients are summed in shard order (the mean of the
/// shards' gradients; a shard with nothing to learn adds zero). The columns
/// are the mean over the shards that had a loss.
#[allow(clippy::too_many_arguments)]
pub fn step_grads(
    stage: usize,
    step: usize,
    model: &Model,
    frozen: &Frozen,
    cfg: &Config,
    tc: &TrainConfig,
    canon: &Canon,
    ds: &Dataset,
    dev: &Device,
) -> (Option<GradientsParams>, Vec<f32>) {
    let t = tc.threads.max(1);
    if t == 1 {
        let (loss, cols) =
            crate::profile::phase("forward + loss (all)", || batch_loss(stage, step, 0, model, frozen, cfg, tc, canon, ds, dev));
        let grads = loss.map(|l| {
            let g = crate::profile::phase("backward", || l.backward());
            GradientsParams::from_grads(g, model)
        });
        return (grads, cols);
    }
    let shards: Vec<(Option<GradientsParams>, Vec<f32>)> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..t)
            .map(|k| {
                s.spawn(move || {
                    let m = fork(model);
                    let (loss, cols) = batch_loss(stage, step, k, &m, frozen, cfg, tc, canon, ds, dev);
                    (loss.map(|l| GradientsParams::from_grads((l / t as f32).backward(), &m)), cols)
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap_or_else(|e| std::panic::resume_unwind(e))).collect()
    });
    let mut acc = burn::optim::GradientsAccumulator::<Model>::new();
    let (mut sum, mut n) = (Vec::<f32>::new(), 0usize);
    for (g, cols) in shards {
        let Some(g) = g else { continue };
        acc.accumulate(model, g);
        if sum.is_empty() {
            sum = vec![0.0; cols.len()];
        }
        for (a, c) in sum.iter_mut().zip(&cols) {
            *a += c;
        }
        n += 1;
    }
    if n == 0 {
        return (None, Vec::new());
    }
    (Some(acc.grads()), sum.into_iter().map(|a| a / n as f32).collect())
}
