//! The model: config ([`config`]), the weights-file contract ([`weights`]) and
//! the network's forward passes ([`net`]), composed of the ops of a
//! [`crate::backend::Backend`]. Nothing here runs a kernel directly.

pub mod config;
pub mod net;
pub mod overrides;
pub mod weights;

pub use crate::backend::{Backend, CpuBackend, GpuBackend};
pub use crate::kernels::rng;
pub use config::Config;
pub use net::{Family, Net};
pub use weights::Weights;
