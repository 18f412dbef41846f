//! Host matrix products: the CPU twins of `linear`, `vn_linear`, `conv2d` and
//! `conv_transpose` and the trainer's own convolution (`tools/train/src/fastconv.rs`) are
//! matrix products on the `gemm` crate (the kernel burn's `flex` backend uses).
//!
//! - [`matmul`]: `dst (+)= a·b` on strided views, one thread, bounds-checked;
//! - [`ConvShape`] with [`ConvShape::tiles`], [`ConvShape::im2col_tile`] and
//!   [`ConvShape::forward_image`]: a stride-1 convolution as products over
//!   tiles of whole output rows, each tile's columns about [`TILE_FLOATS`].
//!
//! A product's result does not depend on how many threads the caller runs:
//! callers split work into fixed chunks, and each chunk's product runs on one
//! thread.

/// A strided read-only matrix view: element `(i, j)` at `data[i·rs + j·cs]`.
#[derive(Clone, Copy, Debug)]
pub struct View<'a> {
    /// The elements (the view reads `data[0 ..= (rows−1)·rs + (cols−1)·cs]`).
    pub data: &'a [f32],
    /// Rows.
    pub rows: usize,
    /// Columns.
    pub cols: usize,
    /// Row stride.
    pub rs: usize,
    /// Column stride.
    pub cs: usize,
}

impl<'a> View<'a> {
    /// A row-major `rows × cols` matrix.
    pub fn rows(data: &'a [f32], rows: usize, cols: usize) -> Self {
        Self { data, rows, cols, rs: cols, cs: 1 }
    }
    /// The transpose of a row-major `rows × cols` matrix (a `cols × rows` view).
    pub fn transposed(data: &'a [f32], rows: usize, cols: usize) -> Self {
        Self { data, rows: cols, cols: rows, rs: 1, cs: cols }
    }
    fn last(&self) -> usize {
        (self.rows - 1) * self.rs + (self.cols - 1) * self.cs
    }
}

/// `dst = a·b`, or `dst += a·b` with `accumulate`. `dst` is `a.rows × b.cols`
/// with row stride `dst_rs` and column stride 1. Runs on the calling thread.
///
/// Panics if the inner sizes differ or a view reaches past its slice.
pub fn matmul(dst: &mut [f32], dst_rs: usize, accumulate: bool, a: View, b: View) {
    matmul_strided(dst, dst_rs, 1, accumulate, a, b)
}

