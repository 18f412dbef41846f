//! The trainer's stride-1 2-D convolution (the U-Net's 3×3 and 1×1 layers) as
//! one im2col + one matrix product over the whole batch, forward and backward.
//!
//! Why: burn `flex` 0.22 sends a convolution with ≤ 16 input channels to a
//! direct loop, and computes the weight gradient as a convolution whose
//! "channels" are the batch (≤ 16 again), so the U-Net's 64² layers ran at
//! 11–18 GFLOP/s forward and 12–15 GFLOP/s for the weight gradient
//! (`docs/train/profile.md`, `examples/convbench.rs`). Here every product is
//! one `[co, ci·k²] × [ci·k², n·h·w]` matrix product (flex's gemm), whose
//! long side is the batch's pixels.
//!
//! It is a burn backend extension: [`FastConv`] is implemented for `Flex`
//! (the host code below) and for `Autodiff<B>` (the backward node). On any
//! other device [`conv2d_s1`] is burn's own `conv2d`. The results equal
//! burn's convolution up to float summation order (tests in `train/tests.rs`).

use std::sync::atomic::{AtomicBool, Ordering};

use burn::backend::tensor::FloatTensor;
use burn::backend::{Backend, DispatchDevice, Flex, backend_extension};
use burn::tensor::ops::ConvOptions;
use burn::tensor::{Tensor, TensorData};
use burn_autodiff::checkpoint::base::Checkpointer;
use burn_autodiff::checkpoint::strategy::CheckpointStrategy;
use burn_autodiff::grads::Gradients;
use burn_autodiff::ops::{Backward, Ops, OpsKind};
use burn_autodiff::{Autodiff, NodeId};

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

/// Shapes of one convolution.
#[derive(Clone, Copy, Debug)]
struct Dims {
    n: usize,
    ci: usize,
    h: usize,
    w: usize,
    co: usize,
    k: usize,
    pad: usize,
    ho: usize,
    wo: usize,
}

impl Dims {
    fn new(x: &[usize], w: &[usize], pad: usize) -> Self {
        assert!(x.len() == 4 && w.len() == 4 && x[1] == w[1] && w[2] == w[3], "conv_s1: x {x:?}, w {w:?}");
        let k = w[2];
        assert!(x[2] + 2 * pad >= k && x[3] + 2 * pad >= k, "conv_s1: kernel {k} larger than the padded input {x:?}");
        Self { n: x[0], ci: x[1], h: x[2], w: x[3], co: w[0], k, pad, ho: x[2] + 2 * pad - k + 1, wo: x[3] + 2 * pad - k + 1 }
    }
    /// Rows of the column matrix: `ci·k²`.
    fn kk(&self) -> usize {
        self.ci * self.k * self.k
    }
    /// For kernel offset `kx`, the output columns `ox` whose input `ox + kx − pad` lies inside `[0, w)`.
    fn valid_x(&self, kx: usize) -> (usize, usize) {
        let lo = self.pad.saturating_sub(kx);
        let hi = (self.w + self.pad).saturating_sub(kx).min(self.wo);
        (lo, hi.max(lo))
    }
}

/// One tile of the column matrix: output rows `oy0 .. oy0 + rows` of image `b`,
/// `[ci·k², rows·wo]`, row `(c·k + ky)·k + kx` (the order of a `[co, ci, k, k]`
/// weight read as `[co, ci·k²]`). Out-of-image taps are 0.
fn im2col_tile(x: &[f32], d: &Dims, b: usize, oy0: usize, rows: usize, cols: &mut [f32]) {
    let (hw, nt) = (d.h * d.w, rows * d.wo);
    for c in 0..d.ci {
        let src = &x[(b * d.ci + c) * hw..][..hw];
        for ky in 0..d.k {
            for kx in 0..d.k {
                let row = &mut cols[((c * d.k + ky) * d.k + kx) * nt..][..nt];
                let (x0, x1) = d.valid_x(kx);
                for (j, dst) in row.chunks_exact_mut(d.wo).enumerate() {
                    let iy = oy0 + j + ky;
                    if iy < d.pad || iy - d.pad >= d.h || x0 == x1 {
                        dst.fill(0.0);
                        continue;
                    }
                    let s0 = (iy - d.pad) * d.w + x0 + kx - d.pad;
                    dst[..x0].fill(0.0);
                    dst[x0..x1].copy_from_slice(&src[s0..s0 + (x1 - x0)]);
                    dst[x1..].fill(0.0);
                }
            }
        }
    }
}

