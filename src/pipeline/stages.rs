//! The stages of SPEC §4–5 as one chain of kernels, generic over the backend.
use std::time::Instant;

use super::result::{Grasp, GraspPair, GraspResult, StageCounts};
use crate::error::Result;
use crate::kernels::{
    crop::CropParams, final_pairs::FinalPairsParams, fps::FpsParams, gather_rows::GatherRowsParams, mppi_cost::MppiCostParams,
    mppi_sample::MppiSampleParams, mppi_update::MppiUpdateParams, pair_score::PairScoreParams, pose_points::PosePointsParams,
    topk::TopKParams, unique::UniqueParams,
};
use crate::model::backend::PipeOp;
use crate::model::config::{InferenceConfig, Refine};
use crate::model::{Backend, Family, Net};

/// Crops per local-encoder batch (bounds the largest intermediate tensor).
pub const CROP_CHUNK: usize = 256;
const REC: usize = 40;

/// Per-engine constant buffers.
pub struct Fixed<B: Backend> {
    k: usize,
    pairs_u: B::T,
    pairs_o: B::T,
    local_q: B::T,
    gripper_q: B::T,
    n_outer: usize,
    n_inner: usize,
}

fn pair_lists(k: usize) -> (Vec<f32>, Vec<f32>) {
    let mut u = Vec::with_capacity(k * (k - 1));
    let mut o = Vec::with_capacity(2 * k * (k - 1));
    for i in 0..k {
        for j in i + 1..k {
            u.extend([i as f32, j as f32]);
            o.extend([i as f32, j as f32, j as f32, i as f32]);
        }
    }
    (u, o)
}

impl<B: Backend> Fixed<B> {
    /// Build the constant buffers for `net`'s config.
    pub fn new(net: &Net<B>, outer: &[f32], inner: &[f32]) -> Result<Self> {
        let cfg = &net.cfg;
        let b = &net.backend;
        let k = cfg.inference.n_candidates;
        let (u, o) = pair_lists(k);
        let grip: Vec<f32> = outer.iter().chain(inner).copied().collect();
        let nq = grip.len() / 3;
        let mut tile = Vec::with_capacity(CROP_CHUNK * grip.len());
        for _ in 0..CROP_CHUNK {
            for q in grip.chunks(3) {
                tile.extend([q[0] / cfg.local.crop_size, (q[1] - cfg.local.d_crop) / cfg.local.crop_size, q[2] / cfg.local.crop_size]);
            }
        }
        debug_assert_eq!(tile.len(), CROP_CHUNK * nq * 3);
        Ok(Self {
            k,
            pairs_u: b.upload(&u)?,
            pairs_o: b.upload(&o)?,
            local_q: b.upload(&tile)?,
            gripper_q: b.upload(&grip)?,
            n_outer: outer.len() / 3,
            n_inner: inner.len() / 3,
        })
    }
}

struct Eval<T> {
    poses: T,
    cost: T,
    xi: T,
}

struct Run<'a, B: Backend> {
    net: &'a Net<B>,
    f: &'a Fixed<B>,
    o: &'a InferenceConfig,
    n: usize,
    u: usize,
    seed: u32,
    cloud: B::T,
    scene: B::T,
    planes: B::T,
    base: B::T,
    mu: B::T,
    sigma: B::T,
    stats: B::T,
}

