//! The engine's test binary: shader validation (no GPU), GPU-vs-CPU parity of
//! every kernel and of whole encoders, analytic checks of the CPU reference, and
//! the weights-file contract.
//!
//! GPU tests need an adapter (lavapipe in CI). When none exists they FAIL with a
//! message saying how to get one; they are never skipped silently.

mod analytic;
mod bad_input;
mod common;
mod encoder;
mod layers;
mod parity;
mod pipeline;
mod pipeline_kernels;
mod shaders;
mod weights;
