//! Finger contacts from the occupancy along the closing line (`shaders/grasp_contacts.wgsl`; see the shader for buffer layouts).
pub use crate::contract::grasp_contacts::*;
use crate::error::GpuError;
use crate::gpu::{GpuTensor, Stream};

/// Record one launch with `bufs` in binding order (`BINDINGS` of its contract).
pub fn record(s: &Stream, p: &GraspContactsParams, bufs: &[&GpuTensor]) -> Result<(), GpuError> {
    s.launch(p, bufs)
}
