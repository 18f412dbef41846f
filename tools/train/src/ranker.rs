//! The learned pair ranker's stage (`partialbigrasp-train ranker`; the
//! engine's `pairing = learned`).
//!
//! It reads pair dumps (`partialbigrasp-eval ceiling --dump`: every pair of a
//! trained engine's own candidates, labelled on the true object), computes
//! each ordered pair's inputs with the engine's own
//! [`partialbigrasp::kernels::pair_rank::features`], trains the
//! `25 → H → H → 1` ReLU MLP with weighted BCE on both orders of every pair
//! (Adam), scores the val pairs after each epoch with the engine's own
//! [`partialbigrasp::kernels::pair_rank::logit`] on the exported weights,
//! keeps the epoch with the best val metric, and writes `ranker.safetensors`
//! (one tensor, `ranker.weights`, laid out as
//! [`PairRankParams::weights_len`]) and `ranker.json` (the report).
//!
//! - [`RankerConfig`]: the recipe (hidden width, epochs, learning rate, …).
//! - [`Pairs::load`]: dumps → features, labels, views.
//! - [`train`]: the epochs, the kept weights and the report.
//! - [`write`]: the two files, the weights read back through the engine's loader.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Context, Result};
use burn::optim::decay::WeightDecayConfig;
use burn::optim::{AdamConfig, GradientsParams};
use burn::tensor::{Device, Tensor, TensorData};
use partialbigrasp::kernels::pair_rank::{features, logit, PairRankParams, RankGrasp, FEATURES, MAX_HIDDEN};
use partialbigrasp::model::weights::{HostTensor, Weights, RANKER};
use partialbigrasp_data::pair_dump::{self, DumpGrasp, DumpPair};
use partialbigrasp_data::ranking::{average_precision, precision_at, ranked};
use serde::Serialize;

use crate::layers::{Mlp3, Named};
use crate::rng::Rng;
use crate::train::loss::bce_logits_weighted;

/// Pairs in the ranking the val metrics read (the paper's top 100).
pub const TOP: usize = 100;

/// The label the ranker learns.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Target {
    /// Force-closed on the true object.
    Fc,
    /// Force-closed with neither gripper colliding.
    FcFree,
}

/// How each training sample weighs in the loss.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Weighting {
    /// Each view's positives weigh 1 in total, and so do its (kept) negatives:
    /// the ranker learns to order pairs within a scene.
    View,
    /// The classes balanced over all pairs of the epoch.
    Class,
}

/// The val metric that keeps an epoch and stops training.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Select {
    /// FC share of each view's top 100, averaged over the views.
    P100,
    /// Per-view average precision for FC, averaged over the views with an FC pair.
    Ap,
    /// Share of FC ∧ collision-free pairs in each view's top 100.
    P100Free,
}

/// Which dumped pairs a split keeps.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Subset {
    /// Every pair.
    All,
    /// Only pairs whose grasps hold no observed point in their bodies: the
    /// pairs the shipped `max_cloud_hits = 0` lets through (needs cloud counts).
    CloudOk,
}

/// Learning rate over the epochs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Schedule {
    /// `lr` throughout.
    Constant,
    /// Cosine from `lr` at epoch 1 towards 0 after the last epoch.
    Cosine,
}

