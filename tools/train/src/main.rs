//! `partialbigrasp-train`: train PartialBiGrasp's three stages, evaluate, and
//! write the parity fixture. Thin CLI over the library.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use anyhow::{Context, Result};
use burn::tensor::Device;
use clap::{Parser, Subcommand};
use partialbigrasp::model::config::Config;
use partialbigrasp_train::data::{Dataset, LoadParams};
use partialbigrasp_train::metrics::evaluate;
use partialbigrasp_train::ranker;
use partialbigrasp_train::train::checkpoint::{write_ckpt, Interrupted, State};
use partialbigrasp_train::train::config::TrainConfig;
use partialbigrasp_train::train::epochs::train_critic_epochs;
use partialbigrasp_train::train::stages::run_with_hook;
use partialbigrasp_train::weights_io::{init_model, load_dir, save_dir};
use serde_json::json;

#[derive(Parser)]
#[command(name = "partialbigrasp-train", about = "Trainer of PartialBiGrasp (burn flex CPU backend)")]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Train the three stages (SPEC §8) and write config.json + model.safetensors + metrics.json.
    Train {
        /// Dataset root (with dataset.json), from `partialbigrasp-data generate`.
        #[arg(long)]
        data: PathBuf,
        /// Output model directory.
        #[arg(long)]
        out: PathBuf,
        /// Network config: `small`, `sharp`, `paper` or a config.json path.
        #[arg(long, default_value = "small")]
        config: String,
        /// Trainer config: `small`, `sharp`, `paper` or a JSON path.
        #[arg(long, default_value = "small")]
        train_config: String,
        /// Override the steps of the three stages, e.g. `1500,600,800`.
        #[arg(long)]
        steps: Option<String>,
        /// Train without the local residual (the paper's "No Residual" ablation).
        #[arg(long)]
        no_residual: bool,
        /// Resume from `out/checkpoint` when it exists.
        #[arg(long)]
        resume: bool,
        /// Start from this model dir (e.g. to retrain only stage 3 on trained global weights).
        #[arg(long)]
        init: Option<PathBuf>,
        /// First stage to run (with --init), 1..=3.
        #[arg(long, default_value_t = 1)]
        from_stage: usize,
        /// Seed (weights, batches).
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Use at most this many objects per split (0 = all).
        #[arg(long, default_value_t = 0)]
        max_objects: usize,
        /// Val views evaluated after each stage (0 = all).
        #[arg(long, default_value_t = 0)]
        eval_views: usize,
        /// Last stage to run (e.g. `--init M --from-stage 2 --to-stage 2` retrains only the critic).
        #[arg(long, default_value_t = 3)]
        to_stage: usize,
        /// burn backend: `flex` (CPU) or `wgpu` (any wgpu adapter; needs `--features wgpu`).
        #[arg(long, default_value = "flex")]
        backend: String,
        /// Evaluate every this many steps (at a checkpoint, so a multiple of
        /// the recipe's `ckpt_every`) and append a row to `OUT/logs/curve.csv`; 0 = only after each stage.
        #[arg(long, default_value_t = 0)]
        eval_every: usize,
        /// Keep only the first N training views (0 = all): the overfit check.
        #[arg(long, default_value_t = 0)]
        max_views: usize,
        /// Evaluate on the training views instead of val (the overfit check).
        #[arg(long)]
        eval_on_train: bool,
    },
    /// Training throughput per stage (views/s, optimiser steps included) of
    /// network × recipe rows, in one process; the first row is the baseline.
    Bench {
        /// Dataset root.
        #[arg(long)]
        data: PathBuf,
        /// Rows `net:recipe[:burn-conv]` (net `small` or `sharp`, recipe `small`, `sharp` or a JSON path; `:burn-conv` runs burn's own `conv2d` instead of `fastconv`).
        #[arg(long, value_delimiter = ',', default_value = "small:small,small:sharp,sharp:sharp")]
        rows: Vec<String>,
        /// Timed steps per stage and row (after one warm-up step).
        #[arg(long, default_value_t = 20)]
        steps: usize,
        /// Use at most this many training objects (0 = all).
        #[arg(long, default_value_t = 0)]
        max_objects: usize,
        /// burn backend: `flex` (CPU) or `wgpu` (needs `--features wgpu`).
        #[arg(long, default_value = "flex")]
        backend: String,
        /// Also print the wall time per phase of the timed stage-1 steps of each row.
        #[arg(long)]
        profile: bool,
    },
    /// Evaluate a model dir (or the untrained init with --random) on a split.
    Eval {
        /// Dataset root.
        #[arg(long)]
        data: PathBuf,
        /// Model dir.
        #[arg(long)]
        model: Option<PathBuf>,
        /// Evaluate the seeded random init of the small config instead.
        #[arg(long)]
        random: bool,
        /// Split.
        #[arg(long, default_value = "val")]
        split: String,
        /// Views (0 = all).
        #[arg(long, default_value_t = 0)]
        views: usize,
        /// burn backend: `flex` (CPU) or `wgpu` (needs `--features wgpu`).
        #[arg(long, default_value = "flex")]
        backend: String,
        /// Print the breakdown of the control-point error instead
        /// (`pose_breakdown`: per head, the floor of the pose parametrisation, oracle heads).
        #[arg(long)]
        pose_breakdown: bool,
        /// Only the split's objects of these categories (comma-separated).
        #[arg(long, value_delimiter = ',')]
        categories: Vec<String>,
    },
    /// Print the metrics.json of model dirs as a markdown table (untrained vs after each stage).
    Report {
        /// Model dirs with a metrics.json.
        #[arg(num_args = 1..)]
        dirs: Vec<PathBuf>,
    },
    /// Train the learned pair ranker (`pairing = learned`) on pair dumps of a
    /// trained model's own candidates (`partialbigrasp-eval ceiling --dump`):
    /// writes `ranker.safetensors` and `ranker.json` (tools/train/README.md).
    Ranker {
        /// Training dumps, comma-separated.
        #[arg(long, value_delimiter = ',', required = true)]
        train: Vec<PathBuf>,
        /// Val dumps, comma-separated: they keep the epoch and stop training.
        #[arg(long, value_delimiter = ',', required = true)]
        val: Vec<PathBuf>,
        /// The model directory whose candidates the dumps hold (its gripper depth).
        #[arg(long)]
        weights: PathBuf,
        /// Where to write the ranker (default: --weights).
        #[arg(long)]
        out: Option<PathBuf>,
        /// A model directory whose ranker is scored on the same val pairs, for the report.
        #[arg(long)]
        baseline: Option<PathBuf>,
        /// The recipe.
        #[command(flatten)]
        cfg: ranker::RankerConfig,
    },
    /// The heads-only probe: train the grasp heads alone on a model's frozen
    /// global planes, at its widths or wider, and print the val breakdown of
    /// the control-point error (`heads_probe`, tools/train/README.md).
    HeadsProbe {
        /// Dataset root.
        #[arg(long)]
        data: PathBuf,
        /// Model dir whose planes (and, for arms without `fresh:`, heads) are used.
        #[arg(long)]
        model: PathBuf,
        /// Trainer config (`small`, `sharp`, `paper` or a JSON path): batch, n_gsp, n_pose, λ, lr[0] and its schedule.
        #[arg(long, default_value = "small")]
        train_config: String,
        /// Steps.
        #[arg(long, default_value_t = 3000)]
        steps: usize,
        /// Arms, comma-separated, each `[fresh:]G_LATxHIDDEN`: the heads' widths
        /// (≥ the model's; its heads widened, or the seeded init with `fresh:`), on one cache of planes.
        #[arg(long, value_delimiter = ',', required = true)]
        arms: Vec<String>,
        /// Val breakdown every N steps.
        #[arg(long, default_value_t = 1000)]
        eval_every: usize,
        /// Val views.
        #[arg(long, default_value_t = 96)]
        eval_views: usize,
        /// Training objects (0 = all).
        #[arg(long, default_value_t = 0)]
        max_objects: usize,
        /// Seed.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Write each arm's model dir and `probe.json` (every arm's rows) here.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Write the parity fixture (tiny config, trainer-initialised weights, burn forward outputs).
    Fixture {
        /// Output directory.
        #[arg(long, default_value = "tests/fixtures/parity")]
        out: PathBuf,
        /// Seed of the weights and the synthetic cloud.
        #[arg(long, default_value_t = 7)]
        seed: u64,
    },
}

