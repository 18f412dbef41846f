//! `partialbigrasp bench`: the pipeline's throughput on the demo scene.
//!
//! Two engines on the same device: a timed one (it waits at every stage
//! boundary and times every compute pass with timestamp queries) gives the
//! per-stage wall and device times; an untimed one — the library's default,
//! waiting only to read back — gives the end-to-end latency and the
//! dispatches, submits and host waits per stage. The work of each stage (FLOPs,
//! bytes) is exact, from the kernel contracts; the CPU reference path runs the
//! same scenes for the ratio.
use std::time::Instant;

use clap::Args;
use partialbigrasp::backend::Work;
use partialbigrasp::gpu::Counts;
use partialbigrasp::model::config::{InferenceConfig, LocalField};
use partialbigrasp::model::Weights;
use partialbigrasp::{Config, DeviceChoice, Engine, GraspResult};
use serde_json::{json, Value};

use crate::args::{demo_cloud, device, model, options, Common};

#[derive(Args)]
pub struct BenchArgs {
    /// Scenes timed on the device (after the warm-up), on each engine.
    #[arg(long, default_value_t = 5)]
    pub scenes: usize,
    /// Warm-up scenes (pipeline compilation, first allocations).
    #[arg(long, default_value_t = 1)]
    pub warmup: usize,
    /// Scenes timed on the CPU reference path for the ratio (0 skips it), on
    /// one thread and on every core (rayon; `RAYON_NUM_THREADS` sets how many).
    #[arg(long, default_value_t = 1)]
    pub cpu_scenes: usize,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
    /// Also time the refinement with the other `local_field` setting (same
    /// scenes, timed engine) and report both side by side.
    #[arg(long)]
    pub compare_local_field: bool,
    #[command(flatten)]
    pub common: Common,
}

/// (wall seconds, result) of every scene.
type Runs = Vec<(f64, GraspResult)>;

fn pct(v: &[f64], q: f64) -> f64 {
    let mut v = v.to_vec();
    v.sort_by(f64::total_cmp);
    let i = ((v.len() as f64 - 1.0) * q).round() as usize;
    v[i.min(v.len() - 1)]
}

fn mean(v: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    s / n.max(1) as f64
}

/// `n` scenes of the demo cloud with seeds `seed0..`.
fn run(e: &Engine, pts: &[[f32; 3]], o: &InferenceConfig, n: usize, seed0: u64) -> anyhow::Result<Runs> {
    (0..n)
        .map(|i| {
            let oi = InferenceConfig { seed: seed0 + i as u64, ..o.clone() };
            let t = Instant::now();
            let r = e.grasp(pts, Some(&oi))?;
            Ok((t.elapsed().as_secs_f64(), r))
        })
        .collect()
}

/// The exact work of each stage, averaged over the scenes (the refinement's
/// depends on how many grasps each scene refined).
fn stage_work(cfg: &Config, w: &Weights, o: &InferenceConfig, runs: &Runs) -> anyhow::Result<Vec<(String, Work)>> {
    let mut work: Vec<(String, Work)> = Vec::new();
    for (_, r) in runs {
        for (i, (k, wk)) in partialbigrasp::pipeline::stage_work(cfg, w, o, r.counts.refined_grasps)?.into_iter().enumerate() {
            if work.len() <= i {
                work.push((k, Work::default()));
            }
            work[i].1.flops += wk.flops / runs.len() as f64;
            work[i].1.bytes += wk.bytes / runs.len() as f64;
        }
    }
    Ok(work)
}

/// Mean device time (timestamp queries) of stage `name`, when every run has it.
fn device_secs(runs: &Runs, name: &str) -> Option<f64> {
    let v: Option<Vec<f64>> =
        runs.iter().map(|(_, r)| r.device_times.as_ref().and_then(|d| d.iter().find(|(k, _)| k == name).map(|e| e.1))).collect();
    v.map(|v| mean(v.into_iter()))
}

/// Mean counters of stage `name` over the untimed scenes.
fn stage_counts(runs: &Runs, name: &str) -> Option<Value> {
    let per: Option<Vec<Counts>> =
        runs.iter().map(|(_, r)| r.dispatch.as_ref().and_then(|d| d.iter().find(|(k, _)| k == name).map(|e| e.1))).collect();
    let per = per?;
    let m = |f: fn(&Counts) -> usize| mean(per.iter().map(|c| f(c) as f64));
    Some(json!({"dispatches": m(|c| c.dispatches), "submits": m(|c| c.submits), "host_waits": m(|c| c.host_waits)}))
}

