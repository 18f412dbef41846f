//! Stage 3 (SPEC §5): batched MPPI over every unique grasp. Each evaluation
//! samples poses around the current means, crops the cloud at every sample,
//! re-encodes each crop with the local encoder (plus the global residual) and
//! scores the gripper's outer / inner points in that field; `refine = global`
//! scores them in the global field instead. With `local_field = per_iteration`
//! the iterations encode one crop per grasp, at its current mean, and score
//! every sample's gripper points moved into that crop's frame.
use super::encode::Encoded;
use super::fixed::Fixed;
use super::pairs::TopPairs;
use crate::backend::Backend;
use crate::bufs;
use crate::error::Result;
use crate::kernels::layout::sample_mode;
use crate::kernels::{
    cloud_hits::CloudHitsParams,
    crop::{Crop, CropParams},
    frame_points::FramePointsParams,
    gather_rows::GatherRowsParams,
    mppi_cost::MppiCostParams,
    mppi_sample::MppiSampleParams,
    mppi_update::MppiUpdateParams,
    pose_points::PosePointsParams,
};
use crate::model::config::{Fallback, InferenceConfig, LocalField, Refine};
use crate::model::{Family, Net};

/// Smallest variance MPPI's covariance update may reach.
const SIGMA_FLOOR: f32 = 1e-8;

/// One evaluation of `grasps × samples` poses.
pub struct Eval<T> {
    /// `[c][12]` sample poses (R row-major, t).
    pub poses: T,
    /// `[c][4]` cost J, max outer occupancy, max inner occupancy, contact term.
    pub cost: T,
    /// `[c][6]` the sampled twists ξ.
    pub xi: T,
    /// `[c][2]` observed points inside each sample's gripper body and closing
    /// region, when the cost's cloud term ran (`w_cloud > 0`).
    pub hits: Option<T>,
}

/// The refinement's result: the cost of every unique grasp before, and the
/// evaluation of its final pose after.
pub struct Refined<T> {
    /// `[u][4]` costs at the unrefined poses.
    pub before: T,
    /// The final poses and their costs.
    pub after: Eval<T>,
    /// `[u][2]` observed points inside the body / the closing region of each
    /// unique grasp at its final pose (`shaders/cloud_hits.wgsl`).
    pub hits: T,
    /// Unique grasps refined.
    pub grasps: usize,
    /// With `fallback = unrefined` after a refinement: `[u][12]` the unrefined
    /// poses and `[u][2]` their cloud counts, for validating them instead
    /// when no refined pair passes (the costs there are `before`).
    pub unrefined: Option<(T, T)>,
}

/// The MPPI state of one scene: the unique grasps, their means and covariances.
struct Mppi<'a, B: Backend> {
    net: &'a Net<B>,
    fixed: &'a Fixed<B>,
    o: &'a InferenceConfig,
    enc: &'a Encoded<B>,
    base: &'a B::T,
    stats: &'a B::T,
    mu: B::T,
    sigma: B::T,
    u: usize,
    seed: u32,
    field: Refine,
    per_iteration: bool,
    /// `[nb + 1][6]` the gripper's boxes for the cloud check, and `nb`.
    boxes: (B::T, u32),
}