fn read_json<T: serde::de::DeserializeOwned>(p: &str) -> Result<T> {
    serde_json::from_str(&std::fs::read_to_string(p).with_context(|| format!("reading {p}"))?).with_context(|| format!("parsing {p}"))
}

/// The burn device of `--backend` (without autodiff).
fn base_device(backend: &str) -> Result<Device> {
    match backend {
        "flex" => Ok(Device::flex()),
        #[cfg(feature = "wgpu")]
        "wgpu" => {
            let d = Device::wgpu(burn::tensor::DeviceKind::DefaultDevice);
            eprintln!("burn backend: wgpu ({:?})", d.identity());
            Ok(d)
        }
        #[cfg(not(feature = "wgpu"))]
        "wgpu" => anyhow::bail!(
            "--backend wgpu: this binary was built without it; build with `cargo build --release -p partialbigrasp-train --features wgpu`"
        ),
        other => anyhow::bail!("--backend {other:?}: flex or wgpu"),
    }
}

fn net_config(name: &str) -> Result<Config> {
    match Config::named(name) {
        Some(c) => Ok(c),
        None => read_json(name),
    }
}

fn recipe(name: &str) -> Result<TrainConfig> {
    let tc = match name {
        "small" => TrainConfig::small(),
        "sharp" => TrainConfig::sharp(),
        "paper" => TrainConfig::paper(),
        p => read_json(p)?,
    };
    tc.validate()?;
    Ok(tc)
}

