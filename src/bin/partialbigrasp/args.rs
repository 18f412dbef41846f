//! Options shared by the subcommands, and the helpers that turn them into a model, an engine and settings.
use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use clap::{Args, ValueEnum};
use partialbigrasp::io::rgbd;
use partialbigrasp::model::config::{ComEstimateSource, Fallback, InferenceConfig, LocalField, Pairing, Refine};
use partialbigrasp::{Config, DeviceChoice, Engine};

#[derive(Clone, Copy, ValueEnum)]
pub enum Dev {
    Auto,
    Gpu,
    Cpu,
}

#[derive(Clone, Copy, ValueEnum)]
pub enum LocalFieldArg {
    PerSample,
    PerIteration,
}

#[derive(Clone, Copy, ValueEnum)]
pub enum FallbackArg {
    None,
    Unrefined,
}

#[derive(Clone, Copy, ValueEnum)]
pub enum PairingArg {
    Critic,
    Physics,
    Both,
    Learned,
}

#[derive(Clone, Copy, ValueEnum)]
pub enum ComEstimateArg {
    Box,
    Occupancy,
}

#[derive(Clone, Copy, ValueEnum)]
pub enum RefineArg {
    Local,
    Global,
    None,
}

#[derive(Args, Clone)]
pub struct Common {
    /// Model directory (config.json + model.safetensors).
    #[arg(long)]
    pub weights: Option<PathBuf>,
    /// Device: a wgpu adapter if any (auto), only a GPU adapter, or the CPU reference path.
    #[arg(long, value_enum, default_value = "auto")]
    pub device: Dev,
    /// Refinement: local (the method), global decoder, or none.
    #[arg(long, value_enum)]
    pub refine: Option<RefineArg>,
    /// Local refinement field: every sample re-encodes its crop (per-sample, the paper), or one
    /// crop per grasp per iteration at the current mean (per-iteration, ~samples× fewer encodes).
    #[arg(long, value_enum)]
    pub local_field: Option<LocalFieldArg>,
    /// When no pair passes validation after refinement: return nothing (none, the paper), or the
    /// pairs that pass it at their unrefined poses (unrefined; the result says so).
    #[arg(long, value_enum)]
    pub fallback: Option<FallbackArg>,
    /// After refinement, keep a pair only if it passes validation at its unrefined poses too
    /// (it is still returned at its refined poses; default: the model's config.json).
    #[arg(long)]
    pub validate_unrefined: Option<bool>,
    /// How candidate pairs are ranked: the critic (the paper), the physics pair
    /// score (DG16M's force test on predicted contacts), their product, or the
    /// learned pair ranker (needs ranker.safetensors in the model directory).
    #[arg(long, value_enum)]
    pub pairing: Option<PairingArg>,
    /// Object mass (kg) the physics pair score assumes (default 6, DG16M's).
    #[arg(long)]
    pub mass: Option<f32>,
    /// Centre-of-mass estimate of the physics score and the ranker: the observed
    /// cloud's bounding-box centre (box) or the mean of the decoded occupancy (occupancy).
    #[arg(long, value_enum)]
    pub com_estimate: Option<ComEstimateArg>,
    /// RNG seed (resampling, crops, MPPI).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Pairs to return.
    #[arg(long)]
    pub n_pairs: Option<usize>,
    /// MPPI samples per grasp per iteration.
    #[arg(long)]
    pub mppi_samples: Option<usize>,
    /// MPPI iterations.
    #[arg(long)]
    pub mppi_iters: Option<usize>,
    /// Graspability threshold.
    #[arg(long)]
    pub threshold: Option<f32>,
    /// Validation: keep a grasp only if its max outer occupancy is below this (default: the model's
    /// config.json; the paper's is 0.2, the shipped models' 0.2, calibrated on val).
    #[arg(long)]
    pub max_outer: Option<f32>,
    /// Validation: keep a grasp only if its max inner occupancy is above this (default: the model's
    /// config.json; the paper's is 0.7, the shipped models' 0.3, calibrated on val).
    #[arg(long)]
    pub min_inner: Option<f32>,
    /// Validation by the observed cloud: keep a grasp only if at most this many input points lie
    /// inside its open gripper (default: the model's config.json; "off" disables the check).
    #[arg(long, value_parser = parse_cloud_hits)]
    pub max_cloud_hits: Option<CloudHits>,
    /// Grow the gripper's boxes by this much per side (m) for the cloud check (negative shrinks).
    #[arg(long, allow_hyphen_values = true)]
    pub cloud_margin: Option<f32>,
    /// MPPI cost weight per observed point inside the gripper (0: the paper's cost).
    #[arg(long)]
    pub w_cloud: Option<f32>,
    /// The palm's box in the cloud cost and check reaches this far (m) in front of the palm face
    /// (default: the model's config.json, 0). 0.005 lowers collisions and FC together
    /// (docs/eval/refine_depth_val_v2).
    #[arg(long)]
    pub palm_margin: Option<f32>,
    /// Keep every refined pair (skip the occupancy and cloud validation of SPEC §4 step 6).
    #[arg(long, conflicts_with_all = ["max_outer", "min_inner", "max_cloud_hits"])]
    pub no_validation: bool,
}

