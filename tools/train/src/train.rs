//! The three training stages of SPEC §8 / paper §4.1 and Appendix B:
//!
//! 1. `global` encoder + decoder + grasp heads: occupancy BCE, balanced
//!    graspability BCE, control-point L1 (min over the GT grasps at that
//!    contact) and offset L1, pose terms only at positive contacts;
//! 2. dual-grasp critic on visible pairs, pos/neg balanced, order swapped
//!    with p = 0.5, global frozen;
//! 3. `local` encoder + decoder on local occupancy around true and perturbed
//!    grasps, global frozen (with or without the residual).
//!
//! Adam; every step draws its batch from an RNG seeded by (seed, stage,
//! step), so a run resumed from a checkpoint continues the same sequence.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use anyhow::{Context, Result};
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::tensor::activation::relu;
use burn::tensor::{Device, Tensor, TensorData};
use glam::Vec3;
use indicatif::{ProgressBar, ProgressStyle};
use partialbigrasp::model::config::Config;
use serde::{Deserialize, Serialize};

use crate::data::{Dataset, View};
use crate::geom::{crop_points, Aug, Pose};
use burn::module::Module;

use crate::model::{local_encode, pose_tensors, transform_points, Crop, Family, Model, Splat};
use crate::rng::{resample_indices, Rng};
use crate::weights_io::{save_dir, Canon};

/// Hyper-parameters of the trainer (not of the network: those are [`Config`]).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(default)]
pub struct TrainConfig {
    /// Steps of stage 1, 2, 3.
    pub steps: [usize; 3],
    /// Views per batch.
    pub batch: usize,
    /// Adam learning rate per stage.
    pub lr: [f64; 3],
    /// Global occupancy queries per view.
    pub n_occ: usize,
    /// Graspability samples per class per view (balanced).
    pub n_gsp: usize,
    /// Positive contacts per view with pose losses (≤ n_gsp).
    pub n_pose: usize,
    /// Pairs per class per view (stage 2).
    pub n_pairs: usize,
    /// Crops per view (stage 3).
    pub n_crops: usize,
    /// Local queries per crop (stage 3).
    pub n_local_q: usize,
    /// λ_occ, λ_g, λ_cp, λ_off.
    pub lambda: [f32; 4],
    /// Seed.
    pub seed: u64,
    /// Checkpoint every this many steps.
    pub ckpt_every: usize,
    /// Stage-1 global occupancy queries as fractions of `n_occ`: uniform in
    /// the scene cube, uniform in the object's box (the box of the occupied
    /// queries + 5 cm), near the surface. `None`: uniform over the view's
    /// stored queries (half cube, half near-surface), as v1 trained.
    pub occ_mix: Option<[f32; 3]>,
    /// Learning-rate schedule per stage: `constant`, or `cosine` (linear
    /// warm-up over the first `warmup` of the steps, then a cosine from lr
    /// down to `lr_min` × lr at the last step).
    pub lr_schedule: String,
    /// Warm-up fraction of each stage's steps (cosine schedule).
    pub warmup: f32,
    /// Final learning rate as a fraction of the stage's lr (cosine schedule).
    pub lr_min: f32,
    /// Stage 1: rotate each view (cloud, queries, GT grasps) by a random yaw
    /// about gravity (world z) through its centre. The labels are invariant:
    /// occupancy and graspability move with the object, and the force test's
    /// gravity is along −z.
    pub yaw_aug: bool,
    /// Stage 1: mirror each view `x → −x` through its centre with
    /// probability ½ (before the yaw, if any), GT grasps with their baselines
    /// reversed so they stay right-handed ([`Aug::grasp`]). Without
    /// `yaw_aug` the mirror maps the triplanes' grid onto itself (an exact
    /// symmetry of the axis-aligned planes), unlike a continuous yaw.
    pub mirror_aug: bool,
    /// Stages 2–3 read the frozen global encoder's planes of every training
    /// view from a cache computed once per stage, instead of re-encoding the
    /// batch each step (same values: the encoder is frozen and unaugmented).
    pub cache_planes: bool,
    /// Stage 2 by epochs (issue 10): when > 0, at most this many passes over
    /// every unique (view, visible pair) in shuffled order, class-weighted
    /// BCE instead of balanced repetition, keeping the critic with the best
    /// per-view val AP (`steps[1]` is then unused). 0: v1's 16 + 16 pairs per
    /// view drawn with replacement for `steps[1]` steps.
    pub critic_epochs: usize,
    /// Pairs per stage-2 step in epoch mode.
    pub critic_batch: usize,
    /// Epoch mode stops after this many epochs without a better val per-view AP.
    pub critic_patience: usize,
    /// Data-parallel shards per step (issue 30): the batch is split into
    /// `threads` sub-batches of `batch / threads` views, each drawn from its
    /// own RNG stream and run forward and backward on its own thread against a
    /// fork of the model; their gradients are averaged in shard order, so a
    /// step is deterministic whatever the thread timing. 1 = one thread, the
    /// batch drawn exactly as before this option existed.
    pub threads: usize,
}

impl Default for TrainConfig {
    fn default() -> Self {
        Self::small()
    }
}

impl TrainConfig {
    /// Trains on 2 CPU cores in about an hour (with `Config::small`).
    pub fn small() -> Self {
        Self {
            steps: [5000, 8000, 2000],
            batch: 4,
            lr: [1e-3, 5e-4, 1e-3],
            n_occ: 1024,
            n_gsp: 32,
            n_pose: 24,
            n_pairs: 16,
            n_crops: 8,
            n_local_q: 256,
            lambda: [1.0, 1.0, 10.0, 10.0],
            seed: 0,
            ckpt_every: 250,
            occ_mix: None,
            lr_schedule: "constant".into(),
            warmup: 0.0,
            lr_min: 1.0,
            yaw_aug: false,
            mirror_aug: false,
            cache_planes: false,
            critic_epochs: 0,
            critic_batch: 256,
            critic_patience: 3,
            threads: 1,
        }
    }
    /// The v2 recipe (issue 11): four times the occupancy queries per encoder
    /// pass, concentrated in the object's box and near its surface; cosine
    /// schedule; yaw augmentation; cached planes in stages 2–3 (which makes
    /// their steps cheap enough for more of them).
    pub fn sharp() -> Self {
        Self {
            steps: [5000, 8000, 3000],
            n_occ: 4096,
            occ_mix: Some([0.15, 0.35, 0.5]),
            lr_schedule: "cosine".into(),
            warmup: 0.02,
            lr_min: 0.05,
            yaw_aug: true,
            cache_planes: true,
            critic_epochs: 30,
            ..Self::small()
        }
    }
    /// Learning rate of `stage` (1..=3) at `step`.
    pub fn lr_at(&self, stage: usize, step: usize) -> f64 {
        let base = self.lr[stage - 1];
        let n = self.steps[stage - 1].max(1) as f64;
        match self.lr_schedule.as_str() {
            "cosine" => {
                let w = (self.warmup as f64 * n).round();
                let s = step as f64;
                if s < w {
                    base * (s + 1.0) / w
                } else {
                    let t = ((s - w) / (n - w - 1.0).max(1.0)).min(1.0);
                    let lo = self.lr_min as f64;
                    base * (lo + (1.0 - lo) * 0.5 * (1.0 + (std::f64::consts::PI * t).cos()))
                }
            }
            _ => base,
        }
    }
    /// Checks the fields a JSON file may get wrong.
    pub fn validate(&self) -> Result<()> {
        anyhow::ensure!(self.batch >= 1, "batch must be ≥ 1");
        anyhow::ensure!(
            self.threads >= 1 && self.batch % self.threads == 0,
            "threads {} must be ≥ 1 and divide batch {}",
            self.threads,
            self.batch
        );
        anyhow::ensure!(
            matches!(self.lr_schedule.as_str(), "constant" | "cosine"),
            "lr_schedule {:?}: constant or cosine",
            self.lr_schedule
        );
        anyhow::ensure!((0.0..1.0).contains(&self.warmup) && (0.0..=1.0).contains(&self.lr_min), "warmup in [0, 1), lr_min in [0, 1]");
        if let Some(m) = self.occ_mix {
            anyhow::ensure!(
                m.iter().all(|x| *x >= 0.0 && x.is_finite()) && m.iter().sum::<f32>() > 0.0,
                "occ_mix {m:?}: three fractions ≥ 0, not all 0"
            );
        }
        Ok(())
    }
    /// The paper's scale (with `Config::paper`), for a machine with a GPU.
    pub fn paper() -> Self {
        Self {
            steps: [60000, 20000, 30000],
            batch: 16,
            n_occ: 2048,
            n_gsp: 128,
            n_pose: 64,
            n_pairs: 64,
            n_crops: 16,
            n_local_q: 512,
            ckpt_every: 2000,
            ..Self::small()
        }
    }
}