impl<B: Backend> Run<'_, B> {
    fn evaluate(&self, mode: u32, samples: usize, iter: u32, occ: Refine) -> Result<Eval<B::T>> {
        let b = &self.net.backend;
        let cfg = &self.net.cfg;
        let c = self.u * samples;
        let xi = b.alloc(c * 6)?;
        let poses = b.alloc(c * 12)?;
        let crops = b.alloc(c * 16)?;
        let p = MppiSampleParams {
            grasps: self.u as u32,
            samples: samples as u32,
            iter,
            seed: self.seed,
            mode,
            d_crop: cfg.local.d_crop,
            crop_size: cfg.local.crop_size,
            _pad: 0,
        };
        b.pipe(PipeOp::MppiSample {
            p,
            base: &self.base,
            mu: &self.mu,
            sigma: &self.sigma,
            stats: &self.stats,
            xi: &xi,
            pose: &poses,
            crop: &crops,
        })?;
        let cost = b.alloc(c * 4)?;
        let (no, ni) = (self.f.n_outer, self.f.n_inner);
        let nq = no + ni;
        let cp = |crops: usize, first: usize| MppiCostParams {
            crops: crops as u32,
            first: first as u32,
            n_outer: no as u32,
            n_inner: ni as u32,
            k_top: (ni / 4).max(1) as u32,
            w_free: self.o.w_free,
            w_contact: self.o.w_contact,
            w_reg: self.o.w_reg,
        };
        if occ == Refine::Global {
            let pp = PosePointsParams { m: c as u32, nq: nq as u32, mode: 0, stride: 12 };
            let q = b.pose_points(&pp, &poses, &self.f.gripper_q, &self.scene)?;
            let logits = self.net.decode(Family::Global, &self.planes, &q, 1, c * nq)?;
            b.pipe(PipeOp::MppiCost { p: cp(c, 0), logits: &logits, xi: &xi, cost: &cost })?;
        } else {
            let nl = cfg.local.n_local;
            for start in (0..c).step_by(CROP_CHUNK) {
                let cn = CROP_CHUNK.min(c - start);
                let pts = b.alloc(cn * nl * 3)?;
                let counts = b.alloc(cn)?;
                let rec = b.alloc(cn * 16)?;
                let scratch = b.alloc(cn * self.n)?;
                let p = CropParams { n: self.n as u32, n_local: nl as u32, first: start as u32, seed: self.seed };
                b.pipe(PipeOp::Crop {
                    p,
                    crops: cn,
                    cloud: &self.cloud,
                    rec: &crops,
                    scratch: &scratch,
                    pts: &pts,
                    counts: &counts,
                    rec_out: &rec,
                })?;
                let post = self.net.local_encode(&pts, cn, &rec, &self.scene, &self.planes, Some(&counts))?;
                let logits = self.net.decode(Family::Local, &post, &self.f.local_q, cn, nq)?;
                b.pipe(PipeOp::MppiCost { p: cp(cn, start), logits: &logits, xi: &xi, cost: &cost })?;
            }
        }
        Ok(Eval { poses, cost, xi })
    }
}

fn timed<T>(timings: &mut Vec<(String, f64)>, name: &str, sync: impl Fn(&str), f: impl FnOnce() -> Result<T>) -> Result<T> {
    sync(name);
    let t = Instant::now();
    let r = f()?;
    sync("");
    timings.push((name.to_string(), t.elapsed().as_secs_f64()));
    Ok(r)
}

