//! Shared helpers: the one GPU context, random data, and the comparison.
use std::sync::{Arc, OnceLock};

use partialbigrasp::backend::{Backend, Bufs, CpuBackend, GpuBackend};
use partialbigrasp::gpu::GpuContext;
use partialbigrasp::kernels::Kernel;
use partialbigrasp::model::rng::SplitMix64;

static CTX: OnceLock<Arc<GpuContext>> = OnceLock::new();

/// The test GPU context; panics (fails the test) when no adapter exists.
pub fn gpu() -> &'static Arc<GpuContext> {
    CTX.get_or_init(|| match GpuContext::from_env() {
        Ok(c) => {
            eprintln!("GPU tests run on: {}", c.describe());
            Arc::new(c)
        }
        Err(e) => panic!(
            "GPU tests need a wgpu adapter and found none: {e}. Install lavapipe \
             (apt-get install -y mesa-vulkan-drivers libvulkan1) or run on a GPU."
        ),
    })
}

/// `n` uniform values in [-1, 1).
pub fn rand_vec(rng: &mut SplitMix64, n: usize) -> Vec<f32> {
    (0..n).map(|_| rng.next_f32() * 2.0 - 1.0).collect()
}

/// Assert `got ≈ want` elementwise with `|g − w| ≤ atol + rtol·|w|`; NaN anywhere fails.
#[track_caller]
pub fn assert_close(what: &str, got: &[f32], want: &[f32], atol: f32, rtol: f32) {
    assert_eq!(got.len(), want.len(), "{what}: length {} vs {}", got.len(), want.len());
    let mut worst = (0usize, 0f32);
    for (i, (&g, &w)) in got.iter().zip(want).enumerate() {
        assert!(!g.is_nan() && !w.is_nan(), "{what}: NaN at index {i} (got {g}, want {w}) — unwritten output?");
        let err = (g - w).abs();
        let tol = atol + rtol * w.abs();
        assert!(err <= tol, "{what}: index {i}: got {g}, want {w} (|err| {err:.3e} > tol {tol:.3e})");
        if err > worst.1 {
            worst = (i, err);
        }
    }
    assert!(want.iter().any(|v| *v != 0.0), "{what}: reference output is all zeros — the test would prove nothing");
}

/// An output buffer of a parity run.
pub enum Out<'a> {
    /// `n` floats, NaN-poisoned on both sides: an element a kernel does not write fails the comparison.
    Poison(usize),
    /// Starting from these values (in-place and accumulating outputs).
    From(&'a [f32]),
}

fn run_on<B: Backend, K: Kernel>(b: &B, k: &K, read: &[&[f32]], write: &[Out]) -> Vec<Vec<f32>> {
    let r: Vec<B::T> = read.iter().map(|v| b.upload(v).unwrap()).collect();
    let w: Vec<B::T> = write
        .iter()
        .map(|o| match o {
            Out::Poison(n) => b.upload(&vec![f32::NAN; *n]).unwrap(),
            Out::From(v) => b.upload(v).unwrap(),
        })
        .collect();
    let rp: Vec<(&'static str, &B::T)> = K::BINDINGS.read.iter().copied().zip(&r).collect();
    let wp: Vec<(&'static str, &B::T)> = K::BINDINGS.write.iter().copied().zip(&w).collect();
    b.run(k, Bufs { read: &rp, write: &wp }).unwrap();
    b.read_many(&w.iter().collect::<Vec<_>>()).unwrap()
}

/// One kernel run on both backends, the same body: the CPU twin
/// ([`CpuBackend`]) and the GPU ([`GpuBackend`]), `read` in binding order.
/// Returns `[cpu, gpu]`, each the write buffers in binding order.
pub fn both<K: Kernel>(k: &K, read: &[&[f32]], write: &[Out]) -> [Vec<Vec<f32>>; 2] {
    [run_on(&CpuBackend, k, read, write), run_on(&GpuBackend::new(gpu()), k, read, write)]
}
