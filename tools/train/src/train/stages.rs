//! The loop over the stages ([`run`], [`run_with_hook`]): each stage's log,
//! progress, optimizer steps, periodic checkpoints and plot, resumable at
//! any step; and the training throughput of a stage ([`throughput`]).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use anyhow::{Context, Result};
use burn::optim::AdamConfig;
use burn::tensor::Device;
use indicatif::{ProgressBar, ProgressStyle};
use partialbigrasp::model::config::Config;

use super::batch::Frozen;
use super::checkpoint::{stage_optimizer, write_ckpt, Interrupted, State};
use super::config::TrainConfig;
use super::shards::step_grads;
use crate::data::Dataset;
use crate::model::Model;
use crate::weights_io::Canon;

/// Training throughput of `stage`: `steps` optimiser steps (forward,
/// backward, Adam) from `model`, timed after one warm-up step. Returns
/// (views per second, seconds to build the frozen planes / cache).
#[allow(clippy::too_many_arguments)]
pub fn throughput(
    stage: usize,
    steps: usize,
    model: &Model,
    cfg: &Config,
    tc: &TrainConfig,
    canon: &Canon,
    ds: &Dataset,
    dev: &Device,
) -> (f64, f64) {
    let t = Instant::now();
    let frozen = Frozen::new(model, cfg, tc, stage, ds, dev);
    let setup = t.elapsed().as_secs_f64();
    let mut m = model.clone();
    let mut optim = AdamConfig::new().init();
    let mut views = 0usize;
    let mut t0 = Instant::now();
    for step in 0..=steps {
        if step == 1 {
            t0 = Instant::now();
            views = 0;
        }
        if let (Some(grads), _) = step_grads(stage, step, &m, &frozen, cfg, tc, canon, ds, dev) {
            m = crate::profile::phase("Adam step", || optim.step(tc.lr_at(stage, step), m, grads));
        }
        views += tc.batch;
    }
    (views as f64 / t0.elapsed().as_secs_f64(), setup)
}

/// CPU seconds (user + system, all threads) this process has used, from
/// `/proc/self/stat`; 0 where there is no procfs (the curve then shows 0).
pub fn process_cpu_seconds() -> f64 {
    let Ok(s) = std::fs::read_to_string("/proc/self/stat") else { return 0.0 };
    // fields after the parenthesised command name: state is field 3, utime 14, stime 15
    let Some(rest) = s.rfind(')').map(|i| &s[i + 2..]) else { return 0.0 };
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = |i: usize| f.get(i - 3).and_then(|x| x.parse::<f64>().ok()).unwrap_or(0.0);
    // USER_HZ is 100 on every Linux ABI Rust targets
    (ticks(14) + ticks(15)) / 100.0
}

/// Called after every periodic checkpoint with the model and the state
/// written (the campaign's val curve, `curve::append`).
pub type CheckpointHook<'a> = &'a mut dyn FnMut(&Model, &State) -> Result<()>;

/// Runs the stages from `state` on: trains `model` in place, logs, checkpoints
/// (model, optimizer state, step: a resumed run computes what an uninterrupted
/// one would). When `stop` becomes true, the step in progress finishes, the
/// checkpoint is written and the run returns [`Interrupted`].
#[allow(clippy::too_many_arguments)]
pub fn run(
    out: &Path,
    cfg: &Config,
    tc: &TrainConfig,
    canon: &Canon,
    ds: &Dataset,
    model: Model,
    st: State,
    only: Option<usize>,
    dev: &Device,
    stop: &AtomicBool,
) -> Result<(Model, State)> {
    run_with_hook(out, cfg, tc, canon, ds, model, st, only, dev, stop, &mut |_, _| Ok(()))
}