/// The ranker's recipe: the `ranker` command's flags, and their defaults
/// (the one place they are set; [`Default`] parses an empty command line).
#[derive(Clone, Debug, Serialize, clap::Args)]
pub struct RankerConfig {
    /// Hidden width of both hidden layers (1..=64, the shader's `MAX_HIDDEN`).
    #[arg(long, default_value_t = 32)]
    pub hidden: usize,
    /// Most epochs.
    #[arg(long, default_value_t = 12)]
    pub epochs: usize,
    /// Stop after this many epochs without a better val metric.
    #[arg(long, default_value_t = 3)]
    pub patience: usize,
    /// Adam's learning rate.
    #[arg(long, default_value_t = 1e-3)]
    pub lr: f64,
    /// Learning rate per epoch.
    #[arg(long, value_enum, default_value = "constant")]
    pub schedule: Schedule,
    /// Ordered pairs per optimiser step.
    #[arg(long, default_value_t = 1024)]
    pub batch: usize,
    /// Share of the negatives drawn for each epoch (all positives are kept).
    #[arg(long, default_value_t = 0.3)]
    pub neg_keep: f64,
    /// L2 weight decay (Adam's `weight_decay`; not a flag).
    #[arg(skip = 1e-5)]
    pub weight_decay: f64,
    /// The label learned.
    #[arg(long, value_enum, default_value = "fc")]
    pub target: Target,
    /// Sample weights: each view's classes weigh the same (`view`), or the classes over all pairs.
    #[arg(long, value_enum, default_value = "view")]
    pub weighting: Weighting,
    /// The val metric that keeps an epoch: top-100 FC share, per-view AP, top-100 FC ∧ collision-free share.
    #[arg(long, value_enum, default_value = "p100")]
    pub select: Select,
    /// Training pairs kept: all, or those whose grasps hold no observed point (needs cloud counts).
    #[arg(long, value_enum, default_value = "all")]
    pub train_subset: Subset,
    /// The same for the val pairs (those that choose the epoch).
    #[arg(long, value_enum, default_value = "all")]
    pub val_subset: Subset,
    /// Seed of the initial weights and of each epoch's negatives and order.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}

impl Default for RankerConfig {
    fn default() -> Self {
        use clap::{Args, FromArgMatches};
        let m = Self::augment_args(clap::Command::new("ranker")).get_matches_from(["ranker"]);
        Self::from_arg_matches(&m).expect("the flags' defaults parse")
    }
}

impl RankerConfig {
    /// Every field in range, or what is not.
    pub fn validate(&self) -> Result<()> {
        if !(1..=MAX_HIDDEN).contains(&self.hidden) {
            bail!("--hidden {}: must be in 1..={MAX_HIDDEN} (the shader's MAX_HIDDEN)", self.hidden);
        }
        if self.epochs == 0 || self.batch == 0 {
            bail!("--epochs and --batch must be at least 1 (got {} and {})", self.epochs, self.batch);
        }
        if !(self.neg_keep > 0.0 && self.neg_keep <= 1.0) {
            bail!("--neg-keep {}: must be in (0, 1]", self.neg_keep);
        }
        if !(self.lr.is_finite() && self.lr > 0.0) || !(self.weight_decay.is_finite() && self.weight_decay >= 0.0) {
            bail!("--lr must be finite and > 0, the weight decay finite and ≥ 0 (got {} and {})", self.lr, self.weight_decay);
        }
        Ok(())
    }

