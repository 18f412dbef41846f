//! The trainer's stride-1 2-D convolution (the U-Net's 3×3 and 1×1 layers) as
//! im2col + matrix products, forward and backward.
//!
//! Why: burn `flex` 0.22 sends a convolution with ≤ 16 input channels to a
//! direct loop, and computes the weight gradient as a convolution whose
//! "channels" are the batch (≤ 16 again), so the U-Net's 64² layers ran at
//! 11–18 GFLOP/s forward and 12–15 GFLOP/s for the weight gradient
//! (`docs/train/profile.md`, `examples/convbench.rs`). Here every product is
//! a `[co, ci·k²] × [ci·k², pixels]` matrix product over tiles of whole
//! output rows (the engine's `partialbigrasp::kernels::hostmm`, which the
//! CPU twins use too): forward, `dw` and `db` over tiles of the input's
//! columns, and `dx` as the forward convolution of the output gradient with
//! the turned kernel (inner size `co·k²`).
//!
//! It is a burn backend extension: [`FastConv`] is implemented for `Flex`
//! (the host code below) and for `Autodiff<B>` (the backward node). On any
//! other device [`conv2d_s1`] is burn's own `conv2d`. The results equal
//! burn's convolution up to float summation order (the test below).

use std::sync::atomic::{AtomicBool, Ordering};

use burn::backend::tensor::FloatTensor;
use burn::backend::{backend_extension, Backend, DispatchDevice, Flex};
use burn::tensor::ops::ConvOptions;
use burn::tensor::{Tensor, TensorData};
use burn_autodiff::checkpoint::base::Checkpointer;
use burn_autodiff::checkpoint::strategy::CheckpointStrategy;
use burn_autodiff::grads::Gradients;
use burn_autodiff::ops::{Backward, Ops, OpsKind};
use burn_autodiff::{Autodiff, NodeId};
use partialbigrasp::kernels::hostmm::{matmul, ConvShape, View};

fn options(pad: usize) -> ConvOptions<2> {
    ConvOptions::new([1, 1], [pad, pad], [1, 1], 1)
}

/// A stride-1, dilation-1, ungrouped 2-D convolution with square kernel and
/// equal padding on every side, and its gradients.
#[backend_extension(Flex, Autodiff)]
pub trait FastConv: Backend {
    /// `x [n, ci, h, w]`, `w [co, ci, k, k]`, `b [co]` → `[n, co, h + 2·pad − k + 1, …]`.
    fn conv_s1(x: FloatTensor<Self>, w: FloatTensor<Self>, b: FloatTensor<Self>, pad: usize) -> FloatTensor<Self> {
        Self::conv2d(x, w, Some(b), options(pad))
    }

    /// Gradients `(dx, dw, db)` of [`FastConv::conv_s1`] for the output gradient `gy`.
    fn conv_s1_backward(
        x: FloatTensor<Self>,
        w: FloatTensor<Self>,
        b: FloatTensor<Self>,
        gy: FloatTensor<Self>,
        pad: usize,
    ) -> (FloatTensor<Self>, FloatTensor<Self>, FloatTensor<Self>) {
        let dx = Self::conv2d_x_backward(x.clone(), w.clone(), gy.clone(), options(pad));
        let dw = Self::conv2d_weight_backward(x.clone(), w, gy.clone(), options(pad));
        let db = Self::conv2d_bias_backward(x, b, gy);
        (dx, dw, db)
    }
}

/// A contiguous f32 host copy of a flex tensor and its shape.
fn host(t: FloatTensor<Flex>) -> (Vec<f32>, Vec<usize>) {
    let data = t.into_data();
    let shape = data.shape().to_vec();
    (data.convert::<f32>().try_into_vec::<f32>().expect("f32 tensor"), shape)
}

fn flex(v: Vec<f32>, shape: impl Into<Vec<usize>>) -> FloatTensor<Flex> {
    FloatTensor::<Flex>::from_data(TensorData::new(v, shape.into()))
}

