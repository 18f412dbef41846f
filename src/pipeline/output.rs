//! Stage 4 (SPEC §4 steps 6–7): occupancy validation of every top pair at its
//! refined poses, the best `n_pairs_out`, and their records read back — with
//! the stats, in one readback.
use super::pairs::TopPairs;
use super::refine::Refined;
use super::result::{ComEstimate, Grasp, GraspPair, StageCounts};
use crate::backend::Backend;
use crate::bufs;
use crate::error::Result;
use crate::kernels::layout::{pair, stats};
use crate::kernels::{concat::ConcatParams, final_pairs::FinalPairsParams, gather_rows::GatherRowsParams, topk::TopKParams};
use crate::model::config::Pairing;
use crate::model::config::{Fallback, InferenceConfig};
use crate::model::Net;

/// What the host gets back at the end of a scene.
pub struct Output {
    /// The final pairs, best first.
    pub pairs: Vec<GraspPair>,
    /// Per-stage counts.
    pub counts: StageCounts,
    /// The physics pair score's centre-of-mass estimate, when it ran.
    pub com: Option<ComEstimate>,
    /// The pairs are the unrefined fallback (`fallback = unrefined`): no pair
    /// passed validation at its refined poses.
    pub fallback: bool,
    /// The pairs were validated at their refined and their unrefined poses
    /// (`validate_unrefined` after a refinement).
    pub both_poses: bool,
}

/// Run stage 4 and read the result back. With `validate_unrefined`, a pair
/// must also pass at its unrefined poses (their costs from before
/// refinement, their own cloud counts). With `fallback = unrefined`, when no
/// pair passes, stage 4 runs again on the unrefined poses alone and returns
/// what passes there, flagged in [`Output::fallback`].
pub fn output<B: Backend>(net: &Net<B>, top: &TopPairs<B>, r: &Refined<B::T>, o: &InferenceConfig, st: &B::T) -> Result<Output> {
    let b = &net.backend;
    let u = r.grasps;
    let cp = ConcatParams { outer: 1, na: (u * 4) as u32, nb: (u * 4) as u32, _pad: 0 };
    let evals = b.concat(&cp, &r.before, &r.after.cost)?;
    let first = match &r.unrefined {
        // `validate_unrefined`: also at the unrefined poses (their costs before refinement, their own cloud counts)
        Some((_, hits)) if o.validate_unrefined => {
            let hp = ConcatParams { outer: 1, na: (u * 2) as u32, nb: (u * 2) as u32, _pad: 0 };
            let both = b.concat(&hp, &r.hits, hits)?;
            validate_and_select(net, top, &r.after.poses, &evals, &both, 2, u, o, st)?
        }
        _ => validate_and_select(net, top, &r.after.poses, &evals, &r.hits, 1, u, o, st)?,
    };
    match &r.unrefined {
        Some((poses, hits)) if first.pairs.is_empty() && o.fallback == Fallback::Unrefined => {
            let evals = b.concat(&cp, &r.before, &r.before)?;
            let mut again = validate_and_select(net, top, poses, &evals, hits, 1, u, o, st)?;
            // the stages before validation are the same; what the refined poses kept (nothing) is said in `fallback`
            again.fallback = true;
            Ok(again)
        }
        _ => Ok(first),
    }
}

/// Validate every top pair at `poses` (`evals`: `[2][u][4]` costs before and at
/// those poses, `hits`: their cloud counts; with `validate = 2` also at the
/// unrefined poses, `hits` then `[2][u][2]`), keep the best `n_pairs_out`, and
/// read them back with the stats.
#[allow(clippy::too_many_arguments)]
fn validate_and_select<B: Backend>(
    net: &Net<B>,
    top: &TopPairs<B>,
    poses: &B::T,
    evals: &B::T,
    hits: &B::T,
    validate: u32,
    u: usize,
    o: &InferenceConfig,
    st: &B::T,
) -> Result<Output> {
    let b = &net.backend;
    let (kp, nout) = (top.kp, o.n_pairs_out);
    let (out, fscore) = (b.alloc(kp * pair::LEN)?, b.alloc(kp)?);
    let p = FinalPairsParams {
        k: kp as u32,
        validate,
        max_outer: o.max_outer_occ,
        min_inner: o.min_inner_occ,
        max_width: net.cfg.gripper.max_width,
        grasps: u as u32,
        max_hits: o.max_cloud_hits.map_or(-1.0, |h| h as f32),
        ..Default::default()
    };
    b.run(
        &p,
        bufs!(slots: &top.slots, scores: &top.score, poses, cand: &top.cand, uniq: &top.uniq, evals, hits => out: &out, fscore: &fscore),
    )?;
    let (fsel, work) = (b.alloc(nout)?, b.alloc(kp)?);
    let p = TopKParams { n: kp as u32, k: nout as u32, slot: stats::FINAL as u32, start: 0 };
    b.run(&p, bufs!(scores: &fscore => sel: &fsel, stats: st, work: &work))?;
    let fin = b.alloc(nout * pair::LEN)?;
    let p = GatherRowsParams { rows: nout as u32, width: pair::LEN as u32, ..Default::default() };
    b.run(&p, bufs!(src: &out, idx: &fsel => out: &fin))?;
    let mut back = b.read_many(&[&fin, &fscore, st])?.into_iter();
    let (fin, fscore, s) = (back.next().unwrap_or_default(), back.next().unwrap_or_default(), back.next().unwrap_or_default());
    let counts = StageCounts {
        graspable_contacts: s[stats::GRASPABLE] as usize,
        candidates: s[stats::CANDIDATES] as usize,
        top_pairs: s[stats::TOP_PAIRS] as usize,
        refined_grasps: s[stats::UNIQUE] as usize,
        valid_pairs: fscore.iter().filter(|&&v| v >= 0.0).count(),
    };
    let got = s[stats::FINAL] as usize;
    let com = (o.pairing != Pairing::Critic && o.physics.com.is_none()).then(|| ComEstimate {
        xy: [s[stats::COM + 2], s[stats::COM + 3]],
        source: o.physics.com_estimate,
        occupied_points: s[stats::COM] as usize,
        fallback: s[stats::COM + 1] != 0.0,
    });
    let depth = net.cfg.gripper.depth;
    let pairs = fin.chunks(pair::LEN).take(got).map(|r| parse_pair(r, depth)).collect();
    Ok(Output { pairs, counts, com, fallback: false, both_poses: validate == 2 })
}