    fn lr_at(&self, epoch: usize) -> f64 {
        match self.schedule {
            Schedule::Constant => self.lr,
            Schedule::Cosine => self.lr * 0.5 * (1.0 + (std::f64::consts::PI * (epoch - 1) as f64 / self.epochs as f64).cos()),
        }
    }
}

/// The pairs of one split: both orders' inputs, labels, views.
#[derive(Clone, Debug, Default)]
pub struct Pairs {
    /// Inputs of (A, B) and of (B, A), per pair.
    pub x: Vec<[[f32; FEATURES]; 2]>,
    /// Force-closed.
    pub fc: Vec<bool>,
    /// Force-closed and collision-free.
    pub fc_free: Vec<bool>,
    /// The physics score each dump ranked by.
    pub physics: Vec<f32>,
    /// The view of each pair (0-based over all dumps).
    pub view: Vec<u32>,
    /// Views read (header lines), with or without pairs kept.
    pub views: usize,
}

/// The ranker's view of a dumped grasp for a gripper of `depth`.
pub fn rank_grasp(g: &DumpGrasp, depth: f32) -> RankGrasp {
    RankGrasp::from_pose(g.rot, g.t, g.width, g.graspability, depth)
}

/// Both orders' inputs of a dumped pair with centre-of-mass estimate `com`.
pub fn pair_features(p: &DumpPair, com: [f32; 2], depth: f32) -> [[f32; FEATURES]; 2] {
    let (a, b) = (rank_grasp(&p.a, depth), rank_grasp(&p.b, depth));
    [features(&a, &b, p.score, com), features(&b, &a, p.score, com)]
}

impl Pairs {
    /// The pairs of the dumps `paths` (in order), kept by `subset`, with
    /// inputs for a gripper of `depth` (m; the model's `gripper.depth`).
    pub fn load(paths: &[PathBuf], subset: Subset, depth: f32) -> Result<Self> {
        let mut out = Pairs::default();
        for path in paths {
            let views = pair_dump::read(path)?;
            for v in views {
                let vid = out.views as u32;
                out.views += 1;
                if v.pairs.is_empty() {
                    continue;
                }
                let h = &v.header;
                let Some(com) = h.com else {
                    bail!(
                        "{}: {} view {} has pairs but no centre-of-mass estimate, which the ranker's inputs need",
                        path.display(),
                        h.object,
                        h.view
                    );
                };
                for p in &v.pairs {
                    if subset == Subset::CloudOk {
                        let (Some(a), Some(b)) = (p.a.cloud, p.b.cloud) else {
                            bail!(
                                "{}: --*-subset cloud-ok needs the cloud counts, which this dump (made before them) lacks",
                                path.display()
                            );
                        };
                        if a[0] != 0 || b[0] != 0 {
                            continue;
                        }
                    }
                    out.x.push(pair_features(p, com, depth));
                    out.fc.push(p.fc);
                    out.fc_free.push(p.fc_free);
                    out.physics.push(p.score);
                    out.view.push(vid);
                }
            }
        }
        Ok(out)
    }

    /// Pairs.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// No pairs.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    fn labels(&self, t: Target) -> &[bool] {
        match t {
            Target::Fc => &self.fc,
            Target::FcFree => &self.fc_free,
        }
    }

    /// The pair indices of each view that has pairs, in view order.
    fn by_view(&self) -> Vec<Vec<usize>> {
        let mut m: std::collections::BTreeMap<u32, Vec<usize>> = Default::default();
        for (i, &v) in self.view.iter().enumerate() {
            m.entry(v).or_default().push(i);
        }
        m.into_values().collect()
    }
}

/// A ranking of one split's pairs against its labels, averaged over views.
#[derive(Clone, Copy, Debug, Default, Serialize, PartialEq)]
pub struct RankMetrics {
    /// FC share of each view's top 100.
    pub p100_fc: f64,
    /// FC ∧ collision-free share of each view's top 100.
    pub p100_fc_free: f64,
    /// Per-view AP for FC over the views with an FC pair.
    pub ap_fc: f64,
}

/// [`RankMetrics`] of `score` on `pairs`.
pub fn rank_metrics(pairs: &Pairs, score: &[f32]) -> RankMetrics {
    let views = pairs.by_view();
    let (mut p, mut pf, mut aps) = (0.0, 0.0, Vec::new());
    for idx in &views {
        let s: Vec<f32> = idx.iter().map(|&i| score[i]).collect();
        let l: Vec<(bool, bool)> = idx.iter().map(|&i| (pairs.fc[i], pairs.fc_free[i])).collect();
        let (fc, free): (Vec<bool>, Vec<bool>) = ranked(&s, &l).into_iter().unzip();
        p += precision_at(&fc, TOP);
        pf += precision_at(&free, TOP);
        aps.extend(average_precision(&fc));
    }
    let n = views.len().max(1) as f64;
    RankMetrics { p100_fc: p / n, p100_fc_free: pf / n, ap_fc: aps.iter().sum::<f64>() / aps.len().max(1) as f64 }
}

/// The engine's score of every pair under flat ranker weights `w` of hidden
/// width `h`: ½(σ(logit(A, B)) + σ(logit(B, A))), as `pair_rank` computes it.
pub fn score_pairs(pairs: &Pairs, w: &[f32], h: usize) -> Vec<f32> {
    let sig = |v: f32| 1.0 / (1.0 + (-v).exp());
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let chunk = pairs.len().div_ceil(threads).max(1);
    let mut out = vec![0.0f32; pairs.len()];
    std::thread::scope(|s| {
        for (o, x) in out.chunks_mut(chunk).zip(pairs.x.chunks(chunk)) {
            s.spawn(move || {
                for (o, x) in o.iter_mut().zip(x) {
                    *o = 0.5 * (sig(logit(&x[0], w, h)) + sig(logit(&x[1], w, h)));
                }
            });
        }
    });
    out
}

