//! CPU reference of `shaders/concat.wgsl`.
pub use crate::contract::concat::ConcatParams;

/// `y[o] = [a[o], b[o]]` along the inner axis.
pub fn forward(p: &ConcatParams, a: &[f32], b: &[f32], y: &mut [f32]) {
    let (na, nb) = (p.na as usize, p.nb as usize);
    for o in 0..p.outer as usize {
        y[o * (na + nb)..o * (na + nb) + na].copy_from_slice(&a[o * na..(o + 1) * na]);
        y[o * (na + nb) + na..(o + 1) * (na + nb)].copy_from_slice(&b[o * nb..(o + 1) * nb]);
    }
}
