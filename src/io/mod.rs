//! Readers and writers at the edges: point clouds (PLY ascii/binary, NPY,
//! XYZ text), RGB-D input (16-bit depth PNG + mask + camera JSON), and outputs
//! (grasps JSON, a picture, an interactive HTML view, a PLY of grippers for
//! MeshLab/Open3D).
//!
//! Entry points: [`cloud::read_cloud`], [`rgbd::cloud_from_rgbd`],
//! [`output::write_json`], [`output::write_ply`], [`render::render_png`],
//! [`html::write_html`].

pub mod cloud;
pub mod html;
pub mod output;
pub mod render;
pub mod rgbd;

pub use crate::error::IoError;
