//! `config.json`: every hyper-parameter of the network (SPEC §3), the inference
//! and refinement settings (SPEC §4–5) and the gripper model (SPEC §6).
//!
//! [`Config::small`] is the default that trains on a 2-core machine;
//! [`Config::paper`] is the paper's scale (2048 points, 64² planes, c_dim 32,
//! U-Net depth 4). Every field has a default, so a config file may list only
//! what differs.

use serde::{Deserialize, Serialize};

use crate::geometry::gripper::GripperConfig;

/// Architecture of one encoder family (`global` or `local`): VN point encoder,
/// U-Net and occupancy decoder. Both encoders share it except the plane resolution.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct NetConfig {
    /// VN hidden vector channels `h`.
    pub vn_hidden: usize,
    /// VN resnet blocks (≥ 1).
    pub n_blocks: usize,
    /// Vector channels out of `fc_c`; `c_dim = 3 · c_vec`.
    pub c_vec: usize,
    /// U-Net depth D (levels).
    pub unet_depth: usize,
    /// U-Net start filters F.
    pub unet_filters: usize,
    /// Decoder hidden width H.
    pub dec_hidden: usize,
    /// Decoder ResnetBlockFC count B.
    pub dec_blocks: usize,
}

impl NetConfig {
    /// Scalar feature channels `c_dim = 3 · c_vec`.
    pub fn c_dim(&self) -> usize {
        3 * self.c_vec
    }
}

impl Default for NetConfig {
    fn default() -> Self {
        Self { vn_hidden: 16, n_blocks: 3, c_vec: 8, unet_depth: 3, unet_filters: 16, dec_hidden: 32, dec_blocks: 3 }
    }
}

/// Grasp generation module (SPEC §3.4).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct GraspConfig {
    /// Query points per contact (the first offset is 0).
    pub n_queries: usize,
    /// Radius of the query ball (m).
    pub query_radius: f32,
    /// Width of `proj` per query.
    pub g_lat: usize,
    /// Hidden width of each head.
    pub head_hidden: usize,
}

impl Default for GraspConfig {
    fn default() -> Self {
        Self { n_queries: 30, query_radius: 0.04, g_lat: 8, head_hidden: 128 }
    }
}

/// Dual-grasp critic (SPEC §3.5).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct CriticConfig {
    /// Query points in the gripper's closing region.
    pub n_queries: usize,
    /// Width of `proj` per query.
    pub f_lat: usize,
    /// Hidden widths of the pair MLP.
    pub hidden: [usize; 2],
}

impl Default for CriticConfig {
    fn default() -> Self {
        Self { n_queries: 30, f_lat: 8, hidden: [256, 128] }
    }
}

/// Local encoder crop (SPEC §3.6).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct LocalConfig {
    /// Side of the crop cube (m).
    pub crop_size: f32,
    /// Crop centre along the approach axis from the palm (m); default depth − 0.03.
    pub d_crop: f32,
    /// Points per crop (SPEC default 512, kept by [`Config::paper`]; the small
    /// config uses 256 so that the 12 × 4 MPPI refinement of up to 200 grasps
    /// fits a CPU adapter's budget — it is the largest cost of the pipeline).
    pub n_local: usize,
    /// Local plane resolution R_l.
    pub plane_res: usize,
    /// Add the global residual (false = the paper's "No Residual" ablation).
    pub residual: bool,
}

impl Default for LocalConfig {
    fn default() -> Self {
        Self { crop_size: 0.24, d_crop: 0.10, n_local: 256, plane_res: 8, residual: true }
    }
}

/// Where the local refinement scores its samples.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum LocalField {
    /// Every sample re-encodes its own crop (the paper, SPEC §5).
    #[default]
    #[serde(alias = "per-sample")]
    PerSample,
    /// One crop per grasp per iteration, at the current mean `G·exp(μ)`; every
    /// sample's gripper points are moved into that crop's frame and scored in
    /// its field (about `samples`× fewer local encodes).
    #[serde(alias = "per-iteration")]
    PerIteration,
}

/// What the engine returns when no pair passes validation at its refined poses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum Fallback {
    /// Nothing (the paper): the result says why.
    #[default]
    None,
    /// The pairs that pass the same validation at their unrefined poses
    /// (occupancy in the crop at the unrefined pose, the cloud check there),
    /// best first, flagged by [`crate::pipeline::GraspResult::fallback`].
    /// Only when *no* refined pair passes: mixing unrefined pairs into a view
    /// that has refined ones lowered scene success on val
    /// (docs/eval/runs/2026-12-21-recalibration_val96/).
    Unrefined,
}