/// The transpose of [`im2col_tile`]: adds the tile's column gradients into `dx [n, ci, h, w]`.
fn col2im_tile(dcols: &[f32], d: &Dims, b: usize, oy0: usize, rows: usize, dx: &mut [f32]) {
    let (hw, nt) = (d.h * d.w, rows * d.wo);
    for c in 0..d.ci {
        let dst = &mut dx[(b * d.ci + c) * hw..][..hw];
        for ky in 0..d.k {
            for kx in 0..d.k {
                let row = &dcols[((c * d.k + ky) * d.k + kx) * nt..][..nt];
                let (x0, x1) = d.valid_x(kx);
                for (j, src) in row.chunks_exact(d.wo).enumerate() {
                    let iy = oy0 + j + ky;
                    if iy < d.pad || iy - d.pad >= d.h || x0 == x1 {
                        continue;
                    }
                    let s0 = (iy - d.pad) * d.w + x0 + kx - d.pad;
                    for (o, &g) in dst[s0..s0 + (x1 - x0)].iter_mut().zip(&src[x0..x1]) {
                        *o += g;
                    }
                }
            }
        }
    }
}

/// Floats in one column tile (512 KiB, half this machine's 1 MiB L2 per core).
/// Forward + backward over the U-Net's shapes (`examples/convbench.rs`, one
/// core, one run per size, 2026-12-24): 16 Ki 211 ms, 32 Ki 208, 64 Ki 202,
/// 128 Ki 163, 256 Ki 163.
const TILE_FLOATS: usize = 131_072;

/// The tiles of the output: `(b, oy0, rows)`, each whole output rows of one
/// image, sized so that a column tile holds about [`TILE_FLOATS`].
fn tiles(d: &Dims) -> impl Iterator<Item = (usize, usize, usize)> + '_ {
    let rows_t = (TILE_FLOATS / (d.kk() * d.wo).max(1)).clamp(1, d.ho.max(1));
    (0..d.n).flat_map(move |b| (0..d.ho).step_by(rows_t).map(move |oy0| (b, oy0, rows_t.min(d.ho - oy0))))
}

/// A strided read-only matrix view: element `(i, j)` at `data[i·rs + j·cs]`.
#[derive(Clone, Copy)]
struct View<'a> {
    data: &'a [f32],
    rows: usize,
    cols: usize,
    rs: usize,
    cs: usize,
}

impl View<'_> {
    fn last(&self) -> usize {
        (self.rows - 1) * self.rs + (self.cols - 1) * self.cs
    }
}