/// Per-item numerically stable BCE with logits: `max(x,0) − x·y + log(1 + e^{−|x|})`.
fn bce_terms(x: Tensor<1>, y: &[f32]) -> Tensor<1> {
    let t = Tensor::<1>::from_data(TensorData::new(y.to_vec(), [y.len()]), &x.device());
    relu(x.clone()) - x.clone() * t + x.abs().neg().exp().log1p()
}

/// BCE with logits, mean over the items ([`bce_terms`]).
pub fn bce_logits(x: Tensor<1>, y: &[f32]) -> Tensor<1> {
    bce_terms(x, y).mean()
}

fn scalar(t: &Tensor<1>) -> f32 {
    t.clone().into_data().convert::<f32>().try_to_vec::<f32>().expect("f32")[0]
}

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

/// A copy of `v` (without its local crops) moved by `aug` (a yaw about
/// gravity through its centre, perhaps after a mirror), re-centred like the
/// engine would (AABB midpoint of the moved cloud). Its GT grasps move by
/// [`Aug::grasp`].
pub fn augmented(v: &View, aug: &Aug) -> View {
    let cloud: Vec<Vec3> = v.cloud.iter().map(|p| aug.apply(*p)).collect();
    let center = crate::geom::aabb_center(&cloud);
    let occ_points = v.occ_points.iter().map(|p| aug.apply(*p)).collect();
    View {
        object: v.object,
        cloud,
        center,
        gsp: v.gsp.clone(),
        positives: v.positives.clone(),
        negatives: v.negatives.clone(),
        occ_points,
        occ_labels: v.occ_labels.clone(),
        occ_cube: v.occ_cube.clone(),
        occ_box: v.occ_box.clone(),
        occ_surface: v.occ_surface.clone(),
        pairs_pos: v.pairs_pos.clone(),
        pairs_neg: v.pairs_neg.clone(),
        crops: Vec::new(),
        observed: v.observed.iter().map(|p| aug.apply(*p)).collect(),
    }
}

/// Stage-1 global occupancy query indices of a view (`TrainConfig::occ_mix`).
/// The pools are indices, so they follow a yawed view's points.
pub fn occ_queries(v: &View, tc: &TrainConfig, rng: &mut Rng) -> Vec<usize> {
    let Some(m) = tc.occ_mix else {
        return rng.choose(v.occ_points.len(), tc.n_occ);
    };
    let sum: f32 = m.iter().sum();
    let n_box = (tc.n_occ as f32 * m[1] / sum).round() as usize;
    let n_surf = (tc.n_occ as f32 * m[2] / sum).round() as usize;
    let n_cube = tc.n_occ.saturating_sub(n_box + n_surf);
    let box_pool = if v.occ_box.is_empty() { &v.occ_cube } else { &v.occ_box };
    let mut out = Vec::with_capacity(tc.n_occ);
    for (pool, k) in [(&v.occ_cube, n_cube), (box_pool, n_box), (&v.occ_surface, n_surf)] {
        if pool.is_empty() {
            continue;
        }
        // distinct while the pool lasts, then with repeats
        let mut left = k;
        while left > 0 {
            let take = left.min(pool.len());
            out.extend(rng.choose(pool.len(), take).into_iter().map(|i| pool[i]));
            left -= take;
        }
    }
    out
}

/// Losses of one stage-1 batch (each a scalar tensor).
pub struct Stage1Loss {
    /// Total.
    pub total: Tensor<1>,
    /// Parts: occ, gsp, cp, off.
    pub parts: [f32; 4],
}

/// Stage 1 loss on a batch; `aug[b]` moves view `b`'s GT grasps (the
/// identity without augmentation, see [`augmented`]).
#[allow(clippy::too_many_arguments)]
pub fn stage1_loss(
    model: &Model,
    cfg: &Config,
    tc: &TrainConfig,
    canon: &Canon,
    ds: &Dataset,
    views: &[&View],
    aug: &[Aug],
    rng: &mut Rng,
    dev: &Device,
) -> Stage1Loss {
    use crate::profile::phase;
    let (pts, s, centers) = phase("host: batch + splat cells", || batch_points(cfg, views));
    // = model.global.encode, in its three parts
    let feat = phase("VN encoder", || model.global.encoder.forward(&pts, &s, dev));
    let pre = phase("splat", || crate::model::splat(feat, &s));
    let planes = phase("U-Net", || model.global.unet.forward(pre));
    // occupancy
    let mut q = Vec::new();
    let mut qb = Vec::new();
    let mut y = Vec::new();
    phase("host: occupancy queries", || {
        for (b, v) in views.iter().enumerate() {
            for i in occ_queries(v, tc, rng) {
                q.push(((v.occ_points[i] - v.center) / cfg.scene_size).to_array());
                qb.push(b);
                y.push(v.occ_labels[i] as u8 as f32);
            }
        }
    });
    let l_occ = phase("occupancy decoder + BCE", || bce_logits(model.global.decode(&planes, &q, &qb), &y));
    // graspability, balanced: as many negatives as positives per view
    let mut contacts = Vec::new();
    let mut cb = Vec::new();
    let mut gy = Vec::new();
    let mut pose_of = Vec::new(); // (contact row, view, positive index)
    for (b, v) in views.iter().enumerate() {
        let np = v.positives.len().min(tc.n_gsp);
        let pos = rng.choose(v.positives.len(), np);
        for (k, &pi) in pos.iter().enumerate() {
            if k < tc.n_pose {
                pose_of.push((contacts.len(), b, pi));
            }
            contacts.push(v.cloud[v.positives[pi].point]);
            cb.push(b);
            gy.push(1.0);
        }
        let nn = if np > 0 { np } else { tc.n_gsp / 4 };
        for &ni in &rng.choose(v.negatives.len(), nn) {
            contacts.push(v.cloud[v.negatives[ni]]);
            cb.push(b);
            gy.push(0.0);
        }
    }
    let h = phase("grasp heads", || model.grasp.forward(&planes, &contacts, &cb, &centers, &canon.query_offsets, cfg.scene_size));
    let _pose_phase = crate::profile::Scope::new("graspability + pose losses");
    let npos = gy.iter().filter(|&&x| x == 1.0).count();
    let nneg = gy.len() - npos;
    // balanced BCE: mean over positives + mean over negatives, halved
    let l_gsp = if npos > 0 && nneg > 0 {
        let w: Vec<f32> = gy.iter().map(|&t| if t == 1.0 { 0.5 / npos as f32 } else { 0.5 / nneg as f32 } * gy.len() as f32).collect();
        let wt = Tensor::<1>::from_data(TensorData::new(w, [gy.len()]), &h.logit.device());
        (bce_terms(h.logit.clone(), &gy) * wt).mean()
    } else {
        bce_logits(h.logit.clone(), &gy)
    };
    let mut total = l_occ.clone() * tc.lambda[0] + l_gsp.clone() * tc.lambda[1];
    let (mut cp_v, mut off_v) = (0.0, 0.0);
    if !pose_of.is_empty() {
        let rows: Vec<i64> = pose_of.iter().map(|x| x.0 as i64).collect();
        let mp = rows.len();
        let ridx = Tensor::<1, burn::tensor::Int>::from_data(TensorData::new(rows, [mp]), dev);
        let sub = crate::model::HeadOut {
            logit: h.logit.clone().select(0, ridx.clone()),
            approach: h.approach.clone().select(0, ridx.clone()),
            baseline: h.baseline.clone().select(0, ridx.clone()),
            offset: h.offset.clone().select(0, ridx),
        };
        let cvec: Vec<f32> = pose_of.iter().flat_map(|&(r, _, _)| contacts[r].to_array()).collect();
        let ct = Tensor::<2>::from_data(TensorData::new(cvec, [mp, 3]), dev);
        let (cols, t) = pose_tensors(&sub, &ct, cfg.gripper.depth);
        let pred = transform_points(&cols, &t, &canon.control_points); // [mp, nc, 3]
        let nc = canon.control_points.len();
        // GT candidates of each positive: its grasps and their jaw-symmetric twins
        // G·diag(−1, 1, −1) (the same physical parallel-jaw grasp, b → −b).
        let cands: Vec<Vec<Pose>> = pose_of
            .iter()
            .map(|&(_, b, pi)| {
                let obj = &ds.objects[views[b].object];
                views[b].positives[pi]
                    .grasps
                    .iter()
                    .flat_map(|&g| {
                        let p = aug[b].grasp(&obj.grasps[g]);
                        [p, p.jaw_flipped()]
                    })
                    .collect()
            })
            .collect();
        let kmax = cands.iter().map(|c| c.len()).max().unwrap_or(1);
        let mut gt = vec![0f32; mp * kmax * nc * 3];
        let mut pen = vec![0f32; mp * kmax];
        for (m, cs) in cands.iter().enumerate() {
            for k in 0..kmax {
                let Some(g) = cs.get(k) else {
                    pen[m * kmax + k] = 1e3;
                    continue;
                };
                for (i, cpt) in canon.control_points.iter().enumerate() {
                    let w = g.apply(*cpt);
                    gt[((m * kmax + k) * nc + i) * 3..][..3].copy_from_slice(&w.to_array());
                }
            }
        }
        let gt_t = Tensor::<4>::from_data(TensorData::new(gt, [mp, kmax, nc, 3]), dev);
        let pen_t = Tensor::<2>::from_data(TensorData::new(pen, [mp, kmax]), dev);
        let d = (pred.unsqueeze_dim::<4>(1) - gt_t).abs().sum_dim(3).mean_dim(2).reshape([mp, kmax]) + pen_t;
        let dv = to_vec(d.clone());
        let l_cp = d.min_dim(1).mean();
        // offset target of the matched GT grasp, signed along the predicted baseline
        let bv = to_vec(sub.baseline.clone());
        let mut tgt = Vec::with_capacity(mp);
        for (m, &(r, _, _)) in pose_of.iter().enumerate() {
            let cs = &cands[m];
            let kbest = (0..cs.len()).min_by(|&i, &j| dv[m * kmax + i].total_cmp(&dv[m * kmax + j])).unwrap_or(0);
            let g: Pose = cs[kbest];
            let (bg, ag) = (g.r.x_axis, g.r.y_axis);
            let o = (contacts[r] - g.t - cfg.gripper.depth * ag).dot(bg);
            let sgn = if Vec3::from_slice(&bv[3 * m..]).dot(bg) >= 0.0 { 1.0 } else { -1.0 };
            tgt.push(sgn * o);
        }
        let tt = Tensor::<1>::from_data(TensorData::new(tgt, [mp]), dev);
        let l_off = (sub.offset - tt).abs().mean();
        cp_v = scalar(&l_cp);
        off_v = scalar(&l_off);
        total = total + l_cp * tc.lambda[2] + l_off * tc.lambda[3];
    }
    Stage1Loss { parts: [scalar(&l_occ), scalar(&l_gsp), cp_v, off_v], total }
}

