//! What several subcommands share: the method and how it is scored
//! ([`MethodArgs`]), which views of a split they visit ([`Selection`]), a
//! model on a split's views ([`ModelViews`]), the engine they load and the
//! `--set` overrides.

use anyhow::{bail, Context, Result};
use clap::ValueEnum;
use partialbigrasp::model::config::InferenceConfig;
use partialbigrasp::{DeviceChoice, Engine};
use partialbigrasp_eval::data::Dataset;
use std::path::PathBuf;

#[derive(Clone, Copy, ValueEnum)]
pub enum Method {
    /// The engine with a model directory.
    Model,
    /// Antipodal sampling on the partial cloud.
    Baseline,
    /// Scorer check: the dataset's FC-positive pairs visible in the view (first 100).
    Labels,
}

#[derive(Clone, Copy, ValueEnum)]
pub enum DeviceArg {
    Auto,
    Gpu,
    Cpu,
}

/// What runs and how it is scored (shared by `run` and `meshes`).
#[derive(clap::Args)]
pub struct MethodArgs {
    #[arg(long, value_enum, default_value = "model")]
    pub method: Method,
    /// Model directory (config.json + model.safetensors), `--weights` as in `partialbigrasp grasp` (`--model` is an alias).
    #[arg(long = "weights", visible_alias = "model", default_value = "weights/default")]
    pub model: PathBuf,
    /// Refinement (local, global or none): shorthand for `--set refine=…`, the
    /// same path and values as `partialbigrasp grasp --refine` (default: local).
    #[arg(long, default_value = "local", allow_hyphen_values = true)]
    pub refine: String,
    /// Row name in the tables.
    #[arg(long)]
    pub name: String,
    /// Simulate the first N pairs of each view for GS% (0 = none).
    #[arg(long, default_value_t = 100)]
    pub gs_pairs: usize,
    #[arg(long, value_enum, default_value = "auto")]
    pub device: DeviceArg,
}

/// Which views of a split a command visits (shared by `run` and `ceiling`).
#[derive(clap::Args, Clone)]
pub struct Selection {
    /// Views per object (the first N; default all).
    #[arg(long)]
    views_per_object: Option<usize>,
    /// At most this many objects (0 = all).
    #[arg(long, default_value_t = 0)]
    limit: usize,
    /// Skip the split's first N objects (with --limit: run a slice, e.g. in parallel into separate files).
    #[arg(long, default_value_t = 0)]
    offset: usize,
    /// Only objects of these categories (comma-separated; applied before --offset and --limit).
    #[arg(long, value_delimiter = ',')]
    categories: Vec<String>,
}

impl Selection {
    /// The selected object ids of `split` and the views per object.
    pub fn apply(&self, ds: &Dataset, split: &str) -> Result<(Vec<String>, usize)> {
        let mut ids: Vec<String> = partialbigrasp_data::dataset::select_categories(&ds.manifest, ds.split(split)?, &self.categories)
            .context("--categories")?
            .into_iter()
            .map(|(_, id)| id)
            .collect();
        ids.drain(..self.offset.min(ids.len()));
        if self.limit > 0 {
            ids.truncate(self.limit);
        }
        Ok((ids, self.views_per_object.unwrap_or(ds.views_per_object()).min(ds.views_per_object())))
    }
}

/// A model on the views of a split (shared by `ceiling` and `occupancy`).
#[derive(clap::Args, Clone)]
pub struct ModelViews {
    #[arg(long, default_value = "/work/data/partialbigrasp-v1")]
    data: PathBuf,
    #[arg(long, default_value = "test")]
    split: String,
    /// Model directory; `--weights` as in `partialbigrasp grasp`.
    #[arg(long = "weights", visible_alias = "model", default_value = "weights/default")]
    model: PathBuf,
    #[arg(long, value_enum, default_value = "cpu")]
    device: DeviceArg,
    #[command(flatten)]
    sel: Selection,
}

impl ModelViews {
    /// The dataset, the selected object ids, views per object, the engine and its settings.
    pub fn open(&self, what: &str) -> Result<(Dataset, Vec<String>, usize, Engine, InferenceConfig)> {
        let ds = Dataset::open(&self.data)?;
        let (ids, nv) = self.sel.apply(&ds, &self.split)?;
        let (engine, opts) = load_engine(Method::Model, &self.model, self.device, "none")?;
        let (Some(engine), Some(o)) = (engine, opts) else { bail!("{what} needs a model") };
        Ok((ds, ids, nv, engine, o))
    }
}

pub fn load_engine(
    method: Method,
    model: &std::path::Path,
    device: DeviceArg,
    refine: &str,
) -> Result<(Option<Engine>, Option<InferenceConfig>)> {
    let engine = match method {
        Method::Model => {
            if !model.join("model.safetensors").exists() {
                bail!("{} has no model.safetensors", model.display());
            }
            let dev = match device {
                DeviceArg::Auto => DeviceChoice::Auto,
                DeviceArg::Gpu => DeviceChoice::Gpu,
                DeviceArg::Cpu => DeviceChoice::Cpu,
            };
            Some(Engine::new(model, dev).with_context(|| format!("loading {}", model.display()))?)
        }
        Method::Baseline | Method::Labels => None,
    };
    let opts = engine.as_ref().map(|e| apply_overrides(e.config().inference.clone(), &[format!("refine={refine}")])).transpose()?;
    Ok((engine, opts))
}

/// Applies `key=value` overrides through the engine's one override path
/// (`partialbigrasp::model::overrides`: the same names, values and errors as
/// the CLI's `--set` and the Python keywords).
pub fn apply_overrides(o: InferenceConfig, set: &[String]) -> Result<InferenceConfig> {
    use partialbigrasp::model::overrides::{apply, parse_assignment};
    let v = set.iter().map(|s| parse_assignment(s).map_err(|e| anyhow::anyhow!("--set {e}"))).collect::<Result<Vec<_>>>()?;
    apply(&o, &v).map_err(|e| anyhow::anyhow!("--set {e}"))
}
