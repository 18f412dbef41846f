//! Stage 2 (SPEC §4 steps 3–5): candidates by graspability and farthest-point
//! sampling, the critic on every candidate pair, the top pairs, and the unique
//! grasps among them (the refinement's batch).
use super::encode::Encoded;
use super::fixed::{pair_lists, Fixed};
use crate::backend::Backend;
use crate::bufs;
use crate::error::{Error, Result};
use crate::kernels::layout::grasp::LEN as GRASP_RECORD;
use crate::kernels::layout::stats;
use crate::kernels::occupancy_com::{centres, mode as com_mode};
use crate::kernels::pair_rank::PairRankParams;
use crate::kernels::pose_points::{PosePointsParams, MODE_POSE};
use crate::kernels::{fps::FpsParams, gather_rows::GatherRowsParams, pair_score::PairScoreParams, topk::TopKParams, unique::UniqueParams};
use crate::kernels::{
    grasp_contacts::GraspContactsParams, occupancy_com::OccupancyComParams, pair_physics::mode, pair_physics::PairPhysicsParams,
};
use crate::model::config::{ComEstimateSource, InferenceConfig, Pairing, PhysicsContacts};
use crate::model::Family;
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
    let kp = match o.pairing {
        Pairing::Critic => o.k_pairs,
        Pairing::Physics | Pairing::Both | Pairing::Learned => o.physics.k_pairs,
    }
    .min(np);
    let cand_idx = b.alloc(k)?;
    let dist = b.alloc(enc.n)?;
    let p = FpsParams { n: enc.n as u32, k: k as u32, thr: o.grasp_threshold, _pad: 0 };
    b.run(&p, bufs!(records: &enc.grasps, contacts: &enc.cloud => cand: &cand_idx, stats: st, dist: &dist))?;
    let rows = GatherRowsParams { rows: k as u32, width: GRASP_RECORD as u32, ..Default::default() };
    let cand = b.alloc(k * GRASP_RECORD)?;
    b.run(&rows, bufs!(src: &enc.grasps, idx: &cand_idx => out: &cand))?;
    let desc = net.critic_descriptors(&enc.planes, &cand, GRASP_RECORD as u32, &enc.scene, k)?;
    let logits = net.critic_logits(&desc, k, lists.ordered(), 2 * np)?;
    let score = b.alloc(np)?;
    let p = PairScoreParams { pairs: np as u32, depth: net.cfg.gripper.depth, min_dist: o.min_pair_distance, _pad: 0 };
    b.run(&p, bufs!(logits: &logits, pairs: lists.unordered(), rec: &cand, stats: st => score: &score))?;
    let score = match o.pairing {
        Pairing::Critic => score,
        Pairing::Physics | Pairing::Both | Pairing::Learned => physics_scores(net, fixed, enc, &cand, &score, lists.unordered(), o, st)?,
    };
    let sel = b.alloc(kp)?;
    let work = b.alloc(np)?;
    let p = TopKParams { n: np as u32, k: kp as u32, slot: stats::TOP_PAIRS as u32, start: 0 };
    b.run(&p, bufs!(scores: &score => sel: &sel, stats: st, work: &work))?;
    let (slots, uniq, map) = (b.alloc(3 * kp)?, b.alloc(k)?, b.alloc(k)?);
    let p = UniqueParams { k: kp as u32, kc: k as u32, ..Default::default() };
    b.run(&p, bufs!(sel: &sel, pairs: lists.unordered() => slots: &slots, uniq: &uniq, stats: st, map: &map))?;
    let base = b.alloc(k * GRASP_RECORD)?;
    b.run(&rows, bufs!(src: &cand, idx: &uniq => out: &base))?;
    Ok(TopPairs { cand, score, slots, uniq, base, kp })
}

