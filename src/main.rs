//! `partialbigrasp` command line: `info`, `grasp`, `bench`, `random-weights`.
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Context};
use clap::{Args, Parser, Subcommand, ValueEnum};
use partialbigrasp::io::{cloud, output, render, rgbd};
use partialbigrasp::model::config::{InferenceConfig, Refine};
use partialbigrasp::model::weights::{random_weights, write_model_dir};
use partialbigrasp::{Config, DeviceChoice, Engine, GraspResult};

#[derive(Parser)]
#[command(name = "partialbigrasp", version, about = "Bimanual grasp pairs from one partial view (wgpu engine)")]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Adapters found, the one chosen, its backend and limits, and whether the CPU path would run.
    Info,
    /// Grasp pairs for one scene: a cloud file, an RGB-D triple, or the shipped demo.
    Grasp(GraspArgs),
    /// Throughput: per-stage time and work, latency percentiles, the CPU-path ratio.
    Bench(BenchArgs),
    /// Write a random-but-valid model directory (config.json + model.safetensors).
    RandomWeights {
        /// `small`, `paper`, or a config.json path.
        #[arg(long, default_value = "small")]
        config: String,
        /// Seed.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
    },
}

#[derive(Clone, Copy, ValueEnum)]
enum Dev {
    Auto,
    Gpu,
    Cpu,
}

#[derive(Clone, Copy, ValueEnum)]
enum RefineArg {
    Local,
    Global,
    None,
}

#[derive(Args, Clone)]
struct Common {
    /// Model directory (config.json + model.safetensors).
    #[arg(long)]
    weights: Option<PathBuf>,
    /// Device: a wgpu adapter if any (auto), only a GPU adapter, or the CPU reference path.
    #[arg(long, value_enum, default_value = "auto")]
    device: Dev,
    /// Refinement: local (the method), global decoder, or none.
    #[arg(long, value_enum)]
    refine: Option<RefineArg>,
    /// RNG seed (resampling, crops, MPPI).
    #[arg(long)]
    seed: Option<u64>,
    /// Pairs to return.
    #[arg(long)]
    n_pairs: Option<usize>,
    /// MPPI samples per grasp per iteration.
    #[arg(long)]
    mppi_samples: Option<usize>,
    /// MPPI iterations.
    #[arg(long)]
    mppi_iters: Option<usize>,
    /// Graspability threshold.
    #[arg(long)]
    threshold: Option<f32>,
    /// Validation: keep a grasp only if its max outer occupancy is below this (default: the model's
    /// config.json; the paper's is 0.2, the shipped models' 0.3, calibrated on val).
    #[arg(long)]
    max_outer: Option<f32>,
    /// Validation: keep a grasp only if its max inner occupancy is above this (default: the model's
    /// config.json; the paper's is 0.7, the shipped models' -1 = off, calibrated on val).
    #[arg(long)]
    min_inner: Option<f32>,
    /// Keep every refined pair (skip the occupancy validation of SPEC §4 step 6).
    #[arg(long, conflicts_with_all = ["max_outer", "min_inner"])]
    no_validation: bool,
}

#[derive(Args)]
struct GraspArgs {
    /// Point cloud: .ply (ascii/binary), .npy (float32/float64, N×3) or x y z text.
    #[arg(long, conflicts_with_all = ["depth", "demo"])]
    cloud: Option<PathBuf>,
    /// 16-bit depth PNG (needs --camera; --mask optional).
    #[arg(long, requires = "camera", conflicts_with = "demo")]
    depth: Option<PathBuf>,
    /// Mask PNG, non-zero = object.
    #[arg(long, requires = "depth")]
    mask: Option<PathBuf>,
    /// Camera JSON: intrinsics, depth scale, cam_to_world.
    #[arg(long, requires = "depth")]
    camera: Option<PathBuf>,
    /// Run on the shipped demo scene (weights/demo: depth + mask + camera).
    #[arg(long)]
    demo: bool,
    /// Write the grasps JSON here.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Write a picture of the cloud and the pairs here (PNG).
    #[arg(long)]
    image: Option<PathBuf>,
    /// Write the cloud + gripper boxes as PLY (MeshLab, Open3D).
    #[arg(long)]
    ply: Option<PathBuf>,
    #[command(flatten)]
    common: Common,
}

#[derive(Args)]
struct BenchArgs {
    /// Scenes timed on the device (after the warm-up).
    #[arg(long, default_value_t = 5)]
    scenes: usize,
    /// Warm-up scenes (pipeline compilation, first allocations).
    #[arg(long, default_value_t = 1)]
    warmup: usize,
    /// Scenes timed on the CPU reference path for the ratio (0 skips it).
    #[arg(long, default_value_t = 1)]
    cpu_scenes: usize,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    common: Common,
}

