//! Host side of every shader: its `#[repr(C)]` params struct (mirrored by the
//! WGSL `Params`), the buffers it binds and its dispatch maths. One file per
//! shader stem; the CPU reference of the same kernel is in [`crate::cpu`].

pub mod concat;
pub mod conv2d;
pub mod conv_transpose;
pub mod critic_pairs;
pub mod crop;
pub mod crop_mask;
pub mod csr;
pub mod final_pairs;
pub mod fps;
pub mod gather_rows;
pub mod grasp_pose;
pub mod linear;
pub mod local_residual;
pub mod max_pool;
pub mod mppi_cost;
pub mod mppi_sample;
pub mod mppi_update;
pub mod pair_score;
pub mod plane_index;
pub mod pose_points;
pub mod scatter_max;
pub mod scatter_mean;
pub mod topk;
pub mod triplane_query;
pub mod unique;
pub mod vn_leaky_relu;
pub mod vn_linear;

use crate::gpu::buffer::{split_groups, MAX_GROUPS};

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
