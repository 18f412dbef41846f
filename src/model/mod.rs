//! The model: config ([`config`]), the weights-file contract ([`weights`]), the
//! op set on two backends ([`backend`]) and the forward passes ([`net`]).

pub mod backend;
pub mod config;
pub mod count;
pub mod net;
pub mod rng;
pub mod weights;

pub use backend::{Backend, CpuBackend, GpuBackend};
pub use config::Config;
pub use net::{Family, Net};
pub use weights::Weights;
