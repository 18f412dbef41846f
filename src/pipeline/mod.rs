//! The inference pipeline of SPEC §4–5: a partial cloud in, refined
//! force-closure grasp pairs out. Every stage after resampling runs as kernels
//! on the engine's backend (GPU, or the CPU reference path with the same code
//! and the same counter-based RNG); only the final pairs and a few counters
//! are read back.
//!
//! Entry points: [`Engine::new`] / [`Engine::from_parts`] (weights uploaded
//! once), [`Engine::grasp`] (one scene), [`Engine::grasp_batch`] (several).
//!
//! The stages, one file each, pass named structs of device tensors:
//! `encode` ([`encode::Encoded`]: cloud, scene, global planes, grasp records) →
//! `pairs` ([`pairs::TopPairs`]: candidates, pair scores, top pairs, unique
//! grasps) → `refine` ([`refine::Refined`]: costs before, poses and costs
//! after) → `output` (validated pairs read back with the stats). `run` holds
//! the stage boundaries; `fixed` the per-engine constant buffers.

mod encode;
mod fixed;
mod input;
mod output;
mod pairs;
mod refine;
mod result;
mod run;

pub use fixed::{crop_chunk, CROP_CHUNK_MAX};
pub use run::STAGES;

pub use input::{resample, validate_cloud};
pub use result::{ComEstimate, Grasp, GraspPair, GraspResult, Settings, StageCounts};

use std::path::Path;
use std::sync::Arc;

use crate::backend::{CountBackend, CpuBackend, GpuBackend, Work};
use crate::error::{Error, ModelError, Result};
use crate::gpu::GpuContext;
use crate::model::config::InferenceConfig;
use crate::model::{Config, Net, Weights};

/// Which device the engine should use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DeviceChoice {
    /// A wgpu adapter if one exists, else the CPU reference path (said once, on stderr).
    Auto,
    /// A wgpu adapter or an error.
    Gpu,
    /// The CPU reference path.
    Cpu,
}

enum Dev {
    Gpu(Net<GpuBackend>, fixed::Fixed<GpuBackend>),
    Cpu(Net<CpuBackend>, fixed::Fixed<CpuBackend>),
}

/// A loaded model on a device, reused across calls.
pub struct Engine {
    cfg: Config,
    dev: Dev,
    path: String,
    weights_sha256: String,
}

impl Engine {
    /// Load `dir/config.json` and `dir/model.safetensors` (validated) and put them on a device.
    pub fn new(dir: &Path, device: DeviceChoice) -> Result<Self> {
        let (cfg, w) = load_dir(dir)?;
        Self::build(cfg, &w, device, Timing::Off)
    }

    /// Put an in-memory config + weights on a device. It waits for the device
    /// only to read back (twice per scene); [`GraspResult::timings`] holds the
    /// scene's total wall time.
    pub fn from_parts(cfg: Config, w: &Weights, device: DeviceChoice) -> Result<Self> {
        Self::build(cfg, w, device, Timing::Off)
    }

    /// As [`Engine::from_parts`], waiting for the device at every stage
    /// boundary so that [`GraspResult::timings`] holds per-stage wall times.
    pub fn with_stage_timing(cfg: Config, w: &Weights, device: DeviceChoice) -> Result<Self> {
        Self::build(cfg, w, device, Timing::Stages)
    }

    /// As [`Engine::with_stage_timing`], also timing every compute pass with
    /// timestamp queries where the adapter has them ([`GraspResult::device_times`]);
    /// for benchmarks.
    pub fn with_device_timing(cfg: Config, w: &Weights, device: DeviceChoice) -> Result<Self> {
        Self::build(cfg, w, device, Timing::Device)
    }

    fn build(cfg: Config, w: &Weights, device: DeviceChoice, timing: Timing) -> Result<Self> {
        cfg.validate().map_err(|reason| ModelError::Config { path: "<memory>".into(), reason })?;
        let gpu = match device {
            DeviceChoice::Cpu => None,
            DeviceChoice::Gpu => Some(GpuContext::from_env()?),
            DeviceChoice::Auto => match GpuContext::from_env() {
                Ok(c) => Some(c),
                Err(e) => {
                    eprintln!("partialbigrasp: {e}; running the CPU reference path (slow, single-threaded)");
                    None
                }
            },
        };
        let (dev, path) = match gpu {
            Some(ctx) => {
                let ctx = Arc::new(ctx);
                let path = format!("GPU: {}", ctx.describe());
                let backend = if timing == Timing::Device { GpuBackend::timed(&ctx) } else { GpuBackend::new(&ctx) };
                let net = Net::new(backend, &cfg, w)?;
                let fixed = fixed::Fixed::new(&net, w, timing != Timing::Off)?;
                (Dev::Gpu(net, fixed), path)
            }
            None => {
                let net = Net::new(CpuBackend, &cfg, w)?;
                let fixed = fixed::Fixed::new(&net, w, timing != Timing::Off)?;
                (Dev::Cpu(net, fixed), "CPU reference path".to_string())
            }
        };
        let weights_sha256 = {
            use sha2::Digest;
            sha2::Sha256::digest(w.to_bytes()).iter().map(|b| format!("{b:02x}")).collect()
        };
        Ok(Self { cfg, dev, path, weights_sha256 })
    }