fn bench(data: &Path, rows: &[String], steps: usize, max_objects: usize, backend: &str, profile: bool) -> Result<()> {
    let mut table = Vec::new();
    for row in rows {
        let (row_main, burn_conv) = match row.rsplit_once(':') {
            Some((head, "burn-conv")) => (head, true),
            _ => (row.as_str(), false),
        };
        let (net, recipe_name) =
            row_main.split_once(':').with_context(|| format!("--rows {row:?}: net:recipe[:burn-conv], e.g. small:sharp"))?;
        partialbigrasp_train::fastconv::set_burn_conv(burn_conv);
        let cfg = net_config(net)?;
        cfg.validate().map_err(anyhow::Error::msg)?;
        let tc = recipe(recipe_name)?;
        let dev = base_device(backend)?.autodiff();
        let ds = Dataset::load(data, "train", &load_params(&cfg, tc.seed, max_objects))?;
        let (model, canon) = init_model(&cfg, tc.seed, &dev);
        let mut r = vec![row.clone()];
        for stage in 1..=3 {
            partialbigrasp_train::profile::enable(profile && stage == 1);
            let (vps, setup) = partialbigrasp_train::train::stages::throughput(stage, steps, &model, &cfg, &tc, &canon, &ds, &dev);
            let phases = partialbigrasp_train::profile::take();
            partialbigrasp_train::profile::enable(false);
            if !phases.is_empty() {
                // the warm-up step is in the sums too: per step = sum / (steps + 1)
                let per = |s: f64| 1000.0 * s / (steps + 1) as f64;
                let all: f64 =
                    phases.iter().filter(|p| matches!(p.0, "forward + loss (all)" | "backward" | "Adam step")).map(|p| p.1).sum();
                println!("\n{row}, stage 1, ms per step of {} views ({} steps + 1 warm-up):\n", tc.batch, steps);
                println!("| phase | ms / step | share of the step |\n| --- | ---: | ---: |");
                for (n, s) in &phases {
                    println!("| {n} | {:.1} | {:.1} % |", per(*s), 100.0 * s / all);
                }
            }
            eprintln!("{row} stage {stage}: {vps:.2} views/s (setup {setup:.1} s)");
            r.push(format!("{vps:.2}"));
            r.push(format!("{setup:.1}"));
        }
        table.push(r);
    }
    println!("| net:recipe | stage 1 views/s | setup s | stage 2 views/s | setup s | stage 3 views/s | setup s |");
    println!("| --- | --- | --- | --- | --- | --- | --- |");
    let base: Vec<f64> = table[0].iter().skip(1).step_by(2).map(|x| x.parse().unwrap_or(f64::NAN)).collect();
    for r in &table {
        let cells: Vec<String> = (0..3)
            .flat_map(|k| {
                let v: f64 = r[1 + 2 * k].parse().unwrap_or(f64::NAN);
                [format!("{v:.2} (×{:.2})", v / base[k]), r[2 + 2 * k].clone()]
            })
            .collect();
        println!("| {} | {} |", r[0], cells.join(" | "));
    }
    Ok(())
}