/// Stage 2 loss (critic BCE) on a batch with its frozen `planes`; returns (loss, accuracy).
#[allow(clippy::too_many_arguments)]
pub fn stage2_loss(
    model: &Model,
    planes: Tensor<4>,
    cfg: &Config,
    tc: &TrainConfig,
    canon: &Canon,
    ds: &Dataset,
    views: &[&View],
    rng: &mut Rng,
) -> Option<(Tensor<1>, f32)> {
    let mut poses = Vec::new();
    let mut pb = Vec::new();
    let (mut a, mut b, mut y) = (Vec::new(), Vec::new(), Vec::new());
    for (bi, v) in views.iter().enumerate() {
        if v.pairs_pos.is_empty() || v.pairs_neg.is_empty() {
            continue;
        }
        let obj = &ds.objects[v.object];
        for (list, label) in [(&v.pairs_pos, 1.0f32), (&v.pairs_neg, 0.0)] {
            for _ in 0..tc.n_pairs {
                let pr = obj.pairs[list[rng.below(list.len())]];
                let (i, j) = (poses.len(), poses.len() + 1);
                poses.push(obj.grasps[pr[0]]);
                poses.push(obj.grasps[pr[1]]);
                pb.push(bi);
                pb.push(bi);
                if rng.chance(0.5) {
                    a.push(j);
                    b.push(i);
                } else {
                    a.push(i);
                    b.push(j);
                }
                y.push(label);
            }
        }
    }
    if y.is_empty() {
        return None;
    }
    let centers: Vec<Vec3> = views.iter().map(|v| v.center).collect();
    let desc = model.critic.descriptors(&planes, &poses, &pb, &centers, &canon.critic_points, cfg.scene_size);
    let logits = model.critic.pair_logits(&desc, &a, &b);
    let lv = to_vec(logits.clone());
    let acc = lv.iter().zip(&y).filter(|(l, t)| (**l >= 0.0) == (**t == 1.0)).count() as f32 / y.len() as f32;
    Some((bce_logits(logits, &y), acc))
}

/// Crops of a view for the local encoder: points of the resampled cloud in
/// the crop, resampled to `n_local` (or empty).
pub fn make_crop(cfg: &Config, v: &View, pose: &Pose, batch: usize, rng: &mut Rng) -> Crop {
    let inside = crop_points(&v.cloud, pose, cfg.local.d_crop, cfg.local.crop_size);
    let idx = resample_indices(inside.len(), cfg.local.n_local, rng);
    Crop { pose: *pose, batch, pts: idx.iter().map(|&i| inside[i].to_array()).collect() }
}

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
        let (loss, cols) = crate::profile::phase("forward + loss (all)", || batch_loss(stage, step, 0, model, frozen, cfg, tc, canon, ds, dev));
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

/// Training throughput of `stage`: `steps` optimiser steps (forward,
/// backward, Adam) from `model`, timed after one warm-up step. Returns
/// (views per second, seconds to build the frozen planes / cache).
#[allow(clippy::too_many_arguments)]
pub fn throughput(
    stage: usize,
    steps: usize,
    model: &Model,
    cfg: &Config,
    tc: &TrainConfig,
    canon: &Canon,
    ds: &Dataset,
    dev: &Device,
) -> (f64, f64) {
    let t = Instant::now();
    let frozen = Frozen::new(model, cfg, tc, stage, ds, dev);
    let setup = t.elapsed().as_secs_f64();
    let mut m = model.clone();
    let mut optim = AdamConfig::new().init();
    let mut views = 0usize;
    let mut t0 = Instant::now();
    for step in 0..=steps {
        if step == 1 {
            t0 = Instant::now();
            views = 0;
        }
        if let (Some(grads), _) = step_grads(stage, step, &m, &frozen, cfg, tc, canon, ds, dev) {
            m = crate::profile::phase("Adam step", || optim.step(tc.lr_at(stage, step), m, grads));
        }
        views += tc.batch;
    }
    (views as f64 / t0.elapsed().as_secs_f64(), setup)
}

/// Where a run writes: `out/` gets the model dir, `out/logs/stage{k}.csv|png`,
/// `out/checkpoint/` (model + `state.json`).
#[derive(Serialize, Deserialize, Debug, Clone, Default, PartialEq)]
pub struct State {
    /// Stage being trained (1..=3).
    pub stage: usize,
    /// Steps done in that stage.
    pub step: usize,
    /// Wall time per stage so far (s).
    pub seconds: [f64; 3],
    /// Last running losses per stage.
    pub final_loss: [f32; 3],
    /// Process CPU time per stage so far (s; user + system, every thread, evals included).
    #[serde(default)]
    pub cpu_seconds: [f64; 3],
    /// The model's parameter ids in visiting order when the checkpoint was
    /// written: the keys of the saved optimizer state (`checkpoint/optim.bpk`),
    /// given back to the reloaded model on resume ([`with_param_ids`]).
    #[serde(default)]
    pub param_ids: Vec<u64>,
}