    /// SHA-256 (hex) of the weights as the engine holds them, serialized as
    /// `model.safetensors` is written (`Weights::to_bytes`): for a model
    /// directory this project wrote, `sha256sum model.safetensors`.
    pub fn weights_sha256(&self) -> &str {
        &self.weights_sha256
    }

    /// The model's config.
    pub fn config(&self) -> &Config {
        &self.cfg
    }

    /// Crops per local-encoder batch in the refinement: as many as this
    /// device's largest storage binding holds ([`crop_chunk`]).
    pub fn crop_chunk(&self) -> usize {
        match &self.dev {
            Dev::Gpu(_, f) => f.crop_chunk,
            Dev::Cpu(_, f) => f.crop_chunk,
        }
    }

    /// What runs: the adapter, or the CPU reference path.
    pub fn device(&self) -> &str {
        &self.path
    }

    /// Grasp pairs for one world-frame cloud (`[N][3]`, metres, +z up), with the
    /// config's inference settings or `opts` overriding them.
    pub fn grasp(&self, cloud: &[[f32; 3]], opts: Option<&InferenceConfig>) -> Result<GraspResult> {
        let o = opts.unwrap_or(&self.cfg.inference);
        validate_opts(o)?;
        validate_cloud(cloud)?;
        let pts = resample(cloud, o.n_points, o.seed);
        let mut r = match &self.dev {
            Dev::Gpu(net, f) => run::run(net, f, &pts, cloud.len(), o)?,
            Dev::Cpu(net, f) => run::run(net, f, &pts, cloud.len(), o)?,
        };
        r.device = self.path.clone();
        r.input_points = cloud.len();
        r.settings = Some(Settings {
            engine_version: env!("CARGO_PKG_VERSION").to_string(),
            weights_sha256: self.weights_sha256.clone(),
            inference: o.clone(),
        });
        Ok(r)
    }

    /// The global occupancy logits (SPEC §3.4, the completed shape: > 0 is
    /// occupied) at world points `query` (`[Q][3]`, metres) for the scene of
    /// `cloud`, with the cloud resampled as [`Engine::grasp`] does. Points
    /// outside the scene cube (`scene_size` around the cloud's bounding-box
    /// centre) are answered from the planes' edges, as the model does everywhere.
    pub fn occupancy(&self, cloud: &[[f32; 3]], query: &[[f32; 3]], opts: Option<&InferenceConfig>) -> Result<Vec<f32>> {
        let o = opts.unwrap_or(&self.cfg.inference);
        validate_opts(o)?;
        validate_cloud(cloud)?;
        if query.is_empty() {
            return Ok(Vec::new());
        }
        if let Some((i, q)) = query.iter().enumerate().find(|(_, q)| !q.iter().all(|v| v.is_finite())) {
            return Err(Error::Input(format!("query point {i} = {q:?} is not finite")));
        }
        let pts = resample(cloud, o.n_points, o.seed);
        match &self.dev {
            Dev::Gpu(net, _) => occupancy(net, &pts, query),
            Dev::Cpu(net, _) => occupancy(net, &pts, query),
        }
    }

    /// Several scenes, one after another on the same device buffers and pipelines.
    pub fn grasp_batch(&self, clouds: &[Vec<[f32; 3]>], opts: Option<&InferenceConfig>) -> Result<Vec<GraspResult>> {
        clouds.iter().map(|c| self.grasp(c, opts)).collect()
    }
}

/// [`Engine::occupancy`] on a backend: the global encoding (no grasp heads), the queries normalized into its scene cube, decode.
fn occupancy<B: crate::backend::Backend>(net: &Net<B>, pts: &[[f32; 3]], query: &[[f32; 3]]) -> Result<Vec<f32>> {
    let g = encode::global(net, pts)?;
    let b = &net.backend;
    let s = g.scene;
    let norm: Vec<f32> = query.iter().flat_map(|p| (0..3).map(move |a| (p[a] - s[a]) / s[3])).collect();
    let logits = net.decode(crate::model::Family::Global, &g.planes, &b.upload(&norm)?, 1, query.len())?;
    b.read(&logits)
}

/// How much an engine waits for the device to time itself.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Timing {
    /// Waits only to read back.
    Off,
    /// Waits at every stage boundary (per-stage wall times).
    Stages,
    /// As `Stages`, plus timestamp queries around every compute pass.
    Device,
}