/// Why fewer than `n_pairs_out` pairs came out, from the stage counts
/// (`both_poses`: [`Output::both_poses`]).
pub fn reason(pairs: usize, c: &StageCounts, o: &InferenceConfig, both_poses: bool) -> Option<String> {
    if pairs >= o.n_pairs_out {
        None
    } else if c.graspable_contacts == 0 {
        Some(format!("no contact has graspability above {}", o.grasp_threshold))
    } else if c.candidates < 2 {
        Some(format!("only {} distinct graspable contact(s); a pair needs 2", c.candidates))
    } else if c.top_pairs == 0 {
        Some(format!("no candidate pair has its grasp centres at least {} m apart", o.min_pair_distance))
    } else if c.valid_pairs < c.top_pairs {
        Some(format!(
            "{} of {} top pairs passed occupancy validation (max outer < {}, max inner > {}{}{})",
            c.valid_pairs,
            c.top_pairs,
            o.max_outer_occ,
            o.min_inner_occ,
            o.max_cloud_hits.map_or(String::new(), |h| format!(", at most {h} observed points inside each gripper")),
            if both_poses { ", at the refined and the unrefined poses" } else { "" }
        ))
    } else {
        Some(format!("only {} candidate pairs exist (requested {})", c.top_pairs, o.n_pairs_out))
    }
}

/// Decode one pair record ([`pair`] layout). The arm rule (docs/grasps-json.md):
/// `a` is the grasp whose centre has the smaller world y, the right arm of a
/// robot that faces +x; the pair score is symmetric, so the order carries no
/// other meaning.
fn parse_pair(r: &[f32], depth: f32) -> GraspPair {
    let grasp = |e: usize| {
        let p = &r[pair::POSE + 12 * e..pair::POSE + 12 * e + 12];
        Grasp {
            pose: [[p[0], p[1], p[2], p[9]], [p[3], p[4], p[5], p[10]], [p[6], p[7], p[8], p[11]], [0.0, 0.0, 0.0, 1.0]],
            width: r[pair::WIDTH + e],
            graspability: r[pair::GRASPABILITY + e],
            cost_before: r[pair::COST + 2 * e],
            cost_after: r[pair::COST + 2 * e + 1],
            max_outer_occupancy: r[pair::OCCUPANCY + 2 * e],
            max_inner_occupancy: r[pair::OCCUPANCY + 2 * e + 1],
            cloud_hits: r[pair::CLOUD + 2 * e] as usize,
            cloud_between: r[pair::CLOUD + 2 * e + 1] as usize,
            contact_index: r[pair::CANDIDATE + e] as usize,
        }
    };
    let (a, b) = (grasp(0), grasp(1));
    let (a, b) = if a.tcp(depth)[1] <= b.tcp(depth)[1] { (a, b) } else { (b, a) };
    GraspPair { score: r[pair::SCORE], a, b }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_grasp_with_the_smaller_centre_y_is_a() {
        // two grasps approaching along −z (approach column (0, 0, −1)); palms at y = 0.3 and y = −0.2
        let mut r = vec![0f32; pair::LEN];
        r[pair::SCORE] = 0.7;
        for (e, y) in [(0usize, 0.3f32), (1, -0.2)] {
            let p = &mut r[pair::POSE + 12 * e..pair::POSE + 12 * e + 12];
            // row-major 3×3 rotation [b, a, b×a] as columns: b = x, a = −z, b×a = y
            p[..9].copy_from_slice(&[1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, -1.0, 0.0]);
            p[9..12].copy_from_slice(&[0.1, y, 0.5]);
            r[pair::CANDIDATE + e] = e as f32 + 10.0;
        }
        let p = parse_pair(&r, 0.13);
        assert_eq!((p.a.contact_index, p.b.contact_index), (11, 10), "swapped: a has the smaller y");
        assert!(p.a.tcp(0.13)[1] < p.b.tcp(0.13)[1]);
        assert_eq!(p.score, 0.7);
        // already in order: kept
        let q = parse_pair(&r.iter().enumerate().map(|(i, v)| if i == pair::POSE + 10 { -0.5 } else { *v }).collect::<Vec<_>>(), 0.13);
        assert_eq!((q.a.contact_index, q.b.contact_index), (10, 11));
    }
}
