//! The VN leaky ReLU's elementwise part as one op, forward and backward.
//!
//! Why: [`crate::layers::VnLeaky`] written in burn tensor ops is a chain of
//! about a dozen elementwise ops over `[P, 3, C]` (two products, two sums
//! over the axis, a compare, a division, a mask, a broadcast product, a
//! difference and the final blend), each its own autodiff node with its own
//! buffers, on tensors of 4 views × 2,048 points (`docs/train/profile.md`).
//! Here the part after the direction map `d = W_d x` (a matrix product that
//! stays burn's) is one pass over the vectors, and its backward is another.
//!
//! For one vector pair `x, d ∈ R³` (axis-major `[P, 3, C]`, the trainer's
//! layout), with `dot = x·d`, `n = d·d + 1e-6`, `a = dot / n`:
//! - `q = x` where `dot ≥ 0`, else `q = x − a d`; the output is `0.2 x + 0.8 q`;
//! - backward, for the output gradient `g` and `h = 0.8 g`: where `dot ≥ 0`,
//!   `gx = g` and `gd = 0`; else `gx = 0.2 g + h − (h·d)/n · d` and
//!   `gd = −(h·d)(x/n − 2 dot/n² · d) − a h`.
//!
//! A burn backend extension as [`crate::fastconv`]: implemented for `Flex`
//! and `Autodiff<B>`; on other devices (or after [`set_burn_vn`]) the burn
//! chain runs. The test below checks values and both gradients against it.

use std::sync::atomic::{AtomicBool, Ordering};

use burn::backend::tensor::FloatTensor;
use burn::backend::{Backend, DispatchDevice, Flex, backend_extension};
use burn::tensor::{Tensor, TensorData};
use burn_autodiff::checkpoint::base::Checkpointer;
use burn_autodiff::checkpoint::strategy::CheckpointStrategy;
use burn_autodiff::grads::Gradients;
use burn_autodiff::ops::{Backward, Ops, OpsKind};
use burn_autodiff::{Autodiff, NodeId};

/// The leaky slope of the VN leaky ReLU.
pub const SLOPE: f32 = 0.2;
/// The guard added to `|d|²`.
pub const EPS: f32 = 1e-6;

/// The VN leaky ReLU of `x [P, 3, C]` given its direction `d [P, 3, C]`.
#[backend_extension(Flex, Autodiff)]
pub trait FastVn: Backend {
    /// `0.2 x + 0.8 q` (module docs).
    fn vn_leaky(x: FloatTensor<Self>, d: FloatTensor<Self>) -> FloatTensor<Self>;

    /// Gradients `(gx, gd)` of [`FastVn::vn_leaky`] for the output gradient `g`.
    fn vn_leaky_backward(
        x: FloatTensor<Self>,
        d: FloatTensor<Self>,
        g: FloatTensor<Self>,
    ) -> (FloatTensor<Self>, FloatTensor<Self>);
}

/// A contiguous f32 host copy of a flex tensor and its shape.
fn host(t: FloatTensor<Flex>) -> (Vec<f32>, Vec<usize>) {
    let data = t.into_data();
    let shape = data.shape().to_vec();
    (data.convert::<f32>().try_into_vec::<f32>().expect("f32 tensor"), shape)
}

fn flex(v: Vec<f32>, shape: Vec<usize>) -> FloatTensor<Flex> {
    FloatTensor::<Flex>::from_data(TensorData::new(v, shape))
}

/// `(p, c)` of every vector of a `[P, 3, C]` tensor as the offset of its
/// first axis and the axis stride.
fn vectors(shape: &[usize]) -> impl Iterator<Item = (usize, usize)> {
    assert_eq!(shape.len(), 3, "vn_leaky: [P, 3, C] tensors");
    assert_eq!(shape[1], 3, "vn_leaky: the middle axis holds the 3 coordinates");
    let (p, c) = (shape[0], shape[2]);
    (0..p).flat_map(move |i| (0..c).map(move |k| (i * 3 * c + k, c)))
}

fn dot3(a: &[f32], b: &[f32], o: usize, s: usize) -> f32 {
    a[o] * b[o] + a[o + s] * b[o + s] + a[o + 2 * s] * b[o + 2 * s]
}

