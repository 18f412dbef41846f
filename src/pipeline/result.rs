//! What the pipeline returns.
use serde::Serialize;

/// One refined grasp of a pair (world frame, SPEC §1 gripper frame).
#[derive(Clone, Debug, Serialize, PartialEq, schemars::JsonSchema)]
pub struct Grasp {
    /// 4×4 row-major pose: columns of R are baseline, approach, baseline × approach; t at the palm.
    pub pose: [[f32; 4]; 4],
    /// Opening width (m): 2·|predicted offset|, at most the gripper's max width.
    pub width: f32,
    /// Graspability p_g of the contact it came from.
    pub graspability: f32,
    /// Refinement cost J at the initial pose.
    pub cost_before: f32,
    /// Refinement cost J at the refined pose.
    pub cost_after: f32,
    /// Max predicted occupancy at the outer (collision) points, refined pose.
    pub max_outer_occupancy: f32,
    /// Max predicted occupancy at the inner (contact) points, refined pose.
    pub max_inner_occupancy: f32,
    /// Observed (distinct, resampled) cloud points inside the open gripper's
    /// boxes at the refined pose, grown by `cloud_margin`: a seen collision.
    pub cloud_hits: usize,
    /// Observed cloud points between the open fingers at the refined pose.
    pub cloud_between: usize,
    /// Index of the contact in the resampled cloud.
    pub contact_index: usize,
}

impl Grasp {
    /// The grasp centre (TCP) in the world: the palm origin plus `depth` along
    /// the approach axis, i.e. the pose applied to the gripper point (0, depth, 0).
    pub fn tcp(&self, depth: f32) -> [f32; 3] {
        std::array::from_fn(|i| self.pose[i][3] + depth * self.pose[i][1])
    }
}

/// The physics pair score's centre-of-mass estimate (`pairing = physics | both`).
#[derive(Clone, Debug, Serialize, PartialEq, schemars::JsonSchema)]
pub struct ComEstimate {
    /// Horizontal position (world x, y; m; its height does not matter to the force test).
    pub xy: [f32; 2],
    /// Where it comes from: `box` (the observed cloud's bounding-box centre) or
    /// `occupancy` (the mean of the occupied grid points of the decoded global field).
    pub source: crate::model::config::ComEstimateSource,
    /// Grid points the decoder called occupied (0 for `box`).
    pub occupied_points: usize,
    /// Nothing was occupied: the cloud's mean was used instead.
    pub fallback: bool,
}

/// A bimanual grasp pair.
#[derive(Clone, Debug, Serialize, PartialEq, schemars::JsonSchema)]
pub struct GraspPair {
    /// Pair score: the critic's symmetric score in [0, 1] (`pairing = critic`); the
    /// physics score (over the tested centres of mass, weighted: 1 where DG16M's
    /// force test holds, `exp(−excess residual / (soft·m·g))` where it fails) plus
    /// 10⁻³ × the critic's (`physics`); or the two multiplied (`both`).
    pub score: f32,
    /// First grasp.
    pub a: Grasp,
    /// Second grasp.
    pub b: Grasp,
}

/// How many items each stage kept.
#[derive(Clone, Debug, Default, Serialize, PartialEq, schemars::JsonSchema)]
pub struct StageCounts {
    /// Contacts with p_g above the threshold.
    pub graspable_contacts: usize,
    /// Candidates after farthest-point sampling.
    pub candidates: usize,
    /// Pairs kept after pairing (the top `k_pairs`, or `physics.k_pairs`, of those far enough apart).
    pub top_pairs: usize,
    /// Unique grasps refined.
    pub refined_grasps: usize,
    /// Pairs whose two grasps pass the occupancy validation (before the final cut).
    pub valid_pairs: usize,
}

/// What produced a result, so that it can be reproduced: the engine's version,
/// the weights' identity and every effective inference setting (the seed among them).
#[derive(Clone, Debug, Serialize, PartialEq, schemars::JsonSchema)]
pub struct Settings {
    /// `CARGO_PKG_VERSION` of the engine.
    pub engine_version: String,
    /// [`crate::pipeline::Engine::weights_sha256`].
    pub weights_sha256: String,
    /// The inference settings the call ran with (the model's config.json with
    /// the call's overrides applied).
    pub inference: crate::model::config::InferenceConfig,
}

/// The pipeline's answer for one scene.
#[derive(Clone, Debug, Serialize)]
pub struct GraspResult {
    /// What produced it (set by [`crate::pipeline::Engine::grasp`]).
    pub settings: Option<Settings>,
    /// Pairs, best first.
    pub pairs: Vec<GraspPair>,
    /// Per-stage counts.
    pub counts: StageCounts,
    /// Why fewer pairs than requested came out, if so, or that the pairs are
    /// the unrefined fallback.
    pub reason: Option<String>,
    /// `fallback = unrefined` ran: no pair passed validation at its refined
    /// poses, and these pairs are at their unrefined poses (their `cost_after`
    /// and occupancies are the unrefined ones).
    pub fallback: bool,
    /// Per-stage wall time (s) when the engine times its stages (it then waits
    /// for the device at every stage boundary: [`crate::pipeline::Engine::with_stage_timing`]);
    /// otherwise one entry, `total`, the whole scene's wall time.
    pub timings: Vec<(String, f64)>,
    /// Dispatches, submits and host waits per stage, on a device (`None` on the CPU path).
    pub dispatch: Option<Vec<(String, crate::gpu::Counts)>>,
    /// Per-stage device time (s): the sum of every kernel's time between its
    /// timestamps, when the engine was made with timing on and the adapter has
    /// timestamp queries ([`crate::pipeline::Engine::with_device_timing`]).
    pub device_times: Option<Vec<(String, f64)>>,
    /// What ran.
    pub device: String,
    /// Points in the input cloud.
    pub input_points: usize,
    /// MPPI samples evaluated (grasps × samples × iterations).
    pub mppi_samples: usize,
    /// Refinement mode that ran.
    pub refine: String,
    /// Pairing mode that ran (`critic`, `physics`, `both`).
    pub pairing: String,
    /// The centre-of-mass estimate of the physics pair score, when it ran.
    pub com: Option<ComEstimate>,
}
