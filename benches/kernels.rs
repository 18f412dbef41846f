//! Kernel throughput on the chosen adapter vs the CPU reference, same process,
//! same shapes (realistic for the `small` config: 2048 points, 32² global planes,
//! 16² local planes, a batch of 96 crops × 512 points for the local encoder).
//!
//! `cargo bench --bench kernels` prints a markdown table: per kernel, the FLOP or
//! byte count of one call, GPU time and rate, CPU-reference time and rate, and the
//! GPU/CPU ratio, plus a 512³ matmul through the `linear` kernel as the adapter's
//! practical GEMM ceiling. GPU times: `reps` calls recorded in one stream, then
//! submitted and waited for; the clock brackets the submit-and-wait.

use std::time::Instant;

use partialbigrasp::cpu;
use partialbigrasp::gpu::{GpuContext, GpuTensor, Stream};
use partialbigrasp::kernels::*;
use partialbigrasp::model::rng::SplitMix64;
use partialbigrasp::model::weights::random_weights;
use partialbigrasp::model::{Backend, Config, CpuBackend, GpuBackend, Net};

struct Row {
    name: String,
    shape: String,
    work: f64,
    flops: bool,
    gpu_s: f64,
    cpu_s: f64,
}

fn rv(rng: &mut SplitMix64, n: usize) -> Vec<f32> {
    (0..n).map(|_| rng.next_f32() * 2.0 - 1.0).collect()
}

fn time_gpu(ctx: &std::sync::Arc<GpuContext>, reps: usize, f: &dyn Fn(&Stream)) -> f64 {
    let s = Stream::new(ctx);
    f(&s); // warm-up (pipeline creation)
    s.flush();
    ctx.sync();
    let t = Instant::now();
    for _ in 0..reps {
        f(&s);
    }
    s.flush();
    ctx.sync();
    t.elapsed().as_secs_f64() / reps as f64
}

fn time_cpu(reps: usize, f: &mut dyn FnMut()) -> f64 {
    f();
    let t = Instant::now();
    for _ in 0..reps {
        f();
    }
    t.elapsed().as_secs_f64() / reps as f64
}

