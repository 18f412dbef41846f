//! Options shared by the subcommands, and the helpers that turn them into a model, an engine and settings.
use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use clap::{Args, ValueEnum};
use partialbigrasp::io::rgbd;
use partialbigrasp::model::config::InferenceConfig;
use partialbigrasp::{Config, DeviceChoice, Engine};

#[derive(Clone, Copy, ValueEnum)]
pub enum Dev {
    Auto,
    Gpu,
    Cpu,
}

/// Model, device and every inference setting. The setting flags are
/// shorthands for `--set KEY=VALUE` (the dotted keys of config.json's
/// `inference` block, `partialbigrasp_settings` in the docs): each goes through
/// the one override path ([`partialbigrasp::model::overrides::apply`]), so a
/// flag, a `--set` and a Python keyword take the same values and give the same
/// errors. Values are JSON or a bare word; negative numbers are accepted.
#[derive(Args, Clone)]
pub struct Common {
    /// Model directory (config.json + model.safetensors).
    #[arg(long, help_heading = "Model")]
    pub weights: Option<PathBuf>,
    /// Device: a wgpu adapter if any (auto), only a GPU adapter, or the CPU reference path.
    #[arg(long, value_enum, default_value = "auto", help_heading = "Model")]
    pub device: Dev,
    /// Any inference setting by its config.json name, e.g. `--set physics.iters=32 --set refine=none`
    /// (repeatable; applied after the flags below).
    #[arg(long = "set", value_name = "KEY=VALUE", allow_hyphen_values = true, help_heading = "Settings")]
    pub set: Vec<String>,
    /// RNG seed (resampling, crops, MPPI) [`seed`].
    #[arg(long, allow_hyphen_values = true, help_heading = "Settings")]
    pub seed: Option<String>,
    /// Pairs to return [`n_pairs_out`].
    #[arg(long, allow_hyphen_values = true, help_heading = "Settings")]
    pub n_pairs: Option<String>,
    /// Graspability threshold [`grasp_threshold`].
    #[arg(long, allow_hyphen_values = true, help_heading = "Settings")]
    pub threshold: Option<String>,
    /// How candidate pairs are ranked: critic (the paper), physics (DG16M's force test on
    /// predicted contacts), both (their product), learned (ranker.safetensors) [`pairing`].
    #[arg(long, allow_hyphen_values = true, help_heading = "Pairing")]
    pub pairing: Option<String>,
    /// Object mass (kg) the physics pair score assumes [`physics.mass`].
    #[arg(long, allow_hyphen_values = true, help_heading = "Pairing")]
    pub mass: Option<String>,
    /// Centre-of-mass estimate: box (the observed cloud's bounding-box centre) or occupancy
    /// (the mean of the decoded occupancy) [`physics.com_estimate`].
    #[arg(long, allow_hyphen_values = true, help_heading = "Pairing")]
    pub com_estimate: Option<String>,
    /// Refinement: local (the method), global (the global decoder) or none [`refine`].
    #[arg(long, allow_hyphen_values = true, help_heading = "Refinement")]
    pub refine: Option<String>,
    /// Local refinement field: per-sample (every sample re-encodes its crop, the paper) or
    /// per-iteration (one crop per grasp per iteration at the current mean) [`local_field`].
    #[arg(long, allow_hyphen_values = true, help_heading = "Refinement")]
    pub local_field: Option<String>,
    /// MPPI samples per grasp per iteration [`mppi_samples`].
    #[arg(long, allow_hyphen_values = true, help_heading = "Refinement")]
    pub mppi_samples: Option<String>,
    /// MPPI iterations [`mppi_iters`].
    #[arg(long, allow_hyphen_values = true, help_heading = "Refinement")]
    pub mppi_iters: Option<String>,
    /// MPPI cost weight per observed point inside the gripper (0: the paper's cost) [`w_cloud`].
    #[arg(long, allow_hyphen_values = true, help_heading = "Refinement")]
    pub w_cloud: Option<String>,
    /// The contact term's K (0 = N_inner / 4) [`k_inner`].
    #[arg(long, allow_hyphen_values = true, help_heading = "Refinement")]
    pub k_inner: Option<String>,
    /// Final poses backed off along their approach by this much (m) [`standoff`].
    #[arg(long, allow_hyphen_values = true, help_heading = "Refinement")]
    pub standoff: Option<String>,
    /// Keep a grasp only if its max outer occupancy is below this (paper 0.2) [`max_outer_occ`].
    #[arg(long, allow_hyphen_values = true, help_heading = "Validation")]
    pub max_outer: Option<String>,
    /// Keep a grasp only if its max inner occupancy is above this (paper 0.7) [`min_inner_occ`].
    #[arg(long, allow_hyphen_values = true, help_heading = "Validation")]
    pub min_inner: Option<String>,
    /// Keep a grasp only if at most this many input points lie inside its open gripper
    /// ("off" disables the check) [`max_cloud_hits`].
    #[arg(long, allow_hyphen_values = true, help_heading = "Validation")]
    pub max_cloud_hits: Option<String>,
    /// Grow the gripper's boxes by this much per side (m) for the cloud check (negative shrinks) [`cloud_margin`].
    #[arg(long, allow_hyphen_values = true, help_heading = "Validation")]
    pub cloud_margin: Option<String>,
    /// The palm's box in the cloud cost and check reaches this far (m) in front of the palm face [`palm_margin`].
    #[arg(long, allow_hyphen_values = true, help_heading = "Validation")]
    pub palm_margin: Option<String>,
    /// When no pair passes validation after refinement: none (return nothing, the paper) or
    /// unrefined (the pairs that pass at their unrefined poses; the result says so) [`fallback`].
    #[arg(long, allow_hyphen_values = true, help_heading = "Validation")]
    pub fallback: Option<String>,
    /// After refinement, keep a pair only if it passes validation at its unrefined poses too [`validate_unrefined`].
    #[arg(long, allow_hyphen_values = true, help_heading = "Validation")]
    pub validate_unrefined: Option<String>,
    /// Keep every refined pair (no occupancy or cloud validation, SPEC §4 step 6).
    #[arg(long, conflicts_with_all = ["max_outer", "min_inner", "max_cloud_hits"], help_heading = "Validation")]
    pub no_validation: bool,
}