/// One epoch's row of the report.
#[derive(Clone, Debug, Serialize)]
pub struct EpochRow {
    /// 1-based.
    pub epoch: usize,
    /// Learning rate.
    pub lr: f64,
    /// Mean weighted BCE over the epoch's steps.
    pub loss: f64,
    /// Val ranking under this epoch's weights.
    #[serde(flatten)]
    pub val: RankMetrics,
    /// Seconds since training began.
    pub seconds: f64,
}

/// What [`train`] gives: the kept weights and the report.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    /// The recipe.
    pub config: RankerConfig,
    /// Gripper depth the inputs were computed for (m).
    pub depth: f32,
    /// The dumps.
    pub train_dumps: Vec<PathBuf>,
    /// The val dumps.
    pub val_dumps: Vec<PathBuf>,
    /// Training views read.
    pub train_views: usize,
    /// Training pairs kept.
    pub train_pairs: usize,
    /// Share of training pairs with the target label.
    pub train_pos_rate: f64,
    /// Val views read.
    pub val_views: usize,
    /// Val pairs kept.
    pub val_pairs: usize,
    /// Val ranking by the physics score (what `pairing = physics` gives).
    pub val_physics: RankMetrics,
    /// Val ranking by the labels themselves (the best any ranker can do).
    pub val_best_possible: RankMetrics,
    /// The ranker being replaced, scored on the same val pairs (`--baseline`).
    pub val_baseline: Option<(PathBuf, RankMetrics)>,
    /// Every epoch run.
    pub epochs: Vec<EpochRow>,
    /// The epoch whose weights were kept.
    pub kept_epoch: usize,
    /// Seconds, loading excluded.
    pub seconds: f64,
    /// The weights' flat length and its hidden width.
    pub weights_len: usize,
}

fn he(rng: &mut Rng, out: usize, inp: usize, scale: f32) -> HostTensor {
    let s = (2.0 / inp as f32).sqrt() * scale;
    HostTensor { shape: vec![out, inp], data: (0..out * inp).map(|_| rng.normal() * s).collect() }
}

/// The seeded initial network: He-normal weights (the last layer halved), zero biases.
fn init(h: usize, seed: u64, dev: &Device) -> Mlp3 {
    let mut rng = Rng::new(seed, 11);
    let mut w = Named::new();
    let zeros = |n: usize| HostTensor { shape: vec![n], data: vec![0.0; n] };
    w.insert("r.0.weight".into(), he(&mut rng, h, FEATURES, 1.0));
    w.insert("r.0.bias".into(), zeros(h));
    w.insert("r.1.weight".into(), he(&mut rng, h, h, 1.0));
    w.insert("r.1.bias".into(), zeros(h));
    w.insert("r.2.weight".into(), he(&mut rng, 1, h, 0.5));
    w.insert("r.2.bias".into(), zeros(1));
    Mlp3::load(&w, "r", dev)
}

/// The network and the input normalisation in the engine's flat layout
/// ([`PairRankParams::weights_len`]): mean, std, W1 [h][D], b1, W2 [h][h], b2, w3, b3.
pub fn flat(net: &Mlp3, mean: &[f32], std: &[f32]) -> Vec<f32> {
    let mut n = Named::new();
    net.save(&mut n, "r");
    let mut w = Vec::with_capacity(PairRankParams::weights_len(n["r.0.bias"].data.len()));
    w.extend_from_slice(mean);
    w.extend_from_slice(std);
    for k in ["r.0.weight", "r.0.bias", "r.1.weight", "r.1.bias", "r.2.weight", "r.2.bias"] {
        w.extend_from_slice(&n[k].data);
    }
    w
}