fn shape(xs: &[usize], ws: &[usize], pad: usize) -> ConvShape {
    let d = ConvShape::new(xs, ws, pad).unwrap_or_else(|e| panic!("conv_s1: {e}"));
    // the input gradient is a convolution padded by k − 1 − pad ([`input_gradient_shape`])
    assert!(pad < d.k, "conv_s1: padding {pad} must be below the kernel size {}", d.k);
    d
}

impl FastConv for Flex {
    fn conv_s1(x: FloatTensor<Self>, w: FloatTensor<Self>, b: FloatTensor<Self>, pad: usize) -> FloatTensor<Self> {
        let ((xv, xs), (wv, ws), (bv, _)) = (host(x), host(w), host(b));
        let d = shape(&xs, &ws, pad);
        let ohw = d.ho * d.wo;
        let mut out = vec![0f32; d.n * d.co * ohw];
        let mut cols = Vec::new();
        if ohw > 0 && d.co > 0 {
            for (b, yb) in out.chunks_exact_mut(d.co * ohw).enumerate() {
                d.forward_image(&xv, &wv, &bv, b, yb, &mut cols);
            }
        }
        flex(out, [d.n, d.co, d.ho, d.wo])
    }

    fn conv_s1_backward(
        x: FloatTensor<Self>,
        w: FloatTensor<Self>,
        _b: FloatTensor<Self>,
        gy: FloatTensor<Self>,
        pad: usize,
    ) -> (FloatTensor<Self>, FloatTensor<Self>, FloatTensor<Self>) {
        let ((xv, xs), (wv, ws), (gv, _)) = (host(x), host(w), host(gy));
        let d = shape(&xs, &ws, pad);
        let (kk, ohw) = (d.kk(), d.ho * d.wo);
        let mut dx = vec![0f32; xv.len()];
        let mut dw = vec![0f32; wv.len()];
        let mut db = vec![0f32; d.co];
        let mut cols = Vec::new();
        if ohw > 0 && d.co > 0 {
            for b in 0..d.n {
                for (oy0, rows) in d.tiles() {
                    let nt = rows * d.wo;
                    let g = View { data: &gv[b * d.co * ohw + oy0 * d.wo..], rows: d.co, cols: nt, rs: ohw, cs: 1 };
                    for (o, s) in db.iter_mut().enumerate() {
                        *s += g.data[o * ohw..][..nt].iter().sum::<f32>();
                    }
                    d.im2col_tile(&xv, b, oy0, rows, &mut cols);
                    // dW += G · colsᵀ
                    matmul(&mut dw, kk, true, g, View::transposed(&cols, kk, nt));
                }
            }
            // dx is the forward convolution of G with the kernel turned by 180°
            // and its two channel axes swapped, padded by k − 1 − pad: a product
            // of inner size co·k², where Wᵀ·G then col2im had inner size co
            let t = input_gradient_shape(&d);
            let wt = turned_kernel(&wv, &d);
            let zero = vec![0f32; d.ci];
            let hw = d.h * d.w;
            if hw > 0 && d.ci > 0 {
                for (b, dxb) in dx.chunks_exact_mut(d.ci * hw).enumerate() {
                    t.forward_image(&gv, &wt, &zero, b, dxb, &mut cols);
                }
            }
        }
        (flex(dx, xs), flex(dw, ws), flex(db, [d.co]))
    }
}

/// The convolution whose output is the input gradient of `d`: input `[n, co,
/// ho, wo]`, weight `[ci, co, k, k]`, padding `k − 1 − pad`, output `[n, ci, h, w]`.
fn input_gradient_shape(d: &ConvShape) -> ConvShape {
    let t = ConvShape::new(&[d.n, d.co, d.ho, d.wo], &[d.ci, d.co, d.k, d.k], d.k - 1 - d.pad)
        .unwrap_or_else(|e| panic!("conv_s1 backward: {e}"));
    debug_assert_eq!((t.ho, t.wo), (d.h, d.w));
    t
}