fn load_params(cfg: &Config, seed: u64, max_objects: usize) -> LoadParams {
    LoadParams {
        n_points: cfg.inference.n_points,
        crop_size: cfg.local.crop_size,
        contact_radius: 0.0075,
        max_gt: 16,
        seed,
        max_objects,
        keep_observed: false,
        categories: Vec::new(),
    }
}

fn main() -> Result<()> {
    match Cli::parse().cmd {
        Cmd::Fixture { out, seed } => partialbigrasp_train::fixture::write_fixture(&out, seed),
        Cmd::Ranker { train, val, weights, out, baseline, cfg } => {
            let out = out.unwrap_or_else(|| weights.clone());
            let r = ranker::run(&ranker::RankerRun { train, val, weights, out: out.clone(), baseline }, &cfg)?;
            let kept = &r.epochs[r.kept_epoch - 1];
            println!(
                "kept epoch {} by {:?}: val p@100 FC {:.4}, FC∧free {:.4}, AP {:.4} (physics {:.4} / {:.4}); wrote {}/ranker.safetensors",
                r.kept_epoch,
                cfg.select,
                kept.val.p100_fc,
                kept.val.p100_fc_free,
                kept.val.ap_fc,
                r.val_physics.p100_fc,
                r.val_physics.ap_fc,
                out.display()
            );
            Ok(())
        }
        Cmd::Report { dirs } => report(&dirs),
        Cmd::HeadsProbe { data, model, train_config, steps, arms, eval_every, eval_views, max_objects, seed, out } => {
            use partialbigrasp_train::heads_probe::{cache_planes, probe_init, run, ProbeConfig};
            let dev = Device::flex();
            let (base, named) = partialbigrasp_train::weights_io::load_named(&model)?;
            let tc = recipe(&train_config)?;
            anyhow::ensure!(steps > 0 && eval_every > 0, "--steps and --eval-every must be ≥ 1");
            // every arm checked before the data is loaded
            let mut probes = Vec::new();
            for a in &arms {
                let (fresh, dims) = match a.strip_prefix("fresh:") {
                    Some(d) => (true, d),
                    None => (false, a.as_str()),
                };
                let (g, h) = dims
                    .split_once('x')
                    .and_then(|(g, h)| Some((g.parse::<usize>().ok()?, h.parse::<usize>().ok()?)))
                    .with_context(|| format!("--arms {a:?}: [fresh:]G_LATxHIDDEN, e.g. 8x128 or fresh:16x256"))?;
                let p = ProbeConfig { steps, g_lat: g, head_hidden: h, fresh, eval_every, eval_views, seed };
                probe_init(&named, &base, &p).with_context(|| format!("--arms {a:?}"))?;
                probes.push((a.clone(), p));
            }
            let lp = load_params(&base, seed, max_objects);
            let train_ds = Dataset::load(&data, "train", &lp)?;
            let val_ds = Dataset::load(&data, "val", &LoadParams { seed: 1, keep_observed: true, ..lp.clone() })?;
            let cache = cache_planes(&named, &base, &train_ds, &dev);
            let mut all = Vec::new();
            for (name, p) in &probes {
                let (rows, m, cfg) = run(&named, &base, p, &tc, &train_ds, &cache, &val_ds, &dev, |r| {
                    println!(
                        "{name} step {}: train gsp {:.4} cp {:.4} off {:.4} | val cp {:.2} / {:.2} mm, baseline {:.1} deg, offset {:.2} mm, approach {:.1} deg ({:.0} s)",
                        r.step,
                        r.train[0],
                        r.train[1],
                        r.train[2],
                        r.val.cp_mm_mean,
                        r.val.cp_mm_median,
                        r.val.baseline_deg_median,
                        r.val.offset_mm_median,
                        r.val.approach_deg_median,
                        r.seconds
                    )
                })?;
                if let Some(o) = &out {
                    save_dir(&o.join(name.replace(':', "_")), &cfg, &m)?;
                }
                all.push(json!({ "arm": name, "probe": p, "rows": rows }));
            }
            if let Some(o) = &out {
                std::fs::create_dir_all(o)?;
                std::fs::write(
                    o.join("probe.json"),
                    serde_json::to_string_pretty(&json!({ "model": model, "train_config": train_config, "arms": all }))?,
                )?;
                println!("wrote {}", o.display());
            }
            Ok(())
        }
        Cmd::Bench { data, rows, steps, max_objects, backend, profile } => bench(&data, &rows, steps, max_objects, &backend, profile),
        Cmd::Eval { data, model, random, split, views, backend, pose_breakdown, categories } => {
            let dev = base_device(&backend)?;
            let (cfg, m, canon) = match (model, random) {
                (Some(dir), false) => load_dir(&dir, &dev)?,
                _ => {
                    let cfg = Config::small();
                    let (m, c) = init_model(&cfg, 0, &dev);
                    (cfg, m, c)
                }
            };
            let ds = Dataset::load(&data, &split, &LoadParams { keep_observed: true, categories, ..load_params(&cfg, 1, 0) })?;
            if pose_breakdown {
                let b = partialbigrasp_train::pose_breakdown::pose_breakdown(&m, &cfg, &canon, &ds, views, &dev);
                println!("{}", serde_json::to_string_pretty(&b)?);
                return Ok(());
            }
            let met = evaluate(&m, &cfg, &canon, &ds, views, &dev);
            println!("{}", serde_json::to_string_pretty(&met)?);
            Ok(())
        }
        Cmd::Train {
            data,
            out,
            config,
            train_config,
            steps,
            no_residual,
            resume,
            init,
            from_stage,
            seed,
            max_objects,
            eval_views,
            to_stage,
            backend,
            eval_every,
            max_views,
            eval_on_train,
        } => {
            let mut cfg = net_config(&config)?;
            let mut tc = recipe(&train_config)?;
            tc.seed = seed;
            if let Some(s) = steps {
                let v: Vec<usize> = s
                    .split(',')
                    .map(|x| x.trim().parse())
                    .collect::<Result<_, _>>()
                    .context("--steps: three integers, e.g. 1500,600,800")?;
                anyhow::ensure!(v.len() == 3, "--steps: three integers, e.g. 1500,600,800");
                tc.steps = [v[0], v[1], v[2]];
            }
            if no_residual {
                cfg.local.residual = false;
                cfg.name = format!("{}-no-residual", cfg.name);
            }
            cfg.validate().map_err(anyhow::Error::msg)?;
            let dev = base_device(&backend)?;
            on_stop_signal()?;
            let opts = RunOpts { resume, from_stage, to_stage, max_objects, eval_views, eval_every, max_views, eval_on_train };
            anyhow::ensure!(
                eval_every % tc.ckpt_every == 0,
                "--eval-every {eval_every}: a multiple of the recipe's ckpt_every ({}), since evaluations run at checkpoints",
                tc.ckpt_every
            );
            match train(&data, &out, &cfg, &tc, init.as_deref(), &opts, &dev) {
                Err(e) if e.downcast_ref::<Interrupted>().is_some() => {
                    eprintln!("{e}: {}", out.display());
                    std::process::exit(130)
                }
                r => r,
            }
        }
    }
}