/// One JSON row per stage: times from the timed engine, work, counters from
/// the untimed one, the CPU path's time.
fn stage_rows(timed: &Runs, untimed: &Runs, cpu: Option<&Runs>, work: &[(String, Work)]) -> Vec<Value> {
    let names: Vec<String> = timed[0].1.timings.iter().map(|(k, _)| k.clone()).collect();
    let secs = |rs: &Runs, i: usize| mean(rs.iter().map(|(_, r)| r.timings[i].1));
    names
        .iter()
        .enumerate()
        .map(|(i, name)| {
            let t = secs(timed, i);
            let wk = work.iter().find(|(n, _)| n == name).map(|(_, w)| *w).unwrap_or_default();
            let ct = cpu.map(|c| secs(c, i));
            json!({
                "stage": name, "seconds": t, "device_seconds": device_secs(timed, name),
                "gflop": wk.flops / 1e9, "gb": wk.bytes / 1e9, "gflop_per_s": wk.flops / 1e9 / t, "gb_per_s": wk.bytes / 1e9 / t,
                "cpu_seconds": ct, "cpu_over_device": ct.map(|c| c / t), "per_scene": stage_counts(untimed, name),
            })
        })
        .collect()
}

/// Refinement wall time, device time and work for both `local_field` settings.
fn compare_local_field(
    e: &Engine,
    cfg: &Config,
    w: &Weights,
    o: &InferenceConfig,
    pts: &[[f32; 3]],
    scenes: usize,
) -> anyhow::Result<Value> {
    let mut rows = serde_json::Map::new();
    for field in [LocalField::PerSample, LocalField::PerIteration] {
        let of = InferenceConfig { local_field: field, ..o.clone() };
        let runs = run(e, pts, &of, scenes, 0)?;
        let work = stage_work(cfg, w, &of, &runs)?;
        let i = runs[0].1.timings.iter().position(|(k, _)| k == "refinement").unwrap_or(2);
        let wk = work.get(i).map(|x| x.1).unwrap_or_default();
        let name = format!("{field:?}");
        rows.insert(
            name,
            json!({
                "refinement_s": mean(runs.iter().map(|(_, r)| r.timings[i].1)), "refinement_device_s": device_secs(&runs, "refinement"),
                "refinement_gflop": wk.flops / 1e9, "scene_s": mean(runs.iter().map(|(t, _)| *t)),
                "refined_grasps": mean(runs.iter().map(|(_, r)| r.counts.refined_grasps as f64)),
                "pairs": mean(runs.iter().map(|(_, r)| r.pairs.len() as f64)),
            }),
        );
    }
    Ok(Value::Object(rows))
}

fn latency(rs: &Runs) -> Value {
    let lat: Vec<f64> = rs.iter().map(|(t, _)| *t).collect();
    json!({"p50": pct(&lat, 0.5), "p95": pct(&lat, 0.95), "mean": mean(lat.iter().copied())})
}

fn print_table(doc: &Value) {
    outln!("device: {}", doc["device"].as_str().unwrap_or("?"));
    outln!("| stage | wall s | kernel s (timestamps) | GFLOP | GB | GFLOP/s (wall) | CPU-ref s | CPU/device | dispatches | submits | host waits |");
    outln!("|---|---|---|---|---|---|---|---|---|---|---|");
    let f = |v: &Value, d: usize| v.as_f64().map_or("—".into(), |x| format!("{x:.d$}"));
    for s in doc["stages"].as_array().into_iter().flatten() {
        let c = &s["per_scene"];
        outln!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            s["stage"].as_str().unwrap_or("?"),
            f(&s["seconds"], 3),
            f(&s["device_seconds"], 3),
            f(&s["gflop"], 3),
            f(&s["gb"], 3),
            f(&s["gflop_per_s"], 2),
            f(&s["cpu_seconds"], 3),
            f(&s["cpu_over_device"], 2),
            f(&c["dispatches"], 0),
            f(&c["submits"], 0),
            f(&c["host_waits"], 0),
        );
    }
    let l = &doc["latency_s"];
    outln!(
        "end to end (untimed engine): p50 {} s, p95 {} s, {} scenes/s, {} MPPI samples/s; timed engine: mean {} s",
        f(&l["p50"], 3),
        f(&l["p95"], 3),
        f(&doc["scenes_per_s"], 3),
        f(&doc["mppi_samples_per_s"], 0),
        f(&doc["timed_latency_s"]["mean"], 3)
    );
    if let Some(m) = doc["local_field_comparison"].as_object() {
        for (k, v) in m {
            outln!(
                "local_field {k}: refinement {} s ({} s on the device), {} GFLOP, scene {} s, {} pairs",
                f(&v["refinement_s"], 3),
                f(&v["refinement_device_s"], 3),
                f(&v["refinement_gflop"], 2),
                f(&v["scene_s"], 3),
                f(&v["pairs"], 1)
            );
        }
    }
    if let Some(c) = doc["cpu_reference"]["mean_s"].as_f64() {
        let th = &doc["cpu_reference"]["threads"];
        outln!(
            "CPU reference path: {c:.3} s/scene on {} threads = {}× the device; one thread {} s ({}× slower); same pairs on both: {}",
            th["threads"],
            f(&doc["cpu_reference"]["cpu_over_device"], 2),
            f(&th["one_thread_mean_s"], 3),
            f(&th["speedup_over_one_thread"], 2),
            th["same_pairs_on_one_and_all_threads"]
        );
    }
}

