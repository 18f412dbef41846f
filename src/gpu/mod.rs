//! The GPU layer: adapter choice ([`GpuContext`]), buffers ([`GpuTensor`]),
//! pipelines cached by shader and entry point, and the dispatch [`Stream`].

pub mod buffer;
pub mod context;
pub mod pipeline;
pub mod stream;

pub use crate::kernels::split_groups;
pub use buffer::GpuTensor;
pub use context::{list_adapters, AdapterSummary, Counts, GpuContext};
pub use stream::Stream;
