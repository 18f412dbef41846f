//! The operations the network is composed of, on two backends: [`CpuBackend`]
//! (the [`crate::cpu`] references on host vectors) and [`GpuBackend`] (the WGSL
//! kernels, recorded into one [`Stream`] and read back only when asked).
//! The model code in [`super::net`] is written once against [`Backend`].

use std::sync::Arc;

use crate::error::Result;
use crate::gpu::{GpuContext, GpuTensor, Stream};
use crate::kernels::{
    concat::ConcatParams, conv2d::Conv2dParams, conv_transpose::ConvTransposeParams, critic_pairs::CriticPairsParams,
    grasp_pose::GraspPoseParams, linear::LinearParams, local_residual::LocalResidualParams, max_pool::MaxPoolParams,
    plane_index::PlaneIndexParams, pose_points::PosePointsParams, scatter_max::ScatterParams, triplane_query::TriplaneQueryParams,
    vn_linear::VnLinearParams,
};
use crate::kernels::{
    crop::CropParams, crop_mask::CropMaskParams, final_pairs::FinalPairsParams, fps::FpsParams, gather_rows::GatherRowsParams,
    mppi_cost::MppiCostParams, mppi_sample::MppiSampleParams, mppi_update::MppiUpdateParams, pair_score::PairScoreParams, topk::TopKParams,
    unique::UniqueParams,
};
use crate::{cpu, kernels};