/// How candidate pairs are ranked (SPEC §4 step 4).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum Pairing {
    /// The dual-grasp critic (the paper).
    #[default]
    Critic,
    /// The physics pair score ([`PhysicsConfig`]); the critic breaks ties.
    Physics,
    /// The critic's score times the physics score.
    Both,
    /// The learned pair ranker (`shaders/pair_rank.wgsl`, weights in the model
    /// directory's `ranker.safetensors`): an MLP on the pair's geometry about the
    /// estimated centre of mass and its physics score, trained on pairs of the
    /// engine's predicted candidates labelled on the true objects.
    Learned,
}

/// The physics pair score: DG16M's force test on predicted contacts under a
/// few centres of mass estimated from the decoded global occupancy.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct PhysicsConfig {
    /// Object mass assumed by the force test (kg; DG16M: 6).
    pub mass: f32,
    /// Friction coefficient μ.
    pub friction: f32,
    /// Bound on each contact force (N).
    pub max_force: f32,
    /// Solver iterations.
    pub iters: u32,
    /// Pass threshold on the residual, relative to the weight (1e-2 matches
    /// Clarabel's labels at 99 %; 0 with `soft` > 0 ranks by the residual itself).
    pub tau: f32,
    /// A centre counts `exp(−excess / (soft·m·g))` where the residual exceeds
    /// `tau·m·g` (0 = hard pass/fail). The default (τ 0, soft 0.02) scores every
    /// centre by `exp(−‖r‖ / (0.02 m g))`: chosen on val, it ranks better than the
    /// hard share (top-100 FC 15.2 % against 13.7 %).
    pub soft: f32,
    /// Where the centre-of-mass estimate comes from: the centre of the
    /// cloud's bounding box (`box`, the default: median error 0.5 cm on val
    /// against 2.8 cm) or the mean of the occupied points of the decoded
    /// global occupancy on a grid (`occupancy`, the estimate before
    /// 2026-12-21, which `weights/v1*`'s rankers were trained with).
    pub com_estimate: ComEstimateSource,
    /// Occupancy grid per axis over the scene cube for the centre of mass (`com_estimate = occupancy`).
    pub com_grid: usize,
    /// Horizontal offset (m) of the four extra centres of mass (±x, ±y) around
    /// the estimate (0 = the estimate only). Vertical offsets cannot change the
    /// test: gravity's torque about a centre does not depend on its height.
    pub com_offset: f32,
    /// Weight of the estimate among the five centres (the rest share 1 − this).
    pub com_weight: f32,
    /// Occupancy samples along each grasp's closing line (contact search).
    pub line_samples: usize,
    /// Where the contacts come from: the occupancy along the closing line,
    /// falling back to the predicted width (`field`), or the width only (`width`).
    pub contacts: PhysicsContacts,
    /// Occupied above this global-decoder logit (contacts and centre of mass).
    pub occ_logit: f32,
    /// Top pairs kept when this score ranks them (`pairing = physics | both`),
    /// in place of `k_pairs`: its best pairs share few grasps, and when those fail
    /// the occupancy validation a view returns nothing, so it keeps more (val:
    /// scene success 4.6 % with 200, 7.0 % with 1000). More unique grasps are
    /// then refined (at most `n_candidates`).
    pub k_pairs: usize,
    /// A known centre of mass (world, m): used instead of the estimate (the
    /// offsets still apply). The evaluator's `--oracle-com` sets the true one.
    pub com: Option<[f32; 3]>,
}

/// Where the physics pair score's centre-of-mass estimate comes from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum ComEstimateSource {
    /// The horizontal centre of the observed cloud's bounding box (the scene
    /// centre): no decoding.
    #[default]
    Box,
    /// The mean of the grid points the global occupancy marks occupied
    /// (logit > `occ_logit`); the cloud's mean when none is.
    Occupancy,
}

/// Contacts of the physics pair score.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum PhysicsContacts {
    /// First occupied point from each finger along the closing line; the
    /// predicted width where the line has none.
    #[default]
    Field,
    /// The grasp centre ∓ half the predicted width along the baseline.
    Width,
    /// As `field`, but a grasp whose closing line has no occupied sample gets
    /// no contacts: it closes on nothing, and every pair with it scores 0.
    #[serde(rename = "field_only")]
    FieldOnly,
}

impl Default for PhysicsConfig {
    fn default() -> Self {
        Self {
            mass: 6.0,
            friction: 0.4,
            max_force: 60.0,
            iters: 64,
            tau: 0.0,
            soft: 0.02,
            com_estimate: ComEstimateSource::Box,
            com_grid: 32,
            com_offset: 0.03,
            com_weight: 0.2,
            line_samples: 24,
            contacts: PhysicsContacts::FieldOnly,
            occ_logit: 0.0,
            k_pairs: 1000,
            com: None,
        }
    }
}

