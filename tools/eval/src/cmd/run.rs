//! `run`: a method on every view of a split, scored on the true objects,
//! appended to a JSONL (views already there are skipped).

use super::args::{apply_overrides, load_engine, Method, MethodArgs, Selection};
use super::view::{eval_view, log};
use anyhow::Result;
use partialbigrasp_eval::data::{Dataset, View};
use partialbigrasp_eval::run::{append, done_keys, sim_object};
use partialbigrasp_eval::sim::SimConfig;
use std::path::PathBuf;
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    #[arg(long, default_value = "/work/data/partialbigrasp-v1")]
    data: PathBuf,
    #[arg(long, default_value = "test")]
    split: String,
    #[command(flatten)]
    m: MethodArgs,
    #[command(flatten)]
    sel: Selection,
    /// Inference overrides, `key=value` on the model config's `inference`
    /// (e.g. `mppi_samples=6`); recorded in the row's note by whoever reports it.
    #[arg(long = "set")]
    set: Vec<String>,
    /// Diagnostic: give the physics pair score the object's true centre of
    /// mass instead of its estimate (an upper bound for the estimate, not a result).
    #[arg(long)]
    oracle_com: bool,
    /// Output JSONL.
    #[arg(long)]
    out: PathBuf,
}

pub fn run(a: Args) -> Result<()> {
    let Args { data, split, m: MethodArgs { method, model, refine, name, gs_pairs, device }, sel, set, oracle_com, out } = a;
    let ds = Dataset::open(&data)?;
    let (ids, nv) = sel.apply(&ds, &split)?;
    let (engine, opts) = load_engine(method, &model, device, &refine)?;
    let opts = opts.map(|o| apply_overrides(o, &set)).transpose()?;
    let done = done_keys(&out)?;
    let sim_cfg = SimConfig::default();
    let t_all = Instant::now();
    let total = ids.len() * nv;
    let mut k = 0;
    for id in &ids {
        let obj = ds.object(id)?;
        let sim = sim_object(&obj);
        for v in 0..nv {
            k += 1;
            if done.contains(&(id.clone(), v)) {
                continue;
            }
            let view = View::load(&ds.root.join("objects").join(id), v)?;
            let eye = view.cam_to_world.w_axis.truncate();
            let labels = match method {
                Method::Labels => Some(partialbigrasp_eval::data::label_pairs(&ds.root.join("objects").join(id), v, 100)?),
                _ => None,
            };
            let oracle = opts.as_ref().filter(|_| oracle_com).map(|o| {
                let mut o = o.clone();
                o.physics.com = Some(obj.com.to_array());
                o
            });
            let rec = eval_view(
                engine.as_ref(),
                labels.as_deref(),
                oracle.as_ref().or(opts.as_ref()),
                &obj,
                &sim,
                &ds.force,
                &view.cloud,
                eye,
                v,
                &name,
                gs_pairs,
                &sim_cfg,
            )?;
            log(k, total, &rec, t_all.elapsed().as_secs_f64());
            append(&out, &rec)?;
        }
    }
    Ok(())
}
