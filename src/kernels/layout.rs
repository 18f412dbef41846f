//! Layouts the pipeline kernels share, named once: the slots of the per-scene
//! stats buffer, the records of a pose, a grasp, a crop and a grasp's
//! contacts, and the 44-float output record of a grasp pair. The same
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

/// A rigid pose `[pose::LEN]` f32: R row-major (9), then t (3).
pub mod pose {
    /// Rotation, row-major, 9 floats.
    pub const R: usize = 0;
    /// Translation, 3 floats.
    pub const T: usize = 9;
    /// Floats per pose.
    pub const LEN: usize = 12;
}

/// One grasp record of the grasp heads (`shaders/grasp_pose.wgsl`), `[grasp::LEN]` f32:
/// the gripper frame's pose (SPEC §1: R's columns baseline, approach, their cross
/// product; t at the palm), then the head outputs.
pub mod grasp {
    /// Rotation, row-major (9).
    pub const R: usize = 0;
    /// Palm position (3).
    pub const T: usize = 9;
    /// Graspability p_g = sigmoid(logit).
    pub const GRASPABILITY: usize = 12;
    /// Signed offset (m) from the contact to the grasp centre along the baseline (the width is 2|offset|).
    pub const OFFSET: usize = 13;
    /// Graspability logit.
    pub const LOGIT: usize = 14;
    /// Floats per record (the last one unused).
    pub const LEN: usize = 16;
}

/// One crop record of the local encoder (`shaders/crop.wgsl`, `mppi_sample.wgsl`,
/// `local_residual.wgsl`), `[crop::LEN]` f32.
pub mod crop {
    /// Crop frame rotation, row-major (9).
    pub const R: usize = 0;
    /// Crop centre (3).
    pub const CENTRE: usize = 9;
    /// Side of the crop cube (m).
    pub const SIZE: usize = 12;
    /// Index of the scene the crop belongs to.
    pub const SCENE: usize = 13;
    /// Key of the crop's point-subsampling stream.
    pub const KEY: usize = 15;
    /// Floats per record.
    pub const LEN: usize = 16;
}

/// One grasp's finger contacts (`shaders/grasp_contacts.wgsl`), `[contact::LEN]` f32.
pub mod contact {
    /// First finger's contact point (3).
    pub const P0: usize = 0;
    /// Its outward normal (3).
    pub const N0: usize = 3;
    /// Second finger's contact point (3).
    pub const P1: usize = 6;
    /// Its outward normal (3).
    pub const N1: usize = 9;
    /// 1 when the contacts are valid, else 0.
    pub const VALID: usize = 12;
    /// Floats per record.
    pub const LEN: usize = 16;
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
    ("POSE_T", pose::T),
    ("POSE_LEN", pose::LEN),
    ("GRASP_T", grasp::T),
    ("GRASP_PG", grasp::GRASPABILITY),
    ("GRASP_OFFSET", grasp::OFFSET),
    ("GRASP_LOGIT", grasp::LOGIT),
    ("GRASP_LEN", grasp::LEN),
    ("CROP_CENTRE", crop::CENTRE),
    ("CROP_SIZE", crop::SIZE),
    ("CROP_SCENE", crop::SCENE),
    ("CROP_KEY", crop::KEY),
    ("CROP_LEN", crop::LEN),
    ("CONTACT_P0", contact::P0),
    ("CONTACT_N0", contact::N0),
    ("CONTACT_P1", contact::P1),
    ("CONTACT_N1", contact::N1),
    ("CONTACT_VALID", contact::VALID),
    ("CONTACT_LEN", contact::LEN),
];