/// Set by SIGINT / SIGTERM: the training loops checkpoint at the end of the
/// step in progress and stop (a second signal exits at once).
static STOP: AtomicBool = AtomicBool::new(false);

fn on_stop_signal() -> Result<()> {
    ctrlc::set_handler(|| {
        if STOP.swap(true, Ordering::SeqCst) {
            eprintln!("second stop signal: exiting without a checkpoint");
            std::process::exit(130);
        }
        eprintln!("stop requested: checkpointing at the end of this step (signal again to quit at once)");
    })
    .context("installing the SIGINT / SIGTERM handler")
}

/// The run options of `train` beside the configs.
struct RunOpts {
    resume: bool,
    from_stage: usize,
    to_stage: usize,
    max_objects: usize,
    eval_views: usize,
    eval_every: usize,
    max_views: usize,
    eval_on_train: bool,
}

fn train(data: &Path, out: &Path, cfg: &Config, tc: &TrainConfig, init: Option<&Path>, o: &RunOpts, base: &Device) -> Result<()> {
    let RunOpts { resume, from_stage, to_stage, max_objects, eval_views, .. } = *o;
    let dev = base.clone().autodiff();
    let t0 = Instant::now();
    let lp = load_params(cfg, tc.seed, max_objects);
    let mut train_ds = Dataset::load(data, "train", &LoadParams { keep_observed: o.eval_on_train, ..lp.clone() })?;
    if o.max_views > 0 {
        train_ds.views.truncate(o.max_views);
    }
    let val_ds = if o.eval_on_train {
        train_ds.clone()
    } else {
        Dataset::load(data, "val", &LoadParams { seed: 1, keep_observed: true, ..lp.clone() })?
    };
    let load_s = t0.elapsed().as_secs_f64();
    eprintln!(
        "loaded {} train views ({} objects), {} val views in {load_s:.1} s",
        train_ds.views.len(),
        train_ds.objects.len(),
        val_ds.views.len()
    );
    std::fs::create_dir_all(out)?;
    std::fs::write(out.join("train_config.json"), serde_json::to_string_pretty(tc)?)?;
    let ck = out.join("checkpoint");
    let metrics_path = out.join("metrics.json");
    let mut report: serde_json::Value =
        if resume && metrics_path.exists() { read_json(&metrics_path.display().to_string())? } else { json!({}) };
    let resuming = resume && ck.join("state.json").exists();
    let (mut model, canon, mut st) = if resuming {
        let (_, m, c) = load_dir(&ck, &dev)?;
        let st: State = read_json(&ck.join("state.json").display().to_string())?;
        eprintln!("resuming stage {} at step {}", st.stage, st.step);
        (m, c, st)
    } else if let Some(dir) = init {
        let (init_cfg, init_named) = partialbigrasp_train::weights_io::load_named(dir)?;
        let named = if partialbigrasp_train::widen::heads_wider(&init_cfg, cfg) {
            // a branch with wider grasp heads: the init's heads, widened so that they compute the same
            eprintln!(
                "init {}: grasp heads widened from g_lat {} / hidden {} to {} / {}",
                dir.display(),
                init_cfg.grasp.g_lat,
                init_cfg.grasp.head_hidden,
                cfg.grasp.g_lat,
                cfg.grasp.head_hidden
            );
            partialbigrasp_train::widen::widen_grasp(&init_named, &init_cfg, cfg, tc.seed)?
        } else if partialbigrasp_train::widen::planes_wider(&init_cfg, cfg) {
            // a line with more plane channels: the init's planes, widened so that the model computes the same
            eprintln!("init {}: plane channels widened from c_vec {} to {}", dir.display(), init_cfg.net.c_vec, cfg.net.c_vec);
            partialbigrasp_train::widen::widen_planes(&init_named, &init_cfg, cfg, tc.seed)?
        } else {
            // the init's tensors must fit this run's config (the engine's check, with its message)
            let bytes = partialbigrasp::model::weights::Weights { tensors: init_named }.to_bytes();
            partialbigrasp::model::weights::Weights::from_bytes(cfg, &bytes, &dir.display().to_string())
                .map_err(|e| anyhow::anyhow!("--init {} does not fit the run's config: {e}", dir.display()))?
                .tensors
        };
        (
            partialbigrasp_train::model::Model::load(cfg, &named, &dev),
            partialbigrasp_train::weights_io::Canon::from_named(&named),
            State::at_stage(from_stage),
        )
    } else {
        let (m, c) = init_model(cfg, tc.seed, &dev);
        (m, c, State::at_stage(1))
    };
    // the seeded init's val metrics, once per run (not again on every resume)
    if report.get("untrained").is_none() && init.is_none() && !resuming {
        let (m0, c0) = init_model(cfg, tc.seed, base);
        let met = evaluate(&m0, cfg, &c0, &val_ds, eval_views, base);
        eprintln!("untrained: {}", serde_json::to_string(&met)?);
        report["untrained"] = serde_json::to_value(&met)?;
    }
    for stage in st.stage..=to_stage.min(3) {
        if stage == 2 && tc.critic_epochs > 0 {
            std::fs::create_dir_all(out.join("logs"))?;
            let (m, secs, loss) = train_critic_epochs(model, cfg, tc, &canon, &train_ds, &val_ds, &out.join("logs"), &dev, &STOP)?;
            model = m;
            st.seconds[1] = secs;
            st.final_loss[1] = loss;
            st.stage = 3;
            st.step = 0;
            write_ckpt(out, cfg, &model, &st, None)?;
        } else {
            let curve = out.join("logs").join("curve.csv");
            let mut hook = |m: &partialbigrasp_train::model::Model, s: &State| -> Result<()> {
                if o.eval_every == 0 || s.step % o.eval_every != 0 {
                    return Ok(());
                }
                let t = Instant::now();
                let met = evaluate(m, cfg, &canon, &val_ds, eval_views, base);
                partialbigrasp_train::curve::append(&curve, s, tc.batch, t.elapsed().as_secs_f64(), &met)?;
                eprintln!("eval at stage {} step {}: {}", s.stage, s.step, serde_json::to_string(&met)?);
                Ok(())
            };
            let (m, s) = run_with_hook(out, cfg, tc, &canon, &train_ds, model, st, Some(stage), &dev, &STOP, &mut hook)?;
            model = m;
            st = s;
        }
        let met = evaluate(&model, cfg, &canon, &val_ds, eval_views, base);
        eprintln!("after stage {stage}: {}", serde_json::to_string(&met)?);
        report[format!("after_stage{stage}")] = serde_json::to_value(&met)?;
        report["seconds_per_stage"] = json!(st.seconds);
        report["final_running_loss"] = json!(st.final_loss);
        std::fs::write(&metrics_path, serde_json::to_string_pretty(&report)?)?;
        save_dir(out, cfg, &model)?;
    }
    report["dataset"] = json!({"root": data.display().to_string(), "train_views": train_ds.views.len(), "train_objects": train_ds.objects.len(), "val_views": val_ds.views.len(), "val_objects": val_ds.objects.len()});
    report["steps"] = json!(tc.steps);
    report["batch"] = json!(tc.batch);
    report["residual"] = json!(cfg.local.residual);
    report["total_seconds"] = json!(t0.elapsed().as_secs_f64());
    std::fs::write(&metrics_path, serde_json::to_string_pretty(&report)?)?;
    save_dir(out, cfg, &model)?;
    eprintln!("wrote {}", out.display());
    Ok(())
}