/// The physics pair score of every candidate pair (`pairing = physics | both`):
/// each candidate's finger contacts from the global occupancy along its closing
/// line, the centres of mass ([`com_centres`]), and DG16M's force test on all pairs under those centres,
/// combined with the critic's `critic [P]` scores by the pairing mode.
#[allow(clippy::too_many_arguments)]
fn physics_scores<B: Backend>(
    net: &Net<B>,
    fixed: &Fixed<B>,
    enc: &Encoded<B>,
    cand: &B::T,
    critic: &B::T,
    pairs: &B::T,
    o: &InferenceConfig,
    st: &B::T,
) -> Result<B::T> {
    let b = &net.backend;
    let ph = &o.physics;
    let (k, np) = (o.n_candidates, o.n_candidates * (o.n_candidates - 1) / 2);
    let g = &net.cfg.gripper;
    let gc = GraspContactsParams {
        k: k as u32,
        samples: ph.line_samples.max(2) as u32,
        fallback: match ph.contacts {
            PhysicsContacts::FieldOnly => 0,
            PhysicsContacts::Field => 1,
            PhysicsContacts::Width => 2,
        },
        depth: g.depth,
        half: 0.5 * g.max_width,
        thr: ph.occ_logit,
        ..Default::default()
    };
    let s = gc.samples as usize;
    let pp = PosePointsParams { m: k as u32, nq: s as u32, mode: MODE_POSE, stride: GRASP_RECORD as u32 };
    let line = b.pose_points(&pp, cand, &b.upload(&gc.line())?, &enc.scene)?;
    let occ = net.decode(Family::Global, &enc.planes, &line, 1, k * s)?;
    let contacts = b.alloc(k * crate::kernels::pair_physics::CONTACT_RECORD)?;
    b.run(&gc, bufs!(cand, occ: &occ, stats: st => contacts: &contacts))?;
    let ncom = if ph.com_offset > 0.0 { 5 } else { 1 };
    let coms = com_centres(net, fixed, enc, o, ncom, st)?;
    let p = PairPhysicsParams {
        pairs: np as u32,
        ncom: ncom as u32,
        iters: ph.iters,
        mode: if o.pairing == Pairing::Both { mode::BOTH } else { mode::PHYSICS },
        mu: ph.friction,
        fmax: ph.max_force,
        weight: ph.mass * 9.81,
        tau: ph.tau,
        soft: ph.soft,
        ..Default::default()
    };
    let score = b.alloc(np)?;
    b.run(&p, bufs!(pairs, contacts: &contacts, coms: &coms, critic => score: &score))?;
    match o.pairing {
        Pairing::Learned => learned_scores(net, cand, pairs, &score, &coms, np),
        _ => Ok(score),
    }
}

/// The `ncom` centres of mass the physics score tests (`coms [ncom][4]`):
/// around a given centre (`physics.com`), the scene's centre (`box`), or the
/// mean of the occupancy decoded on a grid over the scene cube (`occupancy`).
fn com_centres<B: Backend>(net: &Net<B>, fixed: &Fixed<B>, enc: &Encoded<B>, o: &InferenceConfig, ncom: usize, st: &B::T) -> Result<B::T> {
    let b = &net.backend;
    let ph = &o.physics;
    Ok(match ph.com {
        Some(c) => b.upload(&centres(c, ncom, ph.com_offset, ph.com_weight))?,
        None if ph.com_estimate == ComEstimateSource::Box => {
            // the scene's centre: no grid, no decode; `logits`/`pts`/`cloud` are not read
            let coms = b.alloc(4 * ncom)?;
            let (offset, weight) = (ph.com_offset, ph.com_weight);
            let p = OccupancyComParams { q: 0, n: 0, ncom: ncom as u32, mode: com_mode::BOX, offset, weight, ..Default::default() };
            b.run(&p, bufs!(logits: &enc.scene, pts: &enc.scene, cloud: &enc.scene, scene: &enc.scene => coms: &coms, stats: st))?;
            coms
        }
        None => {
            let gq = ph.com_grid.max(1);
            let own;
            let grid = match &fixed.com_grid {
                Some((g, t)) if *g == gq => t,
                _ => {
                    own = b.upload(&OccupancyComParams::grid(gq))?;
                    &own
                }
            };
            let q = gq * gq * gq;
            let logits = net.decode(Family::Global, &enc.planes, grid, 1, q)?;
            let coms = b.alloc(4 * ncom)?;
            let (offset, weight, thr) = (ph.com_offset, ph.com_weight, ph.occ_logit);
            let p = OccupancyComParams { q: q as u32, n: enc.n as u32, ncom: ncom as u32, offset, weight, thr, ..Default::default() };
            b.run(&p, bufs!(logits: &logits, pts: grid, cloud: &enc.cloud, scene: &enc.scene => coms: &coms, stats: st))?;
            coms
        }
    })
}

/// `pairing = learned`: the ranker's MLP on every pair's geometry about the
/// first centre of mass in `coms` and its physics score `phys [P]`.
fn learned_scores<B: Backend>(net: &Net<B>, cand: &B::T, pairs: &B::T, phys: &B::T, coms: &B::T, np: usize) -> Result<B::T> {
    let Some((weights, hidden)) = net.ranker() else {
        return Err(Error::Input(
            "pairing = learned needs the ranker's weights: ranker.safetensors in the model directory (`partialbigrasp-train ranker`, tools/train/README.md)".into(),
        ));
    };
    let g = &net.cfg.gripper;
    let p = PairRankParams { pairs: np as u32, hidden: hidden as u32, depth: g.depth, max_width: g.max_width };
    let ranked = net.backend.alloc(np)?;
    net.backend.run(&p, bufs!(pairs, rec: cand, phys, coms, weights => score: &ranked))?;
    Ok(ranked)
}