/// Input mean and standard deviation (+ 10⁻³) over both orders of every training pair.
fn normalisation(tr: &Pairs) -> (Vec<f32>, Vec<f32>) {
    let n = (2 * tr.len()).max(1) as f64;
    let (mut s, mut s2) = ([0.0f64; FEATURES], [0.0f64; FEATURES]);
    for x in tr.x.iter().flatten() {
        for k in 0..FEATURES {
            s[k] += x[k] as f64;
            s2[k] += (x[k] as f64).powi(2);
        }
    }
    let mean: Vec<f32> = s.iter().map(|v| (v / n) as f32).collect();
    let std = (0..FEATURES).map(|k| ((s2[k] / n - (s[k] / n).powi(2)).max(0.0).sqrt() + 1e-3) as f32).collect();
    (mean, std)
}

/// Trains the ranker on `tr`, keeps the epoch that ranks `va` best by
/// `cfg.select`. Returns the kept flat weights and the report. `baseline`:
/// flat weights and hidden width of a ranker to score on `va` for the report.
pub fn train(cfg: &RankerConfig, tr: &Pairs, va: &Pairs, baseline: Option<(PathBuf, Vec<f32>, usize)>) -> Result<(Vec<f32>, Report)> {
    cfg.validate()?;
    let y = tr.labels(cfg.target);
    if tr.is_empty() || !y.iter().any(|&l| l) || !y.iter().any(|&l| !l) {
        bail!(
            "the training dumps hold {} pairs, {} of them positive for {:?}: a ranker needs both classes",
            tr.len(),
            y.iter().filter(|&&l| l).count(),
            cfg.target
        );
    }
    if va.is_empty() {
        bail!("the val dumps hold no pairs (after --val-subset {:?})", cfg.val_subset);
    }
    let t0 = Instant::now();
    let dev = Device::flex().autodiff();
    let (mean, std) = normalisation(tr);
    // samples: 2 per pair (both orders), sample s = pair s / 2, order s % 2
    let ns = 2 * tr.len();
    let label = |s: usize| y[s / 2];
    let pos: Vec<usize> = (0..ns).filter(|&s| label(s)).collect();
    let neg: Vec<usize> = (0..ns).filter(|&s| !label(s)).collect();
    // per-view weights: a view's positives sum to 1, its kept negatives to 1 (then mean 1)
    let mut npos: HashMap<u32, f64> = HashMap::new();
    let mut nneg: HashMap<u32, f64> = HashMap::new();
    for s in 0..ns {
        *(if label(s) { &mut npos } else { &mut nneg }).entry(tr.view[s / 2]).or_default() += 1.0;
    }
    let mut wview: Vec<f32> = (0..ns)
        .map(|s| {
            let v = tr.view[s / 2];
            if label(s) {
                1.0 / npos[&v].max(1.0)
            } else {
                1.0 / (nneg[&v] * cfg.neg_keep).max(1.0)
            }
        } as f32)
        .collect();
    let wsum: f64 = wview.iter().map(|&w| w as f64).sum();
    wview.iter_mut().for_each(|w| *w = (*w as f64 * ns as f64 / wsum) as f32);

    let val_physics = rank_metrics(va, &va.physics);
    let best: Vec<f32> = va.labels(Target::Fc).iter().zip(&va.physics).map(|(&l, &p)| l as u8 as f32 + 1e-6 * p).collect();
    let val_best_possible = rank_metrics(va, &best);
    let val_baseline = baseline.map(|(p, w, h)| (p, rank_metrics(va, &score_pairs(va, &w, h))));
    eprintln!(
        "ranker: train {} views / {} pairs ({:.4} positive), val {} views / {} pairs; val physics p@100 FC {:.4}, AP {:.4}{}",
        tr.views,
        tr.len(),
        pos.len() as f64 / ns as f64,
        va.views,
        va.len(),
        val_physics.p100_fc,
        val_physics.ap_fc,
        val_baseline
            .as_ref()
            .map(|(p, m)| format!("; baseline {}: p@100 FC {:.4}, AP {:.4}", p.display(), m.p100_fc, m.ap_fc))
            .unwrap_or_default()
    );

    let mut net = init(cfg.hidden, cfg.seed, &dev);
    let mut optim = AdamConfig::new()
        .with_epsilon(1e-8)
        .with_weight_decay((cfg.weight_decay > 0.0).then(|| WeightDecayConfig::new(cfg.weight_decay as f32)))
        .init();
    let mut rng = Rng::new(cfg.seed, 12);
    let (mut best_key, mut best_ep, mut kept) = (f64::NEG_INFINITY, 0usize, Vec::new());
    let mut rows = Vec::new();
    for ep in 1..=cfg.epochs {
        let lr = cfg.lr_at(ep);
        let mut idx: Vec<usize> = pos.clone();
        idx.extend(neg.iter().copied().filter(|_| rng.f32() < cfg.neg_keep as f32));
        rng.shuffle(&mut idx);
        let wpos = (idx.len() - pos.len()) as f32 / pos.len().max(1) as f32;
        let (mut loss_sum, mut steps) = (0.0f64, 0usize);
        for b in idx.chunks(cfg.batch) {
            let mut xb = Vec::with_capacity(b.len() * FEATURES);
            for &s in b {
                xb.extend(tr.x[s / 2][s % 2].iter().zip(mean.iter().zip(&std)).map(|(x, (m, d))| (x - m) / d));
            }
            let yb: Vec<f32> = b.iter().map(|&s| label(s) as u8 as f32).collect();
            let wb: Vec<f32> = match cfg.weighting {
                Weighting::View => b.iter().map(|&s| wview[s]).collect(),
                Weighting::Class => b.iter().map(|&s| if label(s) { wpos } else { 1.0 }).collect(),
            };
            let x = Tensor::<2>::from_data(TensorData::new(xb, [b.len(), FEATURES]), &dev);
            let logits = net.forward(x).reshape([b.len()]);
            let loss = bce_logits_weighted(logits, &yb, &wb);
            loss_sum += loss.clone().into_data().convert::<f32>().try_to_vec::<f32>().expect("f32")[0] as f64;
            steps += 1;
            let grads = GradientsParams::from_grads(loss.backward(), &net);
            net = optim.step(lr, net, grads);
        }
        let w = flat(&net, &mean, &std);
        let val = rank_metrics(va, &score_pairs(va, &w, cfg.hidden));
        let row = EpochRow { epoch: ep, lr, loss: loss_sum / steps.max(1) as f64, val, seconds: t0.elapsed().as_secs_f64() };
        eprintln!(
            "ranker epoch {ep}: loss {:.4}, val p@100 FC {:.4}, FC∧free {:.4}, AP {:.4} ({:.0} s)",
            row.loss, val.p100_fc, val.p100_fc_free, val.ap_fc, row.seconds
        );
        rows.push(row);
        let key = match cfg.select {
            Select::P100 => val.p100_fc,
            Select::Ap => val.ap_fc,
            Select::P100Free => val.p100_fc_free,
        };
        if key > best_key {
            (best_key, best_ep, kept) = (key, ep, w);
        } else if ep - best_ep >= cfg.patience {
            break;
        }
    }
    let report = Report {
        config: cfg.clone(),
        depth: 0.0,
        train_dumps: Vec::new(),
        val_dumps: Vec::new(),
        train_views: tr.views,
        train_pairs: tr.len(),
        train_pos_rate: pos.len() as f64 / ns as f64,
        val_views: va.views,
        val_pairs: va.len(),
        val_physics,
        val_best_possible,
        val_baseline,
        epochs: rows,
        kept_epoch: best_ep,
        seconds: t0.elapsed().as_secs_f64(),
        weights_len: kept.len(),
    };
    Ok((kept, report))
}