/// Which refinement runs (SPEC §4 ablations).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum Refine {
    /// MPPI on the local occupancy (the method).
    Local,
    /// MPPI on the global decoder.
    Global,
    /// No refinement.
    None,
}

/// Inference pipeline and MPPI settings (SPEC §4–5); overridable per call.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct InferenceConfig {
    /// Points after resampling.
    pub n_points: usize,
    /// Graspability threshold.
    pub grasp_threshold: f32,
    /// Farthest-point-sampled candidates.
    pub n_candidates: usize,
    /// Minimum distance between the two grasp centres of a pair (m).
    pub min_pair_distance: f32,
    /// Pairs kept after pairing.
    pub k_pairs: usize,
    /// How candidate pairs are ranked.
    pub pairing: Pairing,
    /// The physics pair score (`pairing = physics | both`).
    pub physics: PhysicsConfig,
    /// Pairs returned.
    pub n_pairs_out: usize,
    /// Refinement mode.
    pub refine: Refine,
    /// Where `refine = local` scores its samples (default: per sample, the paper).
    pub local_field: LocalField,
    /// MPPI samples per grasp per iteration.
    pub mppi_samples: usize,
    /// MPPI iterations.
    pub mppi_iters: usize,
    /// Initial translation std-dev in the grasp frame (m).
    pub sigma_t: [f32; 3],
    /// Initial rotation std-dev (rad).
    pub sigma_r: [f32; 3],
    /// Cost weight of outer-point occupancy.
    pub w_free: f32,
    /// Cost weight of missing inner contact.
    pub w_contact: f32,
    /// Cost weight of |ξ|².
    pub w_reg: f32,
    /// Cost weight of the collision term: the mean occupancy of the `k_outer`
    /// most occupied outer points (0 = off, the paper's cost).
    pub w_collide: f32,
    /// Outer points in the collision term (1 = the max).
    pub k_outer: usize,
    /// K of the contact term: the K-th most occupied inner point must be
    /// occupied (0 = `N_i / 4`, SPEC §5's default; the paper leaves K open).
    pub k_inner: usize,
    /// Move every final pose back along its approach by this much (m) after
    /// refinement, before validation (0 = off, the paper). Refinement drives
    /// the palm into the object, but a uniform standoff loses more FC than it
    /// saves in collisions (1 cm halves FC on val: docs/eval/runs/2026-12-21-refine_depth_val_v2/).
    pub standoff: f32,
    /// MPPI temperature λ.
    pub lambda: f32,
    /// Covariance decay per iteration.
    pub sigma_decay: f32,
    /// Validation: max outer occupancy.
    pub max_outer_occ: f32,
    /// Validation: required max inner occupancy.
    pub min_inner_occ: f32,
    /// Validation by the observed cloud: keep a grasp only if at most this many
    /// of the (resampled, distinct) input points lie inside its open gripper's
    /// boxes at its final pose (`None`: no cloud check, the paper).
    pub max_cloud_hits: Option<u32>,
    /// Grow the gripper's boxes by this much per side (m) for the cloud check
    /// and the cloud cost term (negative shrinks them, tolerating sensor noise).
    pub cloud_margin: f32,
    /// MPPI cost weight per observed point inside the gripper's boxes (0 = off,
    /// the paper's cost).
    pub w_cloud: f32,
    /// The palm's box in the cloud check and the cloud cost reaches this far
    /// (m) in front of the palm face, toward the fingers: observed points
    /// just in front of the palm count as hits (0 = the body only). The
    /// local field cannot place the palm to the 5 mm between its face and the
    /// first inner points; the cloud can (docs/eval/runs/2026-12-21-refine_depth_val_v2/).
    pub palm_margin: f32,
    /// What to return when no pair passes validation after refinement
    /// (`refine = local | global`; with `refine = none` there is nothing to fall back to).
    pub fallback: Fallback,
    /// After a refinement, keep a pair only if it also passes validation at
    /// its unrefined poses (the same occupancy thresholds, read in the crop at
    /// the unrefined pose, and the cloud check there); the pair is still
    /// returned at its refined poses. Refinement lowers the very occupancies
    /// the check reads, so at the refined poses alone the check passes grasps
    /// that collide (docs/eval/runs/2026-12-22-validate_both_val96/). Off: the paper.
    pub validate_unrefined: bool,
    /// Seed of the counter-based RNG.
    pub seed: u64,
}

