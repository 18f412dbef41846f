//! Initialisation, saving and loading of the model through the engine's
//! weights contract (`partialbigrasp::model::weights`): the same names and
//! shapes, plus the canonical point sets, in `config.json` + `model.safetensors`.

use std::path::Path;

use anyhow::{Context, Result};
use burn::tensor::Device;
use glam::Vec3;
use partialbigrasp::model::config::Config;
use partialbigrasp::model::weights::{canonical_points, expected_tensors, write_model_dir, HostTensor, ShapeRule, Weights};

use crate::layers::Named;
use crate::model::Model;
use crate::rng::Rng;

/// The canonical point sets of a config (SPEC §3), as vectors.
#[derive(Clone, Debug)]
pub struct Canon {
    /// `grasp.query_offsets`.
    pub query_offsets: Vec<Vec3>,
    /// `critic.query_points`.
    pub critic_points: Vec<Vec3>,
    /// `gripper.control_points`.
    pub control_points: Vec<Vec3>,
}

fn vecs(t: &HostTensor) -> Vec<Vec3> {
    t.data.chunks_exact(3).map(|c| Vec3::new(c[0], c[1], c[2])).collect()
}

impl Canon {
    /// From named tensors (a loaded weights file or [`canonical_points`]).
    pub fn from_named(w: &Named) -> Self {
        Self {
            query_offsets: vecs(&w["grasp.query_offsets"]),
            critic_points: vecs(&w["critic.query_points"]),
            control_points: vecs(&w["gripper.control_points"]),
        }
    }
    /// Generated from the gripper config.
    pub fn of(cfg: &Config) -> Self {
        Self::from_named(&canonical_points(cfg).into_iter().collect())
    }
}

/// PyTorch-like init (uniform ±1/√fan_in for weights and their biases), seeded.
pub fn init_named(cfg: &Config, seed: u64) -> Named {
    let mut rng = Rng::new(seed, 0x1A17);
    let shapes: Vec<(String, Vec<usize>)> = expected_tensors(cfg)
        .into_iter()
        .filter_map(|(n, r)| match r {
            ShapeRule::Exact(s) => Some((n, s)),
            ShapeRule::Points => None,
        })
        .collect();
    let points: Named = canonical_points(cfg).into_iter().collect();
    let mut out = Named::new();
    for (name, shape) in &shapes {
        if let Some(p) = points.get(name) {
            out.insert(name.clone(), p.clone());
            continue;
        }
        let wname = name.strip_suffix(".bias").map(|p| format!("{p}.weight")).unwrap_or_else(|| name.clone());
        let ws = &shapes.iter().find(|(n, _)| *n == wname).expect("bias has a weight").1;
        let fan_in = if wname.contains("upconv") { ws[1] * ws[2] * ws[3] } else { ws[1..].iter().product() };
        let bound = 1.0 / (fan_in.max(1) as f32).sqrt();
        let n: usize = shape.iter().product();
        let data = (0..n).map(|_| rng.range(-bound, bound)).collect();
        out.insert(name.clone(), HostTensor { shape: shape.clone(), data });
    }
    for (n, t) in points {
        out.entry(n).or_insert(t);
    }
    out
}

/// A fresh model and its canonical points.
pub fn init_model(cfg: &Config, seed: u64, dev: &Device) -> (Model, Canon) {
    let w = init_named(cfg, seed);
    (Model::load(cfg, &w, dev), Canon::from_named(&w))
}

/// Loads `dir/config.json` + `dir/model.safetensors` (validated by the engine's loader).
pub fn load_dir(dir: &Path, dev: &Device) -> Result<(Config, Model, Canon)> {
    let (cfg, named) = load_named(dir)?;
    let model = Model::load(&cfg, &named, dev);
    Ok((cfg, model, Canon::from_named(&named)))
}

/// A model directory's config and named tensors (validated by the engine's
/// loader), before they become a [`Model`].
pub fn load_named(dir: &Path) -> Result<(Config, Named)> {
    let cfg = read_config(dir)?;
    let w = Weights::load(&cfg, &dir.join("model.safetensors")).map_err(|e| anyhow::anyhow!("{e}"))?;
    Ok((cfg, w.tensors))
}

/// A model directory's `config.json`.
pub fn read_config(dir: &Path) -> Result<Config> {
    let p = dir.join("config.json");
    serde_json::from_str(&std::fs::read_to_string(&p).with_context(|| format!("reading {}", p.display()))?)
        .with_context(|| format!("parsing {}", p.display()))
}

/// Writes the model (every SPEC tensor + the canonical points) into `dir`.
pub fn save_dir(dir: &Path, cfg: &Config, model: &Model) -> Result<()> {
    let mut t = model.save();
    for (n, p) in canonical_points(cfg) {
        t.insert(n, p);
    }
    // Validate against the contract before writing.
    let w = Weights { tensors: t };
    Weights::from_bytes(cfg, &w.to_bytes(), "in-memory").map_err(|e| anyhow::anyhow!("weights do not match the contract: {e}"))?;
    write_model_dir(dir, cfg, &w).with_context(|| format!("writing {}", dir.display()))
}
