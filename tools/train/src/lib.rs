//! `partialbigrasp-train`: the trainer of PartialBiGrasp (paper §4.1,
//! Appendix B; SPEC §3, §8) on burn's `flex` CPU backend with autodiff.
//!
//! - [`model`]: the network of SPEC §3, an implementation independent of the engine's.
//! - [`weights_io`]: init / save / load through the engine's weights contract.
//! - [`data`]: the dataset of `tools/data` (views, labels, grasps, pairs).
//! - [`inputs`]: the network's inputs from views (batch clouds + splat, frozen planes and their cache, local crops).
//! - [`train`]: the three stages, checkpoints, loss logs and plots.
//! - [`metrics`]: validation metrics on the val split.
//! - [`contact`]: the contact-geometry metric (fingers' landing on the field vs the true solid).
//! - [`pose_breakdown`]: where the grasp heads' control-point error comes from (per head, the floor, oracles).
//! - [`curve`]: the campaign's val curve, one row per evaluation during training.
//! - [`profile`]: wall time per phase of a training step (`bench --profile`).
//! - [`ranker`]: the learned pair ranker's stage (pair dumps → `ranker.safetensors`).
//! - [`widen`]: function-preserving widening of the grasp heads or the plane channels (an init for a wider branch).
//! - [`heads_probe`]: the grasp heads trained alone on a model's frozen planes (which limits the poses: heads or planes).
//! - [`fixture`]: the parity fixture the engine's test reads.
#![warn(missing_docs)]

/// The contact-geometry metric's measurement (shared with the evaluator).
pub use partialbigrasp_data::contact;
pub mod curve;
pub mod data;
pub mod fastconv;
pub mod fixture;
pub mod geom;
pub mod heads_probe;
pub mod inputs;
pub mod layers;
pub mod metrics;
pub mod model;
pub mod plot;
pub mod pose_breakdown;
pub mod profile;
pub mod ranker;
pub mod rng;
pub mod train;
pub mod weights_io;
pub mod widen;
