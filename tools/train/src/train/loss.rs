//! BCE with logits (per item, mean, weighted) and the read-backs of a
//! loss tensor's values to the host.

use burn::tensor::activation::relu;
use burn::tensor::{Tensor, TensorData};

/// Per-item numerically stable BCE with logits: `max(x,0) − x·y + log(1 + e^{−|x|})`.
pub(super) fn bce_terms(x: Tensor<1>, y: &[f32]) -> Tensor<1> {
    let t = Tensor::<1>::from_data(TensorData::new(y.to_vec(), [y.len()]), &x.device());
    relu(x.clone()) - x.clone() * t + x.abs().neg().exp().log1p()
}

/// BCE with logits, mean over the items ([`bce_terms`]).
pub fn bce_logits(x: Tensor<1>, y: &[f32]) -> Tensor<1> {
    bce_terms(x, y).mean()
}

/// The value of a one-element tensor.
pub fn scalar(t: &Tensor<1>) -> f32 {
    t.clone().into_data().convert::<f32>().try_to_vec::<f32>().expect("f32")[0]
}

pub(super) fn to_vec<const D: usize>(t: Tensor<D>) -> Vec<f32> {
    t.into_data().convert::<f32>().try_to_vec::<f32>().expect("f32")
}

/// Weighted BCE with logits: `Σ wᵢ·bce(xᵢ, yᵢ) / Σ wᵢ`.
pub fn bce_logits_weighted(x: Tensor<1>, y: &[f32], w: &[f32]) -> Tensor<1> {
    let sw: f32 = w.iter().sum();
    let wt = Tensor::<1>::from_data(TensorData::new(w.iter().map(|v| v / sw).collect::<Vec<f32>>(), [w.len()]), &x.device());
    (bce_terms(x, y) * wt).sum()
}
