//! `settings`: the effective inference settings a `run` would use, as JSON,
//! after `--refine` and every `--set` (the same override path as the CLI's
//! `--set` and the Python keywords), without running anything.
use anyhow::Result;
use std::path::PathBuf;

use super::args::{apply_overrides, load_engine, DeviceArg, Method};

#[derive(clap::Args)]
pub struct Args {
    /// Model directory (config.json + model.safetensors), `--weights` as in `partialbigrasp grasp` (`--model` is an alias).
    #[arg(long = "weights", visible_alias = "model", default_value = "weights/default")]
    model: PathBuf,
    /// As `run --refine`.
    #[arg(long, default_value = "local", allow_hyphen_values = true)]
    refine: String,
    /// `key=value`, as `run --set`.
    #[arg(long = "set", allow_hyphen_values = true)]
    set: Vec<String>,
}

pub fn run(a: Args) -> Result<()> {
    let (_, opts) = load_engine(Method::Model, &a.model, DeviceArg::Cpu, &a.refine)?;
    let o = apply_overrides(opts.ok_or_else(|| anyhow::anyhow!("{}: no settings", a.model.display()))?, &a.set)?;
    println!("{}", serde_json::to_string_pretty(&o)?);
    Ok(())
}