impl State {
    /// The start of stage `stage`.
    pub fn at_stage(stage: usize) -> Self {
        Self { stage, ..Self::default() }
    }
}

/// CPU seconds (user + system, all threads) this process has used, from
/// `/proc/self/stat`; 0 where there is no procfs (the curve then shows 0).
pub fn process_cpu_seconds() -> f64 {
    let Ok(s) = std::fs::read_to_string("/proc/self/stat") else { return 0.0 };
    // fields after the parenthesised command name: state is field 3, utime 14, stime 15
    let Some(rest) = s.rfind(')').map(|i| &s[i + 2..]) else { return 0.0 };
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = |i: usize| f.get(i - 3).and_then(|x| x.parse::<f64>().ok()).unwrap_or(0.0);
    // USER_HZ is 100 on every Linux ABI Rust targets
    (ticks(14) + ticks(15)) / 100.0
}

struct IdList(Vec<u64>);

impl burn::module::ModuleVisitor for IdList {
    fn visit_float<const D: usize>(&mut self, p: &burn::module::Param<Tensor<D>>) {
        self.0.push(p.id.val());
    }
}

struct SetIds<'a>(&'a [u64], usize);

impl burn::module::ModuleMapper for SetIds<'_> {
    fn map_float<const D: usize>(&mut self, mut p: burn::module::Param<Tensor<D>>) -> burn::module::Param<Tensor<D>> {
        if let Some(&id) = self.0.get(self.1) {
            p.id = burn::module::ParamId::from(id);
        }
        self.1 += 1;
        p
    }
}

/// The parameter ids of `model` in visiting order.
pub fn param_ids(model: &Model) -> Vec<u64> {
    let mut v = IdList(Vec::new());
    model.visit(&mut v);
    v.0
}

/// `model` with the ids of its parameters set to `ids` (visiting order), so
/// that an optimizer state saved for the model that had them applies to it.
pub fn with_param_ids(model: Model, ids: &[u64]) -> Result<Model> {
    let n = param_ids(&model).len();
    anyhow::ensure!(n == ids.len(), "the checkpoint's state names {} parameters, the model has {n}", ids.len());
    let mut m = SetIds(ids, 0);
    Ok(model.map(&mut m))
}

/// Weighted BCE with logits: `Σ wᵢ·bce(xᵢ, yᵢ) / Σ wᵢ`.
pub fn bce_logits_weighted(x: Tensor<1>, y: &[f32], w: &[f32]) -> Tensor<1> {
    let sw: f32 = w.iter().sum();
    let wt = Tensor::<1>::from_data(TensorData::new(w.iter().map(|v| v / sw).collect::<Vec<f32>>(), [w.len()]), &x.device());
    (bce_terms(x, y) * wt).sum()
}

/// Stage 2 by epochs (`TrainConfig::critic_epochs`): every unique visible
/// pair of every training view once per epoch, class-weighted, planes from a
/// cache; after each epoch the per-view critic AP on `val` decides which
/// critic is kept and when to stop. Writes `logs/stage2.csv` (per step) and
/// `logs/stage2_epochs.csv`; returns the best model, wall seconds and the
/// final running loss. When `stop` becomes true it returns [`Interrupted`]
/// before the next step (the epochs are not checkpointed).
#[allow(clippy::too_many_arguments)]
pub fn train_critic_epochs(
    mut model: Model,
    cfg: &Config,
    tc: &TrainConfig,
    canon: &Canon,
    ds: &Dataset,
    val: &Dataset,
    logs: &Path,
    dev: &Device,
    stop: &AtomicBool,
) -> Result<(Model, f64, f32)> {
    let t0 = Instant::now();
    let frozen = model.global.valid();
    let cache = PlaneCache::build(&frozen, cfg, &ds.views, 8, dev);
    let vcache = PlaneCache::build(&frozen, cfg, &val.views, 8, dev);
    let mut items: Vec<(usize, usize, bool)> = Vec::new();
    for (vi, v) in ds.views.iter().enumerate() {
        items.extend(v.pairs_pos.iter().map(|&p| (vi, p, true)));
        items.extend(v.pairs_neg.iter().map(|&p| (vi, p, false)));
    }
    let npos = items.iter().filter(|x| x.2).count().max(1);
    let nneg = (items.len() - npos).max(1);
    let (w_pos, w_neg) = (items.len() as f32 / (2.0 * npos as f32), items.len() as f32 / (2.0 * nneg as f32));
    let per_epoch = items.len().div_ceil(tc.critic_batch.max(1));
    let sched = TrainConfig { steps: [0, per_epoch * tc.critic_epochs, 0], ..tc.clone() };
    eprintln!(
        "stage 2 by epochs: {} unique pairs ({npos} positive) over {} views, {per_epoch} steps per epoch, planes cached in {:.1} s",
        items.len(),
        ds.views.len(),
        t0.elapsed().as_secs_f64()
    );
    let mut csv = std::fs::File::create(logs.join("stage2.csv"))?;
    writeln!(csv, "step,loss,acc,seconds")?;
    let mut ecsv = std::fs::File::create(logs.join("stage2_epochs.csv"))?;
    writeln!(ecsv, "epoch,val_ap,val_ap_per_view,seconds")?;
    let (ap0, apv0) = crate::metrics::critic_ap(&model, cfg, canon, val, &vcache, dev);
    writeln!(ecsv, "0,{ap0},{apv0},{:.2}", t0.elapsed().as_secs_f64())?;
    let mut best = (apv0, model.clone());
    let mut optim = AdamConfig::new().init();
    let (mut step, mut since, mut run_loss) = (0usize, 0usize, None::<f32>);
    for epoch in 1..=tc.critic_epochs {
        Rng::new(tc.seed, 2 << 32 | epoch as u64).shuffle(&mut items);
        let mut rng = Rng::new(tc.seed, 3 << 32 | epoch as u64);
        for chunk in items.chunks(tc.critic_batch.max(1)) {
            if stop.load(Ordering::SeqCst) {
                return Err(Interrupted { stage: 2, step: 0 }.into());
            }
            let mut uniq: Vec<usize> = chunk.iter().map(|x| x.0).collect();
            uniq.sort_unstable();
            uniq.dedup();
            let planes = cache.planes(&uniq, dev);
            let centers: Vec<Vec3> = uniq.iter().map(|&i| ds.views[i].center).collect();
            let (mut poses, mut pb, mut a, mut b, mut y, mut w) = (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
            for &(vi, p, lab) in chunk {
                let bi = uniq.binary_search(&vi).expect("in uniq");
                let obj = &ds.objects[ds.views[vi].object];
                let pr = obj.pairs[p];
                let (i, j) = (poses.len(), poses.len() + 1);
                poses.extend([obj.grasps[pr[0]], obj.grasps[pr[1]]]);
                pb.extend([bi, bi]);
                let (x, z) = if rng.chance(0.5) { (j, i) } else { (i, j) };
                a.push(x);
                b.push(z);
                y.push(lab as u8 as f32);
                w.push(if lab { w_pos } else { w_neg });
            }
            let desc = model.critic.descriptors(&planes, &poses, &pb, &centers, &canon.critic_points, cfg.scene_size);
            let logits = model.critic.pair_logits(&desc, &a, &b);
            let lv = to_vec(logits.clone());
            let acc = lv.iter().zip(&y).filter(|(l, t)| (**l >= 0.0) == (**t == 1.0)).count() as f32 / y.len() as f32;
            let loss = bce_logits_weighted(logits, &y, &w);
            let v = scalar(&loss);
            run_loss = Some(run_loss.map_or(v, |r| 0.98 * r + 0.02 * v));
            let grads = GradientsParams::from_grads(loss.backward(), &model);
            model = optim.step(sched.lr_at(2, step), model, grads);
            writeln!(csv, "{step},{v},{acc},{:.2}", t0.elapsed().as_secs_f64())?;
            step += 1;
        }
        let (ap, apv) = crate::metrics::critic_ap(&model, cfg, canon, val, &vcache, dev);
        writeln!(ecsv, "{epoch},{ap},{apv},{:.2}", t0.elapsed().as_secs_f64())?;
        eprintln!("stage 2 epoch {epoch}: running loss {:.4}, val AP {ap:.3}, per-view AP {apv:.3}", run_loss.unwrap_or(f32::NAN));
        if apv > best.0 {
            best = (apv, model.clone());
            since = 0;
        } else {
            since += 1;
            if since >= tc.critic_patience {
                eprintln!("stage 2: no better per-view AP for {since} epochs, keeping epoch {}", epoch - since);
                break;
            }
        }
    }
    drop(csv);
    crate::plot::plot_csv(&logs.join("stage2.csv"), &logs.join("stage2.png"))?;
    Ok((best.1, t0.elapsed().as_secs_f64(), run_loss.unwrap_or(0.0)))
}

/// A stop was requested (SIGINT / SIGTERM): the run wrote its checkpoint at
/// the end of the step it was in and returned this error. `--resume` goes on
/// from `step` of `stage` (stage 2 by epochs restarts its epochs; the stage-1
/// checkpoint before it is kept).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Interrupted {
    /// Stage the run was in.
    pub stage: usize,
    /// Steps of that stage done and checkpointed.
    pub step: usize,
}