/// `w [co, ci, k, k]` as `[ci, co, k, k]` turned by 180°: `t[i][o][ky][kx] = w[o][i][k−1−ky][k−1−kx]`.
fn turned_kernel(w: &[f32], d: &ConvShape) -> Vec<f32> {
    let kk = d.k * d.k;
    let mut t = vec![0f32; w.len()];
    for o in 0..d.co {
        for i in 0..d.ci {
            let src = &w[(o * d.ci + i) * kk..][..kk];
            let dst = &mut t[(i * d.co + o) * kk..][..kk];
            for (j, v) in dst.iter_mut().enumerate() {
                *v = src[kk - 1 - j];
            }
        }
    }
    t
}

impl<B: Backend + FastConv, C: CheckpointStrategy> FastConv for Autodiff<B, C> {
    fn conv_s1(x: FloatTensor<Self>, w: FloatTensor<Self>, b: FloatTensor<Self>, pad: usize) -> FloatTensor<Self> {
        #[derive(Debug)]
        struct ConvS1;

        impl<B: Backend + FastConv> Backward<B, 3> for ConvS1 {
            type State = (NodeId, NodeId, NodeId, usize);

            fn backward(self, ops: Ops<Self::State, 3>, grads: &mut Gradients, checkpointer: &mut Checkpointer) {
                let [node_x, node_w, node_b] = ops.parents;
                let gy = grads.consume::<B>(&ops.node);
                let (xs, ws, bs, pad) = ops.state;
                let x = checkpointer.retrieve_node_output::<B::FloatTensorPrimitive>(xs);
                let w = checkpointer.retrieve_node_output::<B::FloatTensorPrimitive>(ws);
                let b = checkpointer.retrieve_node_output::<B::FloatTensorPrimitive>(bs);
                let (dx, dw, db) = B::conv_s1_backward(x, w, b, gy, pad);
                if let Some(node) = node_x {
                    grads.register::<B>(node.id, dx);
                }
                if let Some(node) = node_w {
                    grads.register::<B>(node.id, dw);
                }
                if let Some(node) = node_b {
                    grads.register::<B>(node.id, db);
                }
            }
        }

        match ConvS1.prepare::<C>([x.node(), w.node(), b.node()]).compute_bound().stateful() {
            OpsKind::Tracked(mut prep) => {
                let (xs, ws, bs) = (prep.checkpoint(&x), prep.checkpoint(&w), prep.checkpoint(&b));
                prep.finish((xs, ws, bs, pad), B::conv_s1(x.into_primitive(), w.into_primitive(), b.into_primitive(), pad))
            }
            OpsKind::UnTracked(prep) => prep.finish(B::conv_s1(x.into_primitive(), w.into_primitive(), b.into_primitive(), pad)),
        }
    }
}

/// Set by [`set_burn_conv`]: burn's own `conv2d` even on `flex` (the
/// baseline rows of `partialbigrasp-train bench`).
static BURN_CONV: AtomicBool = AtomicBool::new(false);

/// Makes [`conv2d_s1`] use burn's own `conv2d` on every device (`true`), or
/// [`FastConv`] on `flex` again (`false`, the default).
pub fn set_burn_conv(on: bool) {
    BURN_CONV.store(on, Ordering::Relaxed);
}

/// Whether [`conv2d_s1`] runs [`FastConv`] for tensors on `dev`: on burn's
/// `flex` backend (with or without autodiff), unless [`set_burn_conv`].
fn fast_on(dev: &burn::tensor::Device) -> bool {
    !BURN_CONV.load(Ordering::Relaxed) && matches!(dev.as_dispatch().clone().inner(), DispatchDevice::Flex(_))
}