fn report(dirs: &[PathBuf]) -> Result<()> {
    let keys = [
        ("occ_iou_global", "occupancy IoU, global"),
        ("occ_iou_local", "occupancy IoU, local"),
        ("occ_iou_global_uniform", "occupancy IoU, global, uniform queries"),
        ("occ_iou_global_surface", "occupancy IoU, global, near-surface queries"),
        ("occ_iou_local_uniform", "occupancy IoU, local, uniform queries"),
        ("occ_iou_local_surface", "occupancy IoU, local, near-surface queries"),
        ("gsp_precision", "graspability precision @ 0.8"),
        ("gsp_recall", "graspability recall @ 0.8"),
        ("gsp_positive_rate", "(positive rate of labelled points)"),
        ("gsp_ap", "graspability average precision"),
        ("gsp_ap_per_view", "graspability AP per view (mean)"),
        ("cp_error_mm_mean", "control-point error at positives, mean (mm)"),
        ("cp_error_mm_median", "control-point error at positives, median (mm)"),
        ("critic_accuracy", "critic accuracy"),
        ("critic_ap", "critic average precision"),
        ("critic_ap_per_view", "critic AP per view (mean)"),
        ("critic_positive_rate", "(FC-positive rate of visible pairs)"),
    ];
    for d in dirs {
        let j: serde_json::Value = read_json(&d.join("metrics.json").display().to_string())?;
        let cols: Vec<&str> =
            ["untrained", "after_stage1", "after_stage2", "after_stage3"].into_iter().filter(|c| j.get(*c).is_some()).collect();
        println!("### {}\n", d.display());
        println!("| metric | {} |", cols.join(" | "));
        println!("| --- |{}", " --- |".repeat(cols.len()));
        for (k, label) in keys {
            let vals: Vec<String> = cols.iter().map(|c| j[*c][k].as_f64().map(|v| format!("{v:.3}")).unwrap_or_default()).collect();
            println!("| {label} | {} |", vals.join(" | "));
        }
        println!("\nseconds per stage: {}; final running losses: {}\n", j["seconds_per_stage"], j["final_running_loss"]);
    }
    Ok(())
}
