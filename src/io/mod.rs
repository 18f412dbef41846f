//! Readers and writers at the edges: point clouds (PLY ascii/binary, NPY,
//! XYZ text), RGB-D input (16-bit depth PNG + mask + camera JSON), and outputs
//! (grasps JSON, a picture, a PLY of grippers for MeshLab/Open3D).
//!
//! Entry points: [`cloud::read_cloud`], [`rgbd::cloud_from_rgbd`],
//! [`output::write_json`], [`output::write_ply`], [`render::render_png`].

pub mod cloud;
pub mod output;
pub mod render;
pub mod rgbd;

pub use crate::error::IoError;
