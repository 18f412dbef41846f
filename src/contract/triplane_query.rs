//! Bilinear triplane query (`shaders/triplane_query.wgsl`).
//!
//! The contract of `shaders/triplane_query.wgsl`, shared by its launch ([`crate::kernels::triplane_query`])
//! and its CPU twin ([`crate::cpu::triplane_query`]).
use super::{f, groups_1d, Bindings, Contract, Work};
use crate::shaders::Shader;

/// `planes [batch][3][c][R][R]`, `pts [batch][q][3]` normalized → `out [batch][q][c]`.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct TriplaneQueryParams {
    /// Queries per batch element.
    pub q: u32,
    /// Batch elements.
    pub batch: u32,
    /// Plane resolution.
    pub res: u32,
    /// Channels.
    pub c: u32,
}

impl Contract for TriplaneQueryParams {
    const SHADER: Shader = Shader::TriplaneQuery;
    const BINDINGS: Bindings = Bindings { read: &["planes", "pts"], write: &["out"] };
    fn groups(&self) -> [u32; 3] {
        groups_1d((self.q * self.batch) as usize, 128)
    }
    fn work(&self) -> Work {
        let out = self.out_len() as f64;
        Work::new(24.0 * out, f(self.q * self.batch * 3) + 13.0 * out)
    }
}

impl TriplaneQueryParams {
    /// Elements of `out` (`[q][batch][c]`).
    pub fn out_len(&self) -> usize {
        (self.q * self.batch * self.c) as usize
    }
}
