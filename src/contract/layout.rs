//! Layouts the pipeline kernels share, named once: the slots of the per-scene
//! stats buffer and the 40-float output record of a grasp pair. The same
//! numbers are WGSL constants in `shaders/common/layout.wgsl`
//! (`tests/engine/shaders.rs` checks that the two agree).

/// Slots of the per-scene stats buffer (`[STATS_LEN]` f32, counts stored as floats).
pub mod stats {
    /// Contacts above the graspability threshold (written by fps).
    pub const GRASPABLE: usize = 0;
    /// Candidates taken by farthest-point sampling (fps).
    pub const CANDIDATES: usize = 1;
    /// Top pairs selected (topk over the critic's pair scores).
    pub const TOP_PAIRS: usize = 2;
    /// Unique grasps among the top pairs, the refinement batch (unique).
    pub const UNIQUE: usize = 3;
    /// Unused.
    pub const SPARE: usize = 4;
    /// Final pairs kept (topk over the validated scores).
    pub const FINAL: usize = 5;
    /// The physics pair score's centre-of-mass estimate (occupancy_com), 4
    /// slots from here: occupied grid points, fallback to the cloud's mean (0/1),
    /// estimate x, y (world).
    pub const COM: usize = 8;
    /// Length of the stats buffer.
    pub const LEN: usize = 12;
}

/// The output record of one grasp pair (`[pair::LEN]` f32), written by
/// `final_pairs`. Grasp `e` ∈ {0 = A, 1 = B}.
pub mod pair {
    /// Pose of grasp e: R row-major (9) then t (3), at `POSE + 12 e`.
    pub const POSE: usize = 0;
    /// Opening width of grasp e, at `WIDTH + e`.
    pub const WIDTH: usize = 24;
    /// Graspability p_g of grasp e, at `GRASPABILITY + e`.
    pub const GRASPABILITY: usize = 26;
    /// The pair score.
    pub const SCORE: usize = 28;
    /// MPPI cost before / after refinement of grasp e, at `COST + 2 e` / `COST + 2 e + 1`.
    pub const COST: usize = 29;
    /// Candidate index of grasp e, at `CANDIDATE + e`.
    pub const CANDIDATE: usize = 33;
    /// Max outer / inner occupancy of grasp e at its final pose, at `OCCUPANCY + 2 e` / `+ 1`.
    pub const OCCUPANCY: usize = 35;
    /// Observed cloud points inside the body / the closing region of grasp e at
    /// its final pose (`shaders/cloud_hits.wgsl`), at `CLOUD + 2 e` / `+ 1`.
    pub const CLOUD: usize = 40;
    /// Floats per record.
    pub const LEN: usize = 44;
}

/// MPPI sampling modes of `shaders/mppi_sample.wgsl`.
pub mod sample_mode {
    /// ξ = μ + L z: random samples around the mean.
    pub const SAMPLE: u32 = 0;
    /// ξ = μ: the current mean.
    pub const MEAN: u32 = 1;
    /// ξ = 0: the unrefined grasp.
    pub const ZERO: u32 = 2;
    /// As `SAMPLE` for the first S − 1 samples of each grasp, ξ = 0 for the last:
    /// the first MPPI iteration with the unrefined pose's evaluation folded in.
    pub const SAMPLE_THEN_ZERO: u32 = 3;
}

/// Selections per launch of `shaders/topk.wgsl` (`src/kernels/topk.rs` records
/// ceil(k / TOPK_CHUNK) launches; one long launch went wrong on lavapipe).
pub const TOPK_CHUNK: u32 = 128;

/// Every constant above with its WGSL name, for the mirror test.
pub const WGSL_MIRROR: &[(&str, usize)] = &[
    ("STAT_GRASPABLE", stats::GRASPABLE),
    ("STAT_CANDIDATES", stats::CANDIDATES),
    ("STAT_TOP_PAIRS", stats::TOP_PAIRS),
    ("STAT_UNIQUE", stats::UNIQUE),
    ("STAT_FINAL", stats::FINAL),
    ("STAT_COM", stats::COM),
    ("PAIR_POSE", pair::POSE),
    ("PAIR_WIDTH", pair::WIDTH),
    ("PAIR_GRASPABILITY", pair::GRASPABILITY),
    ("PAIR_SCORE", pair::SCORE),
    ("PAIR_COST", pair::COST),
    ("PAIR_CANDIDATE", pair::CANDIDATE),
    ("PAIR_OCCUPANCY", pair::OCCUPANCY),
    ("PAIR_CLOUD", pair::CLOUD),
    ("PAIR_LEN", pair::LEN),
    ("MODE_SAMPLE", sample_mode::SAMPLE as usize),
    ("MODE_MEAN", sample_mode::MEAN as usize),
    ("MODE_ZERO", sample_mode::ZERO as usize),
    ("MODE_SAMPLE_THEN_ZERO", sample_mode::SAMPLE_THEN_ZERO as usize),
    ("TOPK_CHUNK", TOPK_CHUNK as usize),
];