/// Read and validate `dir/config.json` and `dir/model.safetensors`.
pub fn load_dir(dir: &Path) -> Result<(Config, Weights)> {
    let cpath = dir.join("config.json");
    let text = std::fs::read_to_string(&cpath).map_err(|cause| ModelError::Io { path: cpath.display().to_string(), cause })?;
    let cfg: Config =
        serde_json::from_str(&text).map_err(|e| ModelError::Config { path: cpath.display().to_string(), reason: e.to_string() })?;
    cfg.validate().map_err(|reason| ModelError::Config { path: cpath.display().to_string(), reason })?;
    let mut w = Weights::load(&cfg, &dir.join("model.safetensors"))?;
    let ranker = dir.join("ranker.safetensors");
    if ranker.exists() {
        w.load_ranker(&ranker)?;
    }
    Ok((cfg, w))
}

fn validate_opts(o: &InferenceConfig) -> Result<()> {
    let bad = |m: String| Err(Error::Input(m));
    if o.n_points < 64 {
        return bad(format!("n_points = {} must be ≥ 64", o.n_points));
    }
    if o.n_candidates < 2 || o.n_candidates > 4096 {
        return bad(format!("n_candidates = {} must be in 2..=4096", o.n_candidates));
    }
    if o.k_pairs == 0 || o.n_pairs_out == 0 || o.mppi_samples == 0 {
        return bad("k_pairs, n_pairs_out and mppi_samples must be ≥ 1".into());
    }
    let ni = crate::geometry::gripper::GripperConfig::N_INNER;
    if o.k_inner > ni {
        return bad(format!("k_inner = {} must be ≤ the gripper's {ni} inner points (0 = {})", o.k_inner, ni / 4));
    }
    if !(o.standoff.is_finite() && (0.0..=0.05).contains(&o.standoff)) {
        return bad(format!("standoff = {} m must be in [0, 0.05]", o.standoff));
    }
    if !(o.lambda > 0.0) {
        return bad(format!("lambda = {} must be > 0", o.lambda));
    }
    if !(o.cloud_margin.is_finite() && (-0.02..=0.05).contains(&o.cloud_margin)) {
        return bad(format!("cloud_margin = {} m must be in [-0.02, 0.05]", o.cloud_margin));
    }
    if !(o.palm_margin.is_finite() && (0.0..=0.05).contains(&o.palm_margin)) {
        return bad(format!("palm_margin = {} m must be in [0, 0.05]", o.palm_margin));
    }
    if !(o.w_cloud >= 0.0 && o.w_cloud.is_finite()) {
        return bad(format!("w_cloud = {} must be a finite number ≥ 0", o.w_cloud));
    }
    let ph = &o.physics;
    if ph.k_pairs == 0 || ph.line_samples < 2 || ph.com_grid == 0 || ph.com_grid > 128 {
        return bad(format!(
            "physics: k_pairs = {} must be ≥ 1, line_samples = {} ≥ 2, com_grid = {} in 1..=128",
            ph.k_pairs, ph.line_samples, ph.com_grid
        ));
    }
    for (name, v) in [("mass", ph.mass), ("max_force", ph.max_force)] {
        if !(v > 0.0 && v.is_finite()) {
            return bad(format!("physics.{name} = {v} must be a positive number"));
        }
    }
    if !(ph.friction >= 0.0 && ph.friction.is_finite()) || !(ph.tau >= 0.0) || !(ph.soft >= 0.0) || !(0.0..=1.0).contains(&ph.com_weight) {
        return bad(format!(
            "physics: friction = {}, tau = {}, soft = {} must be ≥ 0 and com_weight = {} in [0, 1]",
            ph.friction, ph.tau, ph.soft, ph.com_weight
        ));
    }
    if ph.com.is_some_and(|c| c.iter().any(|v| !v.is_finite())) || !ph.com_offset.is_finite() || !ph.occ_logit.is_finite() {
        return bad("physics: com, com_offset and occ_logit must be finite".into());
    }
    Ok(())
}

/// Exact FLOP and byte counts of each pipeline stage for `cfg` with `opts` and
/// `refined` unique grasps in the refinement (the data-dependent size; every
/// other stage has fixed sizes), by running the stages on the counting
/// backend. Returns (stage name, work) in order.
pub fn stage_work(cfg: &Config, w: &Weights, opts: &InferenceConfig, refined: usize) -> Result<Vec<(String, Work)>> {
    let net = Net::new(CountBackend::with_reads(refined as f32), cfg, w)?;
    let fixed = fixed::Fixed::new(&net, w, true)?;
    let pts = vec![[0.0f32; 3]; opts.n_points];
    let r = run::run(&net, &fixed, &pts, opts.n_points, opts)?;
    let marks = net.backend.marks();
    let mut prev = Work::default();
    Ok(r.timings
        .iter()
        .zip(marks)
        .map(|((name, _), m)| {
            let d = Work { flops: m.flops - prev.flops, bytes: m.bytes - prev.bytes };
            prev = m;
            (name.clone(), d)
        })
        .collect())
}