impl<B: Backend> Mppi<'_, B> {
    /// Sample `samples` poses per grasp (`mode` from [`sample_mode`]) and score
    /// them, each in its own crop's field (or the global one).
    fn evaluate(&self, mode: u32, samples: usize, iter: u32) -> Result<Eval<B::T>> {
        self.evaluate_at(mode, samples, iter, 0.0)
    }

    /// [`Self::evaluate`] at poses moved back `standoff` along their approach.
    fn evaluate_at(&self, mode: u32, samples: usize, iter: u32, standoff: f32) -> Result<Eval<B::T>> {
        let (xi, poses, crops) = self.sample_at(mode, samples, iter, standoff)?;
        let c = self.u * samples;
        let cost = self.net.backend.alloc(c * 4)?;
        if self.field == Refine::Global {
            self.global_cost(c, &poses, &xi, &cost)?;
        } else {
            self.local_cost(c, &crops, &xi, &cost)?;
        }
        let hits = self.cloud_term(c, &poses, &cost)?;
        Ok(Eval { poses, cost, xi, hits })
    }

    /// Observed points inside each of `c` poses' gripper (`[c][2]`), adding
    /// `w · hits` to their costs.
    fn cloud(&self, c: usize, poses: &B::T, cost: &B::T, w: f32) -> Result<B::T> {
        let b = &self.net.backend;
        let hits = b.alloc(2 * c)?;
        let p = CloudHitsParams { m: c as u32, n: self.enc.distinct as u32, nb: self.boxes.1, stride: 12, w, ..Default::default() };
        b.run(&p, bufs!(poses, cloud: &self.enc.cloud, boxes: &self.boxes.0 => hits: &hits, cost))?;
        Ok(hits)
    }

    /// The cost's cloud term, when it is on (`w_cloud > 0`).
    fn cloud_term(&self, c: usize, poses: &B::T, cost: &B::T) -> Result<Option<B::T>> {
        (self.o.w_cloud > 0.0).then(|| self.cloud(c, poses, cost, self.o.w_cloud)).transpose()
    }

    /// Sample `samples` poses per grasp and score them all in one field per
    /// grasp: the crop at its current mean (`local_field = per_iteration`).
    fn evaluate_in_mean_field(&self, mode: u32, samples: usize, iter: u32) -> Result<Eval<B::T>> {
        let b = &self.net.backend;
        let (xi, poses, _) = self.sample(mode, samples, iter)?;
        let (_, _, mean_crops) = self.sample(sample_mode::MEAN, 1, 0)?;
        let (u, nq) = (self.u, self.fixed.nq());
        let post = self.encode_crops(u, &mean_crops, 0)?;
        let p = FramePointsParams { grasps: u as u32, samples: samples as u32, nq: nq as u32, _pad: 0 };
        let q = b.alloc(p.out_len())?;
        b.run(&p, bufs!(poses: &poses, crops: &mean_crops, pts: &self.fixed.gripper_q => out: &q))?;
        let logits = self.net.decode(Family::Local, &post, &q, u, samples * nq)?;
        let cost = b.alloc(u * samples * 4)?;
        b.run(&self.cost_params(u * samples, 0), bufs!(logits: &logits, xi: &xi => cost: &cost))?;
        let hits = self.cloud_term(u * samples, &poses, &cost)?;
        Ok(Eval { poses, cost, xi, hits })
    }

    /// `(xi, poses, crop records)` of `samples` poses per grasp.
    fn sample(&self, mode: u32, samples: usize, iter: u32) -> Result<(B::T, B::T, B::T)> {
        self.sample_at(mode, samples, iter, 0.0)
    }

    /// [`Self::sample`] with the poses moved back `standoff` along their approach.
    fn sample_at(&self, mode: u32, samples: usize, iter: u32, standoff: f32) -> Result<(B::T, B::T, B::T)> {
        let b = &self.net.backend;
        let local = &self.net.cfg.local;
        let c = self.u * samples;
        let (xi, poses, crops) = (b.alloc(c * 6)?, b.alloc(c * 12)?, b.alloc(c * 16)?);
        let p = MppiSampleParams {
            grasps: self.u as u32,
            samples: samples as u32,
            iter,
            seed: self.seed,
            mode,
            d_crop: local.d_crop,
            crop_size: local.crop_size,
            standoff,
        };
        b.run(&p, bufs!(base: self.base, mu: &self.mu, sigma: &self.sigma, stats: self.stats => xi: &xi, pose: &poses, crop: &crops))?;
        Ok((xi, poses, crops))
    }

    /// Crop the cloud at records `first..first + n_crops` of `crops` and encode
    /// those crops (one chunk). Returns their local planes.
    fn encode_crops(&self, n_crops: usize, crops: &B::T, first: usize) -> Result<B::T> {
        let b = &self.net.backend;
        let (nl, n) = (self.net.cfg.local.n_local, self.enc.n);
        let (pts, counts, rec, scratch) = (b.alloc(n_crops * nl * 3)?, b.alloc(n_crops)?, b.alloc(n_crops * 16)?, b.alloc(n_crops * n)?);
        let p = CropParams { n: n as u32, n_local: nl as u32, first: first as u32, seed: self.seed };
        b.run(
            &Crop { p, crops: n_crops },
            bufs!(cloud: &self.enc.cloud, rec: crops => scratch: &scratch, pts: &pts, counts: &counts, rec_out: &rec),
        )?;
        self.net.local_encode(&pts, n_crops, &rec, &self.enc.scene, &self.enc.planes, Some(&counts))
    }

    /// Sample and score one MPPI batch, in per-sample or per-iteration fields.
    fn evaluate_batch(&self, mode: u32, samples: usize, iter: u32) -> Result<Eval<B::T>> {
        if self.per_iteration {
            self.evaluate_in_mean_field(mode, samples, iter)
        } else {
            self.evaluate(mode, samples, iter)
        }
    }

    fn cost_params(&self, crops: usize, first: usize) -> MppiCostParams {
        let (no, ni) = (self.fixed.n_outer, self.fixed.n_inner);
        MppiCostParams {
            crops: crops as u32,
            first: first as u32,
            n_outer: no as u32,
            n_inner: ni as u32,
            k_top: if self.o.k_inner == 0 { (ni / 4).max(1) } else { self.o.k_inner.min(ni) } as u32,
            w_free: self.o.w_free,
            w_contact: self.o.w_contact,
            w_reg: self.o.w_reg,
            k_outer: self.o.k_outer.max(1) as u32,
            w_collide: self.o.w_collide,
            _p0: 0,
            _p1: 0,
        }
    }

    /// Score the gripper points of `c` poses in the global field.
    fn global_cost(&self, c: usize, poses: &B::T, xi: &B::T, cost: &B::T) -> Result<()> {
        let nq = self.fixed.nq();
        let pp = PosePointsParams { m: c as u32, nq: nq as u32, mode: 0, stride: 12 };
        let q = self.net.backend.pose_points(&pp, poses, &self.fixed.gripper_q, &self.enc.scene)?;
        let logits = self.net.decode(Family::Global, &self.enc.planes, &q, 1, c * nq)?;
        self.net.backend.run(&self.cost_params(c, 0), bufs!(logits: &logits, xi => cost))
    }

    /// Crop, re-encode and score `c` crops, `fixed.crop_chunk` at a time.
    fn local_cost(&self, c: usize, crops: &B::T, xi: &B::T, cost: &B::T) -> Result<()> {
        let b = &self.net.backend;
        let nq = self.fixed.nq();
        for start in (0..c).step_by(self.fixed.crop_chunk) {
            let cn = self.fixed.crop_chunk.min(c - start);
            let post = self.encode_crops(cn, crops, start)?;
            let logits = self.net.decode(Family::Local, &post, &self.fixed.local_q, cn, nq)?;
            b.run(&self.cost_params(cn, start), bufs!(logits: &logits, xi => cost))?;
        }
        Ok(())
    }

    /// One MPPI iteration: evaluate samples around the means, update means and covariances.
    fn iterate(&self, it: usize) -> Result<()> {
        let e = self.evaluate_batch(sample_mode::SAMPLE, self.o.mppi_samples, it as u32 + 1)?;
        self.update(&e, self.o.mppi_samples)
    }

    /// The first iteration with the unrefined poses' evaluation folded in: one
    /// batch of S + 1 samples per grasp, the last at ξ = 0, whose costs are the
    /// "before" costs. The same numbers as evaluating the two apart (the crop
    /// key keeps each crop's resampling), in one local-encoder pass.
    fn first_iteration(&self) -> Result<B::T> {
        let b = &self.net.backend;
        let s = self.o.mppi_samples;
        let e = self.evaluate_batch(sample_mode::SAMPLE_THEN_ZERO, s + 1, 1)?;
        self.update(&e, s + 1)?;
        let idx: Vec<f32> = (0..self.u).map(|u| (u * (s + 1) + s) as f32).collect();
        let before = b.alloc(self.u * 4)?;
        let p = GatherRowsParams { rows: self.u as u32, width: 4, ..Default::default() };
        b.run(&p, bufs!(src: &e.cost, idx: &b.upload(&idx)? => out: &before))?;
        Ok(before)
    }

    /// Softmax update of the means and covariances from the first
    /// `mppi_samples` of every `stride` samples of `e`.
    fn update(&self, e: &Eval<B::T>, stride: usize) -> Result<()> {
        let p = MppiUpdateParams {
            grasps: self.u as u32,
            samples: self.o.mppi_samples as u32,
            lambda: self.o.lambda,
            decay: self.o.sigma_decay,
            floor: SIGMA_FLOOR,
            stride: stride as u32,
            ..Default::default()
        };
        self.net.backend.run(&p, bufs!(cost: &e.cost, xi: &e.xi, stats: self.stats => mu: &self.mu, sigma: &self.sigma))
    }
}

