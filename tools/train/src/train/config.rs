//! The trainer's recipe: [`TrainConfig`] and its named presets (`small`,
//! `sharp`, `paper`), the learning-rate schedule and the checks of a JSON recipe.

use anyhow::Result;
use serde::{Deserialize, Serialize};

/// Hyper-parameters of the trainer (not of the network: those are [`Config`](partialbigrasp::model::config::Config)).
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
    /// Graspability negatives per view: 0 draws as many as the view's
    /// positives (`n_gsp / 4` when it has none), so every view is balanced;
    /// N > 0 draws N whatever the positives, so a view with few graspable
    /// points (a closed box) weighs its negatives more than one with many.
    /// The loss gives each class half the weight over the batch either way
    /// (`gsp_weights` "balanced").
    pub gsp_negatives: usize,
    /// Graspability BCE weights: "balanced" gives each class half the weight
    /// over the batch, which teaches every view a 50 % prior whatever its
    /// shape; "prior" weighs each drawn point by the number of its view's
    /// points of its class that it stands for, positives scaled by the
    /// training set's negatives-to-positives ratio
    /// ([`Dataset::graspable_odds`](crate::data::Dataset::graspable_odds)),
    /// so the average view stays balanced while a closed box, with a tenth of
    /// the average share of graspable points, keeps that share in the loss.
    pub gsp_weights: String,
    /// Hard graspability negatives: 0 draws the negatives at random (the
    /// draw of `gsp_negatives`); K ≥ 2 draws K times as many at random, scores
    /// them with the graspability head in the same forward, and keeps half
    /// of the draw at random and the other half as the highest-scored of the
    /// rest ([`pick_hard_negatives`](crate::train::stage1::pick_hard_negatives)), so the loss sees the
    /// negatives the head confuses (a closed box's flat faces) beside a
    /// random sample that keeps its prior.
    pub gsp_hard: usize,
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
    /// reversed so they stay right-handed ([`Aug::grasp`](crate::geom::Aug::grasp)). Without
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
            gsp_negatives: 0,
            gsp_weights: "balanced".into(),
            gsp_hard: 0,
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
        anyhow::ensure!(matches!(self.gsp_weights.as_str(), "balanced" | "prior"), "gsp_weights {:?}: balanced or prior", self.gsp_weights);
        anyhow::ensure!(self.gsp_hard != 1, "gsp_hard 1: 0 (random negatives) or a pool factor ≥ 2");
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
