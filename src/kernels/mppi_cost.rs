//! MPPI sample cost (`shaders/mppi_cost.wgsl`; see the shader for buffer layouts).
use super::{f, groups_1d, Bindings, Kernel, Work};
use super::Shader;

/// Params of `shaders/mppi_cost.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct MppiCostParams {
    /// Crops in this chunk.
    pub crops: u32,
    /// First crop of this chunk.
    pub first: u32,
    /// Outer points.
    pub n_outer: u32,
    /// Inner points.
    pub n_inner: u32,
    /// K of TopK(o_inner).
    pub k_top: u32,
    /// Weight of the free-space term.
    pub w_free: f32,
    /// Weight of the contact term.
    pub w_contact: f32,
    /// Weight of |xi|^2.
    pub w_reg: f32,
    /// Outer points in the collision term (the mean of the `k_outer` largest; 1 = the max).
    pub k_outer: u32,
    /// Weight of the collision term (0: the paper's cost).
    pub w_collide: f32,
    /// Padding.
    pub _p0: u32,
    /// Padding.
    pub _p1: u32,
}

impl Kernel for MppiCostParams {
    type Params = Self;
    fn params(&self) -> Self {
        *self
    }
    const SHADER: Shader = Shader::MppiCost;
    const BINDINGS: Bindings = Bindings { read: &["logits", "xi"], write: &["cost"] };
    fn groups(&self) -> [u32; 3] {
        groups_1d(self.crops as usize, 64)
    }
    fn work(&self) -> Work {
        Work::new(
            f(self.crops) * f(self.n_inner * self.n_inner + self.n_outer * self.n_outer + 10 * (self.n_outer + self.n_inner)),
            f(self.crops * (self.n_outer + self.n_inner + 10)),
        )
    }
    fn twin(&self, r: &[&[f32]], w: &mut [&mut [f32]]) {
        let (&[logits, xi], [cost]) = (r, w) else { return };
        forward(self, logits, xi, cost);
    }
}

// ---- CPU twin ----

fn occ(v: f32) -> f32 {
    1.0 / (1.0 + (-v).exp())
}

/// Costs of a chunk of crops, written at `first`.
pub fn forward(p: &MppiCostParams, logits: &[f32], xi: &[f32], cost: &mut [f32]) {
    let (no, ni) = (p.n_outer as usize, p.n_inner as usize);
    for k in 0..p.crops as usize {
        let g = p.first as usize + k;
        let l = &logits[k * (no + ni)..(k + 1) * (no + ni)];
        let outer: Vec<f32> = l[..no].iter().map(|&v| occ(v)).collect();
        let inner: Vec<f32> = l[no..].iter().map(|&v| occ(v)).collect();
        let sum_o: f32 = outer.iter().sum();
        let max_o = outer.iter().fold(0f32, |a, &b| a.max(b));
        let mut top_o = 0f32;
        for (a, &oa) in outer.iter().enumerate() {
            let rank = outer.iter().enumerate().filter(|&(c, &oc)| oc > oa || (oc == oa && c < a)).count();
            if rank < p.k_outer as usize {
                top_o += oa;
            }
        }
        top_o /= (p.k_outer as usize).min(no).max(1) as f32;
        let max_i = inner.iter().fold(0f32, |a, &b| a.max(b));
        let mut kth = 0.0;
        for (a, &oa) in inner.iter().enumerate() {
            let rank = inner.iter().enumerate().filter(|&(c, &oc)| oc > oa || (oc == oa && c < a)).count();
            if rank + 1 == p.k_top as usize {
                kth = oa;
            }
        }
        let x2: f32 = xi[6 * g..6 * g + 6].iter().map(|v| v * v).sum();
        cost[4 * g] = p.w_free * sum_o / no.max(1) as f32 + p.w_collide * top_o + p.w_contact * (1.0 - kth) + p.w_reg * x2;
        cost[4 * g + 1] = max_o;
        cost[4 * g + 2] = max_i;
        cost[4 * g + 3] = kth;
    }
}