/// [`run`] with a hook called after each periodic checkpoint.
#[allow(clippy::too_many_arguments)]
pub fn run_with_hook(
    out: &Path,
    cfg: &Config,
    tc: &TrainConfig,
    canon: &Canon,
    ds: &Dataset,
    mut model: Model,
    mut st: State,
    only: Option<usize>,
    dev: &Device,
    stop: &AtomicBool,
    hook: CheckpointHook<'_>,
) -> Result<(Model, State)> {
    let logs = out.join("logs");
    std::fs::create_dir_all(&logs)?;
    for stage in st.stage..=3 {
        if only.is_some_and(|o| o != stage) {
            continue;
        }
        let steps = tc.steps[stage - 1];
        let start = if stage == st.stage { st.step } else { 0 };
        st.stage = stage;
        let csv_path: PathBuf = logs.join(format!("stage{stage}.csv"));
        let mut csv = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&csv_path)
            .with_context(|| format!("opening {}", csv_path.display()))?;
        if start == 0 {
            csv.set_len(0)?;
            let head = match stage {
                1 => "step,loss,occ,gsp,cp,off,seconds",
                2 => "step,loss,acc,seconds",
                _ => "step,loss,seconds",
            };
            writeln!(csv, "{head}")?;
        }
        let (m, mut optim) = stage_optimizer(out, stage, &st, model)?;
        model = m;
        let frozen = Frozen::new(&model, cfg, tc, stage, ds, dev);
        let pb = ProgressBar::new(steps as u64);
        pb.set_style(
            ProgressStyle::with_template(&format!("stage {stage} {{elapsed_precise}} [{{bar:30}}] {{pos}}/{{len}} eta {{eta}} {{msg}}"))?
                .progress_chars("=> "),
        );
        pb.set_position(start as u64);
        let t0 = Instant::now();
        let base = st.seconds[stage - 1];
        let (cpu0, cpu_base) = (process_cpu_seconds(), st.cpu_seconds[stage - 1]);
        // the running loss goes on from the checkpoint's (a resume logs what the uninterrupted run would)
        let mut run_loss: Option<f32> = (start > 0 && st.final_loss[stage - 1] != 0.0).then_some(st.final_loss[stage - 1]);
        for step in start..steps {
            let (grads, cols) = step_grads(stage, step, &model, &frozen, cfg, tc, canon, ds, dev);
            if let Some(grads) = grads {
                let v = cols[0];
                run_loss = Some(match run_loss {
                    None => v,
                    Some(r) => 0.98 * r + 0.02 * v,
                });
                let line = cols.iter().map(|c| c.to_string()).collect::<Vec<_>>().join(",");
                model = optim.step(tc.lr_at(stage, step), model, grads);
                let secs = base + t0.elapsed().as_secs_f64();
                writeln!(csv, "{step},{line},{secs:.2}")?;
            }
            pb.set_message(format!("loss {:.4}", run_loss.unwrap_or(f32::NAN)));
            pb.inc(1);
            if pb.is_hidden() && (step + 1) % 250 == 0 {
                // no terminal (a log file): a plain progress line instead of the bar
                eprintln!(
                    "stage {stage} step {}/{steps} running loss {:.4} ({:.0} s)",
                    step + 1,
                    run_loss.unwrap_or(f32::NAN),
                    base + t0.elapsed().as_secs_f64()
                );
            }
            st.step = step + 1;
            st.seconds[stage - 1] = base + t0.elapsed().as_secs_f64();
            st.cpu_seconds[stage - 1] = cpu_base + (process_cpu_seconds() - cpu0);
            st.final_loss[stage - 1] = run_loss.unwrap_or(0.0); // JSON has no NaN: resume must read it back
            if stop.load(Ordering::SeqCst) {
                drop(csv);
                write_ckpt(out, cfg, &model, &st, Some(&optim))?;
                return Err(Interrupted { stage, step: st.step }.into());
            }
            if (step + 1) % tc.ckpt_every == 0 && step + 1 < steps {
                csv.flush()?;
                write_ckpt(out, cfg, &model, &st, Some(&optim))?;
                hook(&model, &st)?;
            }
        }
        pb.finish();
        drop(csv);
        crate::plot::plot_csv(&csv_path, &logs.join(format!("stage{stage}.png")))?;
        hook(&model, &st)?;
        if stage < 3 {
            st.stage = stage + 1;
            st.step = 0;
        }
        write_ckpt(out, cfg, &model, &st, None)?;
    }
    Ok((model, st))
}
