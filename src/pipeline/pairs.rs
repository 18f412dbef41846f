//! Stage 2 (SPEC §4 steps 3–5): candidates by graspability and farthest-point
//! sampling, the critic on every candidate pair, the top pairs, and the unique
//! grasps among them (the refinement's batch).
use super::encode::Encoded;
use super::fixed::{pair_lists, Fixed};
use crate::backend::{Backend, PipeOp};
use crate::contract::layout::stats;
use crate::contract::{fps::FpsParams, gather_rows::GatherRowsParams, pair_score::PairScoreParams, topk::TopKParams, unique::UniqueParams};
use crate::error::Result;
use crate::model::config::InferenceConfig;
use crate::model::net::GRASP_RECORD;
use crate::model::Net;

/// The top pairs on the device.
pub struct TopPairs<B: Backend> {
    /// `[k][16]` the candidates' grasp records.
    pub cand: B::T,
    /// `[P]` the critic's symmetric score of every candidate pair (-1 = not a pair).
    pub score: B::T,
    /// `[kp][3]` per top pair: (pair index, grasp slot A, grasp slot B), -1 = none.
    pub slots: B::T,
    /// `[k]` candidate index of each unique grasp slot (-1 unused).
    pub uniq: B::T,
    /// `[k][16]` the grasp record of each unique grasp slot.
    pub base: B::T,
    /// Top pairs asked for (the length of `slots`).
    pub kp: usize,
}

/// The candidate pair lists for `k` candidates: the engine's, or built for this call.
enum Lists<'a, B: Backend> {
    Fixed(&'a Fixed<B>),
    Own(B::T, B::T),
}

impl<B: Backend> Lists<'_, B> {
    fn unordered(&self) -> &B::T {
        match self {
            Lists::Fixed(f) => &f.pairs_u,
            Lists::Own(u, _) => u,
        }
    }
    fn ordered(&self) -> &B::T {
        match self {
            Lists::Fixed(f) => &f.pairs_o,
            Lists::Own(_, o) => o,
        }
    }
}

/// Run stage 2; counts go to `stats` ([`stats`] slots).
pub fn top_pairs<B: Backend>(net: &Net<B>, fixed: &Fixed<B>, enc: &Encoded<B>, o: &InferenceConfig, st: &B::T) -> Result<TopPairs<B>> {
    let b = &net.backend;
    let k = o.n_candidates;
    let lists = if k == fixed.k {
        Lists::Fixed(fixed)
    } else {
        let (u, v) = pair_lists(k);
        Lists::Own(b.upload(&u)?, b.upload(&v)?)
    };
    let np = k * (k - 1) / 2;
    let kp = o.k_pairs.min(np);
    let cand_idx = b.alloc(k)?;
    let dist = b.alloc(enc.n)?;
    let p = FpsParams { n: enc.n as u32, k: k as u32, thr: o.grasp_threshold, _pad: 0 };
    b.pipe(PipeOp::Fps { p, records: &enc.grasps, contacts: &enc.cloud, cand: &cand_idx, stats: st, dist: &dist })?;
    let rows = GatherRowsParams { rows: k as u32, width: GRASP_RECORD as u32, ..Default::default() };
    let cand = b.alloc(k * GRASP_RECORD)?;
    b.pipe(PipeOp::GatherRows { p: rows, src: &enc.grasps, idx: &cand_idx, out: &cand })?;
    let desc = net.critic_descriptors(&enc.planes, &cand, GRASP_RECORD as u32, &enc.scene, k)?;
    let logits = net.critic_logits(&desc, k, lists.ordered(), 2 * np)?;
    let score = b.alloc(np)?;
    let p = PairScoreParams { pairs: np as u32, depth: net.cfg.gripper.depth, min_dist: o.min_pair_distance, _pad: 0 };
    b.pipe(PipeOp::PairScore { p, logits: &logits, pairs: lists.unordered(), rec: &cand, stats: st, score: &score })?;
    let sel = b.alloc(kp)?;
    let work = b.alloc(np)?;
    let p = TopKParams { n: np as u32, k: kp as u32, slot: stats::TOP_PAIRS as u32, _pad: 0 };
    b.pipe(PipeOp::TopK { p, scores: &score, sel: &sel, stats: st, work: &work })?;
    let (slots, uniq, map) = (b.alloc(3 * kp)?, b.alloc(k)?, b.alloc(k)?);
    let p = UniqueParams { k: kp as u32, kc: k as u32, ..Default::default() };
    b.pipe(PipeOp::Unique { p, sel: &sel, pairs: lists.unordered(), slots: &slots, uniq: &uniq, stats: st, map: &map })?;
    let base = b.alloc(k * GRASP_RECORD)?;
    b.pipe(PipeOp::GatherRows { p: rows, src: &cand, idx: &uniq, out: &base })?;
    Ok(TopPairs { cand, score, slots, uniq, base, kp })
}
