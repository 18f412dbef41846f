//! The backend layer: the operations the network and the pipeline are composed
//! of, on three implementations — [`CpuBackend`] (the [`crate::cpu`] references
//! on host vectors), [`GpuBackend`] (the WGSL kernels, recorded on one
//! [`Stream`](crate::gpu::Stream) and read back only when asked) and
//! [`CountBackend`] (computes nothing, counts FLOPs and bytes from the kernel
//! contracts). The network ([`crate::model::Net`]) and the pipeline stages are
//! written once against [`Backend`]; output sizes, workgroups and work come from
//! each kernel's contract in [`crate::contract`], so they are written once too.

mod count;
mod cpu;
mod gpu;

pub use count::CountBackend;
pub use cpu::{CpuBackend, CpuTensor};
pub use gpu::GpuBackend;

pub use crate::contract::Work;
use crate::contract::{
    cloud_hits::CloudHitsParams, grasp_contacts::GraspContactsParams, occupancy_com::OccupancyComParams, pair_physics::PairPhysicsParams,
    pair_rank::PairRankParams,
};
use crate::contract::{
    concat::ConcatParams, conv2d::Conv2dParams, conv_transpose::ConvTransposeParams, critic_pairs::CriticPairsParams,
    grasp_pose::GraspPoseParams, linear::LinearParams, local_residual::LocalResidualParams, max_pool::MaxPoolParams,
    plane_index::PlaneIndexParams, pose_points::PosePointsParams, triplane_query::TriplaneQueryParams, vn_linear::VnLinearParams,
};
use crate::contract::{
    crop::CropParams, crop_mask::CropMaskParams, final_pairs::FinalPairsParams, fps::FpsParams, frame_points::FramePointsParams,
    gather_rows::GatherRowsParams, mppi_cost::MppiCostParams, mppi_sample::MppiSampleParams, mppi_update::MppiUpdateParams,
    pair_score::PairScoreParams, topk::TopKParams, unique::UniqueParams,
};
use crate::error::Result;
use crate::gpu::Counts;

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
    /// `shaders/grasp_contacts.wgsl`
    GraspContacts { p: GraspContactsParams, cand: &'a T, occ: &'a T, stats: &'a T, contacts: &'a T },
    /// `shaders/occupancy_com.wgsl`
    OccupancyCom { p: OccupancyComParams, logits: &'a T, pts: &'a T, cloud: &'a T, scene: &'a T, coms: &'a T, stats: &'a T },
    /// `shaders/pair_physics.wgsl`
    PairPhysics { p: PairPhysicsParams, pairs: &'a T, contacts: &'a T, coms: &'a T, critic: &'a T, score: &'a T },
    /// `shaders/pair_rank.wgsl`
    PairRank { p: PairRankParams, pairs: &'a T, rec: &'a T, phys: &'a T, coms: &'a T, weights: &'a T, score: &'a T },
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
    /// `shaders/frame_points.wgsl`
    FramePoints { p: FramePointsParams, poses: &'a T, crops: &'a T, pts: &'a T, out: &'a T },
    /// `shaders/cloud_hits.wgsl`
    CloudHits { p: CloudHitsParams, poses: &'a T, cloud: &'a T, boxes: &'a T, hits: &'a T, cost: &'a T },
    /// `shaders/final_pairs.wgsl`
    FinalPairs {
        p: FinalPairsParams,
        slots: &'a T,
        scores: &'a T,
        poses: &'a T,
        cand: &'a T,
        uniq: &'a T,
        evals: &'a T,
        hits: &'a T,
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
    /// Read a tensor back (on the GPU this submits all recorded work and waits).
    fn read(&self, t: &Self::T) -> Result<Vec<f32>>;
    /// Read several tensors back at once (on the GPU: one copy, one host wait).
    fn read_many(&self, ts: &[&Self::T]) -> Result<Vec<Vec<f32>>> {
        ts.iter().map(|t| self.read(t)).collect()
    }
    /// [`crate::kernels::vn_linear`].
    fn vn_linear(&self, p: &VnLinearParams, x: &Self::T, w: &Self::T, add: Option<&Self::T>) -> Result<Self::T>;
    /// [`crate::kernels::vn_leaky_relu`] over `count` vector channels.
    fn vn_leaky_relu(&self, count: usize, x: &Self::T, d: &Self::T) -> Result<Self::T>;
    /// [`crate::kernels::plane_index`] (+ cell lists on the GPU).
    fn cells(&self, p: &PlaneIndexParams, pts: &Self::T) -> Result<Self::Cells>;
    /// [`crate::kernels::scatter_max`]: `[batch][n][f]` → pooled, same shape.
    fn scatter_max(&self, cells: &Self::Cells, f: usize, feat: &Self::T) -> Result<Self::T>;
    /// [`crate::kernels::scatter_mean`]: `[batch][n][f]` → `[batch][3][f][R][R]`.
    fn scatter_mean(&self, cells: &Self::Cells, f: usize, feat: &Self::T) -> Result<Self::T>;
    /// [`crate::kernels::conv2d`].
    fn conv2d(&self, p: &Conv2dParams, x: &Self::T, w: &Self::T, b: &Self::T) -> Result<Self::T>;
    /// [`crate::kernels::max_pool`].
    fn max_pool(&self, p: &MaxPoolParams, x: &Self::T) -> Result<Self::T>;
    /// [`crate::kernels::conv_transpose`].
    fn conv_transpose(&self, p: &ConvTransposeParams, x: &Self::T, w: &Self::T, b: &Self::T) -> Result<Self::T>;
    /// [`crate::kernels::concat`].
    fn concat(&self, p: &ConcatParams, a: &Self::T, b: &Self::T) -> Result<Self::T>;
    /// [`crate::kernels::triplane_query`].
    fn triplane_query(&self, p: &TriplaneQueryParams, planes: &Self::T, pts: &Self::T) -> Result<Self::T>;
    /// [`crate::kernels::linear`].
    fn linear(&self, p: &LinearParams, x: &Self::T, w: &Self::T, b: &Self::T, add: Option<&Self::T>) -> Result<Self::T>;
    /// [`crate::kernels::local_residual`], in place on `local`.
    fn local_residual(&self, p: &LocalResidualParams, crops: &Self::T, scenes: &Self::T, global: &Self::T, local: &Self::T) -> Result<()>;
    /// [`crate::kernels::pose_points`].
    fn pose_points(&self, p: &PosePointsParams, poses: &Self::T, pts: &Self::T, scene: &Self::T) -> Result<Self::T>;
    /// [`crate::kernels::grasp_pose`].
    fn grasp_pose(&self, p: &GraspPoseParams, contacts: &Self::T, heads: &Self::T) -> Result<Self::T>;
    /// [`crate::kernels::critic_pairs`].
    fn critic_pairs(&self, p: &CriticPairsParams, pairs: &Self::T, u: &Self::T, v: &Self::T) -> Result<Self::T>;
    /// A zero-filled tensor of `n` elements.
    fn alloc(&self, n: usize) -> Result<Self::T>;
    /// Run one pipeline kernel in place.
    fn pipe(&self, op: PipeOp<'_, Self::T>) -> Result<()>;
    /// Submit recorded work and wait (GPU); nothing on the CPU. For stage timings.
    fn sync(&self) {}
    /// Submit recorded work without waiting (GPU); nothing on the CPU.
    fn flush(&self) {}
    /// Name the pipeline stage whose work is recorded next (device timing labels).
    fn stage(&self, _name: &str) {}
    /// Dispatches, submits and host waits so far, where the backend has a device.
    fn counters(&self) -> Option<Counts> {
        None
    }
    /// The largest tensor (elements) this backend may hold, e.g. the adapter's
    /// storage-binding limit; sizes the refinement's crop chunks. Host backends
    /// use 2²⁵ (128 MiB), the binding limit WebGPU guarantees.
    fn max_tensor_len(&self) -> usize {
        1 << 25
    }
    /// Device time per stage from timestamp queries, where the backend has them.
    fn device_times(&self) -> Option<Vec<(String, f64)>> {
        None
    }
}

impl<T> PipeOp<'_, T> {
    /// FLOPs and bytes of the op, from its kernel's contract.
    pub fn work(&self) -> Work {
        use crate::contract::Contract;
        match self {
            PipeOp::Fps { p, .. } => p.work(),
            PipeOp::GatherRows { p, .. } => p.work(),
            PipeOp::PairScore { p, .. } => p.work(),
            PipeOp::GraspContacts { p, .. } => p.work(),
            PipeOp::OccupancyCom { p, .. } => p.work(),
            PipeOp::PairPhysics { p, .. } => p.work(),
            PipeOp::PairRank { p, .. } => p.work(),
            PipeOp::TopK { p, .. } => p.work(),
            PipeOp::Unique { p, .. } => p.work(),
            PipeOp::MppiSample { p, .. } => p.work(),
            PipeOp::Crop { p, crops, .. } => p.work(*crops),
            PipeOp::CropMask { p, .. } => p.work(),
            PipeOp::MppiCost { p, .. } => p.work(),
            PipeOp::MppiUpdate { p, .. } => p.work(),
            PipeOp::FramePoints { p, .. } => p.work(),
            PipeOp::CloudHits { p, .. } => p.work(),
            PipeOp::FinalPairs { p, .. } => p.work(),
        }
    }
}
