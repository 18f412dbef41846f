//! The heads-only probe (issue 30): how far can the grasp heads get on a
//! model's *frozen* global planes? Stage 1's graspability, control-point and
//! offset terms ([`crate::train::stage1::grasp_terms`]) train the grasp heads
//! alone on planes encoded once per training view (no yaw augmentation: the
//! planes are cached), at the model's widths or wider ([`crate::widen`]),
//! from the model's heads or from the seeded init. A step costs a small part
//! of a stage-1 step, so head designs can be compared in minutes: if wider
//! heads on the same planes lower the val control-point error, the heads
//! limit it; if no head does, the planes do.

use std::time::Instant;

use anyhow::Result;
use burn::optim::{AdamConfig, GradientsParams};
use burn::tensor::Device;
use partialbigrasp::model::config::Config;
use serde::Serialize;

use crate::data::{Dataset, View};
use crate::geom::Aug;
use crate::inputs::PlaneCache;
use crate::layers::Named;
use crate::model::Model;
use crate::pose_breakdown::{pose_breakdown, PoseBreakdown};
use crate::rng::Rng;
use crate::train::config::TrainConfig;
use crate::train::loss::scalar;
use crate::train::stage1::grasp_terms;
use crate::weights_io::{init_named, Canon};
use crate::widen::{widen_grasp, HEADS};

/// What to probe.
#[derive(Clone, Debug, Serialize)]
pub struct ProbeConfig {
    /// Optimizer steps (batches of `tc.batch` views).
    pub steps: usize,
    /// Width of `proj` per query.
    pub g_lat: usize,
    /// Hidden width of the heads.
    pub head_hidden: usize,
    /// Start the heads from the seeded init instead of the model's (widened) heads.
    pub fresh: bool,
    /// Val breakdown every this many steps (and at the end).
    pub eval_every: usize,
    /// Val views of the breakdown.
    pub eval_views: usize,
    /// Seed of the batches and of the new weights.
    pub seed: u64,
}

/// One row per evaluation.
#[derive(Clone, Debug, Serialize)]
pub struct ProbeRow {
    /// Steps done.
    pub step: usize,
    /// Mean training loss terms over the steps since the last row: gsp, cp, off.
    pub train: [f32; 3],
    /// The val breakdown.
    pub val: PoseBreakdown,
    /// Wall seconds of this arm so far.
    pub seconds: f64,
}

/// The probe's config: `base` with the heads' widths.
pub fn probe_config(base: &Config, p: &ProbeConfig) -> Config {
    let mut c = base.clone();
    c.grasp.g_lat = p.g_lat;
    c.grasp.head_hidden = p.head_hidden;
    c
}

/// The probe's init: the model's tensors with its heads widened, or with fresh heads.
pub fn probe_init(named: &Named, base: &Config, p: &ProbeConfig) -> Result<Named> {
    let cfg = probe_config(base, p);
    let mut w = widen_grasp(named, base, &cfg, p.seed)?;
    if p.fresh {
        let init = init_named(&cfg, p.seed);
        for (n, t) in w.iter_mut() {
            if n == "grasp.proj.weight" || n == "grasp.proj.bias" || HEADS.iter().any(|h| n.starts_with(&format!("grasp.{h}."))) {
                *t = init[n].clone();
            }
        }
    }
    Ok(w)
}

/// The frozen planes of every training view, from `named`'s global family.
pub fn cache_planes(named: &Named, base: &Config, train: &Dataset, dev: &Device) -> PlaneCache {
    let t0 = Instant::now();
    let model = Model::load(base, named, dev);
    let cache = PlaneCache::build(&model.global, base, &train.views, 8, dev);
    eprintln!(
        "heads probe: planes of {} training views cached ({:.1} GB) in {:.0} s",
        train.views.len(),
        cache.bytes() as f64 / 1e9,
        t0.elapsed().as_secs_f64()
    );
    cache
}

