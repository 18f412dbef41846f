//! Every kernel of the engine, one module per shader stem. A module holds the
//! kernel's `#[repr(C)]` params (mirrored by the WGSL `Params`), its contract as
//! a [`Kernel`] impl (named buffers in binding order, launches, work) and its
//! CPU twin in plain Rust (the test oracle and the last-resort path). How a
//! kernel is run is not here: [`crate::backend::Backend::run`] records its
//! launches on the GPU, runs its twin on the CPU, or adds up its work.
//!
//! This module imports nothing of the device side (`crate::gpu`,
//! `crate::backend`, wgpu): a twin shares nothing with the GPU path but these
//! descriptions (enforced by `tests/engine/layers.rs`).
//!
//! Also here, because the WGSL and the twins must agree on them bit for bit:
//! the counter-based RNG ([`rng`]), the pipeline's shared stats slots and the
//! record layouts ([`layout`], mirrored in `shaders/common/layout.wgsl`), and
//! the shader registry ([`Shader`]).

pub mod hostmm;
pub mod layout;
pub mod rng;
#[macro_use]
mod registry;
pub use registry::{Mirror, ParamsMember, ScalarKind};

// Every kernel: `Shader variant => module, [commons], [entry points], the type
// whose Kernel impl holds the bindings; { the WGSL Params members in order,
// each `= rust_field` or `= rust_array[i]` where the names differ };` declares
// `pub mod <module>;`, registers `shaders/<module>.wgsl` and lists its Params
// layout for the naga check. Adding a kernel is one line here.
registry! {
    VnLinear => vn_linear, [], ["main"], vn_linear::VnLinearParams; { n, cin, cout, add };
    VnLeakyRelu => vn_leaky_relu, [], ["main"], vn_leaky_relu::VnLeakyReluParams; { count, _p0 = _p[0], _p1 = _p[1], _p2 = _p[2] };
    Linear => linear, [GEMM], ["main"], linear::LinearParams; { rows, fin, fout, flags };
    Conv2d => conv2d, [], ["main"], conv2d::Conv2dParams; { batch, cin, cout, h, w, ksize, relu, _pad };
    ConvTranspose => conv_transpose, [GEMM], ["main"], conv_transpose::ConvTransposeParams; { batch, cin, cout, h, w, _p0 = _p[0], _p1 = _p[1], _p2 = _p[2] };
    MaxPool => max_pool, [], ["main"], max_pool::MaxPoolParams; { planes, h, w, _pad };
    Concat => concat, [], ["main"], concat::ConcatParams; { outer, na, nb, _pad };
    PlaneIndex => plane_index, [TRIPLANE], ["main"], plane_index::PlaneIndexParams; { n, batch, res, _pad };
    Csr => csr, [SCAN], ["scan_blocks", "scan_totals", "scan_add", "clear", "fill", "sort"], csr::CsrLists; { total, n, entries, nblocks };
    ScatterMax => scatter_max, [], ["cell_max", "gather"], scatter_max::ScatterMax; { n, batch, res, f };
    ScatterMean => scatter_mean, [], ["main"], scatter_mean::ScatterMean; { n, batch, res, f };
    TriplaneQuery => triplane_query, [TRIPLANE, BILINEAR], ["main"], triplane_query::TriplaneQueryParams; { q, batch, res, c };
    LocalResidual => local_residual, [LAYOUT, TRIPLANE, BILINEAR], ["main"], local_residual::LocalResidualParams; { crops, res_l, c, res_g };
    PosePoints => pose_points, [LAYOUT], ["main"], pose_points::PosePointsParams; { m, nq, mode, stride };
    GraspPose => grasp_pose, [LAYOUT], ["main"], grasp_pose::GraspPoseParams; { m, depth, _p0 = _p[0], _p1 = _p[1] };
    CriticPairs => critic_pairs, [], ["main"], critic_pairs::CriticPairsParams; { pairs, hid, _p0 = _p[0], _p1 = _p[1] };
    Fps => fps, [LAYOUT, ARGMAX], ["main"], fps::FpsParams; { n, k, thr, _pad };
    GatherRows => gather_rows, [], ["main"], gather_rows::GatherRowsParams; { rows, width, _p0, _p1 };
    PairScore => pair_score, [LAYOUT], ["main"], pair_score::PairScoreParams; { pairs, depth, min_dist, _pad };
    TopK => topk, [LAYOUT, ARGMAX], ["main"], topk::TopKParams; { n, k, slot, start };
    Unique => unique, [LAYOUT], ["main"], unique::UniqueParams; { k, kc, _p0, _p1 };
    MppiSample => mppi_sample, [LAYOUT, RNG, SE3], ["main"], mppi_sample::MppiSampleParams; { grasps, samples, iter, seed, mode, d_crop, crop_size, standoff };
    Crop => crop, [LAYOUT, RNG, SCAN], ["main"], crop::Crop; { n, n_local, first, seed };
    CropMask => crop_mask, [], ["main"], crop_mask::CropMaskParams; { crops, per, _p0, _p1 };
    MppiCost => mppi_cost, [], ["main"], mppi_cost::MppiCostParams; { crops, first, n_outer, n_inner, k_top, w_free, w_contact, w_reg, k_outer, w_collide, _p0, _p1 };
    MppiUpdate => mppi_update, [LAYOUT], ["main"], mppi_update::MppiUpdateParams; { grasps, samples, lambda, decay, floor, stride, _p1, _p2 };
    FinalPairs => final_pairs, [LAYOUT], ["main"], final_pairs::FinalPairsParams; { k, validate, max_outer, min_inner, max_width, grasps, max_hits, _p1 = _p0 };
    FramePoints => frame_points, [LAYOUT], ["main"], frame_points::FramePointsParams; { grasps, samples, nq, _pad };
    PairPhysics => pair_physics, [LAYOUT], ["main"], pair_physics::PairPhysicsParams; { pairs, ncom, iters, mode, mu, fmax, weight, tau, soft, _p0 = _pad[0], _p1 = _pad[1], _p2 = _pad[2] };
    GraspContacts => grasp_contacts, [LAYOUT], ["main"], grasp_contacts::GraspContactsParams; { k, samples, fallback, _p1 = _pad, depth, half, thr, _p3 = _pad2 };
    OccupancyCom => occupancy_com, [LAYOUT], ["main"], occupancy_com::OccupancyComParams; { q, n, ncom, mode, offset, weight, thr, _p2 = _pad2 };
    CloudHits => cloud_hits, [LAYOUT], ["main"], cloud_hits::CloudHitsParams; { m, n, nb, stride, w, _p0, _p1, _p2 };
    PairRank => pair_rank, [LAYOUT], ["main"], pair_rank::PairRankParams; { pairs, hidden, depth, max_width };
}