/// Run SPEC §4–5 on an already validated and resampled world-frame cloud.
pub fn run<B: Backend>(net: &Net<B>, fixed: &Fixed<B>, pts: &[[f32; 3]], o: &InferenceConfig) -> Result<GraspResult> {
    let b = &net.backend;
    let cfg = &net.cfg;
    let n = pts.len();
    let (mut lo, mut hi) = ([f32::MAX; 3], [f32::MIN; 3]);
    for p in pts {
        for a in 0..3 {
            lo[a] = lo[a].min(p[a]);
            hi[a] = hi[a].max(p[a]);
        }
    }
    let centre: [f32; 3] = std::array::from_fn(|a| 0.5 * (lo[a] + hi[a]));
    let world: Vec<f32> = pts.iter().flatten().copied().collect();
    let norm: Vec<f32> = pts.iter().flat_map(|p| (0..3).map(move |a| (p[a] - centre[a]) / cfg.scene_size)).collect();
    let mut timings = Vec::new();
    let dt0 = b.device_times().unwrap_or_default();
    let sync = |stage: &str| {
        if stage.is_empty() {
            b.sync();
        } else {
            b.stage(stage);
        }
    };

    // Global encoding and grasp heads on every contact.
    let (cloud, scene, planes, rec) = timed(&mut timings, "global encode + grasp heads", sync, || {
        let cloud = b.upload(&world)?;
        let scene = b.upload(&[centre[0], centre[1], centre[2], cfg.scene_size])?;
        let planes = net.global_encode(&b.upload(&norm)?, 1, n)?;
        let rec = net.grasp_heads(&planes, &cloud, &scene, n)?;
        Ok((cloud, scene, planes, rec))
    })?;

    // Candidates, critic on all pairs, top pairs, unique grasps.
    let k = o.n_candidates;
    let own;
    let (pairs_u, pairs_o) = if k == fixed.k {
        (&fixed.pairs_u, &fixed.pairs_o)
    } else {
        let (u, v) = pair_lists(k);
        own = (b.upload(&u)?, b.upload(&v)?);
        (&own.0, &own.1)
    };
    let np = k * (k - 1) / 2;
    let kp = o.k_pairs.min(np);
    let stats = b.alloc(8)?;
    let (cand_rec, score, slots, uniq, base) = timed(&mut timings, "candidates + critic + top pairs", sync, || {
        let cand = b.alloc(k)?;
        let dist = b.alloc(n)?;
        let p = FpsParams { n: n as u32, k: k as u32, thr: o.grasp_threshold, _pad: 0 };
        b.pipe(PipeOp::Fps { p, records: &rec, contacts: &cloud, cand: &cand, stats: &stats, dist: &dist })?;
        let cand_rec = b.alloc(k * 16)?;
        b.pipe(PipeOp::GatherRows {
            p: GatherRowsParams { rows: k as u32, width: 16, ..Default::default() },
            src: &rec,
            idx: &cand,
            out: &cand_rec,
        })?;
        let desc = net.critic_descriptors(&planes, &cand_rec, 16, &scene, k)?;
        let logits = net.critic_logits(&desc, k, pairs_o, 2 * np)?;
        let score = b.alloc(np)?;
        let p = PairScoreParams { pairs: np as u32, depth: cfg.gripper.depth, min_dist: o.min_pair_distance, _pad: 0 };
        b.pipe(PipeOp::PairScore { p, logits: &logits, pairs: pairs_u, rec: &cand_rec, stats: &stats, score: &score })?;
        let sel = b.alloc(kp)?;
        let work = b.alloc(np)?;
        b.pipe(PipeOp::TopK {
            p: TopKParams { n: np as u32, k: kp as u32, slot: 2, _pad: 0 },
            scores: &score,
            sel: &sel,
            stats: &stats,
            work: &work,
        })?;
        let slots = b.alloc(3 * kp)?;
        let uniq = b.alloc(k)?;
        let map = b.alloc(k)?;
        let p = UniqueParams { k: kp as u32, kc: k as u32, ..Default::default() };
        b.pipe(PipeOp::Unique { p, sel: &sel, pairs: pairs_u, slots: &slots, uniq: &uniq, stats: &stats, map: &map })?;
        let base = b.alloc(k * 16)?;
        b.pipe(PipeOp::GatherRows {
            p: GatherRowsParams { rows: k as u32, width: 16, ..Default::default() },
            src: &cand_rec,
            idx: &uniq,
            out: &base,
        })?;
        Ok((cand_rec, score, slots, uniq, base))
    })?;

    // MPPI refinement (SPEC §5), every unique grasp batched. The one readback
    // before the end: the unique-grasp count (4 bytes), which sizes the batch so
    // no crop is encoded for an unused slot. The grasps stay on the device.
    let u = (b.read(&stats)?[3] as usize).clamp(1, k);
    let mut sigma0 = vec![0f32; 36];
    for d in 0..3 {
        sigma0[7 * d] = o.sigma_t[d] * o.sigma_t[d];
        sigma0[7 * (d + 3)] = o.sigma_r[d] * o.sigma_r[d];
    }
    let sig: Vec<f32> = (0..u).flat_map(|_| sigma0.iter().copied()).collect();
    let run = Run {
        net,
        f: fixed,
        o,
        n,
        u,
        seed: (o.seed ^ (o.seed >> 32)) as u32,
        cloud,
        scene,
        planes,
        base,
        mu: b.upload(&vec![0.0; u * 6])?,
        sigma: b.upload(&sig)?,
        stats,
    };
    let occ = if o.refine == Refine::Global { Refine::Global } else { Refine::Local };
    let floor = 1e-8f32;
    let (before, after) = timed(&mut timings, "refinement", sync, || {
        let before = run.evaluate(2, 1, 0, occ)?;
        if o.refine != Refine::None {
            for it in 0..o.mppi_iters {
                let e = run.evaluate(0, o.mppi_samples, it as u32 + 1, occ)?;
                let p = MppiUpdateParams {
                    grasps: u as u32,
                    samples: o.mppi_samples as u32,
                    lambda: o.lambda,
                    decay: o.sigma_decay,
                    floor,
                    ..Default::default()
                };
                b.pipe(PipeOp::MppiUpdate { p, cost: &e.cost, xi: &e.xi, stats: &run.stats, mu: &run.mu, sigma: &run.sigma })?;
            }
        }
        let after = run.evaluate(if o.refine == Refine::None { 2 } else { 1 }, 1, 0, occ)?;
        Ok((before, after))
    })?;
    let _ = (&before.poses, &after.xi);

    // Validation and the final pairs.
    let nout = o.n_pairs_out;
    let (final_rec, fscore) = timed(&mut timings, "validation + output", sync, || {
        let cp = crate::kernels::concat::ConcatParams { outer: 1, na: (u * 4) as u32, nb: (u * 4) as u32, _pad: 0 };
        let evals = b.concat(&cp, &before.cost, &after.cost)?;
        let out = b.alloc(kp * REC)?;
        let fscore = b.alloc(kp)?;
        let p = FinalPairsParams {
            k: kp as u32,
            validate: 1,
            max_outer: o.max_outer_occ,
            min_inner: o.min_inner_occ,
            max_width: cfg.gripper.max_width,
            grasps: u as u32,
            ..Default::default()
        };
        b.pipe(PipeOp::FinalPairs {
            p,
            slots: &slots,
            scores: &score,
            poses: &after.poses,
            cand: &cand_rec,
            uniq: &uniq,
            evals: &evals,
            out: &out,
            fscore: &fscore,
        })?;
        let fsel = b.alloc(nout)?;
        let work = b.alloc(kp)?;
        b.pipe(PipeOp::TopK {
            p: TopKParams { n: kp as u32, k: nout as u32, slot: 5, _pad: 0 },
            scores: &fscore,
            sel: &fsel,
            stats: &run.stats,
            work: &work,
        })?;
        let fin = b.alloc(nout * REC)?;
        b.pipe(PipeOp::GatherRows {
            p: GatherRowsParams { rows: nout as u32, width: REC as u32, ..Default::default() },
            src: &out,
            idx: &fsel,
            out: &fin,
        })?;
        Ok((b.read(&fin)?, b.read(&fscore)?))
    })?;
    let st = b.read(&run.stats)?;
    let counts = StageCounts {
        graspable_contacts: st[0] as usize,
        candidates: st[1] as usize,
        top_pairs: st[2] as usize,
        refined_grasps: st[3] as usize,
        valid_pairs: fscore.iter().filter(|&&s| s >= 0.0).count(),
    };
    let got = st[5] as usize;
    let pairs: Vec<GraspPair> = final_rec.chunks(REC).take(got).map(parse_pair).collect();
    let reason = if pairs.len() >= nout {
        None
    } else if counts.graspable_contacts == 0 {
        Some(format!("no contact has graspability above {}", o.grasp_threshold))
    } else if counts.candidates < 2 {
        Some(format!("only {} distinct graspable contact(s); a pair needs 2", counts.candidates))
    } else if counts.top_pairs == 0 {
        Some(format!("no candidate pair has its grasp centres at least {} m apart", o.min_pair_distance))
    } else if counts.valid_pairs < counts.top_pairs {
        Some(format!(
            "{} of {} top pairs passed occupancy validation (max outer < {}, max inner > {})",
            counts.valid_pairs, counts.top_pairs, o.max_outer_occ, o.min_inner_occ
        ))
    } else {
        Some(format!("only {} candidate pairs exist (requested {nout})", counts.top_pairs))
    };
    let device_times = b.device_times().map(|v| {
        v.into_iter()
            .filter(|(k, _)| k != "-")
            .map(|(k, t)| {
                let t0 = dt0.iter().find(|(k0, _)| *k0 == k).map_or(0.0, |e| e.1);
                (k, t - t0)
            })
            .collect()
    });
    Ok(GraspResult {
        device_times,
        pairs,
        counts,
        reason,
        timings,
        device: String::new(),
        input_points: 0,
        mppi_samples: if o.refine == Refine::None { 0 } else { st[3] as usize * o.mppi_samples * o.mppi_iters },
        refine: format!("{:?}", o.refine).to_lowercase(),
    })
}

fn parse_pair(r: &[f32]) -> GraspPair {
    let grasp = |e: usize| {
        let p = &r[12 * e..12 * e + 12];
        Grasp {
            pose: [[p[0], p[1], p[2], p[9]], [p[3], p[4], p[5], p[10]], [p[6], p[7], p[8], p[11]], [0.0, 0.0, 0.0, 1.0]],
            width: r[24 + e],
            graspability: r[26 + e],
            cost_before: r[29 + 2 * e],
            cost_after: r[30 + 2 * e],
            max_outer_occupancy: r[35 + 2 * e],
            max_inner_occupancy: r[36 + 2 * e],
            contact_index: r[33 + e] as usize,
        }
    };
    GraspPair { score: r[28], a: grasp(0), b: grasp(1) }
}
