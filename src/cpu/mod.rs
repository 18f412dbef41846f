//! CPU reference of every kernel, in plain Rust: the test oracle for the shaders
//! and the engine's last-resort path when no adapter exists. Same stems and the
//! same params structs as [`crate::kernels`]; every function writes its whole output.

pub mod cloud_hits;
pub mod concat;
pub mod conv2d;
pub mod conv_transpose;
pub mod critic_pairs;
pub mod crop;
pub mod crop_mask;
pub mod final_pairs;
pub mod fps;
pub mod frame_points;
pub mod gather_rows;
pub mod grasp_contacts;
pub mod grasp_pose;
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
pub mod scatter_max;
pub mod scatter_mean;
pub mod topk;
pub mod triplane_query;
pub mod unique;
pub mod vn_leaky_relu;
pub mod vn_linear;
