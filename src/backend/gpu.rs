//! The GPU path: every op records a dispatch on one [`Stream`]; nothing is read
//! back until [`Backend::read`].
use std::sync::Arc;

use super::{Backend, PipeOp};
use crate::contract::{
    concat::ConcatParams, conv2d::Conv2dParams, conv_transpose::ConvTransposeParams, critic_pairs::CriticPairsParams,
    grasp_pose::GraspPoseParams, linear::LinearParams, local_residual::LocalResidualParams, max_pool::MaxPoolParams,
    plane_index::PlaneIndexParams, pose_points::PosePointsParams, scatter_max::ScatterParams, triplane_query::TriplaneQueryParams,
    vn_linear::VnLinearParams,
};
use crate::error::Result;
use crate::gpu::{Counts, GpuContext, GpuTensor, Stream};
use crate::kernels;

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
        Ok(self.stream.read_many(&[t])?.pop().unwrap_or_default())
    }
    fn read_many(&self, ts: &[&GpuTensor]) -> Result<Vec<Vec<f32>>> {
        Ok(self.stream.read_many(ts)?)
    }
    fn vn_linear(&self, p: &VnLinearParams, x: &GpuTensor, w: &GpuTensor, add: Option<&GpuTensor>) -> Result<GpuTensor> {
        let y = self.out(p.out_len())?;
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
        let y = self.out(ScatterParams::on(&cells.p, f).pooled_len())?;
        kernels::scatter_max::record(&self.stream, cells, f as u32, feat, &y)?;
        Ok(y)
    }
    fn scatter_mean(&self, cells: &Self::Cells, f: usize, feat: &GpuTensor) -> Result<GpuTensor> {
        let y = self.out(ScatterParams::on(&cells.p, f).planes_len())?;
        kernels::scatter_mean::record(&self.stream, cells, f as u32, feat, &y)?;
        Ok(y)
    }
    fn conv2d(&self, p: &Conv2dParams, x: &GpuTensor, w: &GpuTensor, b: &GpuTensor) -> Result<GpuTensor> {
        let y = self.out(p.out_len())?;
        kernels::conv2d::record(&self.stream, p, x, w, b, &y)?;
        Ok(y)
    }
    fn max_pool(&self, p: &MaxPoolParams, x: &GpuTensor) -> Result<GpuTensor> {
        let y = self.out(p.out_len())?;
        kernels::max_pool::record(&self.stream, p, x, &y)?;
        Ok(y)
    }
    fn conv_transpose(&self, p: &ConvTransposeParams, x: &GpuTensor, w: &GpuTensor, b: &GpuTensor) -> Result<GpuTensor> {
        let y = self.out(p.out_len())?;
        kernels::conv_transpose::record(&self.stream, p, x, w, b, &y)?;
        Ok(y)
    }
    fn concat(&self, p: &ConcatParams, a: &GpuTensor, b: &GpuTensor) -> Result<GpuTensor> {
        let y = self.out(p.out_len())?;
        kernels::concat::record(&self.stream, p, a, b, &y)?;
        Ok(y)
    }
    fn triplane_query(&self, p: &TriplaneQueryParams, planes: &GpuTensor, pts: &GpuTensor) -> Result<GpuTensor> {
        let y = self.out(p.out_len())?;
        kernels::triplane_query::record(&self.stream, p, planes, pts, &y)?;
        Ok(y)
    }
    fn linear(&self, p: &LinearParams, x: &GpuTensor, w: &GpuTensor, b: &GpuTensor, add: Option<&GpuTensor>) -> Result<GpuTensor> {
        let y = self.out(p.out_len())?;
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
        let y = self.out(p.out_len())?;
        kernels::pose_points::record(&self.stream, p, poses, pts, scene, &y)?;
        Ok(y)
    }
    fn grasp_pose(&self, p: &GraspPoseParams, contacts: &GpuTensor, heads: &GpuTensor) -> Result<GpuTensor> {
        let y = self.out(p.out_len())?;
        kernels::grasp_pose::record(&self.stream, p, contacts, heads, &y)?;
        Ok(y)
    }
    fn critic_pairs(&self, p: &CriticPairsParams, pairs: &GpuTensor, u: &GpuTensor, v: &GpuTensor) -> Result<GpuTensor> {
        let y = self.out(p.out_len())?;
        kernels::critic_pairs::record(&self.stream, p, pairs, u, v, &y)?;
        Ok(y)
    }
    fn alloc(&self, n: usize) -> Result<GpuTensor> {
        self.out(n)
    }
    fn sync(&self) {
        self.stream.sync();
    }
    fn flush(&self) {
        self.stream.flush();
    }
    fn counters(&self) -> Option<Counts> {
        Some(self.ctx.counters.snapshot())
    }
    fn max_tensor_len(&self) -> usize {
        self.ctx.limits.max_storage_buffer_binding_size as usize / 4
    }
    fn stage(&self, name: &str) {
        self.stream.set_stage(name);
    }
    fn device_times(&self) -> Option<Vec<(String, f64)>> {
        self.stream.device_times()
    }
    fn pipe(&self, op: PipeOp<'_, GpuTensor>) -> Result<()> {
        use crate::kernels as k;
        let s = &self.stream;
        match op {
            PipeOp::Fps { p, records, contacts, cand, stats, dist } => k::fps::record(s, &p, &[records, contacts, cand, stats, dist])?,
            PipeOp::GatherRows { p, src, idx, out } => k::gather_rows::record(s, &p, &[src, idx, out])?,
            PipeOp::PairScore { p, logits, pairs, rec, stats, score } => k::pair_score::record(s, &p, &[logits, pairs, rec, stats, score])?,
            PipeOp::TopK { p, scores, sel, stats, work } => k::topk::record(s, &p, &[scores, sel, stats, work])?,
            PipeOp::Unique { p, sel, pairs, slots, uniq, stats, map } => k::unique::record(s, &p, &[sel, pairs, slots, uniq, stats, map])?,
            PipeOp::MppiSample { p, base, mu, sigma, stats, xi, pose, crop } => {
                k::mppi_sample::record(s, &p, &[base, mu, sigma, stats, xi, pose, crop])?
            }
            PipeOp::Crop { p, crops, cloud, rec, scratch, pts, counts, rec_out } => {
                k::crop::record(s, &p, crops, &[cloud, rec, scratch, pts, counts, rec_out])?
            }
            PipeOp::CropMask { p, counts, planes } => k::crop_mask::record(s, &p, &[counts, planes])?,
            PipeOp::MppiCost { p, logits, xi, cost } => k::mppi_cost::record(s, &p, &[logits, xi, cost])?,
            PipeOp::MppiUpdate { p, cost, xi, stats, mu, sigma } => k::mppi_update::record(s, &p, &[cost, xi, stats, mu, sigma])?,
            PipeOp::FramePoints { p, poses, crops, pts, out } => k::frame_points::record(s, &p, &[poses, crops, pts, out])?,
            PipeOp::GraspContacts { p, cand, occ, stats, contacts } => k::grasp_contacts::record(s, &p, &[cand, occ, stats, contacts])?,
            PipeOp::OccupancyCom { p, logits, pts, cloud, scene, coms, stats } => {
                k::occupancy_com::record(s, &p, &[logits, pts, cloud, scene, coms, stats])?
            }
            PipeOp::PairPhysics { p, pairs, contacts, coms, critic, score } => {
                k::pair_physics::record(s, &p, &[pairs, contacts, coms, critic, score])?
            }
            PipeOp::PairRank { p, pairs, rec, phys, coms, weights, score } => {
                k::pair_rank::record(s, &p, &[pairs, rec, phys, coms, weights, score])?
            }
            PipeOp::CloudHits { p, poses, cloud, boxes, hits, cost } => k::cloud_hits::record(s, &p, &[poses, cloud, boxes, hits, cost])?,
            PipeOp::FinalPairs { p, slots, scores, poses, cand, uniq, evals, hits, out, fscore } => {
                k::final_pairs::record(s, &p, &[slots, scores, poses, cand, uniq, evals, hits, out, fscore])?
            }
        }
        Ok(())
    }
}
