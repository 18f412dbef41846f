//! The GPU layer: adapter choice ([`GpuContext`]), buffers ([`GpuTensor`]),
//! pipelines cached by shader and entry point, and a dispatch [`Stream`].

pub mod buffer;
pub mod context;
pub mod pipeline;

pub use buffer::{split_groups, GpuTensor, Stream};
pub use context::{list_adapters, AdapterSummary, GpuContext};
