// Shared layouts of the pipeline kernels, mirrored from src/contract/layout.rs
// (tests/engine/shaders.rs checks both agree).
// Stats buffer slots (counts stored as f32).
const STAT_GRASPABLE: u32 = 0u;
const STAT_CANDIDATES: u32 = 1u;
const STAT_TOP_PAIRS: u32 = 2u;
const STAT_UNIQUE: u32 = 3u;
const STAT_FINAL: u32 = 5u;
const STAT_COM: u32 = 8u;
// Pair output record: pose A at 0, pose B at 12 (R row-major, t), width +e,
// graspability +e, score, cost before/after +2e, candidate +e, occupancy outer/inner +2e,
// cloud points in the body / closing region +2e.
const PAIR_POSE: u32 = 0u;
const PAIR_WIDTH: u32 = 24u;
const PAIR_GRASPABILITY: u32 = 26u;
const PAIR_SCORE: u32 = 28u;
const PAIR_COST: u32 = 29u;
const PAIR_CANDIDATE: u32 = 33u;
const PAIR_OCCUPANCY: u32 = 35u;
const PAIR_CLOUD: u32 = 40u;
const PAIR_LEN: u32 = 44u;
// MPPI sampling modes.
const MODE_SAMPLE: u32 = 0u;
const MODE_MEAN: u32 = 1u;
const MODE_ZERO: u32 = 2u;
const MODE_SAMPLE_THEN_ZERO: u32 = 3u;
// Selections per launch of topk.wgsl.
const TOPK_CHUNK: u32 = 128u;
// A rigid pose: R row-major (9), t (3).
const POSE_T: u32 = 9u;
const POSE_LEN: u32 = 12u;
// Grasp record of the grasp heads: pose (R 9, t 3), p_g, offset, logit, unused.
const GRASP_T: u32 = 9u;
const GRASP_PG: u32 = 12u;
const GRASP_OFFSET: u32 = 13u;
const GRASP_LOGIT: u32 = 14u;
const GRASP_LEN: u32 = 16u;
// Crop record: R (9), centre (3), size, scene index, unused, subsampling key.
const CROP_CENTRE: u32 = 9u;
const CROP_SIZE: u32 = 12u;
const CROP_SCENE: u32 = 13u;
const CROP_KEY: u32 = 15u;
const CROP_LEN: u32 = 16u;
// A grasp's finger contacts: p0, n0, p1, n1 (3 each), valid.
const CONTACT_P0: u32 = 0u;
const CONTACT_N0: u32 = 3u;
const CONTACT_P1: u32 = 6u;
const CONTACT_N1: u32 = 9u;
const CONTACT_VALID: u32 = 12u;
const CONTACT_LEN: u32 = 16u;
