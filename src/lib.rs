//! # partialbigrasp
//!
//! A wgpu compute engine for PartialBiGrasp (bimanual grasp pairs from one partial
//! depth view). Every layer of the network runs as a hand-written WGSL kernel
//! ([`kernels`], `shaders/`); each kernel's module also holds its plain-Rust
//! twin, which is both the test oracle and the fallback when no adapter exists.
//!
//! Entry points:
//! - [`gpu::GpuContext::from_env`]: pick an adapter (honours `WGPU_BACKEND`,
//!   `WGPU_ADAPTER_NAME`) and say which one runs.
//! - [`model::Model`]: config + weights (safetensors), validated tensor by tensor.
//! - [`model::Net`]: the network's forward passes (global encoder, decoder, local
//!   encoder with the global residual) on any [`model::Backend`].
#![warn(missing_docs)]

pub mod backend;
pub mod error;
pub mod geometry;
pub mod gpu;
pub mod io;
pub mod kernels;
pub mod model;
pub mod pipeline;

pub use error::{Error, GpuError, ModelError, Result};
pub use model::Config;
pub use pipeline::{DeviceChoice, Engine, Grasp, GraspPair, GraspResult};