/// Largest workgroup count per dispatch dimension (WebGPU's guaranteed limit).
pub const MAX_GROUPS: u32 = 65_535;

/// The storage buffers of one entry point after the uniform at binding 0, by
/// name, in binding order: the read-only ones, then the read-write ones.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Bindings {
    /// Read-only storage buffers.
    pub read: &'static [&'static str],
    /// Read-write storage buffers.
    pub write: &'static [&'static str],
}

impl Bindings {
    /// (read-only, read-write) counts.
    pub const fn counts(&self) -> (u32, u32) {
        (self.read.len() as u32, self.write.len() as u32)
    }
}

/// Floating-point operations and bytes moved by a piece of work.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Work {
    /// Floating-point operations (a multiply-add counts 2).
    pub flops: f64,
    /// Bytes read and written by the kernels (each buffer once per call).
    pub bytes: f64,
}

impl Work {
    /// `flops` operations over `floats` 4-byte elements moved.
    pub fn new(flops: f64, floats: f64) -> Self {
        Self { flops, bytes: 4.0 * floats }
    }
}

impl std::ops::Add for Work {
    type Output = Work;
    fn add(self, o: Work) -> Work {
        Work { flops: self.flops + o.flops, bytes: self.bytes + o.bytes }
    }
}

/// One dispatch of a kernel: an entry point of its shader, the uniform and the
/// workgroup count.
#[derive(Clone, Copy, Debug)]
pub struct Launch<P> {
    /// Entry point.
    pub entry: &'static str,
    /// The uniform at binding 0.
    pub params: P,
    /// Workgroups.
    pub groups: [u32; 3],
}

/// A kernel: its shader, its buffers by name, its launches, its work and its
/// CPU twin. [`crate::backend::Backend::run`] is generic over this trait.
pub trait Kernel {
    /// The shader's uniform (`Params` in the WGSL).
    type Params: bytemuck::Pod;
    /// The shader.
    const SHADER: Shader;
    /// Its buffers, by name, in binding order.
    const BINDINGS: Bindings;
    /// The uniform of a single `main` launch.
    fn params(&self) -> Self::Params;
    /// Workgroups of a single `main` launch.
    fn groups(&self) -> [u32; 3];
    /// The dispatches of one run, in order: by default one `main` launch.
    fn launches(&self) -> Vec<Launch<Self::Params>> {
        vec![Launch { entry: "main", params: self.params(), groups: self.groups() }]
    }
    /// FLOPs and bytes of one run.
    fn work(&self) -> Work;
    /// The CPU twin: `read` and `write` hold the buffers of [`Self::BINDINGS`],
    /// in binding order (the backend checks names and counts before calling).
    fn twin(&self, read: &[&[f32]], write: &mut [&mut [f32]]);
}

/// `u32` data carried in an `f32` tensor (cell ids, counts, offsets): the same
/// bits the device's `array<u32>` holds.
pub fn as_u32(x: &[f32]) -> &[u32] {
    bytemuck::cast_slice(x)
}

/// Mutable [`as_u32`].
pub fn as_u32_mut(x: &mut [f32]) -> &mut [u32] {
    bytemuck::cast_slice_mut(x)
}

/// Split a 1-D workgroup count into (x, y) with x ≤ 65 535; shaders rebuild the
/// linear id as `wid.x + wid.y * nwg.x` and bounds-check it.
pub fn split_groups(groups: u32) -> [u32; 3] {
    if groups <= MAX_GROUPS {
        [groups.max(1), 1, 1]
    } else {
        let y = groups.div_ceil(MAX_GROUPS);
        [groups.div_ceil(y), y, 1]
    }
}

/// Workgroups for a 1-D kernel over `n` items with `wg` invocations per group.
pub fn groups_1d(n: usize, wg: usize) -> [u32; 3] {
    split_groups(n.div_ceil(wg) as u32)
}

/// Workgroups for a GEMM-shaped kernel (`shaders/common/gemm.wgsl`): 32×64 tiles,
/// M tiles on y, N tiles split over x and z.
pub fn gemm_groups(m: usize, n: usize) -> [u32; 3] {
    let nt = n.div_ceil(64) as u32;
    let mt = m.div_ceil(32) as u32;
    let z = nt.div_ceil(MAX_GROUPS).max(1);
    [nt.div_ceil(z).max(1), mt.max(1), z]
}

/// Floating-point operations of a GEMM of that shape (2·M·N·K).
pub fn gemm_flops(m: usize, n: usize, k: usize) -> f64 {
    2.0 * m as f64 * n as f64 * k as f64
}

pub(crate) fn f(x: u32) -> f64 {
    x as f64
}