/// Stride-1 convolution `x [n, ci, h, w]` ⊛ `w [co, ci, k, k]` + `b`, padding `pad`:
/// [`FastConv`] on `flex`, burn's `conv2d` elsewhere (or after [`set_burn_conv`]).
pub fn conv2d_s1(x: Tensor<4>, w: Tensor<4>, b: Tensor<1>, pad: usize) -> Tensor<4> {
    if fast_on(&x.device()) {
        Tensor::from_dispatch(<burn::backend::Dispatch as FastConv>::conv_s1(x.into_dispatch(), w.into_dispatch(), b.into_dispatch(), pad))
    } else {
        burn::tensor::module::conv2d(x, w, Some(b), options(pad))
    }
}

#[cfg(test)]
mod tests {
    use burn::tensor::{Device, Tensor, TensorData};

    use super::{conv2d_s1, options};
    use crate::rng::Rng;

    fn random(r: &mut Rng, shape: &[usize]) -> Vec<f32> {
        (0..shape.iter().product::<usize>()).map(|_| r.range(-1.0, 1.0)).collect()
    }

    fn close(what: &str, a: &[f32], b: &[f32]) {
        assert_eq!(a.len(), b.len(), "{what}: lengths");
        let scale = b.iter().fold(1e-3f32, |m, v| m.max(v.abs()));
        for (i, (x, y)) in a.iter().zip(b).enumerate() {
            assert!((x - y).abs() <= 2e-5 * scale, "{what}[{i}]: fastconv {x} vs burn {y} (scale {scale})");
        }
    }

    fn vals<const D: usize>(t: Tensor<D>) -> Vec<f32> {
        t.into_data().convert::<f32>().try_into_vec::<f32>().unwrap()
    }

    /// Forward values and the gradients of x, w and b, for a loss that weights
    /// every output differently, against burn's `conv2d` on the same device.
    #[test]
    fn fastconv_equals_burns_conv2d_forward_and_backward_on_odd_shapes() {
        let dev = Device::flex().autodiff();
        assert!(super::fast_on(&dev), "flex with autodiff must take the fast path");
        let mut r = Rng::new(11, 0);
        // (n, ci, co, h, w, k, pad): odd sizes, 1×1, unpadded, and one whose
        // column tiles split the image (ci·k²·w above the tile budget)
        for (n, ci, co, h, w, k, pad) in
            [(3, 5, 7, 9, 11, 3, 1), (2, 17, 4, 6, 5, 1, 0), (1, 3, 2, 7, 4, 3, 0), (2, 64, 6, 13, 70, 3, 1), (1, 2, 3, 1, 1, 3, 1)]
        {
            let (ho, wo) = (h + 2 * pad - k + 1, w + 2 * pad - k + 1);
            let xv = random(&mut r, &[n, ci, h, w]);
            let wv = random(&mut r, &[co, ci, k, k]);
            let bv = random(&mut r, &[co]);
            let rv = random(&mut r, &[n, co, ho, wo]);
            let run = |fast: bool| {
                let x = Tensor::<4>::from_data(TensorData::new(xv.clone(), [n, ci, h, w]), &dev).require_grad();
                let wt = Tensor::<4>::from_data(TensorData::new(wv.clone(), [co, ci, k, k]), &dev).require_grad();
                let b = Tensor::<1>::from_data(TensorData::new(bv.clone(), [co]), &dev).require_grad();
                let y = if fast {
                    conv2d_s1(x.clone(), wt.clone(), b.clone(), pad)
                } else {
                    burn::tensor::module::conv2d(x.clone(), wt.clone(), Some(b.clone()), options(pad))
                };
                assert_eq!(y.dims(), [n, co, ho, wo]);
                let weights = Tensor::<4>::from_data(TensorData::new(rv.clone(), [n, co, ho, wo]), &dev);
                let yv = vals(y.clone());
                let g = (y * weights).sum().backward();
                [yv, vals(x.grad(&g).unwrap()), vals(wt.grad(&g).unwrap()), vals(b.grad(&g).unwrap())]
            };
            let (fast, reference) = (run(true), run(false));
            for (name, (a, b)) in ["y", "dx", "dw", "db"].iter().zip(fast.iter().zip(&reference)) {
                close(&format!("{name} of {:?}", (n, ci, co, h, w, k, pad)), a, b);
            }
        }
    }
}
