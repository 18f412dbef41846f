//! Times one stride-1 3×3 convolution at each of the sharp U-Net's shapes
//! (batch 12 = 4 views × 3 planes): burn's `conv2d` against the trainer's
//! `fastconv::conv2d_s1`, forward and forward + backward, on `flex` with
//! autodiff. `cargo run --release -p partialbigrasp-train --example convbench`
use std::time::Instant;

use burn::tensor::module::conv2d;
use burn::tensor::ops::ConvOptions;
use burn::tensor::{Device, Distribution, Tensor};
use partialbigrasp_train::fastconv::conv2d_s1;

fn time(reps: usize, mut f: impl FnMut()) -> f64 {
    f();
    let t0 = Instant::now();
    for _ in 0..reps {
        f();
    }
    t0.elapsed().as_secs_f64() / reps as f64
}

fn main() {
    let dev = Device::flex().autodiff();
    let n = 12;
    let shapes = [(24, 16, 64), (16, 16, 64), (32, 16, 64), (16, 32, 32), (32, 32, 32), (64, 32, 32), (32, 64, 16), (64, 64, 16)];
    let reps = 5;
    let (mut tot_b, mut tot_f) = (0.0, 0.0);
    println!("| ci→co | R | GFLOP fwd | burn fwd ms | fast fwd ms | burn fwd+bwd ms | fast fwd+bwd ms | ratio fwd+bwd |");
    println!("|---|---|---:|---:|---:|---:|---:|---:|");
    for (ci, co, r) in shapes {
        let gflop = 2.0 * (n * r * r * ci * co * 9) as f64 / 1e9;
        let x0 = Tensor::<4>::random([n, ci, r, r], Distribution::Default, &dev);
        let w0 = Tensor::<4>::random([co, ci, 3, 3], Distribution::Default, &dev);
        let b0 = Tensor::<1>::random([co], Distribution::Default, &dev);
        let burn_f = |x: Tensor<4>, w: Tensor<4>, b: Tensor<1>| conv2d(x, w, Some(b), ConvOptions::new([1, 1], [1, 1], [1, 1], 1));
        let fast_f = |x: Tensor<4>, w: Tensor<4>, b: Tensor<1>| conv2d_s1(x, w, b, 1);
        let fwd = |f: &dyn Fn(Tensor<4>, Tensor<4>, Tensor<1>) -> Tensor<4>| {
            time(reps, || {
                let _: f32 = f(x0.clone(), w0.clone(), b0.clone()).sum().into_scalar();
            })
        };
        let both = |f: &dyn Fn(Tensor<4>, Tensor<4>, Tensor<1>) -> Tensor<4>| {
            time(reps, || {
                let (x, w, b) = (x0.clone().require_grad(), w0.clone().require_grad(), b0.clone().require_grad());
                let g = f(x.clone(), w.clone(), b.clone()).sum().backward();
                let _: f32 = x.grad(&g).unwrap().sum().into_scalar();
                let _: f32 = w.grad(&g).unwrap().sum().into_scalar();
            })
        };
        let (bf, ff, bb, fb) = (fwd(&burn_f), fwd(&fast_f), both(&burn_f), both(&fast_f));
        tot_b += bb;
        tot_f += fb;
        println!(
            "| {ci}→{co} | {r}² | {gflop:.3} | {:.2} | {:.2} | {:.2} | {:.2} | ×{:.2} |",
            bf * 1e3,
            ff * 1e3,
            bb * 1e3,
            fb * 1e3,
            bb / fb
        );
    }
    println!("all shapes, fwd+bwd: burn {:.1} ms, fast {:.1} ms (×{:.2})", tot_b * 1e3, tot_f * 1e3, tot_b / tot_f);
}
