//! Error types, one enum per layer, composed with `#[from]`.

use thiserror::Error;

/// Errors from the GPU layer: adapter, device, shader or buffer problems.
#[derive(Debug, Error)]
pub enum GpuError {
    /// No wgpu adapter matched the request (or none exists on this machine).
    #[error("no GPU adapter found ({0}); the CPU reference path can run instead")]
    NoAdapter(String),
    /// The adapter refused to create a device.
    #[error("could not create a device on adapter '{adapter}': {reason}")]
    Device {
        /// Adapter name.
        adapter: String,
        /// What wgpu said.
        reason: String,
    },
    /// Reading a buffer back from the device failed.
    #[error("buffer readback failed: {0}")]
    Readback(String),
    /// A shader failed validation or pipeline creation.
    #[error("shader '{shader}': {reason}")]
    Shader {
        /// Shader stem.
        shader: String,
        /// The validator's message.
        reason: String,
    },
    /// A tensor shape exceeds what the device allows (e.g. binding size).
    #[error("{0}")]
    Limit(String),
}

/// Errors from loading or validating a model (config + weights).
#[derive(Debug, Error)]
pub enum ModelError {
    /// The weights or config file could not be read.
    #[error("cannot read '{path}': {cause}")]
    Io {
        /// Path that failed.
        path: String,
        /// Underlying error, in the message (not also a `source()`, so a
        /// printed chain names it once).
        cause: std::io::Error,
    },
    /// config.json is not valid.
    #[error("config '{path}' is invalid: {reason}")]
    Config {
        /// Path of the config.
        path: String,
        /// What is wrong.
        reason: String,
    },
    /// The safetensors container itself is malformed (truncated, bad header).
    #[error("weights file '{path}' is not a valid safetensors file: {reason}")]
    Format {
        /// Path of the weights file.
        path: String,
        /// What the parser said.
        reason: String,
    },
    /// A tensor the config requires is absent.
    #[error("weights are missing tensor '{name}' (expected shape {expected:?})")]
    Missing {
        /// Tensor name.
        name: String,
        /// Expected shape.
        expected: Vec<usize>,
    },
    /// A tensor has the wrong shape.
    #[error("tensor '{name}' has shape {found:?}, expected {expected:?}")]
    Shape {
        /// Tensor name.
        name: String,
        /// Shape found in the file.
        found: Vec<usize>,
        /// Shape the config implies.
        expected: Vec<usize>,
    },
    /// A tensor has the wrong dtype.
    #[error("tensor '{name}' has dtype {found}, expected F32")]
    Dtype {
        /// Tensor name.
        name: String,
        /// Dtype found.
        found: String,
    },
    /// A tensor contains NaN or infinite values.
    #[error("tensor '{name}' contains non-finite values")]
    NonFinite {
        /// Tensor name.
        name: String,
    },
}

/// Errors from the engine as a whole.
#[derive(Debug, Error)]
pub enum Error {
    /// GPU layer error.
    #[error(transparent)]
    Gpu(#[from] GpuError),
    /// Model loading error.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// Input data is unusable.
    #[error("invalid input: {0}")]
    Input(String),
    /// A file could not be read or written.
    #[error(transparent)]
    Io(#[from] IoError),
    /// A kernel was run with buffers that are not its bindings (an engine bug).
    #[error("internal error: {0}")]
    Binding(String),
}

/// Result alias for the engine.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Errors reading or writing files.
#[derive(Debug, Error)]
pub enum IoError {
    /// The file could not be read or written.
    #[error("cannot access '{path}': {cause}")]
    File {
        /// Path.
        path: String,
        /// Cause, in the message (not also a `source()`, so a printed chain
        /// names it once).
        cause: std::io::Error,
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
        IoError::File { path: path.display().to_string(), cause: source }
    }
}
