//! The CPU reference path: every op runs its [`crate::cpu`] twin on host vectors.
use super::{Backend, PipeOp};
use crate::contract::{
    concat::ConcatParams, conv2d::Conv2dParams, conv_transpose::ConvTransposeParams, critic_pairs::CriticPairsParams,
    grasp_pose::GraspPoseParams, linear, linear::LinearParams, local_residual::LocalResidualParams, max_pool::MaxPoolParams,
    plane_index::PlaneIndexParams, pose_points::PosePointsParams, scatter_max::ScatterParams, triplane_query::TriplaneQueryParams,
    vn_linear::VnLinearParams,
};
use crate::cpu;
use crate::error::Result;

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
        let mut y = vec![0.0; p.out_len()];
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
        let p = ScatterParams::on(&cells.0, f);
        let mut y = vec![0.0; p.pooled_len()];
        cpu::scatter_max::forward(&p, &feat.borrow(), &cells.1, &mut y);
        Ok(y.into())
    }
    fn scatter_mean(&self, cells: &Self::Cells, f: usize, feat: &CpuTensor) -> Result<CpuTensor> {
        let p = ScatterParams::on(&cells.0, f);
        let mut y = vec![0.0; p.planes_len()];
        cpu::scatter_mean::forward(&p, &feat.borrow(), &cells.1, &mut y);
        Ok(y.into())
    }
    fn conv2d(&self, p: &Conv2dParams, x: &CpuTensor, w: &CpuTensor, b: &CpuTensor) -> Result<CpuTensor> {
        let mut y = vec![0.0; p.out_len()];
        cpu::conv2d::forward(p, &x.borrow(), &w.borrow(), &b.borrow(), &mut y);
        Ok(y.into())
    }
    fn max_pool(&self, p: &MaxPoolParams, x: &CpuTensor) -> Result<CpuTensor> {
        let mut y = vec![0.0; p.out_len()];
        cpu::max_pool::forward(p, &x.borrow(), &mut y);
        Ok(y.into())
    }
    fn conv_transpose(&self, p: &ConvTransposeParams, x: &CpuTensor, w: &CpuTensor, b: &CpuTensor) -> Result<CpuTensor> {
        let mut y = vec![0.0; p.out_len()];
        cpu::conv_transpose::forward(p, &x.borrow(), &w.borrow(), &b.borrow(), &mut y);
        Ok(y.into())
    }
    fn concat(&self, p: &ConcatParams, a: &CpuTensor, b: &CpuTensor) -> Result<CpuTensor> {
        let mut y = vec![0.0; p.out_len()];
        cpu::concat::forward(p, &a.borrow(), &b.borrow(), &mut y);
        Ok(y.into())
    }
    fn triplane_query(&self, p: &TriplaneQueryParams, planes: &CpuTensor, pts: &CpuTensor) -> Result<CpuTensor> {
        let mut y = vec![0.0; p.out_len()];
        cpu::triplane_query::forward(p, &planes.borrow(), &pts.borrow(), &mut y);
        Ok(y.into())
    }
    fn linear(&self, p: &LinearParams, x: &CpuTensor, w: &CpuTensor, b: &CpuTensor, add: Option<&CpuTensor>) -> Result<CpuTensor> {
        let mut y = vec![0.0; p.out_len()];
        let a = add.map(|t| t.borrow());
        let mut p = *p;
        if add.is_some() {
            p.flags |= linear::ADD;
        } else {
            p.flags &= !linear::ADD;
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
        let mut y = vec![0.0; p.out_len()];
        cpu::pose_points::forward(p, &poses.borrow(), &pts.borrow(), &scene.borrow(), &mut y);
        Ok(y.into())
    }
    fn grasp_pose(&self, p: &GraspPoseParams, contacts: &CpuTensor, heads: &CpuTensor) -> Result<CpuTensor> {
        let mut y = vec![0.0; p.out_len()];
        cpu::grasp_pose::forward(p, &contacts.borrow(), &heads.borrow(), &mut y);
        Ok(y.into())
    }
    fn critic_pairs(&self, p: &CriticPairsParams, pairs: &CpuTensor, u: &CpuTensor, v: &CpuTensor) -> Result<CpuTensor> {
        let mut y = vec![0.0; p.out_len()];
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
            PipeOp::GraspContacts { p, cand, occ, stats, contacts } => {
                c::grasp_contacts::forward(&p, &cand.borrow(), &occ.borrow(), &stats.borrow(), &mut contacts.borrow_mut())
            }
            PipeOp::OccupancyCom { p, logits, pts, cloud, scene, coms, stats } => c::occupancy_com::forward(
                &p,
                &logits.borrow(),
                &pts.borrow(),
                &cloud.borrow(),
                &scene.borrow(),
                &mut coms.borrow_mut(),
                &mut stats.borrow_mut(),
            ),
            PipeOp::PairPhysics { p, pairs, contacts, coms, critic, score } => {
                c::pair_physics::forward(&p, &pairs.borrow(), &contacts.borrow(), &coms.borrow(), &critic.borrow(), &mut score.borrow_mut())
            }
            PipeOp::PairRank { p, pairs, rec, phys, coms, weights, score } => c::pair_rank::forward(
                &p,
                &pairs.borrow(),
                &rec.borrow(),
                &phys.borrow(),
                &coms.borrow(),
                &weights.borrow(),
                &mut score.borrow_mut(),
            ),
            PipeOp::FramePoints { p, poses, crops, pts, out } => {
                c::frame_points::forward(&p, &poses.borrow(), &crops.borrow(), &pts.borrow(), &mut out.borrow_mut())
            }
            PipeOp::CloudHits { p, poses, cloud, boxes, hits, cost } => c::cloud_hits::forward(
                &p,
                &poses.borrow(),
                &cloud.borrow(),
                &boxes.borrow(),
                &mut hits.borrow_mut(),
                &mut cost.borrow_mut(),
            ),
            PipeOp::FinalPairs { p, slots, scores, poses, cand, uniq, evals, hits, out, fscore } => c::final_pairs::forward(
                &p,
                &slots.borrow(),
                &scores.borrow(),
                &poses.borrow(),
                &cand.borrow(),
                &uniq.borrow(),
                &evals.borrow(),
                &hits.borrow(),
                &mut out.borrow_mut(),
                &mut fscore.borrow_mut(),
            ),
        }
        Ok(())
    }
}