impl Default for InferenceConfig {
    fn default() -> Self {
        Self {
            n_points: 2048,
            grasp_threshold: 0.8,
            n_candidates: 200,
            min_pair_distance: 0.1,
            k_pairs: 200,
            pairing: Pairing::Critic,
            physics: PhysicsConfig::default(),
            n_pairs_out: 100,
            refine: Refine::Local,
            local_field: LocalField::PerSample,
            mppi_samples: 12,
            mppi_iters: 4,
            sigma_t: [0.01, 0.01, 0.005],
            sigma_r: [0.05, 0.05, 0.05],
            w_free: 1.0,
            w_contact: 1.0,
            w_reg: 1.0,
            w_collide: 0.0,
            k_outer: 1,
            k_inner: 0,
            standoff: 0.0,
            lambda: 0.05,
            sigma_decay: 0.9,
            max_outer_occ: 0.2,
            min_inner_occ: 0.7,
            max_cloud_hits: None,
            cloud_margin: 0.0,
            w_cloud: 0.0,
            palm_margin: 0.0,
            fallback: Fallback::None,
            validate_unrefined: false,
            seed: 0,
        }
    }
}

/// The whole `config.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct Config {
    /// Free-form name (e.g. "small").
    pub name: String,
    /// Normalization scale of the object frame (m).
    pub scene_size: f32,
    /// Global plane resolution R.
    pub plane_res: usize,
    /// Architecture shared by `global.*` and `local.*`.
    pub net: NetConfig,
    /// Grasp module.
    pub grasp: GraspConfig,
    /// Critic.
    pub critic: CriticConfig,
    /// Local encoder crop.
    pub local: LocalConfig,
    /// Inference settings.
    pub inference: InferenceConfig,
    /// Gripper model.
    pub gripper: GripperConfig,
}

impl Default for Config {
    fn default() -> Self {
        Self::small()
    }
}

impl Config {
    /// The default: small enough to train on 2 CPU cores in about an hour.
    pub fn small() -> Self {
        Self {
            name: "small".into(),
            scene_size: 1.6,
            plane_res: 32,
            net: NetConfig::default(),
            grasp: GraspConfig::default(),
            critic: CriticConfig::default(),
            local: LocalConfig::default(),
            inference: InferenceConfig::default(),
            gripper: GripperConfig::default(),
        }
    }

    /// `small` with sharper fields (issue 11): 64² global planes (2.5 cm
    /// cells for the 1.6 m scene) and 16² local planes (1.5 cm cells for the
    /// 0.24 m crop), the rest unchanged.
    pub fn sharp() -> Self {
        Self { name: "sharp".into(), plane_res: 64, local: LocalConfig { plane_res: 16, ..LocalConfig::default() }, ..Self::small() }
    }

    /// A named config: `small`, `sharp` or `paper`.
    pub fn named(name: &str) -> Option<Self> {
        match name {
            "small" => Some(Self::small()),
            "sharp" => Some(Self::sharp()),
            "paper" => Some(Self::paper()),
            _ => None,
        }
    }

    /// The paper's scale, for a machine with a GPU.
    pub fn paper() -> Self {
        Self {
            name: "paper".into(),
            plane_res: 64,
            net: NetConfig { vn_hidden: 32, n_blocks: 5, c_vec: 11, unet_depth: 4, unet_filters: 32, dec_hidden: 32, dec_blocks: 5 },
            grasp: GraspConfig { g_lat: 16, head_hidden: 256, ..GraspConfig::default() },
            critic: CriticConfig { f_lat: 16, ..CriticConfig::default() },
            local: LocalConfig { plane_res: 32, n_local: 512, ..LocalConfig::default() },
            ..Self::small()
        }
    }

    /// Check the combination is usable; the message says which field is wrong.
    pub fn validate(&self) -> Result<(), String> {
        let n = &self.net;
        let pow = 1usize << n.unet_depth.saturating_sub(1);
        if n.vn_hidden == 0 || n.n_blocks == 0 || n.c_vec == 0 || n.unet_depth == 0 || n.unet_filters == 0 || n.dec_hidden == 0 {
            return Err("net: every size must be ≥ 1".into());
        }
        for (what, r) in [("plane_res", self.plane_res), ("local.plane_res", self.local.plane_res)] {
            if r < 2 || r % pow != 0 {
                return Err(format!("{what} = {r} must be ≥ 2 and divisible by 2^(unet_depth-1) = {pow}"));
            }
        }
        if !(self.scene_size > 0.0) || !(self.local.crop_size > 0.0) {
            return Err("scene_size and local.crop_size must be > 0".into());
        }
        if self.grasp.n_queries == 0 || self.critic.n_queries == 0 || self.local.n_local == 0 {
            return Err("grasp.n_queries, critic.n_queries and local.n_local must be ≥ 1".into());
        }
        self.gripper.validate()
    }
}
