//! Scatter-max local pooling with gather-back (`shaders/scatter_max.wgsl`).
//!
//! The contract of `shaders/scatter_max.wgsl`, shared by its launch ([`crate::kernels::scatter_max`])
//! and its CPU twin ([`crate::cpu::scatter_max`]).
use super::plane_index::PlaneIndexParams;
use super::{f, groups_1d, Bindings, Work};

/// `feat [batch][n][f]` → `pooled [batch][n][f]`.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ScatterParams {
    /// Points per batch element.
    pub n: u32,
    /// Batch elements.
    pub batch: u32,
    /// Plane resolution.
    pub res: u32,
    /// Scalar features per point.
    pub f: u32,
}

/// Buffers of both entry points of `shaders/scatter_max.wgsl`, in binding order.
pub const BINDINGS: Bindings = Bindings { read: &["feat", "idx", "offsets", "list"], write: &["scratch", "pooled"] };
/// Buffers of `shaders/scatter_mean.wgsl` (same params), in binding order.
pub const MEAN_BINDINGS: Bindings = Bindings { read: &["feat", "offsets", "list"], write: &["planes"] };

impl ScatterParams {
    /// `f` features per point scattered on the planes of a point set indexed with `p`.
    pub fn on(p: &PlaneIndexParams, f: usize) -> Self {
        Self { n: p.n, batch: p.batch, res: p.res, f: f as u32 }
    }
    /// Plane cells `batch·3·R²`.
    pub fn cells(&self) -> usize {
        (self.batch * 3 * self.res * self.res) as usize
    }
    /// Elements of scatter-max's `pooled` (`[batch][n][f]`).
    pub fn pooled_len(&self) -> usize {
        (self.batch * self.n * self.f) as usize
    }
    /// Elements of scatter-mean's `planes` (`[batch][3][f][R][R]`).
    pub fn planes_len(&self) -> usize {
        self.cells() * self.f as usize
    }
    /// Workgroups of `cell_max`, `gather` and scatter-mean's `main`.
    pub fn groups(&self) -> ([u32; 3], [u32; 3], [u32; 3]) {
        (groups_1d(self.cells() * self.f as usize, 256), groups_1d(self.pooled_len(), 256), groups_1d(self.planes_len(), 256))
    }
    /// Work of scatter-max pooling (cell max and gather-back).
    pub fn max_work(&self) -> Work {
        let e = f(self.batch * 3 * self.n * self.f);
        Work::new(2.0 * e, 3.0 * self.pooled_len() as f64 + 2.0 * e)
    }
    /// Work of scatter-mean splatting.
    pub fn mean_work(&self) -> Work {
        Work::new(f(self.batch * 3 * self.n * self.f), (3 * self.pooled_len() + self.planes_len()) as f64)
    }
}