/// Reads a model directory's `ranker.safetensors` through the engine's
/// loader: (flat weights, hidden width).
pub fn read_ranker(dir: &Path) -> Result<(Vec<f32>, usize)> {
    let mut w = Weights { tensors: Default::default() };
    w.load_ranker(&dir.join("ranker.safetensors")).map_err(|e| anyhow::anyhow!("{e}"))?;
    let h = w.ranker_hidden().context("a loaded ranker has a hidden width")?;
    Ok((w.tensors.remove(RANKER).context("a loaded ranker is in the weights")?.data, h))
}

/// Writes `out/ranker.safetensors` (metadata: hidden, features, kept epoch,
/// its val metrics) and `out/ranker.json`, then reads the weights back through
/// the engine's loader and checks they are the ones written.
pub fn write(out: &Path, w: &[f32], report: &Report) -> Result<()> {
    use safetensors::tensor::{Dtype, TensorView};
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let kept = report.epochs.iter().find(|r| r.epoch == report.kept_epoch).context("the kept epoch is in the report")?;
    let meta = HashMap::from([
        ("hidden".to_string(), report.config.hidden.to_string()),
        ("features".to_string(), FEATURES.to_string()),
        ("kept_epoch".to_string(), report.kept_epoch.to_string()),
        ("val_p100_fc".to_string(), format!("{:.4}", kept.val.p100_fc)),
        ("val_ap_fc".to_string(), format!("{:.4}", kept.val.ap_fc)),
        ("made_by".to_string(), "partialbigrasp-train ranker".to_string()),
    ]);
    let bytes: Vec<u8> = w.iter().flat_map(|x| x.to_le_bytes()).collect();
    let view = TensorView::new(Dtype::F32, vec![w.len()], &bytes).context("the ranker tensor")?;
    let path = out.join("ranker.safetensors");
    safetensors::serialize_to_file(vec![(RANKER.to_string(), view)], Some(meta), &path)
        .with_context(|| format!("writing {}", path.display()))?;
    std::fs::write(out.join("ranker.json"), serde_json::to_string_pretty(report)? + "\n")
        .with_context(|| format!("writing {}/ranker.json", out.display()))?;
    let (back, h) = read_ranker(out)?;
    if back != w || h != report.config.hidden {
        bail!("{}: the engine reads back other weights than were written", path.display());
    }
    Ok(())
}

