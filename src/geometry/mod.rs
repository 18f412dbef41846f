//! Shared geometry for the engine, the dataset generator and the evaluator.
//!
//! Entry points:
//! - [`se3`]: SE(3)/SO(3) exponential and logarithm (ξ = [ρ; φ], translation
//!   first, SPEC §5) and the SPEC §1 gripper frame ([`se3::grasp_pose`]).
//! - [`gripper`]: the SPEC §6 parallel-jaw gripper model ([`gripper::GripperConfig`]):
//!   parry collision geometry and the control / outer / inner point sets.
//! - [`camera`]: pinhole intrinsics and extrinsics, depth image → world cloud.
//!
//! All lengths are metres, all frames right-handed, matrices column-major in
//! memory (glam) and row-major when written to files.

pub mod camera;
pub mod gripper;
pub mod se3;