/// A pipeline kernel with its params and buffers (shader order), for
/// [`Backend::pipe`]. Outputs are written in place into buffers the caller
/// allocated with [`Backend::alloc`]; no buffer may appear twice.
#[allow(missing_docs)]
pub enum PipeOp<'a, T> {
    /// `shaders/fps.wgsl`
    Fps { p: FpsParams, records: &'a T, contacts: &'a T, cand: &'a T, stats: &'a T, dist: &'a T },
    /// `shaders/gather_rows.wgsl`
    GatherRows { p: GatherRowsParams, src: &'a T, idx: &'a T, out: &'a T },
    /// `shaders/pair_score.wgsl`
    PairScore { p: PairScoreParams, logits: &'a T, pairs: &'a T, rec: &'a T, stats: &'a T, score: &'a T },
    /// `shaders/topk.wgsl`
    TopK { p: TopKParams, scores: &'a T, sel: &'a T, stats: &'a T, work: &'a T },
    /// `shaders/unique.wgsl`
    Unique { p: UniqueParams, sel: &'a T, pairs: &'a T, slots: &'a T, uniq: &'a T, stats: &'a T, map: &'a T },
    /// `shaders/mppi_sample.wgsl`
    MppiSample { p: MppiSampleParams, base: &'a T, mu: &'a T, sigma: &'a T, stats: &'a T, xi: &'a T, pose: &'a T, crop: &'a T },
    /// `shaders/crop.wgsl` over `crops` crops.
    Crop { p: CropParams, crops: usize, cloud: &'a T, rec: &'a T, scratch: &'a T, pts: &'a T, counts: &'a T, rec_out: &'a T },
    /// `shaders/crop_mask.wgsl`
    CropMask { p: CropMaskParams, counts: &'a T, planes: &'a T },
    /// `shaders/mppi_cost.wgsl`
    MppiCost { p: MppiCostParams, logits: &'a T, xi: &'a T, cost: &'a T },
    /// `shaders/mppi_update.wgsl`
    MppiUpdate { p: MppiUpdateParams, cost: &'a T, xi: &'a T, stats: &'a T, mu: &'a T, sigma: &'a T },
    /// `shaders/final_pairs.wgsl`
    FinalPairs {
        p: FinalPairsParams,
        slots: &'a T,
        scores: &'a T,
        poses: &'a T,
        cand: &'a T,
        uniq: &'a T,
        evals: &'a T,
        out: &'a T,
        fscore: &'a T,
    },
}

/// A device the network runs on. Tensors are flat f32 buffers; shapes travel in
/// the params structs.
pub trait Backend {
    /// Tensor handle.
    type T;
    /// Cell indices (and, on the GPU, cell lists) of a point set on its planes.
    type Cells;
    /// Human-readable name of what runs.
    fn name(&self) -> String;
    /// Upload host data.
    fn upload(&self, data: &[f32]) -> Result<Self::T>;
    /// Read a tensor back (on the GPU this submits all recorded work).
    fn read(&self, t: &Self::T) -> Result<Vec<f32>>;
    /// [`kernels::vn_linear`].
    fn vn_linear(&self, p: &VnLinearParams, x: &Self::T, w: &Self::T, add: Option<&Self::T>) -> Result<Self::T>;
    /// [`kernels::vn_leaky_relu`] over `count` vector channels.
    fn vn_leaky_relu(&self, count: usize, x: &Self::T, d: &Self::T) -> Result<Self::T>;
    /// [`kernels::plane_index`] (+ cell lists on the GPU).
    fn cells(&self, p: &PlaneIndexParams, pts: &Self::T) -> Result<Self::Cells>;
    /// [`kernels::scatter_max`]: `[batch][n][f]` → pooled, same shape.
    fn scatter_max(&self, cells: &Self::Cells, f: usize, feat: &Self::T) -> Result<Self::T>;
    /// [`kernels::scatter_mean`]: `[batch][n][f]` → `[batch][3][f][R][R]`.
    fn scatter_mean(&self, cells: &Self::Cells, f: usize, feat: &Self::T) -> Result<Self::T>;
    /// [`kernels::conv2d`].
    fn conv2d(&self, p: &Conv2dParams, x: &Self::T, w: &Self::T, b: &Self::T) -> Result<Self::T>;
    /// [`kernels::max_pool`].
    fn max_pool(&self, p: &MaxPoolParams, x: &Self::T) -> Result<Self::T>;
    /// [`kernels::conv_transpose`].
    fn conv_transpose(&self, p: &ConvTransposeParams, x: &Self::T, w: &Self::T, b: &Self::T) -> Result<Self::T>;
    /// [`kernels::concat`].
    fn concat(&self, p: &ConcatParams, a: &Self::T, b: &Self::T) -> Result<Self::T>;
    /// [`kernels::triplane_query`].
    fn triplane_query(&self, p: &TriplaneQueryParams, planes: &Self::T, pts: &Self::T) -> Result<Self::T>;
    /// [`kernels::linear`].
    fn linear(&self, p: &LinearParams, x: &Self::T, w: &Self::T, b: &Self::T, add: Option<&Self::T>) -> Result<Self::T>;
    /// [`kernels::local_residual`], in place on `local`.
    fn local_residual(&self, p: &LocalResidualParams, crops: &Self::T, scenes: &Self::T, global: &Self::T, local: &Self::T) -> Result<()>;
    /// [`kernels::pose_points`].
    fn pose_points(&self, p: &PosePointsParams, poses: &Self::T, pts: &Self::T, scene: &Self::T) -> Result<Self::T>;
    /// [`kernels::grasp_pose`].
    fn grasp_pose(&self, p: &GraspPoseParams, contacts: &Self::T, heads: &Self::T) -> Result<Self::T>;
    /// [`kernels::critic_pairs`].
    fn critic_pairs(&self, p: &CriticPairsParams, pairs: &Self::T, u: &Self::T, v: &Self::T) -> Result<Self::T>;
    /// A zero-filled tensor of `n` elements.
    fn alloc(&self, n: usize) -> Result<Self::T>;
    /// Run one pipeline kernel in place.
    fn pipe(&self, op: PipeOp<'_, Self::T>) -> Result<()>;
    /// Submit recorded work and wait (GPU); nothing on the CPU. For stage timings.
    fn sync(&self) {}
    /// Name the pipeline stage whose work is recorded next (device timing labels).
    fn stage(&self, _name: &str) {}
    /// Device time per stage from timestamp queries, where the backend has them.
    fn device_times(&self) -> Option<Vec<(String, f64)>> {
        None
    }
}

/// The CPU reference path.
#[derive(Default, Clone, Copy, Debug)]
pub struct CpuBackend;

/// CPU tensor: a host vector behind a `RefCell` so in-place kernels can share the trait.
pub type CpuTensor = std::cell::RefCell<Vec<f32>>;

impl Backend for CpuBackend {
    type T = CpuTensor;
    type Cells = (PlaneIndexParams, Vec<u32>);

    fn name(&self) -> String {
        "CPU reference (plain Rust)".into()
    }
    fn upload(&self, data: &[f32]) -> Result<CpuTensor> {
        Ok(CpuTensor::new(data.to_vec()))
    }
    fn read(&self, t: &CpuTensor) -> Result<Vec<f32>> {
        Ok(t.borrow().clone())
    }
    fn vn_linear(&self, p: &VnLinearParams, x: &CpuTensor, w: &CpuTensor, add: Option<&CpuTensor>) -> Result<CpuTensor> {
        let mut y = vec![0.0; (p.n * p.cout * 3) as usize];
        let a = add.map(|t| t.borrow());
        cpu::vn_linear::forward(p, &x.borrow(), &w.borrow(), a.as_deref().map(|v| v.as_slice()), &mut y);
        Ok(y.into())
    }
    fn vn_leaky_relu(&self, count: usize, x: &CpuTensor, d: &CpuTensor) -> Result<CpuTensor> {
        let mut y = vec![0.0; count * 3];
        cpu::vn_leaky_relu::forward(&x.borrow(), &d.borrow(), &mut y);
        Ok(y.into())
    }
    fn cells(&self, p: &PlaneIndexParams, pts: &CpuTensor) -> Result<Self::Cells> {
        let mut idx = vec![0u32; (p.batch * 3 * p.n) as usize];
        cpu::plane_index::forward(p, &pts.borrow(), &mut idx);
        Ok((*p, idx))
    }
    fn scatter_max(&self, cells: &Self::Cells, f: usize, feat: &CpuTensor) -> Result<CpuTensor> {
        let c = &cells.0;
        let p = ScatterParams { n: c.n, batch: c.batch, res: c.res, f: f as u32 };
        let mut y = vec![0.0; (c.batch * c.n) as usize * f];
        cpu::scatter_max::forward(&p, &feat.borrow(), &cells.1, &mut y);
        Ok(y.into())
    }
    fn scatter_mean(&self, cells: &Self::Cells, f: usize, feat: &CpuTensor) -> Result<CpuTensor> {
        let c = &cells.0;
        let p = ScatterParams { n: c.n, batch: c.batch, res: c.res, f: f as u32 };
        let mut y = vec![0.0; (c.batch * 3 * c.res * c.res) as usize * f];
        cpu::scatter_mean::forward(&p, &feat.borrow(), &cells.1, &mut y);
        Ok(y.into())
    }
    fn conv2d(&self, p: &Conv2dParams, x: &CpuTensor, w: &CpuTensor, b: &CpuTensor) -> Result<CpuTensor> {
        let mut y = vec![0.0; (p.batch * p.cout * p.h * p.w) as usize];
        cpu::conv2d::forward(p, &x.borrow(), &w.borrow(), &b.borrow(), &mut y);
        Ok(y.into())
    }
    fn max_pool(&self, p: &MaxPoolParams, x: &CpuTensor) -> Result<CpuTensor> {
        let mut y = vec![0.0; (p.planes * (p.h / 2) * (p.w / 2)) as usize];
        cpu::max_pool::forward(p, &x.borrow(), &mut y);
        Ok(y.into())
    }
    fn conv_transpose(&self, p: &ConvTransposeParams, x: &CpuTensor, w: &CpuTensor, b: &CpuTensor) -> Result<CpuTensor> {
        let mut y = vec![0.0; (p.batch * p.cout * 4 * p.h * p.w) as usize];
        cpu::conv_transpose::forward(p, &x.borrow(), &w.borrow(), &b.borrow(), &mut y);
        Ok(y.into())
    }
    fn concat(&self, p: &ConcatParams, a: &CpuTensor, b: &CpuTensor) -> Result<CpuTensor> {
        let mut y = vec![0.0; (p.outer * (p.na + p.nb)) as usize];
        cpu::concat::forward(p, &a.borrow(), &b.borrow(), &mut y);
        Ok(y.into())
    }
    fn triplane_query(&self, p: &TriplaneQueryParams, planes: &CpuTensor, pts: &CpuTensor) -> Result<CpuTensor> {
        let mut y = vec![0.0; (p.q * p.batch * p.c) as usize];
        cpu::triplane_query::forward(p, &planes.borrow(), &pts.borrow(), &mut y);
        Ok(y.into())
    }
    fn linear(&self, p: &LinearParams, x: &CpuTensor, w: &CpuTensor, b: &CpuTensor, add: Option<&CpuTensor>) -> Result<CpuTensor> {
        let mut y = vec![0.0; (p.rows * p.fout) as usize];
        let a = add.map(|t| t.borrow());
        let mut p = *p;
        if add.is_some() {
            p.flags |= kernels::linear::ADD;
        } else {
            p.flags &= !kernels::linear::ADD;
        }
        cpu::linear::forward(&p, &x.borrow(), &w.borrow(), &b.borrow(), a.as_deref().map(|v| v.as_slice()), &mut y);
        Ok(y.into())
    }
    fn local_residual(
        &self,
        p: &LocalResidualParams,
        crops: &CpuTensor,
        scenes: &CpuTensor,
        global: &CpuTensor,
        local: &CpuTensor,
    ) -> Result<()> {
        cpu::local_residual::forward(p, &crops.borrow(), &scenes.borrow(), &global.borrow(), &mut local.borrow_mut());
        Ok(())
    }
    fn pose_points(&self, p: &PosePointsParams, poses: &CpuTensor, pts: &CpuTensor, scene: &CpuTensor) -> Result<CpuTensor> {
        let mut y = vec![0.0; (p.m * p.nq * 3) as usize];
        cpu::pose_points::forward(p, &poses.borrow(), &pts.borrow(), &scene.borrow(), &mut y);
        Ok(y.into())
    }
    fn grasp_pose(&self, p: &GraspPoseParams, contacts: &CpuTensor, heads: &CpuTensor) -> Result<CpuTensor> {
        let mut y = vec![0.0; p.m as usize * 16];
        cpu::grasp_pose::forward(p, &contacts.borrow(), &heads.borrow(), &mut y);
        Ok(y.into())
    }
    fn critic_pairs(&self, p: &CriticPairsParams, pairs: &CpuTensor, u: &CpuTensor, v: &CpuTensor) -> Result<CpuTensor> {
        let mut y = vec![0.0; (p.pairs * p.hid) as usize];
        cpu::critic_pairs::forward(p, &pairs.borrow(), &u.borrow(), &v.borrow(), &mut y);
        Ok(y.into())
    }
    fn alloc(&self, n: usize) -> Result<CpuTensor> {
        Ok(CpuTensor::new(vec![0.0; n]))
    }
    fn pipe(&self, op: PipeOp<'_, CpuTensor>) -> Result<()> {
        use cpu as c;
        match op {
            PipeOp::Fps { p, records, contacts, cand, stats, dist: _ } => {
                c::fps::forward(&p, &records.borrow(), &contacts.borrow(), &mut cand.borrow_mut(), &mut stats.borrow_mut())
            }
            PipeOp::GatherRows { p, src, idx, out } => c::gather_rows::forward(&p, &src.borrow(), &idx.borrow(), &mut out.borrow_mut()),
            PipeOp::PairScore { p, logits, pairs, rec, stats, score } => {
                c::pair_score::forward(&p, &logits.borrow(), &pairs.borrow(), &rec.borrow(), &stats.borrow(), &mut score.borrow_mut())
            }
            PipeOp::TopK { p, scores, sel, stats, work: _ } => {
                c::topk::forward(&p, &scores.borrow(), &mut sel.borrow_mut(), &mut stats.borrow_mut())
            }
            PipeOp::Unique { p, sel, pairs, slots, uniq, stats, map: _ } => c::unique::forward(
                &p,
                &sel.borrow(),
                &pairs.borrow(),
                &mut slots.borrow_mut(),
                &mut uniq.borrow_mut(),
                &mut stats.borrow_mut(),
            ),
            PipeOp::MppiSample { p, base, mu, sigma, stats, xi, pose, crop } => c::mppi_sample::forward(
                &p,
                &base.borrow(),
                &mu.borrow(),
                &sigma.borrow(),
                &stats.borrow(),
                &mut xi.borrow_mut(),
                &mut pose.borrow_mut(),
                &mut crop.borrow_mut(),
            ),
            PipeOp::Crop { p, crops, cloud, rec, scratch: _, pts, counts, rec_out } => c::crop::forward(
                &p,
                crops,
                &cloud.borrow(),
                &rec.borrow(),
                &mut pts.borrow_mut(),
                &mut counts.borrow_mut(),
                &mut rec_out.borrow_mut(),
            ),
            PipeOp::CropMask { p, counts, planes } => c::crop_mask::forward(&p, &counts.borrow(), &mut planes.borrow_mut()),
            PipeOp::MppiCost { p, logits, xi, cost } => c::mppi_cost::forward(&p, &logits.borrow(), &xi.borrow(), &mut cost.borrow_mut()),
            PipeOp::MppiUpdate { p, cost, xi, stats, mu, sigma } => {
                c::mppi_update::forward(&p, &cost.borrow(), &xi.borrow(), &stats.borrow(), &mut mu.borrow_mut(), &mut sigma.borrow_mut())
            }
            PipeOp::FinalPairs { p, slots, scores, poses, cand, uniq, evals, out, fscore } => c::final_pairs::forward(
                &p,
                &slots.borrow(),
                &scores.borrow(),
                &poses.borrow(),
                &cand.borrow(),
                &uniq.borrow(),
                &evals.borrow(),
                &mut out.borrow_mut(),
                &mut fscore.borrow_mut(),
            ),
        }
        Ok(())
    }
}

/// The GPU path: every op records a dispatch on one stream; nothing is read back
/// until [`Backend::read`].
pub struct GpuBackend {
    /// The device.
    pub ctx: Arc<GpuContext>,
    /// Where dispatches are recorded.
    pub stream: Stream,
}

impl GpuBackend {
    /// A backend recording on a fresh stream of `ctx`.
    pub fn new(ctx: &Arc<GpuContext>) -> Self {
        Self { ctx: ctx.clone(), stream: Stream::new(ctx) }
    }

    /// A backend whose stream times every dispatch with timestamp queries (when
    /// the adapter has them), for per-stage device times.
    pub fn timed(ctx: &Arc<GpuContext>) -> Self {
        Self { ctx: ctx.clone(), stream: Stream::timed(ctx) }
    }
    /// An output buffer from the pool: every kernel writes its whole output.
    fn out(&self, n: usize) -> Result<GpuTensor> {
        Ok(self.stream.scratch(n)?)
    }
}

impl Backend for GpuBackend {
    type T = GpuTensor;
    type Cells = kernels::csr::Cells;

    fn name(&self) -> String {
        format!("GPU: {}", self.ctx.describe())
    }
    fn upload(&self, data: &[f32]) -> Result<GpuTensor> {
        Ok(self.ctx.upload_f32(data)?)
    }
    fn read(&self, t: &GpuTensor) -> Result<Vec<f32>> {
        self.stream.flush();
        Ok(self.ctx.read_f32(t)?)
    }
    fn vn_linear(&self, p: &VnLinearParams, x: &GpuTensor, w: &GpuTensor, add: Option<&GpuTensor>) -> Result<GpuTensor> {
        let y = self.out((p.n * p.cout * 3) as usize)?;
        let p = VnLinearParams { add: add.is_some() as u32, ..*p };
        kernels::vn_linear::record(&self.stream, &p, x, w, add.unwrap_or(x), &y)?;
        Ok(y)
    }
    fn vn_leaky_relu(&self, count: usize, x: &GpuTensor, d: &GpuTensor) -> Result<GpuTensor> {
        let y = self.out(count * 3)?;
        let p = kernels::vn_leaky_relu::VnLeakyReluParams { count: count as u32, _p: [0; 3] };
        kernels::vn_leaky_relu::record(&self.stream, &p, x, d, &y)?;
        Ok(y)
    }
    fn cells(&self, p: &PlaneIndexParams, pts: &GpuTensor) -> Result<Self::Cells> {
        Ok(kernels::csr::build(&self.stream, p, pts)?)
    }
    fn scatter_max(&self, cells: &Self::Cells, f: usize, feat: &GpuTensor) -> Result<GpuTensor> {
        let y = self.out((cells.p.batch * cells.p.n) as usize * f)?;
        kernels::scatter_max::record(&self.stream, cells, f as u32, feat, &y)?;
        Ok(y)
    }
    fn scatter_mean(&self, cells: &Self::Cells, f: usize, feat: &GpuTensor) -> Result<GpuTensor> {
        let c = &cells.p;
        let y = self.out((c.batch * 3 * c.res * c.res) as usize * f)?;
        kernels::scatter_mean::record(&self.stream, cells, f as u32, feat, &y)?;
        Ok(y)
    }
    fn conv2d(&self, p: &Conv2dParams, x: &GpuTensor, w: &GpuTensor, b: &GpuTensor) -> Result<GpuTensor> {
        let y = self.out((p.batch * p.cout * p.h * p.w) as usize)?;
        kernels::conv2d::record(&self.stream, p, x, w, b, &y)?;
        Ok(y)
    }
    fn max_pool(&self, p: &MaxPoolParams, x: &GpuTensor) -> Result<GpuTensor> {
        let y = self.out((p.planes * (p.h / 2) * (p.w / 2)) as usize)?;
        kernels::max_pool::record(&self.stream, p, x, &y)?;
        Ok(y)
    }
    fn conv_transpose(&self, p: &ConvTransposeParams, x: &GpuTensor, w: &GpuTensor, b: &GpuTensor) -> Result<GpuTensor> {
        let y = self.out((p.batch * p.cout * 4 * p.h * p.w) as usize)?;
        kernels::conv_transpose::record(&self.stream, p, x, w, b, &y)?;
        Ok(y)
    }
    fn concat(&self, p: &ConcatParams, a: &GpuTensor, b: &GpuTensor) -> Result<GpuTensor> {
        let y = self.out((p.outer * (p.na + p.nb)) as usize)?;
        kernels::concat::record(&self.stream, p, a, b, &y)?;
        Ok(y)
    }
    fn triplane_query(&self, p: &TriplaneQueryParams, planes: &GpuTensor, pts: &GpuTensor) -> Result<GpuTensor> {
        let y = self.out((p.q * p.batch * p.c) as usize)?;
        kernels::triplane_query::record(&self.stream, p, planes, pts, &y)?;
        Ok(y)
    }
    fn linear(&self, p: &LinearParams, x: &GpuTensor, w: &GpuTensor, b: &GpuTensor, add: Option<&GpuTensor>) -> Result<GpuTensor> {
        let y = self.out((p.rows * p.fout) as usize)?;
        let mut p = *p;
        if add.is_some() {
            p.flags |= kernels::linear::ADD;
        }
        kernels::linear::record(&self.stream, &p, x, w, b, add.unwrap_or(x), &y)?;
        Ok(y)
    }
    fn local_residual(
        &self,
        p: &LocalResidualParams,
        crops: &GpuTensor,
        scenes: &GpuTensor,
        global: &GpuTensor,
        local: &GpuTensor,
    ) -> Result<()> {
        Ok(kernels::local_residual::record(&self.stream, p, crops, scenes, global, local)?)
    }
    fn pose_points(&self, p: &PosePointsParams, poses: &GpuTensor, pts: &GpuTensor, scene: &GpuTensor) -> Result<GpuTensor> {
        let y = self.out((p.m * p.nq * 3) as usize)?;
        kernels::pose_points::record(&self.stream, p, poses, pts, scene, &y)?;
        Ok(y)
    }
    fn grasp_pose(&self, p: &GraspPoseParams, contacts: &GpuTensor, heads: &GpuTensor) -> Result<GpuTensor> {
        let y = self.out(p.m as usize * 16)?;
        kernels::grasp_pose::record(&self.stream, p, contacts, heads, &y)?;
        Ok(y)
    }
    fn critic_pairs(&self, p: &CriticPairsParams, pairs: &GpuTensor, u: &GpuTensor, v: &GpuTensor) -> Result<GpuTensor> {
        let y = self.out((p.pairs * p.hid) as usize)?;
        kernels::critic_pairs::record(&self.stream, p, pairs, u, v, &y)?;
        Ok(y)
    }
    fn alloc(&self, n: usize) -> Result<GpuTensor> {
        self.out(n)
    }
    fn sync(&self) {
        self.stream.flush();
        self.ctx.sync();
    }
    fn stage(&self, name: &str) {
        self.stream.set_stage(name);
    }
    fn device_times(&self) -> Option<Vec<(String, f64)>> {
        self.stream.device_times()
    }
    fn pipe(&self, op: PipeOp<'_, GpuTensor>) -> Result<()> {
        use kernels::groups_1d as g1;
        let s = &self.stream;
        let one = [1, 1, 1];
        match op {
            PipeOp::Fps { p, records, contacts, cand, stats, dist } => {
                kernels::fps::record(s, &p, &[records, contacts, cand, stats, dist], one)?
            }
            PipeOp::GatherRows { p, src, idx, out } => {
                kernels::gather_rows::record(s, &p, &[src, idx, out], g1((p.rows * p.width) as usize, 256))?
            }
            PipeOp::PairScore { p, logits, pairs, rec, stats, score } => {
                kernels::pair_score::record(s, &p, &[logits, pairs, rec, stats, score], g1(p.pairs as usize, 256))?
            }
            PipeOp::TopK { p, scores, sel, stats, work } => kernels::topk::record(s, &p, &[scores, sel, stats, work], one)?,
            PipeOp::Unique { p, sel, pairs, slots, uniq, stats, map } => {
                kernels::unique::record(s, &p, &[sel, pairs, slots, uniq, stats, map], one)?
            }
            PipeOp::MppiSample { p, base, mu, sigma, stats, xi, pose, crop } => {
                kernels::mppi_sample::record(s, &p, &[base, mu, sigma, stats, xi, pose, crop], g1((p.grasps * p.samples) as usize, 64))?
            }
            PipeOp::Crop { p, crops, cloud, rec, scratch, pts, counts, rec_out } => {
                kernels::crop::record(s, &p, &[cloud, rec, scratch, pts, counts, rec_out], crate::gpu::split_groups(crops as u32))?
            }
            PipeOp::CropMask { p, counts, planes } => {
                kernels::crop_mask::record(s, &p, &[counts, planes], g1((p.crops * p.per) as usize, 256))?
            }
            PipeOp::MppiCost { p, logits, xi, cost } => kernels::mppi_cost::record(s, &p, &[logits, xi, cost], g1(p.crops as usize, 64))?,
            PipeOp::MppiUpdate { p, cost, xi, stats, mu, sigma } => {
                kernels::mppi_update::record(s, &p, &[cost, xi, stats, mu, sigma], g1(p.grasps as usize, 64))?
            }
            PipeOp::FinalPairs { p, slots, scores, poses, cand, uniq, evals, out, fscore } => {
                kernels::final_pairs::record(s, &p, &[slots, scores, poses, cand, uniq, evals, out, fscore], g1(p.k as usize, 64))?
            }
        }
        Ok(())
    }
}