fn main() {
    let ctx = match GpuContext::from_env() {
        Ok(c) => std::sync::Arc::new(c),
        Err(e) => {
            eprintln!("no adapter: {e}; the kernel benchmark needs one (lavapipe counts)");
            std::process::exit(1);
        }
    };
    println!("adapter: {}", ctx.describe());
    let mut rng = SplitMix64::new(1);
    let up = |v: &[f32]| ctx.upload_f32(v).unwrap();
    let z = |n: usize| ctx.zeros(n).unwrap();
    let mut rows: Vec<Row> = Vec::new();
    let reps = 10;

    // matmul ceiling: 512 x 512 x 512 through the linear kernel
    {
        let n = 512usize;
        let (x, w, b) = (rv(&mut rng, n * n), rv(&mut rng, n * n), rv(&mut rng, n));
        let p = linear::LinearParams { rows: n as u32, fin: n as u32, fout: n as u32, flags: 0 };
        let (gx, gw, gb, gy) = (up(&x), up(&w), up(&b), z(n * n));
        let g = time_gpu(&ctx, 5, &|s| linear::record(s, &p, &gx, &gw, &gb, &gx, &gy).unwrap());
        let mut y = vec![0.0; n * n];
        let c = time_cpu(1, &mut || cpu::linear::forward(&p, &x, &w, &b, None, &mut y));
        rows.push(Row {
            name: "matmul ceiling (linear 512³)".into(),
            shape: "512×512×512".into(),
            work: p.flops(),
            flops: true,
            gpu_s: g,
            cpu_s: c,
        });
    }
    // vn_linear: block fc_0 on the global cloud and on a local crop batch
    for &(n, cin, cout, tag) in &[(2048usize, 32usize, 16usize, "global"), (96 * 512, 32, 16, "local ×96")] {
        let (x, w) = (rv(&mut rng, n * cin * 3), rv(&mut rng, cout * cin));
        let p = vn_linear::VnLinearParams { n: n as u32, cin: cin as u32, cout: cout as u32, add: 0 };
        let (gx, gw, gy) = (up(&x), up(&w), z(n * cout * 3));
        let g = time_gpu(&ctx, reps, &|s| vn_linear::record(s, &p, &gx, &gw, &gx, &gy).unwrap());
        let mut y = vec![0.0; n * cout * 3];
        let c = time_cpu(3, &mut || cpu::vn_linear::forward(&p, &x, &w, None, &mut y));
        rows.push(Row {
            name: format!("vn_linear ({tag})"),
            shape: format!("n {n}, {cin}→{cout}"),
            work: p.flops(),
            flops: true,
            gpu_s: g,
            cpu_s: c,
        });
    }
    // vn_leaky_relu (elementwise; bytes = read x, d + write y)
    {
        let count = 96 * 512 * 32;
        let (x, d) = (rv(&mut rng, count * 3), rv(&mut rng, count * 3));
        let p = vn_leaky_relu::VnLeakyReluParams { count: count as u32, _p: [0; 3] };
        let (gx, gd, gy) = (up(&x), up(&d), z(count * 3));
        let g = time_gpu(&ctx, reps, &|s| vn_leaky_relu::record(s, &p, &gx, &gd, &gy).unwrap());
        let mut y = vec![0.0; count * 3];
        let c = time_cpu(3, &mut || cpu::vn_leaky_relu::forward(&x, &d, &mut y));
        rows.push(Row {
            name: "vn_leaky_relu (local ×96)".into(),
            shape: format!("{count} vectors"),
            work: (count * 36) as f64,
            flops: false,
            gpu_s: g,
            cpu_s: c,
        });
    }
    // plane index + CSR + scatter max / mean on a local crop batch
    {
        let (batch, n, res, f) = (96usize, 512usize, 16usize, 48usize);
        let pts: Vec<f32> = (0..batch * n * 3).map(|_| rng.next_f32() - 0.5).collect();
        let feat = rv(&mut rng, batch * n * f);
        let pp = plane_index::PlaneIndexParams { n: n as u32, batch: batch as u32, res: res as u32, _pad: 0 };
        let gp = up(&pts);
        let g = time_gpu(&ctx, reps, &|s| {
            csr::build(s, &pp, &gp).unwrap();
        });
        let mut idx = vec![0u32; batch * 3 * n];
        let c = time_cpu(3, &mut || cpu::plane_index::forward(&pp, &pts, &mut idx));
        rows.push(Row {
            name: "plane_index + cell lists".into(),
            shape: format!("{batch}×{n} pts, R {res}"),
            work: (batch * n * (12 + 3 * 12)) as f64,
            flops: false,
            gpu_s: g,
            cpu_s: c,
        });
        let s0 = Stream::new(&ctx);
        let cells = csr::build(&s0, &pp, &gp).unwrap();
        s0.flush();
        let gf = up(&feat);
        let out = z(batch * n * f);
        let sp = scatter_max::ScatterParams { n: n as u32, batch: batch as u32, res: res as u32, f: f as u32 };
        let g = time_gpu(&ctx, reps, &|s| scatter_max::record(s, &cells, f as u32, &gf, &out).unwrap());
        let mut y = vec![0.0; batch * n * f];
        let c = time_cpu(3, &mut || cpu::scatter_max::forward(&sp, &feat, &idx, &mut y));
        rows.push(Row {
            name: "scatter_max pool + gather".into(),
            shape: format!("{batch}×{n}×{f}"),
            work: (batch * n * f * 4 * 5) as f64,
            flops: false,
            gpu_s: g,
            cpu_s: c,
        });
        let fm = 24usize;
        let featm = rv(&mut rng, batch * n * fm);
        let gfm = up(&featm);
        let outp = z(batch * 3 * fm * res * res);
        let spm = scatter_max::ScatterParams { f: fm as u32, ..sp };
        let g = time_gpu(&ctx, reps, &|s| scatter_mean::record(s, &cells, fm as u32, &gfm, &outp).unwrap());
        let mut y = vec![0.0; batch * 3 * fm * res * res];
        let c = time_cpu(3, &mut || cpu::scatter_mean::forward(&spm, &featm, &idx, &mut y));
        rows.push(Row {
            name: "scatter_mean splat".into(),
            shape: format!("{batch}×{n}×{fm} → R {res}"),
            work: (batch * n * fm * 4 * 3 + batch * 3 * fm * res * res * 4) as f64,
            flops: false,
            gpu_s: g,
            cpu_s: c,
        });
    }
    // conv2d 3x3: global level 0 and local batch level 0
    for &(batch, cin, cout, hw, tag) in
        &[(3usize, 16usize, 16usize, 32usize, "global L0"), (288, 16, 16, 16, "local ×96 L0"), (3, 64, 64, 8, "global L2")]
    {
        let (x, w, b) = (rv(&mut rng, batch * cin * hw * hw), rv(&mut rng, cout * cin * 9), rv(&mut rng, cout));
        let p = conv2d::Conv2dParams {
            batch: batch as u32,
            cin: cin as u32,
            cout: cout as u32,
            h: hw as u32,
            w: hw as u32,
            ksize: 3,
            relu: 1,
            _pad: 0,
        };
        let (gx, gw, gb, gy) = (up(&x), up(&w), up(&b), z(batch * cout * hw * hw));
        let g = time_gpu(&ctx, reps, &|s| conv2d::record(s, &p, &gx, &gw, &gb, &gy).unwrap());
        let mut y = vec![0.0; batch * cout * hw * hw];
        let c = time_cpu(3, &mut || cpu::conv2d::forward(&p, &x, &w, &b, &mut y));
        rows.push(Row {
            name: format!("conv2d 3×3 ({tag})"),
            shape: format!("{batch}×{cin}→{cout} @{hw}²"),
            work: p.flops(),
            flops: true,
            gpu_s: g,
            cpu_s: c,
        });
    }
    // conv_transpose, max_pool, concat (local batch, level 1 → 0)
    {
        let (batch, cin, cout, hw) = (288usize, 32usize, 16usize, 8usize);
        let (x, w, b) = (rv(&mut rng, batch * cin * hw * hw), rv(&mut rng, cin * cout * 4), rv(&mut rng, cout));
        let p = conv_transpose::ConvTransposeParams {
            batch: batch as u32,
            cin: cin as u32,
            cout: cout as u32,
            h: hw as u32,
            w: hw as u32,
            _p: [0; 3],
        };
        let (gx, gw, gb, gy) = (up(&x), up(&w), up(&b), z(batch * cout * 4 * hw * hw));
        let g = time_gpu(&ctx, reps, &|s| conv_transpose::record(s, &p, &gx, &gw, &gb, &gy).unwrap());
        let mut y = vec![0.0; batch * cout * 4 * hw * hw];
        let c = time_cpu(3, &mut || cpu::conv_transpose::forward(&p, &x, &w, &b, &mut y));
        rows.push(Row {
            name: "conv_transpose 2×2 s2".into(),
            shape: format!("{batch}×{cin}→{cout} @{hw}²→{}²", 2 * hw),
            work: p.flops(),
            flops: true,
            gpu_s: g,
            cpu_s: c,
        });

        let planes = 288 * 16;
        let xm = rv(&mut rng, planes * 256);
        let pm = max_pool::MaxPoolParams { planes: planes as u32, h: 16, w: 16, _pad: 0 };
        let (gxm, gym) = (up(&xm), z(planes * 64));
        let g = time_gpu(&ctx, reps, &|s| max_pool::record(s, &pm, &gxm, &gym).unwrap());
        let mut y = vec![0.0; planes * 64];
        let c = time_cpu(3, &mut || cpu::max_pool::forward(&pm, &xm, &mut y));
        rows.push(Row {
            name: "max_pool 2×2".into(),
            shape: format!("{planes}×16² → 8²"),
            work: (planes * 256 * 4 + planes * 64 * 4) as f64,
            flops: false,
            gpu_s: g,
            cpu_s: c,
        });

        let (outer, na) = (288usize, 16 * 256usize);
        let (a, bb) = (rv(&mut rng, outer * na), rv(&mut rng, outer * na));
        let pc = concat::ConcatParams { outer: outer as u32, na: na as u32, nb: na as u32, _pad: 0 };
        let (ga, gbb, gyc) = (up(&a), up(&bb), z(outer * 2 * na));
        let g = time_gpu(&ctx, reps, &|s| concat::record(s, &pc, &ga, &gbb, &gyc).unwrap());
        let mut y = vec![0.0; outer * 2 * na];
        let c = time_cpu(3, &mut || cpu::concat::forward(&pc, &a, &bb, &mut y));
        rows.push(Row {
            name: "concat".into(),
            shape: format!("{outer}×({na}+{na})"),
            work: (outer * na * 16) as f64,
            flops: false,
            gpu_s: g,
            cpu_s: c,
        });
    }
    // triplane query: grasp-module queries (2048 contacts × 30 offsets)
    {
        let (q, res, c) = (2048 * 30usize, 32usize, 24usize);
        let planes = rv(&mut rng, 3 * c * res * res);
        let pts: Vec<f32> = (0..q * 3).map(|_| rng.next_f32() - 0.5).collect();
        let p = triplane_query::TriplaneQueryParams { q: q as u32, batch: 1, res: res as u32, c: c as u32 };
        let (gpl, gpt, gy) = (up(&planes), up(&pts), z(q * c));
        let g = time_gpu(&ctx, reps, &|s| triplane_query::record(s, &p, &gpl, &gpt, &gy).unwrap());
        let mut y = vec![0.0; q * c];
        let cc = time_cpu(3, &mut || cpu::triplane_query::forward(&p, &planes, &pts, &mut y));
        rows.push(Row {
            name: "triplane_query".into(),
            shape: format!("{q} pts × {c} ch, R {res}"),
            work: (q * c * 3 * 8) as f64,
            flops: true,
            gpu_s: g,
            cpu_s: cc,
        });
    }
    // linear: grasp head first layer and decoder block
    for &(r, fin, fout, tag) in &[(2048usize, 240usize, 128usize, "grasp head L0"), (96 * 120, 32, 32, "decoder block")] {
        let (x, w, b) = (rv(&mut rng, r * fin), rv(&mut rng, fout * fin), rv(&mut rng, fout));
        let p = linear::LinearParams { rows: r as u32, fin: fin as u32, fout: fout as u32, flags: linear::RELU_OUT };
        let (gx, gw, gb, gy) = (up(&x), up(&w), up(&b), z(r * fout));
        let g = time_gpu(&ctx, reps, &|s| linear::record(s, &p, &gx, &gw, &gb, &gx, &gy).unwrap());
        let mut y = vec![0.0; r * fout];
        let c = time_cpu(3, &mut || cpu::linear::forward(&p, &x, &w, &b, None, &mut y));
        rows.push(Row {
            name: format!("linear ({tag})"),
            shape: format!("{r}×{fin}→{fout}"),
            work: p.flops(),
            flops: true,
            gpu_s: g,
            cpu_s: c,
        });
    }
    // local residual
    {
        let (crops, rl, rg, c) = (96usize, 16usize, 32usize, 24usize);
        let global = rv(&mut rng, 3 * c * rg * rg);
        let mut rec = Vec::new();
        for _ in 0..crops {
            rec.extend([1.0f32, 0., 0., 0., 1., 0., 0., 0., 1.]);
            rec.extend([rng.next_f32() - 0.5, rng.next_f32() - 0.5, rng.next_f32() - 0.5, 0.24, 0.0, 0.0, 0.0]);
        }
        let sc = [0.0f32, 0.0, 0.0, 1.6];
        let local = rv(&mut rng, crops * 3 * c * rl * rl);
        let p = local_residual::LocalResidualParams { crops: crops as u32, res_l: rl as u32, c: c as u32, res_g: rg as u32 };
        let (gr, gs, gg, gl) = (up(&rec), up(&sc), up(&global), up(&local));
        let g = time_gpu(&ctx, reps, &|s| local_residual::record(s, &p, &gr, &gs, &gg, &gl).unwrap());
        let mut y = local.clone();
        let cc = time_cpu(3, &mut || cpu::local_residual::forward(&p, &rec, &sc, &global, &mut y));
        rows.push(Row {
            name: "local_residual".into(),
            shape: format!("{crops} crops, Rl {rl}, Rg {rg}, c {c}"),
            work: (crops * 3 * rl * rl * c * 3 * 8) as f64,
            flops: true,
            gpu_s: g,
            cpu_s: cc,
        });
    }
    // whole global encoder (VN encoder + splat + U-Net), small config, one scene
    {
        let cfg = Config::small();
        let w = random_weights(&cfg, 3);
        let n = cfg.inference.n_points;
        let pts: Vec<f32> = (0..n * 3).map(|_| (rng.next_f32() - 0.5) * 0.9).collect();
        let gnet = Net::new(GpuBackend::new(&ctx), &cfg, &w).unwrap();
        let cnet = Net::new(CpuBackend, &cfg, &w).unwrap();
        let run_g = || {
            let t = gnet.global_encode(&gnet.backend.upload(&pts).unwrap(), 1, n).unwrap();
            gnet.backend.read(&t).unwrap();
        };
        run_g();
        let t = Instant::now();
        for _ in 0..5 {
            run_g();
        }
        let g = t.elapsed().as_secs_f64() / 5.0;
        let c = time_cpu(2, &mut || {
            let t = cnet.global_encode(&cnet.backend.upload(&pts).unwrap(), 1, n).unwrap();
            cnet.backend.read(&t).unwrap();
        });
        let pb = GpuBackend { ctx: ctx.clone(), stream: Stream::profiling(&ctx) };
        let pnet = Net::new(pb, &cfg, &w).unwrap();
        let t = pnet.global_encode(&pnet.backend.upload(&pts).unwrap(), 1, n).unwrap();
        pnet.backend.read(&t).unwrap();
        println!("global encoder, per shader (each dispatch submitted and waited alone):");
        for (k, c, s) in pnet.backend.stream.profile() {
            println!("  {k:>16}: {c:3} dispatches, {:8.3} ms", s * 1e3);
        }
        rows.push(Row {
            name: "global encoder end to end".into(),
            shape: format!("{n} pts, R {}", cfg.plane_res),
            work: 0.0,
            flops: true,
            gpu_s: g,
            cpu_s: c,
        });
    }
    // local encoder + decoder on one chunk of 128 crops (the MPPI inner loop)
    {
        let cfg = Config::small();
        let w = random_weights(&cfg, 4);
        let (crops, nl) = (128usize, cfg.local.n_local);
        let gpts: Vec<f32> = (0..cfg.inference.n_points * 3).map(|_| (rng.next_f32() - 0.5) * 0.9).collect();
        let lpts: Vec<f32> = (0..crops * nl * 3).map(|_| rng.next_f32() - 0.5).collect();
        let mut rec = Vec::new();
        for _ in 0..crops {
            rec.extend([1.0f32, 0., 0., 0., 1., 0., 0., 0., 1., 0.0, 0.0, 0.0, cfg.local.crop_size, 0.0, 0.0, 0.0]);
        }
        let nq = 105usize;
        let q: Vec<f32> = (0..crops * nq * 3).map(|_| rng.next_f32() - 0.5).collect();
        let sc = [0.0f32, 0.0, 0.0, cfg.scene_size];
        let pb = GpuBackend { ctx: ctx.clone(), stream: Stream::profiling(&ctx) };
        let pnet = Net::new(pb, &cfg, &w).unwrap();
        let b = &pnet.backend;
        let tg = pnet.global_encode(&b.upload(&gpts).unwrap(), 1, cfg.inference.n_points).unwrap();
        b.read(&tg).unwrap();
        let pnet2 = Net::new(GpuBackend { ctx: ctx.clone(), stream: Stream::profiling(&ctx) }, &cfg, &w).unwrap();
        let b2 = &pnet2.backend;
        let tg2 = pnet2.global_encode(&b2.upload(&gpts).unwrap(), 1, cfg.inference.n_points).unwrap();
        b2.read(&tg2).unwrap();
        let before: std::collections::BTreeMap<_, _> = b2.stream.profile().into_iter().map(|(k, c, s)| (k, (c, s))).collect();
        let t = Instant::now();
        let post =
            pnet2.local_encode(&b2.upload(&lpts).unwrap(), crops, &b2.upload(&rec).unwrap(), &b2.upload(&sc).unwrap(), &tg2, None).unwrap();
        let logits = pnet2.decode(partialbigrasp::model::Family::Local, &post, &b2.upload(&q).unwrap(), crops, nq).unwrap();
        b2.read(&logits).unwrap();
        let total = t.elapsed().as_secs_f64();
        println!("local encoder + decoder, {crops} crops × {nl} points, per shader (each dispatch alone), total {:.1} ms:", total * 1e3);
        for (k, c, s) in b2.stream.profile() {
            let (c0, s0) = before.get(k).copied().unwrap_or((0, 0.0));
            if c > c0 {
                println!("  {k:>16}: {:3} dispatches, {:8.3} ms", c - c0, (s - s0) * 1e3);
            }
        }
    }
    let _: Option<GpuTensor> = None;

    println!();
    println!("| kernel | shape | work / call | GPU ms | GPU rate | CPU ref ms | CPU rate | GPU / CPU |");
    println!("|---|---|---|---|---|---|---|---|");
    for r in &rows {
        let (unit, scale) = if r.flops { ("GFLOP/s", 1e9) } else { ("GB/s", 1e9) };
        let work = if r.work == 0.0 {
            "—".to_string()
        } else if r.flops {
            format!("{:.1} MFLOP", r.work / 1e6)
        } else {
            format!("{:.1} MB", r.work / 1e6)
        };
        let rate = |s: f64| {
            if r.work == 0.0 {
                "—".to_string()
            } else {
                format!("{:.2} {unit}", r.work / s / scale)
            }
        };
        println!(
            "| {} | {} | {} | {:.3} | {} | {:.3} | {} | {:.2}× |",
            r.name,
            r.shape,
            work,
            r.gpu_s * 1e3,
            rate(r.gpu_s),
            r.cpu_s * 1e3,
            rate(r.cpu_s),
            r.cpu_s / r.gpu_s
        );
    }
}