/// `dst = a·b` (or `dst += a·b` with `accumulate`); `dst` is `a.rows × b.cols`
/// with row stride `dst_rs` and column stride 1. One thread: the trainer's
/// shards already keep both cores busy.
fn matmul(dst: &mut [f32], dst_rs: usize, accumulate: bool, a: View, b: View) {
    let (m, k, n) = (a.rows, a.cols, b.cols);
    assert_eq!(k, b.rows, "matmul: inner sizes {k} and {}", b.rows);
    if m == 0 || n == 0 {
        return;
    }
    assert!((m - 1) * dst_rs + n <= dst.len(), "matmul: destination too short");
    if k == 0 {
        if !accumulate {
            (0..m).for_each(|i| dst[i * dst_rs..][..n].fill(0.0));
        }
        return;
    }
    assert!(a.last() < a.data.len() && b.last() < b.data.len(), "matmul: operand views out of range");
    // SAFETY: every index the product touches was bounds-checked above: dst
    // rows `i·dst_rs + [0, n)` for i < m, a `i·rs + j·cs` for i < m, j < k,
    // b likewise for k × n; the slices are distinct borrows, so nothing aliases.
    unsafe {
        gemm::gemm(
            m,
            n,
            k,
            dst.as_mut_ptr(),
            1,
            dst_rs as isize,
            accumulate,
            a.data.as_ptr(),
            a.cs as isize,
            a.rs as isize,
            b.data.as_ptr(),
            b.cs as isize,
            b.rs as isize,
            1.0,
            1.0,
            false,
            false,
            false,
            gemm::Parallelism::None,
        );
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

impl FastConv for Flex {
    fn conv_s1(x: FloatTensor<Self>, w: FloatTensor<Self>, b: FloatTensor<Self>, pad: usize) -> FloatTensor<Self> {
        let ((xv, xs), (wv, ws), (bv, _)) = (host(x), host(w), host(b));
        let d = Dims::new(&xs, &ws, pad);
        let (kk, ohw) = (d.kk(), d.ho * d.wo);
        let mut out = vec![0f32; d.n * d.co * ohw];
        let mut cols = Vec::new();
        let wm = View { data: &wv, rows: d.co, cols: kk, rs: kk, cs: 1 };
        for (b, oy0, rows) in tiles(&d) {
            let nt = rows * d.wo;
            cols.resize(kk * nt, 0.0);
            im2col_tile(&xv, &d, b, oy0, rows, &mut cols);
            let cm = View { data: &cols, rows: kk, cols: nt, rs: nt, cs: 1 };
            matmul(&mut out[b * d.co * ohw + oy0 * d.wo..], ohw, false, wm, cm);
        }
        for (i, plane) in out.chunks_exact_mut(ohw.max(1)).enumerate() {
            let bias = bv[i % d.co];
            plane.iter_mut().for_each(|v| *v += bias);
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
        let d = Dims::new(&xs, &ws, pad);
        let (kk, ohw) = (d.kk(), d.ho * d.wo);
        let mut dx = vec![0f32; xv.len()];
        let mut dw = vec![0f32; wv.len()];
        let mut db = vec![0f32; d.co];
        let (mut cols, mut dcols) = (Vec::new(), Vec::new());
        // Wᵀ as a `[ci·k², co]` view of the `[co, ci·k²]` weight
        let wt = View { data: &wv, rows: kk, cols: d.co, rs: 1, cs: kk };
        for (b, oy0, rows) in tiles(&d) {
            let nt = rows * d.wo;
            let g = View { data: &gv[b * d.co * ohw + oy0 * d.wo..], rows: d.co, cols: nt, rs: ohw, cs: 1 };
            for (o, s) in db.iter_mut().enumerate() {
                *s += g.data[o * ohw..][..nt].iter().sum::<f32>();
            }
            cols.resize(kk * nt, 0.0);
            dcols.resize(kk * nt, 0.0);
            im2col_tile(&xv, &d, b, oy0, rows, &mut cols);
            // dW += G · colsᵀ (colsᵀ: the `[nt, ci·k²]` view of the tile)
            matmul(&mut dw, kk, true, g, View { data: &cols, rows: nt, cols: kk, rs: 1, cs: nt });
            // dcols = Wᵀ · G, then back onto the image
            matmul(&mut dcols, nt, false, wt, g);
            col2im_tile(&dcols, &d, b, oy0, rows, &mut dx);
        }
        (flex(dx, xs), flex(dw, ws), flex(db, [d.co]))
    }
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
        Tensor::from_dispatch(<burn::backend::Dispatch as FastConv>::conv_s1(
            x.into_dispatch(),
            w.into_dispatch(),
            b.into_dispatch(),
            pad,
        ))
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
