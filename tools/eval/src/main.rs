//! `partialbigrasp-eval`: `run` (a method on a split → JSONL, resumable),
//! `table` (JSONL runs → markdown + JSON tables), `draw` (a view's pairs
//! coloured by outcome → PNG), `meshes` (real OBJ/STL meshes: render views
//! as the generator does, run and score).

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand, ValueEnum};
use glam::Mat4;
use partialbigrasp::geometry::se3::from_row_major;
use partialbigrasp::model::config::Refine;
use partialbigrasp::model::config::{InferenceConfig, Pairing};
use partialbigrasp::{DeviceChoice, Engine};
use partialbigrasp_data::force::ForceConfig;
use partialbigrasp_eval::baseline::{baseline_pairs, BaselineConfig};
use partialbigrasp_eval::data::{Dataset, Object, View};
use partialbigrasp_eval::run::{append, done_keys, read_records, score_pairs, sim_object, ViewRecord};
use partialbigrasp_eval::sim::{SimConfig, SimObject};
use partialbigrasp_eval::{ceiling, report, sweep};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::Instant;

#[derive(Parser)]
#[command(name = "partialbigrasp-eval", about = "FC%, GS%, PC% and coverage on the true objects (SPEC §9)")]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Clone, Copy, ValueEnum)]
enum Method {
    /// The engine with a model directory.
    Model,
    /// Antipodal sampling on the partial cloud.
    Baseline,
    /// Scorer check: the dataset's FC-positive pairs visible in the view (first 100).
    Labels,
}

#[derive(Clone, Copy, ValueEnum)]
enum RefineArg {
    Local,
    Global,
    None,
}

#[derive(Clone, Copy, ValueEnum)]
enum DeviceArg {
    Auto,
    Gpu,
    Cpu,
}

/// What runs and how it is scored (shared by `run` and `meshes`).
#[derive(clap::Args)]
struct MethodArgs {
    #[arg(long, value_enum, default_value = "model")]
    method: Method,
    /// Model directory (config.json + model.safetensors); `--weights` as in `partialbigrasp grasp`.
    #[arg(long, visible_alias = "weights", default_value = "weights/default")]
    model: PathBuf,
    #[arg(long, value_enum, default_value = "local")]
    refine: RefineArg,
    /// Row name in the tables.
    #[arg(long)]
    name: String,
    /// Simulate the first N pairs of each view for GS% (0 = none).
    #[arg(long, default_value_t = 100)]
    gs_pairs: usize,
    #[arg(long, value_enum, default_value = "auto")]
    device: DeviceArg,
}

/// Which views of a split a command visits (shared by `run` and `ceiling`).
#[derive(clap::Args, Clone, Copy)]
struct Selection {
    /// Views per object (the first N; default all).
    #[arg(long)]
    views_per_object: Option<usize>,
    /// At most this many objects (0 = all).
    #[arg(long, default_value_t = 0)]
    limit: usize,
    /// Skip the split's first N objects (with --limit: run a slice, e.g. in parallel into separate files).
    #[arg(long, default_value_t = 0)]
    offset: usize,
}

impl Selection {
    /// The selected object ids of `split` and the views per object.
    fn apply(&self, ds: &Dataset, split: &str) -> Result<(Vec<String>, usize)> {
        let mut ids = ds.split(split)?;
        ids.drain(..self.offset.min(ids.len()));
        if self.limit > 0 {
            ids.truncate(self.limit);
        }
        Ok((ids, self.views_per_object.unwrap_or(ds.views_per_object()).min(ds.views_per_object())))
    }
}

/// A model on the views of a split (shared by `ceiling` and `occupancy`).
#[derive(clap::Args, Clone)]
struct ModelViews {
    #[arg(long, default_value = "/work/data/partialbigrasp-v1")]
    data: PathBuf,
    #[arg(long, default_value = "test")]
    split: String,
    /// Model directory; `--weights` as in `partialbigrasp grasp`.
    #[arg(long, visible_alias = "weights", default_value = "weights/default")]
    model: PathBuf,
    #[arg(long, value_enum, default_value = "cpu")]
    device: DeviceArg,
    #[command(flatten)]
    sel: Selection,
}

