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

use thiserror::Error;

/// Errors reading or writing files.
#[derive(Debug, Error)]
pub enum IoError {
    /// The file could not be read or written.
    #[error("cannot access '{path}': {source}")]
    File {
        /// Path.
        path: String,
        /// Cause.
        #[source]
        source: std::io::Error,
    },
    /// The file's content is not what the format requires.
    #[error("'{path}': {reason}")]
    Format {
        /// Path.
        path: String,
        /// What is wrong and what to do.
        reason: String,
    },
}

impl IoError {
    pub(crate) fn format(path: &std::path::Path, reason: impl Into<String>) -> Self {
        IoError::Format { path: path.display().to_string(), reason: reason.into() }
    }
    pub(crate) fn file(path: &std::path::Path, source: std::io::Error) -> Self {
        IoError::File { path: path.display().to_string(), source }
    }
}