/// Initial covariance of every grasp: diag(σ_t², σ_r²).
fn sigma0(o: &InferenceConfig, u: usize) -> Vec<f32> {
    let mut s = vec![0f32; 36];
    for d in 0..3 {
        s[7 * d] = o.sigma_t[d] * o.sigma_t[d];
        s[7 * (d + 3)] = o.sigma_r[d] * o.sigma_r[d];
    }
    (0..u).flat_map(|_| s.iter().copied()).collect()
}

/// Run stage 3 on the `u` unique grasps of `top` (`refine = none` evaluates the
/// unrefined poses only). The final poses are moved back `o.standoff` along
/// their approach before their last evaluation, which validation reads.
pub fn refine<B: Backend>(
    net: &Net<B>,
    fixed: &Fixed<B>,
    enc: &Encoded<B>,
    top: &TopPairs<B>,
    o: &InferenceConfig,
    stats: &B::T,
    u: usize,
) -> Result<Refined<B::T>> {
    let b = &net.backend;
    let m = Mppi {
        net,
        fixed,
        o,
        enc,
        base: &top.base,
        stats,
        mu: b.upload(&vec![0.0; u * 6])?,
        sigma: b.upload(&sigma0(o, u))?,
        u,
        seed: (o.seed ^ (o.seed >> 32)) as u32,
        field: if o.refine == Refine::Global { Refine::Global } else { Refine::Local },
        per_iteration: o.refine == Refine::Local && o.local_field == LocalField::PerIteration,
        boxes: {
            let (nb, boxes) = CloudHitsParams::boxes(&net.cfg.gripper, o.cloud_margin, o.palm_margin);
            (b.upload(&boxes)?, nb)
        },
    };
    let before = if o.refine != Refine::None && o.mppi_iters > 0 {
        let before = m.first_iteration()?;
        for it in 1..o.mppi_iters {
            m.iterate(it)?;
        }
        before
    } else {
        m.evaluate(sample_mode::ZERO, 1, 0)?.cost
    };
    let last = if o.refine == Refine::None { sample_mode::ZERO } else { sample_mode::MEAN };
    let mut after = m.evaluate_at(last, 1, 0, o.standoff)?;
    let hits = match after.hits.take() {
        Some(h) => h,
        None => m.cloud(u, &after.poses, &after.cost, 0.0)?,
    };
    let unrefined = if (o.fallback == Fallback::Unrefined || o.validate_unrefined) && o.refine != Refine::None {
        // the poses at ξ = 0 (no standoff, as `before` was scored) and their cloud counts; w = 0 leaves the scratch cost alone
        let (_, poses, _) = m.sample(sample_mode::ZERO, 1, 0)?;
        let scratch = b.alloc(u * 4)?;
        let hits = m.cloud(u, &poses, &scratch, 0.0)?;
        Some((poses, hits))
    } else {
        None
    };
    Ok(Refined { before, after, hits, grasps: u, unrefined })
}