/// The stage's inputs: dumps, the model they came from, where to write.
#[derive(Clone, Debug)]
pub struct RankerRun {
    /// Training dumps.
    pub train: Vec<PathBuf>,
    /// Val dumps (they choose the epoch).
    pub val: Vec<PathBuf>,
    /// The model directory whose candidates the dumps hold: its
    /// `config.json` gives the gripper depth of the inputs.
    pub weights: PathBuf,
    /// Where `ranker.safetensors` and `ranker.json` go.
    pub out: PathBuf,
    /// A model directory whose `ranker.safetensors` is scored on the same val pairs, for the report.
    pub baseline: Option<PathBuf>,
}

/// Runs the stage: checks the recipe and the inputs, loads the dumps,
/// trains, writes. Returns the report.
pub fn run(r: &RankerRun, cfg: &RankerConfig) -> Result<Report> {
    cfg.validate()?;
    if r.train.is_empty() || r.val.is_empty() {
        bail!("the ranker needs training dumps (--train) and val dumps (--val)");
    }
    for p in r.train.iter().chain(&r.val) {
        for f in [p.clone(), pair_dump::header_path(p)] {
            if !f.is_file() {
                bail!("{}: no such dump file (`partialbigrasp-eval ceiling --dump FILE` writes FILE and FILE.jsonl)", f.display());
            }
        }
    }
    let model = crate::weights_io::read_config(&r.weights)?;
    let baseline = match &r.baseline {
        Some(d) => {
            let (w, h) = read_ranker(d).with_context(|| format!("the --baseline ranker of {}", d.display()))?;
            Some((d.clone(), w, h))
        }
        None => None,
    };
    std::fs::create_dir_all(&r.out).with_context(|| format!("creating {}", r.out.display()))?;
    let depth = model.gripper.depth;
    let tr = Pairs::load(&r.train, cfg.train_subset, depth)?;
    let va = Pairs::load(&r.val, cfg.val_subset, depth)?;
    let (w, mut report) = train(cfg, &tr, &va, baseline)?;
    report.depth = depth;
    report.train_dumps = r.train.clone();
    report.val_dumps = r.val.clone();
    write(&r.out, &w, &report)?;
    Ok(report)
}