/// `--max-cloud-hits`: a count of points, or `off`.
#[derive(Clone, Copy, Debug)]
pub struct CloudHits(Option<u32>);

fn parse_cloud_hits(s: &str) -> Result<CloudHits, String> {
    match s {
        "off" | "none" => Ok(CloudHits(None)),
        _ => s.parse().map(|v| CloudHits(Some(v))).map_err(|_| format!("expected a count of points or \"off\", got {s:?}")),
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

pub fn options(cfg: &Config, c: &Common) -> InferenceConfig {
    let mut o = cfg.inference.clone();
    if let Some(r) = c.refine {
        o.refine = match r {
            RefineArg::Local => Refine::Local,
            RefineArg::Global => Refine::Global,
            RefineArg::None => Refine::None,
        };
    }
    if let Some(f) = c.local_field {
        o.local_field = match f {
            LocalFieldArg::PerSample => LocalField::PerSample,
            LocalFieldArg::PerIteration => LocalField::PerIteration,
        };
    }
    if let Some(v) = c.validate_unrefined {
        o.validate_unrefined = v;
    }
    if let Some(f) = c.fallback {
        o.fallback = match f {
            FallbackArg::None => Fallback::None,
            FallbackArg::Unrefined => Fallback::Unrefined,
        };
    }
    if let Some(p) = c.pairing {
        o.pairing = match p {
            PairingArg::Critic => Pairing::Critic,
            PairingArg::Physics => Pairing::Physics,
            PairingArg::Both => Pairing::Both,
            PairingArg::Learned => Pairing::Learned,
        };
    }
    if let Some(m) = c.mass {
        o.physics.mass = m;
    }
    if let Some(e) = c.com_estimate {
        o.physics.com_estimate = match e {
            ComEstimateArg::Box => ComEstimateSource::Box,
            ComEstimateArg::Occupancy => ComEstimateSource::Occupancy,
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
    if let Some(CloudHits(v)) = c.max_cloud_hits {
        o.max_cloud_hits = v;
    }
    if let Some(v) = c.cloud_margin {
        o.cloud_margin = v;
    }
    if let Some(v) = c.w_cloud {
        o.w_cloud = v;
    }
    if let Some(v) = c.palm_margin {
        o.palm_margin = v;
    }
    if c.no_validation {
        // thresholds outside [0, 1] that every occupancy passes; finite, so that the
        // settings block of the JSON states them (an infinity would be written as null)
        o.max_outer_occ = 2.0;
        o.min_inner_occ = -1.0;
        o.max_cloud_hits = None;
    }
    o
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
    let d = repo_path("weights/demo");
    let c = rgbd::cloud_from_rgbd(&d.join("depth.png"), Some(&d.join("mask.png")), &d.join("camera.json"))?;
    Ok((c, format!("demo: {}", d.display())))
}
