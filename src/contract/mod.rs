//! The kernel contracts: for every shader stem, the one neutral description
//! that its launch ([`crate::kernels`]) and its CPU twin ([`crate::cpu`]) both
//! use — the `#[repr(C)]` params struct (mirrored by the WGSL `Params`), the
//! named buffers in binding order, output lengths, workgroup counts and the
//! work (FLOPs, bytes) of one call. This module imports neither [`crate::gpu`]
//! nor [`crate::kernels`], so the CPU reference shares nothing with the device
//! path but these shapes (enforced by `tests/engine/layers.rs`).
//!
//! Also here, because the WGSL and the CPU twins must agree on them bit for bit:
//! the counter-based RNG ([`rng`]), the pipeline's shared stats slots and the
//! pair record layout ([`layout`], mirrored in `shaders/common/layout.wgsl`).

pub mod cloud_hits;
pub mod concat;
pub mod conv2d;
pub mod conv_transpose;
pub mod critic_pairs;
pub mod crop;
pub mod crop_mask;
pub mod csr;
pub mod final_pairs;
pub mod fps;
pub mod frame_points;
pub mod gather_rows;
pub mod grasp_contacts;
pub mod grasp_pose;
pub mod layout;
pub mod linear;
pub mod local_residual;
pub mod max_pool;
pub mod mppi_cost;
pub mod mppi_sample;
pub mod mppi_update;
pub mod occupancy_com;
pub mod pair_physics;
pub mod pair_rank;
pub mod pair_score;
pub mod plane_index;
pub mod pose_points;
pub mod rng;
pub mod scatter_max;
pub mod topk;
pub mod triplane_query;
pub mod unique;
pub mod vn_leaky_relu;
pub mod vn_linear;

use crate::shaders::Shader;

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

/// A kernel launched as one dispatch of its shader's `main` entry point: what
/// a generic launch ([`crate::gpu::Stream::launch`]) and the counting backend need.
pub trait Contract: bytemuck::Pod {
    /// The shader.
    const SHADER: Shader;
    /// Its buffers, by name, in binding order.
    const BINDINGS: Bindings;
    /// Workgroups of one launch.
    fn groups(&self) -> [u32; 3];
    /// FLOPs and bytes of one launch.
    fn work(&self) -> Work;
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