impl Common {
    /// The overrides this command line asks for, in the order they apply:
    /// the shorthand flags, `--no-validation`, then every `--set`.
    pub fn overrides(&self) -> anyhow::Result<Vec<(String, serde_json::Value)>> {
        use partialbigrasp::model::overrides::{no_validation, parse_assignment, parse_value};
        let flags: [(&str, &Option<String>); 20] = [
            ("seed", &self.seed),
            ("n_pairs", &self.n_pairs),
            ("threshold", &self.threshold),
            ("pairing", &self.pairing),
            ("mass", &self.mass),
            ("com_estimate", &self.com_estimate),
            ("refine", &self.refine),
            ("local_field", &self.local_field),
            ("mppi_samples", &self.mppi_samples),
            ("mppi_iters", &self.mppi_iters),
            ("w_cloud", &self.w_cloud),
            ("k_inner", &self.k_inner),
            ("standoff", &self.standoff),
            ("max_outer", &self.max_outer),
            ("min_inner", &self.min_inner),
            ("max_cloud_hits", &self.max_cloud_hits),
            ("cloud_margin", &self.cloud_margin),
            ("palm_margin", &self.palm_margin),
            ("fallback", &self.fallback),
            ("validate_unrefined", &self.validate_unrefined),
        ];
        let mut v: Vec<(String, serde_json::Value)> =
            flags.iter().filter_map(|(k, f)| f.as_ref().map(|s| (k.to_string(), parse_value(s)))).collect();
        if self.no_validation {
            v.extend(no_validation());
        }
        for s in &self.set {
            v.push(parse_assignment(s).map_err(|e| anyhow::anyhow!("--set {e}"))?);
        }
        Ok(v)
    }
}

pub fn repo_path(rel: &str) -> PathBuf {
    let p = PathBuf::from(rel);
    if p.exists() {
        return p;
    }
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

pub fn weights_dir(c: &Common) -> PathBuf {
    c.weights.clone().unwrap_or_else(|| repo_path("weights/default"))
}

/// The model's settings with this command line's overrides applied; a bad
/// name or value is an error that names it (`--n-pairs lots: …`).
pub fn options(cfg: &Config, c: &Common) -> anyhow::Result<InferenceConfig> {
    partialbigrasp::model::overrides::apply(&cfg.inference, &c.overrides()?).map_err(|e| anyhow::anyhow!("{e}"))
}

pub fn device(d: Dev) -> DeviceChoice {
    match d {
        Dev::Auto => DeviceChoice::Auto,
        Dev::Gpu => DeviceChoice::Gpu,
        Dev::Cpu => DeviceChoice::Cpu,
    }
}

/// The validated config + weights of the chosen model directory.
pub fn model(c: &Common) -> anyhow::Result<(Config, partialbigrasp::model::Weights)> {
    let dir = weights_dir(c);
    if !dir.join("model.safetensors").exists() {
        bail!(
            "no model at '{}' (model.safetensors missing): pass --weights DIR, or make random weights with `partialbigrasp random-weights --out DIR`",
            dir.display()
        );
    }
    partialbigrasp::pipeline::load_dir(&dir).with_context(|| format!("loading the model from '{}'", dir.display()))
}

/// The engine for a one-off run: it waits at the stage boundaries so that the
/// per-stage times it reports are wall times (at most 4 more host waits).
pub fn engine(c: &Common, d: DeviceChoice) -> anyhow::Result<Engine> {
    let (cfg, w) = model(c)?;
    Ok(Engine::with_stage_timing(cfg, &w, d)?)
}

pub fn demo_cloud() -> anyhow::Result<(Vec<[f32; 3]>, String)> {
    let d = repo_path("assets/demo");
    let c = rgbd::cloud_from_rgbd(&d.join("depth.png"), Some(&d.join("mask.png")), &d.join("camera.json"))?;
    Ok((c, format!("demo: {}", d.display())))
}
