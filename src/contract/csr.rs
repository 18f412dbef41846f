//! Cell → point lists for the scatter kernels (`shaders/csr.wgsl`), built on the
//! device from [`super::plane_index`]'s output. GPU-only plumbing: its result is
//! checked through the scatter kernels' parity with the CPU reference.
//!
//! The contract of `shaders/csr.wgsl`, shared by its launch ([`crate::kernels::csr`])
//! and its CPU twin ([`crate::cpu::csr`]).
use super::Bindings;

/// Params of every csr entry point.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct CsrParams {
    /// Cells T = batch·3·R².
    pub total: u32,
    /// Points per batch element.
    pub n: u32,
    /// batch·3·n index entries.
    pub entries: u32,
    /// ⌈T / 1024⌉ scan blocks.
    pub nblocks: u32,
}

/// Buffers of every entry point of `shaders/csr.wgsl`, in binding order.
pub const BINDINGS: Bindings = Bindings { read: &["idx"], write: &["counts", "offsets", "sums", "list"] };