/// [`matmul`] into a destination with column stride `dst_cs` as well.
///
/// Panics if the inner sizes differ, a view reaches past its slice, or two
/// destination elements share an index (need `dst_rs ≥ cols·dst_cs`, or the
/// same with rows and columns swapped).
pub fn matmul_strided(dst: &mut [f32], dst_rs: usize, dst_cs: usize, accumulate: bool, a: View, b: View) {
    let (m, k, n) = (a.rows, a.cols, b.cols);
    assert_eq!(k, b.rows, "matmul: inner sizes {k} and {}", b.rows);
    if m == 0 || n == 0 {
        return;
    }
    let disjoint = m == 1 && (n == 1 || dst_cs > 0)
        || n == 1 && dst_rs > 0
        || dst_cs > 0 && dst_rs >= n * dst_cs
        || dst_rs > 0 && dst_cs >= m * dst_rs;
    assert!(disjoint, "matmul: destination elements overlap ({m}×{n}, strides {dst_rs} / {dst_cs})");
    assert!((m - 1) * dst_rs + (n - 1) * dst_cs < dst.len(), "matmul: destination too short");
    if k == 0 {
        if !accumulate {
            (0..m).for_each(|i| (0..n).for_each(|j| dst[i * dst_rs + j * dst_cs] = 0.0));
        }
        return;
    }
    assert!(a.last() < a.data.len() && b.last() < b.data.len(), "matmul: operand views out of range");
    // SAFETY: every index the product reads or writes was bounds-checked
    // above (dst `i·dst_rs + j·dst_cs` for i < m, j < n, distinct for distinct (i, j);
    // a `i·rs + j·cs` for i < m, j < k; b likewise for k × n), and `dst` is
    // borrowed mutably apart from `a` and `b`, so nothing it writes is read.
    unsafe {
        gemm::gemm(
            m,
            n,
            k,
            dst.as_mut_ptr(),
            dst_cs as isize,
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

/// Floats in one column tile (512 KiB, half a 1 MiB L2 per core). The
/// trainer's convolution, forward + backward over the U-Net's shapes
/// (`tools/train/examples/convbench.rs`, one core, one run per size,
/// 2026-12-24): 16 Ki 211 ms, 32 Ki 208, 64 Ki 202, 128 Ki 163, 256 Ki 163.
pub const TILE_FLOATS: usize = 131_072;

/// The shape of a stride-1, dilation-1, ungrouped 2-D convolution with a
/// square kernel and equal zero padding on every side, in NCHW: input
/// `[n, ci, h, w]`, weight `[co, ci, k, k]`, output `[n, co, ho, wo]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ConvShape {
    /// Images.
    pub n: usize,
    /// Input channels.
    pub ci: usize,
    /// Input height.
    pub h: usize,
    /// Input width.
    pub w: usize,
    /// Output channels.
    pub co: usize,
    /// Kernel size.
    pub k: usize,
    /// Zero padding on each side.
    pub pad: usize,
    /// Output height, `h + 2·pad − k + 1`.
    pub ho: usize,
    /// Output width.
    pub wo: usize,
}

impl ConvShape {
    /// The shape for `x` dims `[n, ci, h, w]` and weight dims `[co, ci, k, k]`;
    /// an error message if they do not fit together.
    pub fn new(x: &[usize], w: &[usize], pad: usize) -> Result<Self, String> {
        if x.len() != 4 || w.len() != 4 || x[1] != w[1] || w[2] != w[3] {
            return Err(format!("convolution: input {x:?} and weight {w:?} do not fit (NCHW and [co, ci, k, k])"));
        }
        let k = w[2];
        if x[2] + 2 * pad < k || x[3] + 2 * pad < k {
            return Err(format!("convolution: kernel {k} larger than the padded input {x:?} (pad {pad})"));
        }
        Ok(Self { n: x[0], ci: x[1], h: x[2], w: x[3], co: w[0], k, pad, ho: x[2] + 2 * pad - k + 1, wo: x[3] + 2 * pad - k + 1 })
    }

    /// Rows of the column matrix: `ci·k²`, in the order of the weight read as `[co, ci·k²]`.
    pub fn kk(&self) -> usize {
        self.ci * self.k * self.k
    }

    /// For kernel column `kx`, the output columns `ox` whose input column `ox + kx − pad` lies in `[0, w)`.
    fn valid_x(&self, kx: usize) -> (usize, usize) {
        let lo = self.pad.saturating_sub(kx);
        let hi = (self.w + self.pad).saturating_sub(kx).min(self.wo);
        (lo, hi.max(lo))
    }

    /// The input row of output row `oy` at kernel row `ky`, if inside the image.
    fn in_row(&self, oy: usize, ky: usize) -> Option<usize> {
        (oy + ky).checked_sub(self.pad).filter(|&iy| iy < self.h)
    }

    /// The tiles `(first output row, rows)` of one image: whole output rows,
    /// about [`TILE_FLOATS`] column floats each.
    pub fn tiles(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        let rows_t = (TILE_FLOATS / (self.kk() * self.wo).max(1)).clamp(1, self.ho.max(1));
        (0..self.ho).step_by(rows_t).map(move |oy0| (oy0, rows_t.min(self.ho - oy0)))
    }

    /// Columns `[ci·k², rows·wo]` of output rows `oy0 .. oy0 + rows` of image
    /// `b` of `x [n, ci, h, w]` into `cols` (resized); out-of-image taps are 0.
    pub fn im2col_tile(&self, x: &[f32], b: usize, oy0: usize, rows: usize, cols: &mut Vec<f32>) {
        let (hw, nt, k) = (self.h * self.w, rows * self.wo, self.k);
        cols.resize(self.kk() * nt, 0.0);
        for c in 0..self.ci {
            let src = &x[(b * self.ci + c) * hw..][..hw];
            for ky in 0..k {
                for kx in 0..k {
                    let row = &mut cols[((c * k + ky) * k + kx) * nt..][..nt];
                    let (x0, x1) = self.valid_x(kx);
                    for (j, dst) in row.chunks_exact_mut(self.wo).enumerate() {
                        match self.in_row(oy0 + j, ky) {
                            Some(iy) if x0 < x1 => {
                                let s0 = iy * self.w + x0 + kx - self.pad;
                                dst[..x0].fill(0.0);
                                dst[x0..x1].copy_from_slice(&src[s0..s0 + (x1 - x0)]);
                                dst[x1..].fill(0.0);
                            }
                            _ => dst.fill(0.0),
                        }
                    }
                }
            }
        }
    }

    /// Forward of image `b`: `y_b [co, ho, wo] = W · columns + bias`, with
    /// `cols` as scratch. `w` is `[co, ci, k, k]`, `bias` `[co]`, `y_b` that
    /// image's output.
    pub fn forward_image(&self, x: &[f32], w: &[f32], bias: &[f32], b: usize, y_b: &mut [f32], cols: &mut Vec<f32>) {
        let (kk, ohw) = (self.kk(), self.ho * self.wo);
        if ohw == 0 {
            return;
        }
        let wm = View::rows(w, self.co, kk);
        for (oy0, rows) in self.tiles() {
            self.im2col_tile(x, b, oy0, rows, cols);
            let nt = rows * self.wo;
            matmul(&mut y_b[oy0 * self.wo..], ohw, false, wm, View::rows(cols, kk, nt));
        }
        for (plane, &bo) in y_b.chunks_exact_mut(ohw).zip(bias) {
            plane.iter_mut().for_each(|v| *v += bo);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{matmul, ConvShape, View};

    #[test]
    fn matmul_equals_the_triple_loop_on_strided_views() {
        let (m, k, n) = (5, 7, 3);
        let a: Vec<f32> = (0..m * k).map(|i| (i as f32 * 0.37).sin()).collect();
        let b: Vec<f32> = (0..k * n).map(|i| (i as f32 * 0.91).cos()).collect();
        // a as given, b read through its transpose's storage
        let bt: Vec<f32> = (0..n * k).map(|i| b[(i % k) * n + i / k]).collect();
        let mut dst = vec![f32::NAN; m * 4];
        dst.iter_mut().skip(3).step_by(4).for_each(|v| *v = 9.0); // the column the product must not touch
        matmul(&mut dst, 4, false, View::rows(&a, m, k), View::transposed(&bt, n, k));
        for i in 0..m {
            for j in 0..n {
                let want: f32 = (0..k).map(|t| a[i * k + t] * b[t * n + j]).sum();
                assert!((dst[i * 4 + j] - want).abs() < 1e-5, "({i}, {j}): {} vs {want}", dst[i * 4 + j]);
            }
            assert_eq!(dst[i * 4 + 3], 9.0);
        }
        matmul(&mut dst, 4, true, View::rows(&a, m, k), View::transposed(&bt, n, k));
        let want: f32 = 2.0 * (0..k).map(|t| a[t] * b[t * n]).sum::<f32>();
        assert!((dst[0] - want).abs() < 1e-5);
    }

    #[test]
    fn a_convolution_shape_says_what_does_not_fit() {
        assert!(ConvShape::new(&[1, 3, 5, 5], &[2, 4, 3, 3], 1).unwrap_err().contains("do not fit"));
        assert!(ConvShape::new(&[1, 3, 1, 1], &[2, 3, 5, 5], 1).unwrap_err().contains("larger"));
        let s = ConvShape::new(&[2, 3, 6, 5], &[4, 3, 3, 3], 0).unwrap();
        assert_eq!((s.ho, s.wo, s.kk()), (4, 3, 27));
    }
}