fn repo_path(rel: &str) -> PathBuf {
    let p = PathBuf::from(rel);
    if p.exists() {
        return p;
    }
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

fn weights_dir(c: &Common) -> PathBuf {
    c.weights.clone().unwrap_or_else(|| repo_path("weights/default"))
}

fn options(cfg: &Config, c: &Common) -> InferenceConfig {
    let mut o = cfg.inference.clone();
    if let Some(r) = c.refine {
        o.refine = match r {
            RefineArg::Local => Refine::Local,
            RefineArg::Global => Refine::Global,
            RefineArg::None => Refine::None,
        };
    }
    if let Some(s) = c.seed {
        o.seed = s;
    }
    if let Some(n) = c.n_pairs {
        o.n_pairs_out = n;
    }
    if let Some(n) = c.mppi_samples {
        o.mppi_samples = n;
    }
    if let Some(n) = c.mppi_iters {
        o.mppi_iters = n;
    }
    if let Some(t) = c.threshold {
        o.grasp_threshold = t;
    }
    if let Some(v) = c.max_outer {
        o.max_outer_occ = v;
    }
    if let Some(v) = c.min_inner {
        o.min_inner_occ = v;
    }
    if c.no_validation {
        o.max_outer_occ = f32::INFINITY;
        o.min_inner_occ = f32::NEG_INFINITY;
    }
    o
}

fn device(d: Dev) -> DeviceChoice {
    match d {
        Dev::Auto => DeviceChoice::Auto,
        Dev::Gpu => DeviceChoice::Gpu,
        Dev::Cpu => DeviceChoice::Cpu,
    }
}

/// The validated config + weights of the chosen model directory.
fn model(c: &Common) -> anyhow::Result<(Config, partialbigrasp::model::Weights)> {
    let dir = weights_dir(c);
    if !dir.join("model.safetensors").exists() {
        bail!(
            "no model at '{}' (model.safetensors missing): pass --weights DIR, or make random weights with `partialbigrasp random-weights --out DIR`",
            dir.display()
        );
    }
    partialbigrasp::pipeline::load_dir(&dir).with_context(|| format!("loading the model from '{}'", dir.display()))
}

fn engine(c: &Common, d: DeviceChoice) -> anyhow::Result<Engine> {
    let (cfg, w) = model(c)?;
    Ok(Engine::from_parts(cfg, &w, d)?)
}

fn demo_cloud() -> anyhow::Result<(Vec<[f32; 3]>, String)> {
    let d = repo_path("weights/demo");
    let c = rgbd::cloud_from_rgbd(&d.join("depth.png"), Some(&d.join("mask.png")), &d.join("camera.json"))?;
    Ok((c, format!("demo: {}", d.display())))
}

fn main() {
    let cli = Cli::parse();
    let r = match cli.cmd {
        Cmd::Info => info(),
        Cmd::Grasp(a) => grasp(a),
        Cmd::Bench(a) => bench(a),
        Cmd::RandomWeights { config, seed, out } => random(&config, seed, &out),
    };
    if let Err(e) = r {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}

fn random(config: &str, seed: u64, out: &Path) -> anyhow::Result<()> {
    let cfg = match config {
        "small" => Config::small(),
        "paper" => Config::paper(),
        p => serde_json::from_str(&std::fs::read_to_string(p).with_context(|| format!("reading {p}"))?)
            .with_context(|| format!("parsing {p}"))?,
    };
    cfg.validate().map_err(anyhow::Error::msg)?;
    write_model_dir(out, &cfg, &random_weights(&cfg, seed))?;
    println!("wrote random (untrained) weights for config '{}' to {}", cfg.name, out.display());
    Ok(())
}

fn grasp(a: GraspArgs) -> anyhow::Result<()> {
    let (pts, input) = if a.demo {
        demo_cloud()?
    } else if let Some(p) = &a.cloud {
        (cloud::read_cloud(p)?, p.display().to_string())
    } else if let Some(d) = &a.depth {
        let cam = a.camera.as_ref().expect("clap requires --camera");
        (rgbd::cloud_from_rgbd(d, a.mask.as_deref(), cam)?, d.display().to_string())
    } else {
        bail!("give an input: --cloud FILE, --depth PNG --camera JSON [--mask PNG], or --demo");
    };
    let e = engine(&a.common, device(a.common.device))?;
    let o = options(e.config(), &a.common);
    let t = Instant::now();
    let r = e.grasp(&pts, Some(&o))?;
    let dt = t.elapsed().as_secs_f64();
    println!("device: {}", r.device);
    println!(
        "input: {input} ({} points, resampled to {}); refine: {} ({} grasps × {} samples × {} iterations = {} MPPI samples)",
        pts.len(),
        o.n_points,
        r.refine,
        r.counts.refined_grasps,
        o.mppi_samples,
        o.mppi_iters,
        r.mppi_samples
    );
    println!(
        "stages: {} graspable contacts → {} candidates → {} top pairs → {} grasps refined → {} valid pairs → {} returned",
        r.counts.graspable_contacts,
        r.counts.candidates,
        r.counts.top_pairs,
        r.counts.refined_grasps,
        r.counts.valid_pairs,
        r.pairs.len()
    );
    for (k, s) in &r.timings {
        println!("  {k:<34} {:8.3} s", s);
    }
    println!("total {dt:.2} s");
    if let Some(why) = &r.reason {
        println!("note: {why}");
    }
    if let Some(p) = &a.out {
        output::write_json(p, &r, &input)?;
        println!("wrote {}", p.display());
    }
    if let Some(p) = &a.image {
        render::render_png(p, &pts, &r, &e.config().gripper, 1024, 768)?;
        println!("wrote {}", p.display());
    }
    if let Some(p) = &a.ply {
        output::write_ply(p, &pts, &r, &e.config().gripper)?;
        println!("wrote {}", p.display());
    }
    Ok(())
}

fn pct(v: &mut [f64], q: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    let i = ((v.len() as f64 - 1.0) * q).round() as usize;
    v[i.min(v.len() - 1)]
}

fn bench(a: BenchArgs) -> anyhow::Result<()> {
    let (pts, _) = demo_cloud()?;
    let (cfg, w) = model(&a.common)?;
    let e = Engine::with_device_timing(cfg.clone(), &w, device(a.common.device))?;
    let o = options(&cfg, &a.common);
    let run = |e: &Engine, n: usize, seed0: u64| -> anyhow::Result<Vec<(f64, GraspResult)>> {
        (0..n)
            .map(|i| {
                let mut oi = o.clone();
                oi.seed = seed0 + i as u64;
                let t = Instant::now();
                let r = e.grasp(&pts, Some(&oi))?;
                Ok((t.elapsed().as_secs_f64(), r))
            })
            .collect()
    };
    run(&e, a.warmup, 1000)?;
    let dev = run(&e, a.scenes.max(1), 0)?;
    let cpu = if a.cpu_scenes > 0 && e.device() != "CPU reference path" {
        let ce = Engine::from_parts(cfg.clone(), &w, DeviceChoice::Cpu)?;
        Some(run(&ce, a.cpu_scenes, 0)?)
    } else {
        None
    };
    let stage_names: Vec<String> = dev[0].1.timings.iter().map(|(k, _)| k.clone()).collect();
    // exact work of each timed scene (the refinement depends on how many grasps it refined), averaged
    let mut work: Vec<(String, partialbigrasp::model::count::Work)> = Vec::new();
    for (_, r) in &dev {
        for (i, (k, wk)) in partialbigrasp::pipeline::stage_work(&cfg, &w, &o, r.counts.refined_grasps)?.into_iter().enumerate() {
            if work.len() <= i {
                work.push((k, Default::default()));
            }
            work[i].1.flops += wk.flops / dev.len() as f64;
            work[i].1.bytes += wk.bytes / dev.len() as f64;
        }
    }
    let mean_stage = |rs: &[(f64, GraspResult)], i: usize| rs.iter().map(|(_, r)| r.timings[i].1).sum::<f64>() / rs.len() as f64;
    let mean_device = |rs: &[(f64, GraspResult)], name: &str| -> Option<f64> {
        let v: Option<Vec<f64>> =
            rs.iter().map(|(_, r)| r.device_times.as_ref().and_then(|d| d.iter().find(|(k, _)| k == name).map(|e| e.1))).collect();
        v.map(|v| v.iter().sum::<f64>() / v.len().max(1) as f64)
    };
    let mut lat: Vec<f64> = dev.iter().map(|(t, _)| *t).collect();
    let total: f64 = lat.iter().sum();
    let samples: usize = dev.iter().map(|(_, r)| r.mppi_samples).sum();
    let (p50, p95) = (pct(&mut lat, 0.5), pct(&mut lat, 0.95));
    let cpu_mean = cpu.as_ref().map(|c| c.iter().map(|(t, _)| *t).sum::<f64>() / c.len() as f64);
    let mut stages = Vec::new();
    for (i, name) in stage_names.iter().enumerate() {
        let t = mean_stage(&dev, i);
        let wk = work.iter().find(|(n, _)| n == name).map(|(_, w)| *w).unwrap_or_default();
        let ct = cpu.as_ref().map(|c| mean_stage(c, i));
        let dtime = mean_device(&dev, name);
        stages.push(serde_json::json!({
            "stage": name, "seconds": t, "device_seconds": dtime, "gflop": wk.flops / 1e9, "gb": wk.bytes / 1e9,
            "gflop_per_s": wk.flops / 1e9 / t, "gb_per_s": wk.bytes / 1e9 / t,
            "cpu_seconds": ct, "cpu_over_device": ct.map(|c| c / t),
        }));
    }
    let doc = serde_json::json!({
        "device": e.device(), "config": cfg.name,
        "settings": {"n_points": o.n_points, "n_candidates": o.n_candidates, "k_pairs": o.k_pairs, "mppi_samples": o.mppi_samples, "mppi_iters": o.mppi_iters, "refine": format!("{:?}", o.refine).to_lowercase(), "n_local": cfg.local.n_local},
        "scenes": dev.len(), "warmup": a.warmup,
        "latency_s": {"p50": p50, "p95": p95, "mean": total / dev.len() as f64},
        "scenes_per_s": dev.len() as f64 / total,
        "mppi_samples_per_s": samples as f64 / total,
        "stages": stages,
        "cpu_reference": cpu_mean.map(|c| serde_json::json!({"scenes": a.cpu_scenes, "mean_s": c, "cpu_over_device": c / (total / dev.len() as f64)})),
        "timing_note": "stages are synchronized at their boundaries (submit + wait); wall-clock per stage",
    });
    if a.json {
        println!("{}", serde_json::to_string_pretty(&doc)?);
        return Ok(());
    }
    println!("device: {}", e.device());
    println!("scene: shipped demo, {} points → {}; {} scenes after {} warm-up", pts.len(), o.n_points, dev.len(), a.warmup);
    println!("| stage | wall s | kernel s (timestamps) | GFLOP | GB | GFLOP/s (wall) | GB/s (wall) | CPU-ref s | CPU/device |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for s in doc["stages"].as_array().unwrap() {
        let c = s["cpu_seconds"].as_f64().map_or("—".into(), |v| format!("{v:.3}"));
        let r = s["cpu_over_device"].as_f64().map_or("—".into(), |v| format!("{v:.2}×"));
        let dk = s["device_seconds"].as_f64().map_or("—".into(), |v| format!("{v:.3}"));
        println!(
            "| {} | {:.3} | {dk} | {:.3} | {:.3} | {:.2} | {:.2} | {c} | {r} |",
            s["stage"].as_str().unwrap(),
            s["seconds"].as_f64().unwrap(),
            s["gflop"].as_f64().unwrap(),
            s["gb"].as_f64().unwrap(),
            s["gflop_per_s"].as_f64().unwrap(),
            s["gb_per_s"].as_f64().unwrap()
        );
    }
    println!(
        "end to end: p50 {p50:.3} s, p95 {p95:.3} s, {:.3} scenes/s, {:.0} MPPI samples/s",
        dev.len() as f64 / total,
        samples as f64 / total
    );
    if let Some(c) = cpu_mean {
        println!("CPU reference path: {c:.3} s/scene = {:.2}× the device", c / (total / dev.len() as f64));
    }
    Ok(())
}

fn info() -> anyhow::Result<()> {
    let all = partialbigrasp::gpu::list_adapters();
    println!("adapters found: {}", all.len());
    for a in &all {
        println!("  - {} [{} / {}] driver: {}", a.name, a.backend, a.device_type, a.driver);
    }
    match partialbigrasp::gpu::GpuContext::from_env() {
        Ok(ctx) => {
            let l = &ctx.limits;
            println!("chosen: {}", ctx.describe());
            println!("  max storage binding: {} MiB", l.max_storage_buffer_binding_size / (1 << 20));
            println!("  max buffer size: {} MiB", l.max_buffer_size / (1 << 20));
            println!("  max workgroups/dim: {}", l.max_compute_workgroups_per_dimension);
            println!("  max invocations/workgroup: {}", l.max_compute_invocations_per_workgroup);
            println!("  workgroup storage: {} KiB", l.max_compute_workgroup_storage_size / 1024);
            println!("  storage buffers per stage: {}", l.max_storage_buffers_per_shader_stage);
            println!("  timestamp queries: {}", if ctx.timestamps { "yes" } else { "no" });
            println!("CPU reference path: not used (a wgpu adapter is available)");
            if ctx.is_cpu_adapter() {
                println!("note: this adapter is a CPU driver; the kernels run on the CPU through it");
            }
        }
        Err(e) => {
            println!("chosen: none ({e})");
            println!("CPU reference path: WOULD BE USED (no usable wgpu adapter)");
        }
    }
    Ok(())
}