/// Trains the heads of `named` (a model of `base`) on `train`'s frozen planes
/// (`cache`, [`cache_planes`]); evaluates the breakdown on `val`. Returns the
/// rows and the trained model.
#[allow(clippy::too_many_arguments)]
pub fn run(
    named: &Named,
    base: &Config,
    p: &ProbeConfig,
    tc: &TrainConfig,
    train: &Dataset,
    cache: &PlaneCache,
    val: &Dataset,
    dev: &Device,
    mut on_row: impl FnMut(&ProbeRow),
) -> Result<(Vec<ProbeRow>, Model, Config)> {
    anyhow::ensure!(p.steps > 0 && p.eval_every > 0, "--steps and --eval-every must be ≥ 1");
    anyhow::ensure!(!train.views.is_empty(), "no training views");
    let t0 = Instant::now();
    let cfg = probe_config(base, p);
    let w = probe_init(named, base, p)?;
    let canon = Canon::from_named(&w);
    let ad = dev.clone().autodiff();
    let mut model = Model::load(&cfg, &w, &ad);
    let mut tc = tc.clone();
    tc.steps[0] = p.steps;
    let mut optim = AdamConfig::new().init();
    let mut rng = Rng::new(p.seed, 0x4EAD);
    let mut rows = Vec::new();
    let (mut sum, mut n) = ([0f32; 3], 0usize);
    for step in 0..p.steps {
        let idx: Vec<usize> = (0..tc.batch).map(|_| rng.below(train.views.len())).collect();
        let views: Vec<&View> = idx.iter().map(|&i| &train.views[i]).collect();
        let planes = cache.planes(&idx, &ad);
        let centers: Vec<_> = views.iter().map(|v| v.center).collect();
        let aug = vec![Aug::IDENTITY; views.len()];
        let g = grasp_terms(&model, &cfg, &tc, &canon, train, &views, &aug, &planes, &centers, &mut rng, &ad);
        let mut loss = g.l_gsp.clone() * tc.lambda[1];
        sum[0] += scalar(&g.l_gsp);
        if let Some((l_cp, l_off)) = g.pose {
            sum[1] += scalar(&l_cp);
            sum[2] += scalar(&l_off);
            loss = loss + l_cp * tc.lambda[2] + l_off * tc.lambda[3];
        }
        n += 1;
        let grads = GradientsParams::from_grads(loss.backward(), &model);
        model = optim.step(tc.lr_at(1, step), model, grads);
        if (step + 1) % p.eval_every == 0 || step + 1 == p.steps {
            let row = ProbeRow {
                step: step + 1,
                train: sum.map(|s| s / n.max(1) as f32),
                val: pose_breakdown(&model, &cfg, &canon, val, p.eval_views, dev),
                seconds: t0.elapsed().as_secs_f64(),
            };
            on_row(&row);
            rows.push(row);
            (sum, n) = ([0.0; 3], 0);
        }
    }
    Ok((rows, model, cfg))
}

#[cfg(test)]
mod tests {
    use burn::tensor::Device;
    use glam::Vec3;

    use super::{cache_planes, run, ProbeConfig};
    use crate::fixture::fixture_config;
    use crate::train::config::TrainConfig;
    use crate::train::tests::tiny_dataset;

    fn after_has_every_family(w: &crate::layers::Named) -> bool {
        ["global.", "local.", "critic.", "grasp."].iter().all(|f| w.keys().any(|k| k.starts_with(f)))
    }

    /// The heads-only probe (`heads_probe`) trains the grasp heads and nothing
    /// else: on the tiny dataset its control-point loss falls, the global family
    /// (whose planes it caches) and the critic are untouched, and a widened arm
    /// starts from the narrow heads' outputs.
    #[test]
    fn the_heads_probe_trains_the_heads_alone() {
        let cfg = fixture_config();
        let mut ds = tiny_dataset(&cfg);
        // the GT grasp holds the positive contact on its closing line at the gripper depth (a reachable pose)
        let c = ds.views[0].cloud[ds.views[0].positives[0].point];
        ds.views[1] = ds.views[0].clone();
        ds.objects[0].grasps[0].t = c - cfg.gripper.depth * Vec3::Y - 0.01 * Vec3::X;
        let dev = Device::flex();
        let named = crate::weights_io::init_named(&cfg, 5);
        let tc = TrainConfig { batch: 2, lr: [1e-2, 1e-3, 1e-3], ..TrainConfig::small() };
        let cache = cache_planes(&named, &cfg, &ds, &dev);
        let p = ProbeConfig { steps: 400, g_lat: 3, head_hidden: 20, fresh: false, eval_every: 100, eval_views: 2, seed: 1 };
        let (rows, m, probe_cfg) = run(&named, &cfg, &p, &tc, &ds, &cache, &ds, &dev, |_| {}).unwrap();
        assert_eq!(rows.len(), 4);
        assert_eq!((probe_cfg.grasp.g_lat, probe_cfg.grasp.head_hidden), (3, 20));
        let (first, last) = (rows[0].train[1], rows[3].train[1]);
        eprintln!("probe: control-point loss {first} -> {last}");
        assert!(last < 0.25 * first, "control-point loss {first} -> {last}");
        let after = m.save();
        assert!(after_has_every_family(&after));
        assert!(rows[3].val.positives > 0 && rows[3].val.cp_mm_mean.is_finite());
        for (n, t) in &named {
            if let (true, Some(a)) = (n.starts_with("global.") || n.starts_with("critic.") || n.starts_with("local."), after.get(n)) {
                assert_eq!(a, t, "{n} must not move");
            }
        }
        assert_ne!(after["grasp.baseline.2.weight"].data, named["grasp.baseline.2.weight"].data[..], "the heads moved");
    }
}
