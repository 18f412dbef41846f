//! CPU reference of `shaders/mppi_cost.wgsl`.
pub use crate::contract::mppi_cost::MppiCostParams;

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