pub fn bench(a: BenchArgs) -> anyhow::Result<()> {
    let (pts, _) = demo_cloud()?;
    let (cfg, w) = model(&a.common)?;
    let o = options(&cfg, &a.common)?;
    let dev = device(a.common.device);
    let timed_engine = Engine::with_device_timing(cfg.clone(), &w, dev)?;
    let engine = Engine::from_parts(cfg.clone(), &w, dev)?;
    run(&timed_engine, &pts, &o, a.warmup, 1000)?;
    run(&engine, &pts, &o, a.warmup, 1000)?;
    let timed = run(&timed_engine, &pts, &o, a.scenes.max(1), 0)?;
    let untimed = run(&engine, &pts, &o, a.scenes.max(1), 0)?;
    let cpu = if a.cpu_scenes > 0 && engine.device() != "CPU reference path" {
        let cpu_runs = || -> anyhow::Result<Runs> {
            let ce = Engine::with_stage_timing(cfg.clone(), &w, DeviceChoice::Cpu)?;
            run(&ce, &pts, &o, a.cpu_scenes, 0)
        };
        let one = rayon::ThreadPoolBuilder::new().num_threads(1).build()?.install(cpu_runs)?;
        let all = cpu_runs()?;
        Some((one, all))
    } else {
        None
    };
    let cpu_threads = cpu.as_ref().map(|(one, all)| {
        let m = |r: &Runs| mean(r.iter().map(|(t, _)| *t));
        let same = one.iter().zip(all).all(|((_, x), (_, y))| format!("{:?}", x.pairs) == format!("{:?}", y.pairs));
        json!({"threads": rayon::current_num_threads(), "mean_s": m(all), "one_thread_mean_s": m(one),
            "speedup_over_one_thread": m(one) / m(all), "same_pairs_on_one_and_all_threads": same})
    });
    let cpu = cpu.map(|(_, all)| all);
    let work = stage_work(&cfg, &w, &o, &timed)?;
    let field_cmp =
        if a.compare_local_field { Some(compare_local_field(&timed_engine, &cfg, &w, &o, &pts, a.scenes.max(1))?) } else { None };
    let total: f64 = untimed.iter().map(|(t, _)| *t).sum();
    let samples: usize = untimed.iter().map(|(_, r)| r.mppi_samples).sum();
    let cpu_mean = cpu.as_ref().map(|c| mean(c.iter().map(|(t, _)| *t)));
    let whole = |f: fn(&Counts) -> usize| {
        mean(untimed.iter().map(|(_, r)| r.dispatch.as_ref().map_or(0, |d| d.iter().map(|(_, c)| f(c)).sum::<usize>()) as f64))
    };
    let doc = json!({
        "device": engine.device(), "config": cfg.name,
        "settings": {"n_points": o.n_points, "n_candidates": o.n_candidates, "k_pairs": o.k_pairs, "mppi_samples": o.mppi_samples,
            "mppi_iters": o.mppi_iters, "refine": format!("{:?}", o.refine).to_lowercase(), "n_local": cfg.local.n_local,
            "local_plane_res": cfg.local.plane_res, "crop_chunk": engine.crop_chunk()},
        "scenes": untimed.len(), "warmup": a.warmup,
        "latency_s": latency(&untimed),
        "timed_latency_s": latency(&timed),
        "scenes_per_s": untimed.len() as f64 / total,
        "mppi_samples_per_s": samples as f64 / total,
        "per_scene": {"dispatches": whole(|c| c.dispatches), "submits": whole(|c| c.submits), "host_waits": whole(|c| c.host_waits)},
        "stages": stage_rows(&timed, &untimed, cpu.as_ref(), &work),
        "local_field": format!("{:?}", o.local_field),
        "local_field_comparison": field_cmp,
        "cpu_reference": cpu_mean.map(|c| json!({"scenes": a.cpu_scenes, "mean_s": c, "cpu_over_device": c / (total / untimed.len() as f64), "threads": cpu_threads})),
        "timing_note": "stage seconds: timed engine (submit + wait at each stage boundary, timestamps per compute pass); latency and per-scene counters: untimed engine (waits only to read back)",
    });
    if a.json {
        outln!("{}", serde_json::to_string_pretty(&doc)?);
    } else {
        print_table(&doc);
    }
    Ok(())
}