impl FastVn for Flex {
    fn vn_leaky(x: FloatTensor<Self>, d: FloatTensor<Self>) -> FloatTensor<Self> {
        let ((xv, xs), (dv, ds)) = (host(x), host(d));
        assert_eq!(xs, ds, "vn_leaky: x and d shapes");
        let mut out = vec![0f32; xv.len()];
        for (o, s) in vectors(&xs) {
            let dot = dot3(&xv, &dv, o, s);
            let a = if dot >= 0.0 { 0.0 } else { dot / (dot3(&dv, &dv, o, s) + EPS) };
            for j in [o, o + s, o + 2 * s] {
                out[j] = SLOPE * xv[j] + (1.0 - SLOPE) * (xv[j] - a * dv[j]);
            }
        }
        flex(out, xs)
    }

    fn vn_leaky_backward(
        x: FloatTensor<Self>,
        d: FloatTensor<Self>,
        g: FloatTensor<Self>,
    ) -> (FloatTensor<Self>, FloatTensor<Self>) {
        let ((xv, xs), (dv, _), (gv, _)) = (host(x), host(d), host(g));
        let (mut gx, mut gd) = (vec![0f32; xv.len()], vec![0f32; xv.len()]);
        for (o, s) in vectors(&xs) {
            let dot = dot3(&xv, &dv, o, s);
            let idx = [o, o + s, o + 2 * s];
            if dot >= 0.0 {
                for j in idx {
                    gx[j] = gv[j];
                }
                continue;
            }
            let n = dot3(&dv, &dv, o, s) + EPS;
            let a = dot / n;
            // h = 0.8 g, the gradient of q
            let hd = (1.0 - SLOPE) * dot3(&gv, &dv, o, s);
            for j in idx {
                let h = (1.0 - SLOPE) * gv[j];
                gx[j] = SLOPE * gv[j] + h - hd / n * dv[j];
                gd[j] = -hd * (xv[j] / n - 2.0 * dot / (n * n) * dv[j]) - a * h;
            }
        }
        (flex(gx, xs.clone()), flex(gd, xs))
    }
}

impl<B: Backend + FastVn, C: CheckpointStrategy> FastVn for Autodiff<B, C> {
    fn vn_leaky(x: FloatTensor<Self>, d: FloatTensor<Self>) -> FloatTensor<Self> {
        #[derive(Debug)]
        struct VnLeakyOp;

        impl<B: Backend + FastVn> Backward<B, 2> for VnLeakyOp {
            type State = (NodeId, NodeId);

            fn backward(self, ops: Ops<Self::State, 2>, grads: &mut Gradients, checkpointer: &mut Checkpointer) {
                let [node_x, node_d] = ops.parents;
                let g = grads.consume::<B>(&ops.node);
                let (xs, ds) = ops.state;
                let x = checkpointer.retrieve_node_output::<B::FloatTensorPrimitive>(xs);
                let d = checkpointer.retrieve_node_output::<B::FloatTensorPrimitive>(ds);
                let (gx, gd) = B::vn_leaky_backward(x, d, g);
                if let Some(node) = node_x {
                    grads.register::<B>(node.id, gx);
                }
                if let Some(node) = node_d {
                    grads.register::<B>(node.id, gd);
                }
            }
        }

        match VnLeakyOp.prepare::<C>([x.node(), d.node()]).compute_bound().stateful() {
            OpsKind::Tracked(mut prep) => {
                let (xs, ds) = (prep.checkpoint(&x), prep.checkpoint(&d));
                prep.finish((xs, ds), B::vn_leaky(x.into_primitive(), d.into_primitive()))
            }
            OpsKind::UnTracked(prep) => prep.finish(B::vn_leaky(x.into_primitive(), d.into_primitive())),
        }
    }

    fn vn_leaky_backward(
        _x: FloatTensor<Self>,
        _d: FloatTensor<Self>,
        _g: FloatTensor<Self>,
    ) -> (FloatTensor<Self>, FloatTensor<Self>) {
        unreachable!("the backward pass runs on the inner backend")
    }
}

/// Set by [`set_burn_vn`]: the burn chain even on `flex`.
static BURN_VN: AtomicBool = AtomicBool::new(false);

/// Makes [`vn_leaky`] run the chain of burn ops on every device (`true`), or
/// [`FastVn`] on `flex` again (`false`, the default).
pub fn set_burn_vn(on: bool) {
    BURN_VN.store(on, Ordering::Relaxed);
}