impl ModelViews {
    /// The dataset, the selected object ids, views per object, the engine and its settings.
    fn open(&self, what: &str) -> Result<(Dataset, Vec<String>, usize, Engine, InferenceConfig)> {
        let ds = Dataset::open(&self.data)?;
        let (ids, nv) = self.sel.apply(&ds, &self.split)?;
        let (engine, opts) = load_engine(Method::Model, &self.model, self.device, RefineArg::None)?;
        let (Some(engine), Some(o)) = (engine, opts) else { bail!("{what} needs a model") };
        Ok((ds, ids, nv, engine, o))
    }
}

#[derive(Subcommand)]
enum Cmd {
    /// Run a method on every view of a split and score it (appends to --out, skips views already there).
    Run {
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
    },
    /// The pairing ceiling: every pair of each view's candidate grasps (refine none,
    /// validation off, all pairs kept) scored on the true object, against the
    /// critic's ranking (appends to --out, skips views already there; prints the table).
    Ceiling {
        #[command(flatten)]
        views: ModelViews,
        /// Output JSONL (one record per view).
        #[arg(long)]
        out: PathBuf,
        /// Other JSONL files to include in the printed table (parallel slices).
        #[arg(long, num_args = 0..)]
        with: Vec<PathBuf>,
        /// Inference overrides as for `run` (e.g. `pairing=physics`): the
        /// ranking whose precision@100 and AP are reported.
        #[arg(long = "set")]
        set: Vec<String>,
        /// Diagnostic: the physics pair score gets the true centre of mass.
        #[arg(long)]
        oracle_com: bool,
        /// Also write every pair with its labels, for training a pair ranker:
        /// `FILE` gets [`DUMP_FLOATS`] little-endian f32 per pair, `FILE.jsonl`
        /// one line per view (object, category, view, pairs, centre-of-mass estimate).
        /// Ranks by `pairing = physics` whatever the model ships: the score column is
        /// the physics score the ranker reads.
        #[arg(long)]
        dump: Option<PathBuf>,
    },
    /// The global occupancy on a grid over each view's scene cube, for studying
    /// centre-of-mass estimates: `FILE` gets `grid³` little-endian f32 logits per
    /// view (x fastest), `FILE.jsonl` one line per view (object, category, view,
    /// true centre of mass, the grid's centre and size, the cloud's mean and bounds).
    Occupancy {
        #[command(flatten)]
        views: ModelViews,
        /// Grid points per axis.
        #[arg(long, default_value_t = 32)]
        grid: usize,
        #[arg(long)]
        out: PathBuf,
    },
    /// Aggregate JSONL runs into tables (markdown + JSON).
    Table {
        /// JSONL files.
        #[arg(long, num_args = 1.., required = true)]
        runs: Vec<PathBuf>,
        /// Output directory (tables.md, tables.json).
        #[arg(long)]
        out: PathBuf,
        /// Notes for rows: "Name=note", e.g. "No Residual=not available (weights not trained)".
        #[arg(long)]
        note: Vec<String>,
        /// Heading line.
        #[arg(long, default_value = "## Results")]
        title: String,
        /// Only views `0..N` of each object (the same subset for every row).
        #[arg(long)]
        views_per_object: Option<usize>,
        /// Only the (object, view) scenes that every row evaluated (for partial runs).
        #[arg(long)]
        common: bool,
    },
    /// Real meshes (OBJ / STL, watertight): render views as the generator does, run a method, score it.
    Meshes {
        /// Mesh files.
        #[arg(long, num_args = 1.., required = true)]
        meshes: Vec<PathBuf>,
        /// Unit: m | cm | mm | auto | size=<metres> (scale the largest extent to it); append :yup for y-up files.
        #[arg(long, default_value = "auto")]
        mesh_unit: String,
        /// Views rendered per mesh.
        #[arg(long, default_value_t = 4)]
        views: usize,
        #[arg(long, default_value_t = 2026)]
        seed: u64,
        #[command(flatten)]
        m: MethodArgs,
        /// Inference overrides as for `run` (e.g. `pairing=physics`).
        #[arg(long = "set")]
        set: Vec<String>,
        #[arg(long)]
        out: PathBuf,
    },
    /// Re-apply the occupancy validation offline over a grid of thresholds to
    /// runs made without it (`--set max_outer_occ=1.01 --set min_inner_occ=-1
    /// --set max_cloud_hits=null --set n_pairs_out=POOL`, POOL = every pair the
    /// engine validates: `physics.k_pairs` with learned pairing), and pick the pair that maximises scene
    /// success (see `sweep.rs`). Run it on the val split, never on test.
    Sweep {
        /// JSONL runs (their pairs must carry `occ`).
        #[arg(long, num_args = 1.., required = true)]
        runs: Vec<PathBuf>,
        /// Pairs the engine would output after validation.
        #[arg(long, default_value_t = 100)]
        n_out: usize,
        /// Also re-apply the cloud check: keep a pair only if each gripper holds at most
        /// this many observed points (from the counts the runs record; for runs made
        /// with `--set max_cloud_hits=null`)
        #[arg(long)]
        max_cloud_hits: Option<usize>,
        /// Validate at the unrefined poses too (`validate_unrefined = true`): validation-off
        /// `refine none` runs of the same views, joined to `--runs` (refined) by contact
        /// indices; the choice then needs issue 11's goals met (sweep.rs, `sweep_both`)
        #[arg(long, num_args = 1..)]
        unrefined: Vec<PathBuf>,
        /// With --unrefined: a view with no pair kept at both poses gets the pairs kept
        /// at the unrefined poses (`fallback = unrefined`)
        #[arg(long)]
        fallback: bool,
        /// Output JSON (the grid and the choice).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Draw a view's predicted pairs coloured by outcome.
    Draw {
        #[arg(long, default_value = "/work/data/partialbigrasp-v1")]
        data: PathBuf,
        /// JSONL run.
        #[arg(long)]
        run: PathBuf,
        #[arg(long)]
        object: String,
        #[arg(long, default_value_t = 0)]
        view: usize,
        /// Pairs drawn (best first).
        #[arg(long, default_value_t = 20)]
        pairs: usize,
        #[arg(long)]
        out: PathBuf,
    },
}

#[allow(clippy::too_many_arguments)]
fn eval_view(
    engine: Option<&Engine>,
    labels: Option<&[(Mat4, Mat4)]>,
    opts: Option<&InferenceConfig>,
    obj: &Object,
    sim: &SimObject,
    force: &ForceConfig,
    cloud: &[[f32; 3]],
    eye: glam::Vec3,
    v: usize,
    name: &str,
    gs_pairs: usize,
    sim_cfg: &SimConfig,
) -> Result<ViewRecord> {
    let t0 = Instant::now();
    let mut occ = Vec::new();
    let mut cost = Vec::new();
    let mut cloud_hits = Vec::new();
    let mut contacts = Vec::new();
    let mut com_error_m = None;
    let mut fingers = Vec::new();
    let mut valid_pairs = None;
    let mut fallback = None;
    let (pairs, timings, reason, dev): (Vec<(f32, Mat4, Mat4)>, _, _, String) = match engine {
        Some(e) => {
            let r = e.grasp(cloud, opts)?;
            let p = r.pairs.iter().map(|p| (p.score, from_row_major(p.a.pose), from_row_major(p.b.pose))).collect();
            occ = r
                .pairs
                .iter()
                .map(|p| [p.a.max_outer_occupancy, p.a.max_inner_occupancy, p.b.max_outer_occupancy, p.b.max_inner_occupancy])
                .collect();
            cost = r.pairs.iter().map(|p| [p.a.cost_before, p.a.cost_after, p.b.cost_before, p.b.cost_after]).collect();
            cloud_hits = r.pairs.iter().map(|p| [p.a.cloud_hits, p.a.cloud_between, p.b.cloud_hits, p.b.cloud_between]).collect();
            contacts = r.pairs.iter().map(|p| [p.a.contact_index, p.b.contact_index]).collect();
            fingers = contact_fingers(e, opts, obj, cloud, &r)?;
            valid_pairs = Some(r.counts.valid_pairs);
            fallback = Some(r.fallback);
            com_error_m = r.com.as_ref().map(|c| ((c.xy[0] - obj.com.x) as f64).hypot((c.xy[1] - obj.com.y) as f64));
            (p, r.timings.clone(), r.reason.clone(), r.device.clone())
        }
        None if labels.is_some() => {
            let l = labels.unwrap_or_default();
            (l.iter().map(|&(a, b)| (1.0, a, b)).collect(), vec![], None, "dataset labels".into())
        }
        None => {
            let cfg = BaselineConfig { mass: obj.mass, ..Default::default() };
            let p = baseline_pairs(cloud, eye, &obj.gripper, force, &cfg);
            (p.iter().map(|p| (p.score, p.poses[0], p.poses[1])).collect(), vec![], None, "CPU (analytic)".into())
        }
    };
    let latency_s = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let (mut recs, n_enclosed, n_positive) = score_pairs(obj, sim, &pairs, gs_pairs, sim_cfg);
    for (r, o) in recs.iter_mut().zip(occ) {
        r.occ = Some(o);
    }
    for (r, c) in recs.iter_mut().zip(cost) {
        r.cost = Some(c);
    }
    for (r, c) in recs.iter_mut().zip(cloud_hits) {
        r.cloud = Some(c);
    }
    for (r, c) in recs.iter_mut().zip(contacts) {
        r.contacts = Some(c);
    }
    Ok(ViewRecord {
        method: name.to_string(),
        object: obj.id.clone(),
        category: obj.category.clone(),
        view: v,
        n_cloud: cloud.len(),
        latency_s,
        timings,
        reason,
        device: dev,
        pairs: recs,
        n_enclosed,
        n_positive,
        score_s: t1.elapsed().as_secs_f64(),
        com_error_m,
        valid_pairs,
        fallback,
        fingers,
    })
}

/// The contact-geometry metric of a result's distinct grasps on the engine's
/// global field (`Engine::occupancy`), against the object's solid; "seen" is
/// within `SEEN_RADIUS` of the view's cloud.
fn contact_fingers(
    e: &Engine,
    opts: Option<&InferenceConfig>,
    obj: &Object,
    cloud: &[[f32; 3]],
    r: &partialbigrasp::GraspResult,
) -> Result<Vec<partialbigrasp_eval::run::FingerRecord>> {
    use partialbigrasp_data::contact::{measure_fingers, NearSet, SEEN_RADIUS};
    let mut seen_idx = std::collections::BTreeSet::new();
    let grasps: Vec<(glam::Mat3, glam::Vec3)> = r
        .pairs
        .iter()
        .flat_map(|p| [&p.a, &p.b])
        .filter(|g| seen_idx.insert(g.contact_index))
        .map(|g| {
            let m = from_row_major(g.pose);
            (glam::Mat3::from_mat4(m), m.w_axis.truncate())
        })
        .collect();
    if grasps.is_empty() {
        return Ok(Vec::new());
    }
    let pts: Vec<glam::Vec3> = cloud.iter().map(|p| glam::Vec3::from(*p)).collect();
    let near = NearSet::new(&pts, SEEN_RADIUS);
    let err = std::cell::RefCell::new(None);
    let field = |q: &[(usize, glam::Vec3)]| -> Vec<f32> {
        let q: Vec<[f32; 3]> = q.iter().map(|(_, p)| p.to_array()).collect();
        e.occupancy(cloud, &q, opts).unwrap_or_else(|x| {
            *err.borrow_mut() = Some(x);
            vec![-1.0; q.len()]
        })
    };
    let g = &obj.gripper;
    let f = measure_fingers(&grasps, g.depth, g.max_width, &obj.solid, &near, &field);
    if let Some(x) = err.into_inner() {
        anyhow::bail!("the contact metric's occupancy queries: {x}");
    }
    Ok(f.into_iter().map(Into::into).collect())
}

fn log(k: usize, total: usize, rec: &ViewRecord, elapsed: f64) {
    let fc = rec.pairs.iter().filter(|p| p.outcome.fc).count();
    let gs = rec.pairs.iter().filter(|p| p.gs == Some(true)).count();
    let gn = rec.pairs.iter().filter(|p| p.gs.is_some()).count();
    let pc = rec.pairs.iter().filter(|p| p.outcome.pc).count();
    eprintln!(
        "[{k}/{total}] {} ({}) view {}: {} pairs, FC {fc}, GS {gs}/{gn}, PC {pc}, coverage {:.1} %, {:.1} s + {:.1} s scoring (elapsed {elapsed:.0} s)",
        rec.object,
        rec.category,
        rec.view,
        rec.pairs.len(),
        100.0 * rec.coverage(),
        rec.latency_s,
        rec.score_s,
    );
}

fn load_engine(
    method: Method,
    model: &std::path::Path,
    device: DeviceArg,
    refine: RefineArg,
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
    let opts = engine.as_ref().map(|e| {
        let mut o = e.config().inference.clone();
        o.refine = match refine {
            RefineArg::Local => Refine::Local,
            RefineArg::Global => Refine::Global,
            RefineArg::None => Refine::None,
        };
        o
    });
    Ok((engine, opts))
}

/// Applies `key=value` overrides through the engine's one override path
/// (`partialbigrasp::model::overrides`: the same names, values and errors as
/// the CLI's `--set` and the Python keywords).
fn apply_overrides(o: InferenceConfig, set: &[String]) -> Result<InferenceConfig> {
    use partialbigrasp::model::overrides::{apply, parse_assignment};
    let v = set.iter().map(|s| parse_assignment(s).map_err(|e| anyhow::anyhow!("--set {e}"))).collect::<Result<Vec<_>>>()?;
    apply(&o, &v).map_err(|e| anyhow::anyhow!("--set {e}"))
}

fn main() -> Result<()> {
    match Cli::parse().cmd {
        Cmd::Run { data, split, m: MethodArgs { method, model, refine, name, gs_pairs, device }, sel, set, oracle_com, out } => {
            let ds = Dataset::open(&data)?;
            let (ids, nv) = sel.apply(&ds, &split)?;
            let (engine, opts) = load_engine(method, &model, device, refine)?;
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
        Cmd::Meshes { meshes, mesh_unit, views, seed, m: MethodArgs { method, model, refine, name, gs_pairs, device }, set, out } => {
            use partialbigrasp_data::{grasps, mesh_import, rng::Rng, solid::Solid, views as gen_views};
            if matches!(method, Method::Labels) {
                bail!("--method labels needs a dataset (use `run`)");
            }
            let (engine, opts) = load_engine(method, &model, device, refine)?;
            let opts = opts.map(|o| apply_overrides(o, &set)).transpose()?;
            let sim_cfg = SimConfig::default();
            let force = ForceConfig::default();
            let done = done_keys(&out)?;
            let t_all = Instant::now();
            let total = meshes.len() * views;
            let mut k = 0;
            for (mi, path) in meshes.iter().enumerate() {
                let (verts, tris) = mesh_import::load(path, &mesh_unit)?;
                let solid = Solid::from_mesh(verts, tris).map_err(anyhow::Error::msg)?;
                let mut rng = Rng::new(seed, mi as u64);
                let (_, com) = solid.volume_and_centroid(&mut rng, 40_000);
                let gripper = partialbigrasp::geometry::gripper::GripperConfig::default();
                let gs = grasps::sample_grasps(&solid, &gripper, &grasps::GraspConfig::default(), &mut rng);
                let contacts: Vec<glam::Vec3> = gs.iter().flat_map(|g| g.contacts).collect();
                let id = path.file_stem().and_then(|s| s.to_str()).unwrap_or("mesh").to_string();
                let obj = Object::from_solid(&id, "mesh", solid, None, com, 6.0, &contacts, 0.005);
                let sim = sim_object(&obj);
                for v in 0..views {
                    k += 1;
                    let mut vr = Rng::new(seed ^ 0x5EED_0000_0000, mi as u64 * 1000 + v as u64);
                    let view = gen_views::render(&obj.solid, &gen_views::ViewConfig::default(), &mut vr);
                    if done.contains(&(id.clone(), v)) {
                        continue;
                    }
                    let cloud: Vec<[f32; 3]> = view.cloud.iter().map(|p| p.to_array()).collect();
                    let eye = view.cam_to_world.w_axis.truncate();
                    let rec =
                        eval_view(engine.as_ref(), None, opts.as_ref(), &obj, &sim, &force, &cloud, eye, v, &name, gs_pairs, &sim_cfg)?;
                    log(k, total, &rec, t_all.elapsed().as_secs_f64());
                    append(&out, &rec)?;
                }
            }
            Ok(())
        }
        Cmd::Ceiling { views, out, with, set, oracle_com, dump } => {
            ceiling(&views, &out, &set, oracle_com, dump.as_deref())?;
            let mut views = Vec::new();
            for f in std::iter::once(&out).chain(&with) {
                let text = std::fs::read_to_string(f).with_context(|| format!("reading {}", f.display()))?;
                views.extend(text.lines().filter_map(|l| serde_json::from_str::<ceiling::CeilingView>(l).ok()));
            }
            print!("{}", ceiling::table(&views));
            Ok(())
        }
        Cmd::Occupancy { views, grid, out } => occupancy_grid(&views, grid, &out),
        Cmd::Table { runs, out, note, title, views_per_object, common } => {
            let mut recs = Vec::new();
            for r in &runs {
                recs.extend(read_records(r)?);
            }
            if let Some(n) = views_per_object {
                recs.retain(|r| r.view < n);
            }
            if common {
                use std::collections::{BTreeSet, HashSet};
                let methods: BTreeSet<String> = recs.iter().map(|r| r.method.clone()).collect();
                let keys = |m: &String| recs.iter().filter(|r| &r.method == m).map(|r| (r.object.clone(), r.view)).collect::<HashSet<_>>();
                let mut it = methods.iter();
                if let Some(first) = it.next() {
                    let shared = it.fold(keys(first), |acc, m| acc.intersection(&keys(m)).cloned().collect());
                    recs.retain(|r| shared.contains(&(r.object.clone(), r.view)));
                }
            }
            let notes: BTreeMap<String, String> =
                note.iter().filter_map(|n| n.split_once('=').map(|(a, b)| (a.to_string(), b.to_string()))).collect();
            let t1: Vec<String> = ["Dataset labels (scorer check)", "Analytic baseline", "Ours"].map(String::from).to_vec();
            let t2: Vec<String> = ["No Refinement", "Global Refinement", "No Residual", "Ours"].map(String::from).to_vec();
            let mut order = t1.clone();
            order.extend(t2.iter().filter(|x| !t1.contains(x)).cloned());
            let rows = report::rows(&recs, &order, &notes);
            std::fs::create_dir_all(&out)?;
            let md = report::markdown(&rows, &t1, &t2, &title);
            std::fs::write(out.join("tables.md"), &md)?;
            let json = serde_json::json!({
                "rows": rows,
                "paper": report::PAPER.iter().map(|(n, v)| serde_json::json!({"method": n, "fc": v[0], "gs": v[1], "pc": v[2], "coverage": v[3]})).collect::<Vec<_>>(),
                "runs": runs.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
            });
            std::fs::write(out.join("tables.json"), serde_json::to_string_pretty(&json)?)?;
            print!("{md}");
            Ok(())
        }
        Cmd::Sweep { runs, n_out, max_cloud_hits, unrefined, fallback, out } => {
            let read = |files: &[PathBuf]| -> Result<Vec<ViewRecord>> {
                let mut recs = Vec::new();
                for r in files {
                    recs.extend(read_records(r)?);
                }
                Ok(recs)
            };
            let recs = read(&runs)?;
            let res = if unrefined.is_empty() {
                if fallback {
                    bail!("--fallback needs --unrefined (the refine-none runs the fallback's pairs come from)");
                }
                sweep::sweep(&recs, &sweep::default_grid(), n_out, max_cloud_hits)?
            } else {
                sweep::sweep_both(&recs, &read(&unrefined)?, &sweep::default_grid(), n_out, max_cloud_hits, fallback)?
            };
            print!("{}", sweep::markdown(&res));
            if let Some(o) = out {
                std::fs::write(&o, serde_json::to_string_pretty(&res)?)?;
            }
            Ok(())
        }
        Cmd::Draw { data, run, object, view, pairs, out } => {
            let ds = Dataset::open(&data)?;
            let recs = read_records(&run)?;
            let Some(rec) = recs.iter().find(|r| r.object == object && r.view == view) else {
                bail!("{} has no record for {object} view {view}", run.display());
            };
            let obj: Object = ds.object(&object)?;
            partialbigrasp_eval::draw::draw(&ds.root.join("objects").join(&object), &obj, rec, pairs, &out)?;
            println!("{}", out.display());
            Ok(())
        }
    }
}

/// Floats per pair in `ceiling --dump`: pose A (R row-major 9, t 3), pose B
/// (12), widths (2), graspabilities (2), the ranking's score, FC, FC ∧
/// collision-free (0/1), candidate indices (2) — the score is always the
/// physics score (`--dump` ranks by `pairing = physics`) — then the observed points
/// inside grasp A's body and between its fingers, the same for B
/// (`cloud_hits`, at the candidate poses). Each header line names the count
/// (`floats`); dumps before the cloud counts had 33.
const DUMP_FLOATS: usize = 37;

/// Append one view's pairs to `path` and its header line to `path.jsonl`.
fn dump_pairs(
    path: &std::path::Path,
    obj: &partialbigrasp_eval::data::Object,
    view: usize,
    r: &partialbigrasp::GraspResult,
    labels: &[(bool, bool)],
) -> Result<()> {
    use std::io::Write;
    let mut buf: Vec<u8> = Vec::with_capacity(r.pairs.len() * DUMP_FLOATS * 4);
    for (p, l) in r.pairs.iter().zip(labels) {
        let mut rec = Vec::with_capacity(DUMP_FLOATS);
        for g in [&p.a, &p.b] {
            for row in &g.pose[..3] {
                rec.extend_from_slice(&row[..3]);
            }
            rec.extend((0..3).map(|i| g.pose[i][3]));
        }
        rec.extend([p.a.width, p.b.width, p.a.graspability, p.b.graspability, p.score]);
        rec.extend([l.0 as u8 as f32, l.1 as u8 as f32, p.a.contact_index as f32, p.b.contact_index as f32]);
        rec.extend([p.a.cloud_hits, p.a.cloud_between, p.b.cloud_hits, p.b.cloud_between].map(|c| c as f32));
        debug_assert_eq!(rec.len(), DUMP_FLOATS);
        buf.extend(rec.iter().flat_map(|x| x.to_le_bytes()));
    }
    std::fs::OpenOptions::new().create(true).append(true).open(path)?.write_all(&buf)?;
    let com = r.com.as_ref().map(|c| (c.xy, c.fallback));
    let head = serde_json::json!({
        "object": obj.id, "category": obj.category, "view": view, "pairs": r.pairs.len(), "floats": DUMP_FLOATS,
        "com": com.map(|c| c.0), "com_fallback": com.map(|c| c.1), "true_com": obj.com.to_array(),
    });
    let mut side = path.as_os_str().to_owned();
    side.push(".jsonl");
    let mut f = std::fs::OpenOptions::new().create(true).append(true).open(std::path::PathBuf::from(side))?;
    writeln!(f, "{head}")?;
    Ok(())
}

/// `occupancy`: the decoded global occupancy on a `g³` grid over each view's scene cube.
fn occupancy_grid(views: &ModelViews, g: usize, out: &std::path::Path) -> Result<()> {
    use std::io::Write;
    if g == 0 {
        bail!("--grid must be ≥ 1");
    }
    let (ds, ids, nv, engine, _) = views.open("the occupancy grid")?;
    let size = engine.config().scene_size;
    let mut side = out.as_os_str().to_owned();
    side.push(".jsonl");
    let (mut bin, mut head) = (std::fs::File::create(out)?, std::fs::File::create(std::path::PathBuf::from(side))?);
    let t0 = Instant::now();
    for id in &ids {
        let obj = ds.object(id)?;
        for v in 0..nv {
            let view = View::load(&ds.root.join("objects").join(id), v)?;
            let (mut lo, mut hi, mut mean) = ([f32::MAX; 3], [f32::MIN; 3], [0.0f64; 3]);
            for p in &view.cloud {
                for a in 0..3 {
                    lo[a] = lo[a].min(p[a]);
                    hi[a] = hi[a].max(p[a]);
                    mean[a] += p[a] as f64 / view.cloud.len() as f64;
                }
            }
            let centre: [f32; 3] = std::array::from_fn(|a| 0.5 * (lo[a] + hi[a]));
            let c = |i: usize| ((i as f32 + 0.5) / g as f32 - 0.5) * size;
            let mut q = Vec::with_capacity(g * g * g);
            for z in 0..g {
                for y in 0..g {
                    for x in 0..g {
                        q.push([centre[0] + c(x), centre[1] + c(y), centre[2] + c(z)]);
                    }
                }
            }
            let logits = engine.occupancy(&view.cloud, &q, None)?;
            bin.write_all(&logits.iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>())?;
            let rec = serde_json::json!({
                "object": obj.id, "category": obj.category, "view": v, "grid": g, "centre": centre, "size": size,
                "true_com": obj.com.to_array(), "cloud_mean": mean, "cloud_lo": lo, "cloud_hi": hi, "points": view.cloud.len(),
            });
            writeln!(head, "{rec}")?;
            eprintln!(
                "{id} view {v}: {} occupied of {} ({:.0} s)",
                logits.iter().filter(|&&l| l > 0.0).count(),
                logits.len(),
                t0.elapsed().as_secs_f64()
            );
        }
    }
    Ok(())
}

/// `ceiling`: every candidate pair of every view, scored on the true object.
fn ceiling(views: &ModelViews, out: &std::path::Path, set: &[String], oracle_com: bool, dump: Option<&std::path::Path>) -> Result<()> {
    let (ds, ids, nv, engine, o) = views.open("the ceiling")?;
    let mut o = apply_overrides(o, set)?;
    if dump.is_some() && o.pairing != Pairing::Physics {
        // the dump's score column is the ranker's input: the physics score, whatever the model ships
        eprintln!("--dump: ranking by pairing = physics (the ranker reads the physics score), not {:?}", o.pairing);
        o.pairing = Pairing::Physics;
    }
    let all = o.n_candidates * (o.n_candidates - 1) / 2;
    o.k_pairs = all;
    o.physics.k_pairs = all;
    o.n_pairs_out = all;
    o.max_outer_occ = f32::INFINITY;
    o.min_inner_occ = f32::NEG_INFINITY;
    o.max_cloud_hits = None;
    let mut done = std::collections::HashSet::new();
    if let Ok(text) = std::fs::read_to_string(out) {
        for v in text.lines().filter_map(|l| serde_json::from_str::<ceiling::CeilingView>(l).ok()) {
            done.insert((v.object, v.view));
        }
    }
    let t0 = Instant::now();
    for id in &ids {
        let obj = ds.object(id)?;
        for v in 0..nv {
            if done.contains(&(id.clone(), v)) {
                continue;
            }
            let view = View::load(&ds.root.join("objects").join(id), v)?;
            if oracle_com {
                o.physics.com = Some(obj.com.to_array());
            }
            let r = engine.grasp(&view.cloud, Some(&o))?;
            let pairs: Vec<(f32, Mat4, Mat4)> =
                r.pairs.iter().map(|p| (p.score, from_row_major(p.a.pose), from_row_major(p.b.pose))).collect();
            let (labels, outcomes) = ceiling::pair_labels(&obj, &pairs);
            let mut c = ceiling::ceiling_from_labels(&obj, v, &pairs, &labels, &outcomes);
            if let Some(path) = dump {
                dump_pairs(path, &obj, v, &r, &labels)?;
            }
            c.ranking = format!("{:?}{}", o.pairing, if oracle_com { " (true centre of mass)" } else { "" }).to_lowercase();
            eprintln!(
                "{id} ({}) view {v}: {} grasps, {} close, {} pairs, {} FC, ranking p@100 {:.2}, best {:.2} (elapsed {:.0} s)",
                c.category,
                c.grasps,
                c.closed,
                c.pairs,
                c.fc,
                c.critic_p100,
                c.best_p100,
                t0.elapsed().as_secs_f64()
            );
            if let Some(d) = out.parent() {
                std::fs::create_dir_all(d)?;
            }
            use std::io::Write;
            let mut f = std::fs::OpenOptions::new().create(true).append(true).open(out)?;
            writeln!(f, "{}", serde_json::to_string(&c)?)?;
        }
    }
    Ok(())
}