impl std::fmt::Display for Interrupted {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "stopped on request in stage {} after step {} (checkpointed; --resume goes on from there)", self.stage, self.step)
    }
}

impl std::error::Error for Interrupted {}

/// Writes `dir/checkpoint`: the model, the optimizer state of the stage in
/// progress (`optim.bpk`; none at a stage boundary, where the next stage
/// starts a fresh Adam) and `state.json` (written last) with the model's
/// parameter ids that key the optimizer state.
pub fn write_ckpt(dir: &Path, cfg: &Config, model: &Model, st: &State, optim: Option<&ModuleOptimizer>) -> Result<()> {
    let ck = dir.join("checkpoint");
    save_dir(&ck, cfg, model)?;
    let op = ck.join("optim.bpk");
    let mut st = st.clone();
    match optim {
        Some(o) => {
            o.save(&op).map_err(|e| anyhow::anyhow!("writing {}: {e:?}", op.display()))?;
            st.param_ids = param_ids(model);
        }
        None => {
            if op.exists() {
                std::fs::remove_file(&op)?;
            }
            st.param_ids.clear();
        }
    }
    std::fs::write(ck.join("state.json"), serde_json::to_string_pretty(&st)?)?;
    Ok(())
}

/// Adam for `stage`; when `st` is inside that stage and the checkpoint in
/// `out` holds its optimizer state, that state, with `model`'s parameter ids
/// set to the ones it is keyed by (an exact resume). A resume without the
/// state says so: Adam's moments then restart.
fn stage_optimizer(out: &Path, stage: usize, st: &State, model: Model) -> Result<(Model, ModuleOptimizer)> {
    let optim = AdamConfig::new().init();
    if st.stage != stage || st.step == 0 {
        return Ok((model, optim));
    }
    let op = out.join("checkpoint").join("optim.bpk");
    if !op.exists() || st.param_ids.is_empty() {
        eprintln!(
            "warning: resuming stage {stage} at step {} without an optimizer state ({} missing): Adam's moments restart, the resume is not exact",
            st.step,
            op.display()
        );
        return Ok((model, optim));
    }
    let model = with_param_ids(model, &st.param_ids)?;
    let optim = optim.load(&op).map_err(|e| anyhow::anyhow!("reading {}: {e:?}", op.display()))?;
    Ok((model, optim))
}

/// Called after every periodic checkpoint with the model and the state
/// written (the campaign's val curve, [`crate::curve`]).
pub type CheckpointHook<'a> = &'a mut dyn FnMut(&Model, &State) -> Result<()>;

/// Runs the stages from `state` on: trains `model` in place, logs, checkpoints
/// (model, optimizer state, step: a resumed run computes what an uninterrupted
/// one would). When `stop` becomes true, the step in progress finishes, the
/// checkpoint is written and the run returns [`Interrupted`].
#[allow(clippy::too_many_arguments)]
pub fn run(
    out: &Path,
    cfg: &Config,
    tc: &TrainConfig,
    canon: &Canon,
    ds: &Dataset,
    model: Model,
    st: State,
    only: Option<usize>,
    dev: &Device,
    stop: &AtomicBool,
) -> Result<(Model, State)> {
    run_with_hook(out, cfg, tc, canon, ds, model, st, only, dev, stop, &mut |_, _| Ok(()))
}