fn fast_on(dev: &burn::tensor::Device) -> bool {
    !BURN_VN.load(Ordering::Relaxed) && matches!(dev.as_dispatch().clone().inner(), DispatchDevice::Flex(_))
}

/// The VN leaky ReLU's elementwise part, the same function in burn ops.
pub fn vn_leaky_burn(x: Tensor<3>, d: Tensor<3>) -> Tensor<3> {
    let dot = (x.clone() * d.clone()).sum_dim(1);
    let dn = (d.clone() * d.clone()).sum_dim(1);
    let pos = dot.clone().greater_equal_elem(0.0);
    let coef = (dot / (dn + EPS)).mask_fill(pos, 0.0);
    let q = x.clone() - d * coef;
    x * SLOPE + q * (1.0 - SLOPE)
}

/// `0.2 x + 0.8 q` of `x [P, 3, C]` and its direction `d` (module docs):
/// [`FastVn`] on `flex`, [`vn_leaky_burn`] elsewhere (or after [`set_burn_vn`]).
pub fn vn_leaky(x: Tensor<3>, d: Tensor<3>) -> Tensor<3> {
    if fast_on(&x.device()) {
        Tensor::from_dispatch(<burn::backend::Dispatch as FastVn>::vn_leaky(x.into_dispatch(), d.into_dispatch()))
    } else {
        vn_leaky_burn(x, d)
    }
}

#[cfg(test)]
mod tests {
    use burn::tensor::{Device, Tensor, TensorData};

    use super::{vn_leaky, vn_leaky_burn};
    use crate::rng::Rng;

    fn vals<const D: usize>(t: Tensor<D>) -> Vec<f32> {
        t.into_data().convert::<f32>().try_into_vec::<f32>().unwrap()
    }

    /// Values and both gradients against the burn chain, for a loss that
    /// weights every output differently, on odd shapes with vectors on both
    /// sides of the fold (and some exactly on it: d ⟂ x, d = 0).
    #[test]
    fn fastvn_equals_the_burn_chain_forward_and_backward() {
        let dev = Device::flex().autodiff();
        assert!(super::fast_on(&dev));
        let mut r = Rng::new(3, 1);
        for (p, c) in [(7, 5), (1, 1), (33, 2)] {
            let n = p * 3 * c;
            let xv: Vec<f32> = (0..n).map(|_| r.range(-1.0, 1.0)).collect();
            let mut dv: Vec<f32> = (0..n).map(|_| r.range(-1.0, 1.0)).collect();
            if p > 1 {
                // point 0: d = 0 for every channel (dot 0, on the kept side)
                for a in 0..3 {
                    for k in 0..c {
                        dv[a * c + k] = 0.0;
                    }
                }
            }
            let wv: Vec<f32> = (0..n).map(|_| r.range(-1.0, 1.0)).collect();
            let run = |fast: bool| {
                let x = Tensor::<3>::from_data(TensorData::new(xv.clone(), [p, 3, c]), &dev).require_grad();
                let d = Tensor::<3>::from_data(TensorData::new(dv.clone(), [p, 3, c]), &dev).require_grad();
                let y = if fast { vn_leaky(x.clone(), d.clone()) } else { vn_leaky_burn(x.clone(), d.clone()) };
                let w = Tensor::<3>::from_data(TensorData::new(wv.clone(), [p, 3, c]), &dev);
                let yv = vals(y.clone());
                let g = (y * w).sum().backward();
                [yv, vals(x.grad(&g).unwrap()), vals(d.grad(&g).unwrap())]
            };
            let (fast, reference) = (run(true), run(false));
            let mut folded = 0;
            for (name, (a, b)) in ["y", "dx", "dd"].iter().zip(fast.iter().zip(&reference)) {
                assert_eq!(a.len(), b.len());
                for (i, (u, v)) in a.iter().zip(b).enumerate() {
                    assert!((u - v).abs() <= 1e-4 * (1.0 + v.abs()), "{name}[{i}] of ({p}, {c}): fastvn {u} vs burn {v}");
                }
                if *name == "dd" {
                    folded = a.iter().filter(|v| **v != 0.0).count();
                }
            }
            assert!(p * c < 4 || folded > 0, "some vectors fold (a non-zero gradient of d)");
        }
    }
}