/// [`run`] with a hook called after each periodic checkpoint.
#[allow(clippy::too_many_arguments)]
pub fn run_with_hook(
    out: &Path,
    cfg: &Config,
    tc: &TrainConfig,
    canon: &Canon,
    ds: &Dataset,
    mut model: Model,
    mut st: State,
    only: Option<usize>,
    dev: &Device,
    stop: &AtomicBool,
    hook: CheckpointHook<'_>,
) -> Result<(Model, State)> {
    let logs = out.join("logs");
    std::fs::create_dir_all(&logs)?;
    for stage in st.stage..=3 {
        if only.is_some_and(|o| o != stage) {
            continue;
        }
        let steps = tc.steps[stage - 1];
        let start = if stage == st.stage { st.step } else { 0 };
        st.stage = stage;
        let csv_path: PathBuf = logs.join(format!("stage{stage}.csv"));
        let mut csv = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&csv_path)
            .with_context(|| format!("opening {}", csv_path.display()))?;
        if start == 0 {
            csv.set_len(0)?;
            let head = match stage {
                1 => "step,loss,occ,gsp,cp,off,seconds",
                2 => "step,loss,acc,seconds",
                _ => "step,loss,seconds",
            };
            writeln!(csv, "{head}")?;
        }
        let (m, mut optim) = stage_optimizer(out, stage, &st, model)?;
        model = m;
        let frozen = Frozen::new(&model, cfg, tc, stage, ds, dev);
        let pb = ProgressBar::new(steps as u64);
        pb.set_style(
            ProgressStyle::with_template(&format!("stage {stage} {{elapsed_precise}} [{{bar:30}}] {{pos}}/{{len}} eta {{eta}} {{msg}}"))?
                .progress_chars("=> "),
        );
        pb.set_position(start as u64);
        let t0 = Instant::now();
        let base = st.seconds[stage - 1];
        let (cpu0, cpu_base) = (process_cpu_seconds(), st.cpu_seconds[stage - 1]);
        // the running loss goes on from the checkpoint's (a resume logs what the uninterrupted run would)
        let mut run_loss: Option<f32> = (start > 0 && st.final_loss[stage - 1] != 0.0).then_some(st.final_loss[stage - 1]);
        for step in start..steps {
            let (grads, cols) = step_grads(stage, step, &model, &frozen, cfg, tc, canon, ds, dev);
            if let Some(grads) = grads {
                let v = cols[0];
                run_loss = Some(match run_loss {
                    None => v,
                    Some(r) => 0.98 * r + 0.02 * v,
                });
                let line = cols.iter().map(|c| c.to_string()).collect::<Vec<_>>().join(",");
                model = optim.step(tc.lr_at(stage, step), model, grads);
                let secs = base + t0.elapsed().as_secs_f64();
                writeln!(csv, "{step},{line},{secs:.2}")?;
            }
            pb.set_message(format!("loss {:.4}", run_loss.unwrap_or(f32::NAN)));
            pb.inc(1);
            if pb.is_hidden() && (step + 1) % 250 == 0 {
                // no terminal (a log file): a plain progress line instead of the bar
                eprintln!(
                    "stage {stage} step {}/{steps} running loss {:.4} ({:.0} s)",
                    step + 1,
                    run_loss.unwrap_or(f32::NAN),
                    base + t0.elapsed().as_secs_f64()
                );
            }
            st.step = step + 1;
            st.seconds[stage - 1] = base + t0.elapsed().as_secs_f64();
            st.cpu_seconds[stage - 1] = cpu_base + (process_cpu_seconds() - cpu0);
            st.final_loss[stage - 1] = run_loss.unwrap_or(0.0); // JSON has no NaN: resume must read it back
            if stop.load(Ordering::SeqCst) {
                drop(csv);
                write_ckpt(out, cfg, &model, &st, Some(&optim))?;
                return Err(Interrupted { stage, step: st.step }.into());
            }
            if (step + 1) % tc.ckpt_every == 0 && step + 1 < steps {
                csv.flush()?;
                write_ckpt(out, cfg, &model, &st, Some(&optim))?;
                hook(&model, &st)?;
            }
        }
        pb.finish();
        drop(csv);
        crate::plot::plot_csv(&csv_path, &logs.join(format!("stage{stage}.png")))?;
        hook(&model, &st)?;
        if stage < 3 {
            st.stage = stage + 1;
            st.step = 0;
        }
        write_ckpt(out, cfg, &model, &st, None)?;
    }
    Ok((model, st))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::{occ_pools, Positive};
    use crate::fixture::fixture_config;
    use crate::weights_io::init_model;

    /// A synthetic view of `cfg.inference.n_points` random points and 200
    /// queries (even: cube, odd: near a 0.2 m cube, occupied inside it).
    fn view(cfg: &Config, seed: u64) -> View {
        let mut r = Rng::new(seed, 5);
        let c = Vec3::new(r.range(-0.2, 0.2), r.range(-0.2, 0.2), 0.3);
        let cloud: Vec<Vec3> =
            (0..cfg.inference.n_points).map(|_| c + 0.2 * Vec3::new(r.range(-1.0, 1.0), r.range(-1.0, 1.0), r.range(-1.0, 1.0))).collect();
        let occ_points: Vec<Vec3> = (0..200)
            .map(|q| {
                if q % 2 == 0 {
                    c + 0.8 * Vec3::new(r.range(-1.0, 1.0), r.range(-1.0, 1.0), r.range(-1.0, 1.0))
                } else {
                    cloud[q] + 0.01 * Vec3::X
                }
            })
            .collect();
        let occ_labels: Vec<bool> = occ_points.iter().map(|p| (*p - c).abs().max_element() < 0.2).collect();
        let (occ_cube, occ_box, occ_surface) = occ_pools(&occ_points, &occ_labels);
        View {
            object: 0,
            center: crate::geom::aabb_center(&cloud),
            gsp: vec![0; cloud.len()],
            positives: vec![Positive { point: 3, grasps: vec![0] }],
            negatives: vec![1, 2],
            cloud,
            occ_points,
            occ_labels,
            occ_cube,
            occ_box,
            occ_surface,
            pairs_pos: Vec::new(),
            pairs_neg: Vec::new(),
            crops: Vec::new(),
            observed: Vec::new(),
        }
    }

    #[test]
    fn bce_matches_the_formula() {
        let dev = Device::flex();
        let x = [-3.0f32, -0.5, 0.0, 2.0, 40.0];
        let y = [0.0f32, 1.0, 1.0, 0.0, 1.0];
        let got = bce_logits(Tensor::<1>::from_data(TensorData::new(x.to_vec(), [5]), &dev), &y)
            .into_data()
            .convert::<f32>()
            .try_to_vec::<f32>()
            .unwrap()[0];
        let want: f32 = x
            .iter()
            .zip(&y)
            .map(|(&x, &y)| {
                let p = 1.0 / (1.0 + (-x as f64).exp());
                -(y as f64 * p.max(1e-300).ln() + (1.0 - y as f64) * (1.0 - p).max(1e-300).ln())
            })
            .sum::<f64>() as f32
            / 5.0;
        assert!((got - want).abs() < 1e-5, "{got} vs {want}");
        // weights: the weighted mean of the per-item terms
        let w = [1.0f32, 3.0, 0.5, 2.0, 1.5];
        let got_w = scalar(&bce_logits_weighted(Tensor::<1>::from_data(TensorData::new(x.to_vec(), [5]), &dev), &y, &w));
        let terms: Vec<f32> = x
            .iter()
            .zip(&y)
            .map(|(&x, &y)| scalar(&bce_logits(Tensor::<1>::from_data(TensorData::new(vec![x], [1]), &dev), &[y])))
            .collect();
        let want_w = terms.iter().zip(&w).map(|(t, w)| t * w).sum::<f32>() / w.iter().sum::<f32>();
        assert!((got_w - want_w).abs() < 1e-5, "{got_w} vs {want_w}");
    }

    #[test]
    fn cosine_schedule_warms_up_then_decays_to_the_floor() {
        let tc = TrainConfig { steps: [1000, 10, 10], lr: [1e-3, 5e-4, 1e-3], ..TrainConfig::sharp() };
        assert_eq!(TrainConfig::small().lr_at(1, 777), 1e-3);
        let w = (tc.warmup * 1000.0).round() as usize; // 20
        assert!((tc.lr_at(1, 0) - 1e-3 / w as f64).abs() < 1e-12);
        assert!((tc.lr_at(1, w - 1) - 1e-3).abs() < 1e-12);
        assert!((tc.lr_at(1, w) - 1e-3).abs() < 1e-12);
        assert!((tc.lr_at(1, 999) - 1e-3 * tc.lr_min as f64).abs() < 1e-9);
        let mid = tc.lr_at(1, w + (999 - w) / 2);
        assert!((mid - 1e-3 * (1.0 + tc.lr_min as f64) / 2.0).abs() < 2e-6, "{mid}");
        for s in w..999 {
            assert!(tc.lr_at(1, s + 1) <= tc.lr_at(1, s));
        }
        assert!(TrainConfig { lr_schedule: "step".into(), ..TrainConfig::sharp() }.validate().is_err());
        assert!(TrainConfig { occ_mix: Some([0.0, 0.0, 0.0]), ..TrainConfig::sharp() }.validate().is_err());
    }

    #[test]
    fn occupancy_mix_draws_from_its_pools() {
        let cfg = fixture_config();
        let v = view(&cfg, 1);
        assert!(!v.occ_box.is_empty() && v.occ_box.len() < v.occ_cube.len(), "{} of {}", v.occ_box.len(), v.occ_cube.len());
        let tc = TrainConfig { n_occ: 400, occ_mix: Some([0.25, 0.25, 0.5]), ..TrainConfig::sharp() };
        let q = occ_queries(&v, &tc, &mut Rng::new(0, 0));
        assert_eq!(q.len(), 400);
        let in_box = q.iter().filter(|i| v.occ_box.contains(i)).count();
        let surf = q.iter().filter(|&&i| i % 2 == 1).count();
        assert_eq!(surf, 200);
        // box draws are cube queries too: at least the box share is in the box
        assert!(in_box >= 100, "{in_box}");
        // v1: uniform over the stored queries, distinct
        let q1 = occ_queries(&v, &TrainConfig { n_occ: 150, ..TrainConfig::small() }, &mut Rng::new(0, 0));
        let mut d = q1.clone();
        d.sort_unstable();
        d.dedup();
        assert_eq!(d.len(), 150);
    }

    #[test]
    fn a_yawed_view_moves_cloud_queries_and_grasps_rigidly() {
        let cfg = fixture_config();
        let v = view(&cfg, 2);
        let t = Aug::yaw_mirror_about(v.center, 0.7, false);
        let y = augmented(&v, &t);
        let g = Pose { r: glam::Mat3::from_rotation_x(0.3), t: Vec3::new(0.1, -0.2, 0.4) };
        let moved = t.grasp(&g);
        for p in [Vec3::ZERO, Vec3::X, Vec3::new(0.02, 0.05, -0.01)] {
            assert!((moved.apply(p) - t.apply(g.apply(p))).length() < 1e-6);
        }
        for (a, b) in [(0, 5), (7, 100), (3, 42)] {
            let d0 = v.cloud[a].distance(v.cloud[b]);
            assert!((y.cloud[a].distance(y.cloud[b]) - d0).abs() < 1e-5);
            assert!((y.cloud[a].z - v.cloud[a].z).abs() < 1e-6, "a yaw keeps heights");
        }
        assert!((y.occ_points[9] - t.apply(v.occ_points[9])).length() < 1e-6);
        assert_eq!(y.occ_labels, v.occ_labels);
        assert_eq!(y.center, crate::geom::aabb_center(&y.cloud));
        assert!((moved.r.determinant() - 1.0).abs() < 1e-5);
    }

    #[test]
    fn a_mirrored_grasp_is_a_rotation_that_holds_the_mirrored_contacts() {
        // a grasp closing on two contacts, with the contacts off the
        // gripper's axes so that a wrong sign would show
        let g = Pose { r: glam::Mat3::from_euler(glam::EulerRot::ZYX, 0.4, -0.9, 0.25), t: Vec3::new(0.12, -0.3, 0.45) };
        let local = [Vec3::new(-0.031, 0.128, 0.004), Vec3::new(0.027, 0.131, -0.003)];
        let contacts = local.map(|q| g.apply(q));
        let c = Vec3::new(0.05, 0.02, 0.3);
        for (yaw, mirror) in [(0.0, true), (1.1, true), (2.3, false), (0.0, false)] {
            let a = Aug::yaw_mirror_about(c, yaw, mirror);
            let h = a.grasp(&g);
            assert!((h.r.determinant() - 1.0).abs() < 1e-5, "yaw {yaw} mirror {mirror}: det {}", h.r.determinant());
            assert!((h.r.transpose() * h.r - glam::Mat3::IDENTITY).abs_diff_eq(glam::Mat3::ZERO, 1e-5));
            // each moved contact sits where the grasp's frame puts it: the
            // same depth and height, the jaw side swapped by a mirror
            let flip = if mirror { Vec3::new(-1.0, 1.0, 1.0) } else { Vec3::ONE };
            for (q, p) in local.iter().zip(contacts) {
                let got = h.r.transpose() * (a.apply(p) - h.t);
                assert!((got - *q * flip).length() < 1e-5, "yaw {yaw} mirror {mirror}: {got} vs {}", *q * flip);
            }
            // gravity stays down, the centre stays put
            assert!((a.m * Vec3::Z - Vec3::Z).length() < 1e-6);
            assert!((a.apply(c) - c).length() < 1e-6);
            assert_eq!(a.m.determinant() < 0.0, mirror);
        }
        // a mirrored view: distances and labels kept, heights kept, x reflected through the centre
        let cfg = fixture_config();
        let v = view(&cfg, 4);
        let a = Aug::yaw_mirror_about(v.center, 0.0, true);
        let m = augmented(&v, &a);
        for i in [0, 11, 57] {
            assert!((m.cloud[i].x - (2.0 * v.center.x - v.cloud[i].x)).abs() < 1e-5);
            assert_eq!((m.cloud[i].y, m.cloud[i].z), (v.cloud[i].y, v.cloud[i].z));
        }
        assert_eq!(m.occ_labels, v.occ_labels);
        assert!((m.center - v.center).length() < 1e-5, "the AABB midpoint is mirror-symmetric");
    }

    #[test]
    fn cached_planes_equal_the_frozen_encoder() {
        let cfg = fixture_config();
        let (model, _) = init_model(&cfg, 3, &Device::flex());
        let frozen = model.global.valid();
        let views: Vec<View> = (0..5).map(|s| view(&cfg, 10 + s)).collect();
        let cache = PlaneCache::build(&frozen, &cfg, &views, 2, &Device::flex());
        let idx = [4, 0, 3];
        let refs: Vec<&View> = idx.iter().map(|&i| &views[i]).collect();
        let a = to_vec(cache.planes(&idx, &Device::flex()));
        let b = to_vec(frozen_planes(&frozen, &cfg, &refs, &Device::flex()));
        assert_eq!(a.len(), b.len());
        let err = a.iter().zip(&b).map(|(x, y)| (x - y).abs()).fold(0.0f32, f32::max);
        let scale = b.iter().map(|x| x.abs()).fold(0.0f32, f32::max);
        assert!(scale > 0.0 && err <= 1e-5 * scale, "max |cache − encode| = {err} (scale {scale})");
    }

    /// Stage 1 on two synthetic views of one object with one grasp.
    fn tiny_dataset(cfg: &Config) -> Dataset {
        let g = Pose { r: glam::Mat3::IDENTITY, t: Vec3::new(0.0, 0.0, 0.3) };
        let object = crate::data::Object {
            id: "tiny".into(),
            grasps: vec![g],
            contacts: vec![[Vec3::new(-0.02, 0.0, 0.43), Vec3::new(0.02, 0.0, 0.43)]],
            pairs: Vec::new(),
            pair_fc: Vec::new(),
        };
        Dataset { root: PathBuf::new(), objects: vec![object], views: vec![view(cfg, 7), view(cfg, 8)] }
    }

    #[test]
    fn a_stop_request_checkpoints_the_step_it_ends_and_resume_goes_on_from_it() {
        let cfg = fixture_config();
        let dev = Device::flex().autodiff();
        let ds = tiny_dataset(&cfg);
        let tc = TrainConfig { steps: [6, 0, 0], batch: 1, ckpt_every: 1000, ..TrainConfig::small() };
        let out = std::env::temp_dir().join(format!("pbg-stop-test-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&out);
        let (model, canon) = init_model(&cfg, 4, &dev);
        let st = State::at_stage(1);
        // a stop already requested: the first step runs, is checkpointed, and the run ends
        let stop = AtomicBool::new(true);
        let err = run(&out, &cfg, &tc, &canon, &ds, model, st, Some(1), &dev, &stop).err().expect("the run must stop");
        assert_eq!(err.downcast_ref::<Interrupted>(), Some(&Interrupted { stage: 1, step: 1 }), "{err}");
        let saved: State = serde_json::from_str(&std::fs::read_to_string(out.join("checkpoint/state.json")).unwrap()).unwrap();
        assert_eq!((saved.stage, saved.step), (1, 1), "the checkpoint holds the step reached, not the last periodic one");
        let rows = std::fs::read_to_string(out.join("logs/stage1.csv")).unwrap().lines().count();
        assert_eq!(rows, 2, "header + one step logged");
        // resume from the checkpoint: the remaining five steps, appended to the same log
        let (_, m2, c2) = crate::weights_io::load_dir(&out.join("checkpoint"), &dev).unwrap();
        let stop = AtomicBool::new(false);
        let (_, done) = run(&out, &cfg, &tc, &c2, &ds, m2, saved, Some(1), &dev, &stop).unwrap();
        assert_eq!((done.stage, done.step), (2, 0), "stage 1 completed");
        let rows = std::fs::read_to_string(out.join("logs/stage1.csv")).unwrap().lines().count();
        assert_eq!(rows, 7, "header + six steps, none repeated");
        let _ = std::fs::remove_dir_all(&out);
    }

    /// The learning path's regression check (issue 30): stage 1 trained on
    /// one view must fit it. From the seeded init the occupancy BCE is 0.70
    /// and the total stage-1 loss 5.0; 300 steps of the shipped recipe (Adam
    /// 1e-3, batch 1) on that one view must bring the mean of the last 20
    /// logged steps below [`OVERFIT_OCC_BCE`] and [`OVERFIT_TOTAL`]. Measured
    /// 2026-12-22: 0.0001 and 0.87 (the pose terms, λ = 10, fall slower). A
    /// broken gradient, optimizer step or label path leaves the losses near
    /// their start.
    const OVERFIT_OCC_BCE: f32 = 0.01;
    const OVERFIT_TOTAL: f32 = 1.5;

    #[test]
    fn stage_one_overfits_a_single_view() {
        let cfg = Config::small();
        let dev = Device::flex().autodiff();
        let mut ds = tiny_dataset(&cfg);
        ds.views.truncate(1);
        let tc = TrainConfig { steps: [300, 0, 0], batch: 1, ckpt_every: 100_000, ..TrainConfig::small() };
        let out = std::env::temp_dir().join(format!("pbg-overfit-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&out);
        let (model, canon) = init_model(&cfg, 0, &dev);
        let never = AtomicBool::new(false);
        run(&out, &cfg, &tc, &canon, &ds, model, State::at_stage(1), Some(1), &dev, &never).unwrap();
        let csv = std::fs::read_to_string(out.join("logs/stage1.csv")).unwrap();
        let rows: Vec<Vec<f32>> = csv.lines().skip(1).map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect();
        assert_eq!(rows.len(), 300);
        // columns: step, loss, occ, gsp, cp, off, seconds; the mean of the last 20 steps
        let tail = |c: usize| rows[280..].iter().map(|r| r[c]).sum::<f32>() / 20.0;
        let (first_occ, occ, total) = (rows[0][2], tail(2), tail(1));
        eprintln!("overfit: occ BCE {first_occ:.3} -> {occ:.4}, total {:.3} -> {total:.4}", rows[0][1]);
        assert!(first_occ > 0.5, "the init starts near ln 2, got {first_occ}");
        assert!(occ < OVERFIT_OCC_BCE, "occupancy BCE after 300 steps on one view: {occ} (bound {OVERFIT_OCC_BCE})");
        assert!(total < OVERFIT_TOTAL, "total stage-1 loss after 300 steps on one view: {total} (bound {OVERFIT_TOTAL})");
        let _ = std::fs::remove_dir_all(&out);
    }

    /// Every learned tensor of a model, by name, as bits.
    fn bits(m: &Model) -> Vec<(String, Vec<u32>)> {
        m.save().into_iter().map(|(n, t)| (n, t.data.iter().map(|x| x.to_bits()).collect())).collect()
    }

    #[test]
    fn an_interrupted_and_resumed_run_equals_the_uninterrupted_one_bit_for_bit() {
        for threads in [1, 2] {
            exact_resume(threads);
        }
    }

    fn exact_resume(threads: usize) {
        let cfg = fixture_config();
        let dev = Device::flex().autodiff();
        let ds = tiny_dataset(&cfg);
        // stage 1 and stage 3 (the two per-step stages with an optimizer), two checkpoints inside stage 1
        let tc = TrainConfig { steps: [7, 0, 3], batch: 2, ckpt_every: 3, threads, ..TrainConfig::small() };
        let dir = |k: &str| std::env::temp_dir().join(format!("pbg-exact-{k}-{threads}-{}", std::process::id()));
        let (a, b) = (dir("a"), dir("b"));
        let _ = (std::fs::remove_dir_all(&a), std::fs::remove_dir_all(&b));
        let (m0, canon) = init_model(&cfg, 4, &dev);
        let never = AtomicBool::new(false);
        let (straight, st_a) = run(&a, &cfg, &tc, &canon, &ds, m0.clone(), State::at_stage(1), None, &dev, &never).unwrap();
        // the same run stopped after step 4 of stage 1 (between periodic checkpoints), then resumed as a new
        // process would: the model and the optimizer state come back from the files only
        // a fresh run into `b`, asked to stop by the hook at step 3's checkpoint: it ends after step 4
        let interrupted = || -> anyhow::Error {
            let _ = std::fs::remove_dir_all(&b);
            let (m0, _) = init_model(&cfg, 4, &dev);
            let stop = AtomicBool::new(false);
            let mut stopper = |_: &Model, s: &State| -> Result<()> {
                if s.stage == 1 && s.step == 3 {
                    stop.store(true, Ordering::SeqCst);
                }
                Ok(())
            };
            run_with_hook(&b, &cfg, &tc, &canon, &ds, m0, State::at_stage(1), None, &dev, &stop, &mut stopper).err().unwrap()
        };
        let err = interrupted();
        assert_eq!(err.downcast_ref::<Interrupted>(), Some(&Interrupted { stage: 1, step: 4 }), "{err}");
        assert!(b.join("checkpoint/optim.bpk").exists(), "a mid-stage checkpoint holds the optimizer state");
        let saved: State = serde_json::from_str(&std::fs::read_to_string(b.join("checkpoint/state.json")).unwrap()).unwrap();
        assert!(!saved.param_ids.is_empty());
        let (_, m_ck, c_ck) = crate::weights_io::load_dir(&b.join("checkpoint"), &dev).unwrap();
        let stop = AtomicBool::new(false);
        let (resumed, st_b) = run(&b, &cfg, &tc, &c_ck, &ds, m_ck, saved, None, &dev, &stop).unwrap();
        assert_eq!((st_a.stage, st_a.step), (st_b.stage, st_b.step));
        assert_eq!(st_a.final_loss, st_b.final_loss, "the running losses agree");
        assert!(bits(&straight) == bits(&resumed), "the resumed run's weights differ from the uninterrupted run's");
        // the logged losses agree step for step
        let strip = |p: &Path| -> Vec<String> {
            std::fs::read_to_string(p).unwrap().lines().map(|l| l.rsplit_once(',').map(|x| x.0.to_string()).unwrap_or_default()).collect()
        };
        for f in ["logs/stage1.csv", "logs/stage3.csv"] {
            assert_eq!(strip(&a.join(f)), strip(&b.join(f)), "{f}");
        }
        // without the optimizer state the resume is not exact (so the test above can see a difference)
        let _ = interrupted();
        std::fs::remove_file(b.join("checkpoint/optim.bpk")).unwrap();
        let saved: State = serde_json::from_str(&std::fs::read_to_string(b.join("checkpoint/state.json")).unwrap()).unwrap();
        let (_, m_ck, c_ck) = crate::weights_io::load_dir(&b.join("checkpoint"), &dev).unwrap();
        let stop = AtomicBool::new(false);
        let (restarted, _) = run(&b, &cfg, &tc, &c_ck, &ds, m_ck, saved, None, &dev, &stop).unwrap();
        assert!(bits(&straight) != bits(&restarted), "a resume that restarts Adam must differ");
        let _ = (std::fs::remove_dir_all(&a), std::fs::remove_dir_all(&b));
    }

    /// Every gradient `g` holds for `model`'s parameters, in visiting order.
    fn grad_values(model: &Model, g: &GradientsParams) -> Vec<f32> {
        struct V<'a>(&'a GradientsParams, Vec<f32>);
        impl burn::module::ModuleVisitor for V<'_> {
            fn visit_float<const D: usize>(&mut self, p: &burn::module::Param<Tensor<D>>) {
                if let Some(t) = self.0.get::<D>(p.id) {
                    self.1.extend(t.into_data().convert::<f32>().try_to_vec::<f32>().unwrap());
                }
            }
        }
        let mut v = V(g, Vec::new());
        model.visit(&mut v);
        v.1
    }

    /// `threads` = 2: each shard on its own thread against a fork of the
    /// model gives the mean of the shards' gradients computed one after the
    /// other on the model itself; the step is the same every time it runs;
    /// and the shards are different draws (shard 0 is the one-thread batch's
    /// stream).
    #[test]
    fn a_sharded_step_averages_its_shards_gradients_deterministically() {
        let cfg = fixture_config();
        let dev = Device::flex().autodiff();
        let ds = tiny_dataset(&cfg);
        let (model, canon) = init_model(&cfg, 4, &dev);
        let tc = TrainConfig { batch: 2, threads: 2, yaw_aug: true, ..TrainConfig::small() };
        tc.validate().unwrap();
        let frozen = Frozen::new(&model, &cfg, &tc, 1, &ds, &dev);
        let (g1, c1) = step_grads(1, 3, &model, &frozen, &cfg, &tc, &canon, &ds, &dev);
        let (g2, c2) = step_grads(1, 3, &model, &frozen, &cfg, &tc, &canon, &ds, &dev);
        let (v1, v2) = (grad_values(&model, &g1.unwrap()), grad_values(&model, &g2.unwrap()));
        assert!(!v1.is_empty());
        assert_eq!(v1.iter().map(|x| x.to_bits()).collect::<Vec<_>>(), v2.iter().map(|x| x.to_bits()).collect::<Vec<_>>(), "not deterministic");
        assert_eq!(c1, c2);
        // the same two shards one after the other, on the model itself
        let mut acc = burn::optim::GradientsAccumulator::<Model>::new();
        let mut cols = Vec::new();
        for k in 0..2 {
            let (l, c) = batch_loss(1, 3, k, &model, &frozen, &cfg, &tc, &canon, &ds, &dev);
            acc.accumulate(&model, GradientsParams::from_grads((l.unwrap() / 2.0).backward(), &model));
            cols.push(c);
        }
        assert_ne!(cols[0], cols[1], "the two shards drew the same batch");
        let seq = grad_values(&model, &acc.grads());
        assert_eq!(seq.len(), v1.len());
        let scale = seq.iter().fold(0f32, |m, x| m.max(x.abs()));
        let diff = seq.iter().zip(&v1).fold(0f32, |m, (a, b)| m.max((a - b).abs()));
        assert!(diff <= 1e-5 * scale, "threaded vs sequential gradients differ by {diff} (scale {scale})");
        let mean: Vec<f32> = cols[0].iter().zip(&cols[1]).map(|(a, b)| (a + b) / 2.0).collect();
        assert_eq!(c1, mean, "the logged columns are the shards' mean");
        // threads must divide the batch
        assert!(TrainConfig { batch: 3, threads: 2, ..TrainConfig::small() }.validate().is_err());
    }
}
