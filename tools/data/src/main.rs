//! `partialbigrasp-data`: generate a DG16M-style dual-arm grasp dataset,
//! import real meshes, and draw a view with its labels.

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use partialbigrasp_data::dataset::{generate_object, GenConfig, ObjectSummary, Source};
use partialbigrasp_data::objects::{build, CATEGORIES};
use partialbigrasp_data::plan::{Block, Plan, Shard};
use partialbigrasp_data::rng::Rng;
use rayon::prelude::*;
use serde_json::json;
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Parser)]
#[command(name = "partialbigrasp-data", about = "DG16M-style dual-arm grasp dataset generator")]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Generate procedural objects with grasps, pairs, force labels and views.
    Generate {
        /// Output directory (created).
        #[arg(long)]
        out: PathBuf,
        /// A named recipe that fixes objects, categories, views and seed:
        /// `v1` (the shipped weights' 242 objects) or `v2` (v1 + 1,260 more).
        #[arg(long)]
        recipe: Option<String>,
        /// Number of objects (categories cycle) [default: 200].
        #[arg(long)]
        objects: Option<usize>,
        /// Views per object [default: 4].
        #[arg(long)]
        views: Option<usize>,
        /// Seed: the same seed and config give the same dataset [default: 0].
        #[arg(long)]
        seed: Option<u64>,
        /// Worker threads.
        #[arg(long, default_value_t = 2)]
        threads: usize,
        /// Comma-separated categories (default: all).
        #[arg(long)]
        categories: Option<String>,
        /// JSON file with a (partial) GenConfig overriding the defaults.
        #[arg(long)]
        config: Option<PathBuf>,
        /// Real meshes (OBJ/STL) to add as objects, after the procedural ones.
        #[arg(long, num_args = 1..)]
        meshes: Vec<PathBuf>,
        /// Unit of the meshes: m, cm, mm or auto (by size).
        #[arg(long, default_value = "auto")]
        mesh_unit: String,
        /// Build only shard `i` of `n` (objects with index mod n = i, 0-based)
        /// and write `shards/shard-i-of-n.json` instead of `dataset.json`;
        /// `merge` assembles the manifest once every shard is done.
        #[arg(long)]
        shard: Option<String>,
    },
    /// Assemble `dataset.json` from the shard files of `generate --shard`.
    Merge {
        /// Dataset directory holding `shards/` and `objects/`.
        #[arg(long)]
        out: PathBuf,
    },
    /// Draw one view of an object with its cloud and a few positive / negative pairs.
    Show {
        /// Object directory (with object.json).
        #[arg(long)]
        object: PathBuf,
        /// View index.
        #[arg(long, default_value_t = 0)]
        view: usize,
        /// Output PNG.
        #[arg(long)]
        out: PathBuf,
        /// Pairs of each kind to draw.
        #[arg(long, default_value_t = 3)]
        pairs: usize,
    },
}

fn main() -> Result<()> {
    match Cli::parse().cmd {
        Cmd::Generate { out, recipe, objects, views, seed, threads, categories, config, meshes, mesh_unit, shard } => {
            let cfg: GenConfig = match config {
                Some(p) => serde_json::from_str(&std::fs::read_to_string(&p).with_context(|| format!("reading {}", p.display()))?)
                    .with_context(|| format!("parsing {} as a generation config", p.display()))?,
                None => GenConfig::default(),
            };
            cfg.gripper.validate().map_err(anyhow::Error::msg)?;
            let mut plan = match recipe {
                Some(r) => {
                    if objects.is_some() || views.is_some() || seed.is_some() || categories.is_some() {
                        bail!("--recipe {r} fixes --objects, --views, --seed and --categories; drop them");
                    }
                    Plan::recipe(&r)?
                }
                None => {
                    let cats: Vec<String> = match categories {
                        Some(s) => s.split(',').map(|c| c.trim().to_string()).filter(|c| !c.is_empty()).collect(),
                        None => CATEGORIES.iter().map(|c| c.to_string()).collect(),
                    };
                    let count = if cats.is_empty() { 0 } else { objects.unwrap_or(200) };
                    Plan {
                        recipe: "custom".into(),
                        blocks: vec![Block { count, categories: cats }],
                        views: views.unwrap_or(4),
                        seed: seed.unwrap_or(0),
                        meshes: Vec::new(),
                    }
                }
            };
            plan.meshes = meshes.iter().map(|m| m.display().to_string()).collect();
            plan.validate()?;
            let shard = shard.as_deref().map(Shard::parse).transpose()?;
            generate(&out, &plan, threads, &mesh_unit, &cfg, shard)
        }
        Cmd::Merge { out } => merge(&out),
        Cmd::Show { object, view, out, pairs } => partialbigrasp_data::show::show(&object, view, &out, pairs),
    }
}

fn generate(out: &Path, plan: &Plan, threads: usize, unit: &str, cfg: &GenConfig, shard: Option<Shard>) -> Result<()> {
    std::fs::create_dir_all(out.join("objects")).with_context(|| format!("creating {}", out.display()))?;
    // import meshes up front so a bad file fails before hours of work
    let mut mesh_sources = Vec::new();
    for m in &plan.meshes {
        let (verts, tris) = partialbigrasp_data::mesh_import::load(Path::new(m), unit).with_context(|| format!("importing {m}"))?;
        mesh_sources.push((m.clone(), verts, tris));
    }
    let n_proc = plan.n_procedural();
    let jobs: Vec<usize> = (0..plan.total()).filter(|&i| shard.is_none_or(|s| s.owns(i))).collect();
    let total = jobs.len();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads.max(1)).build()?;
    let pb = ProgressBar::new(total as u64);
    // without a terminal the bar is hidden: print a line every ~5 % instead
    let tty = std::io::IsTerminal::is_terminal(&std::io::stderr());
    let done = std::sync::atomic::AtomicUsize::new(0);
    let step = (total / 20).max(1);
    pb.set_style(ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {pos}/{len} objects, eta {eta} {msg}")?.progress_chars("=> "));
    let t0 = Instant::now();
    let results: Vec<Result<ObjectSummary>> = pool.install(|| {
        jobs.par_iter()
            .map(|&i| {
                let id = Plan::id(i);
                let source = match plan.category(i) {
                    Some(cat) => {
                        let mut r = Rng::new(plan.seed, 0xC0FFEE + i as u64);
                        Source::Prims { category: cat.to_string(), prims: build(cat, &mut r).map_err(anyhow::Error::msg)? }
                    }
                    None => {
                        let (path, verts, tris) = mesh_sources[i - n_proc].clone();
                        Source::Mesh { category: "mesh".into(), path, verts, tris }
                    }
                };
                let r = generate_object(&id, &out.join("objects").join(&id), source, plan.views, plan.seed, i as u64, cfg);
                pb.inc(1);
                let k = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                if !tty && (k % step == 0 || k == total) {
                    eprintln!("{k}/{total} objects, {:.0} s", t0.elapsed().as_secs_f32());
                }
                if let Ok(s) = &r {
                    pb.set_message(format!("last: {} {} grasps {} pairs", s.category, s.n_grasps, s.n_pairs));
                }
                r
            })
            .collect()
    });
    pb.finish();
    let mut summaries = Vec::new();
    for r in results {
        summaries.push(r?);
    }
    let secs = t0.elapsed().as_secs_f32();
    match shard {
        Some(s) => {
            let path = out.join(s.file_name());
            std::fs::create_dir_all(path.parent().expect("shards/"))?;
            let doc = json!({
                "format": "partialbigrasp-data shard v1",
                "shard": s, "plan": plan, "config": cfg, "threads": threads,
                "objects": summaries, "seconds": secs,
            });
            std::fs::write(&path, serde_json::to_string_pretty(&doc)?)?;
            println!("shard {}/{}: {} objects in {secs:.0} s -> {}", s.index, s.count, summaries.len(), path.display());
            Ok(())
        }
        None => write_manifest(out, plan, cfg, json!(threads), &summaries, secs),
    }
}

/// `dataset.json`: the plan, the config, seeded splits, per-object summaries, statistics.
fn write_manifest(
    out: &Path,
    plan: &Plan,
    cfg: &GenConfig,
    threads: serde_json::Value,
    summaries: &[ObjectSummary],
    secs: f32,
) -> Result<()> {
    let ids: Vec<String> = summaries.iter().map(|s| s.id.clone()).collect();
    let (train, val, test) = plan.splits(&ids);
    let stats = stats(summaries, secs);
    let manifest = json!({
        "format": "partialbigrasp-data v1",
        "recipe": plan.recipe, "blocks": plan.blocks, "meshes": plan.meshes,
        "seed": plan.seed, "views_per_object": plan.views, "threads": threads,
        "config": cfg,
        "splits": {"train": train, "val": val, "test": test},
        "objects": summaries,
        "stats": stats,
    });
    std::fs::write(out.join("dataset.json"), serde_json::to_string_pretty(&manifest)?)?;
    println!("{}", serde_json::to_string_pretty(&stats)?);
    Ok(())
}

#[derive(serde::Deserialize)]
struct ShardFile {
    shard: Shard,
    plan: Plan,
    config: serde_json::Value,
    threads: usize,
    objects: Vec<ObjectSummary>,
    seconds: f32,
}

fn merge(out: &Path) -> Result<()> {
    let dir = out.join("shards");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .with_context(|| format!("reading {} (run generate --shard first)", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    files.sort();
    let mut shards: Vec<ShardFile> = Vec::new();
    for f in &files {
        let s: ShardFile = serde_json::from_str(&std::fs::read_to_string(f).with_context(|| format!("reading {}", f.display()))?)
            .with_context(|| format!("parsing {}", f.display()))?;
        shards.push(s);
    }
    let Some(first) = shards.first() else { bail!("{}: no shard files", dir.display()) };
    let n = first.shard.count;
    for (s, f) in shards.iter().zip(&files) {
        if s.shard.count != n {
            bail!("{}: shard of {} but {} is of {n}", f.display(), s.shard.count, files[0].display());
        }
        if s.plan != first.plan || s.config != first.config {
            bail!("{}: built with another plan or config than {}", f.display(), files[0].display());
        }
    }
    let missing: Vec<usize> = (0..n).filter(|k| !shards.iter().any(|s| s.shard.index == *k)).collect();
    if !missing.is_empty() {
        bail!("shards {missing:?} of {n} are missing in {}", dir.display());
    }
    let mut summaries: Vec<ObjectSummary> = shards.iter().flat_map(|s| s.objects.clone()).collect();
    summaries.sort_by(|a, b| a.id.cmp(&b.id));
    let want: Vec<String> = (0..first.plan.total()).map(Plan::id).collect();
    let got: Vec<&String> = summaries.iter().map(|s| &s.id).collect();
    if got.len() != want.len() || got.iter().zip(&want).any(|(a, b)| *a != b) {
        bail!("the shards hold {} objects, the plan {}: a shard was built from another plan or twice", got.len(), want.len());
    }
    let cfg: GenConfig = serde_json::from_value(first.config.clone())?;
    let secs = shards.iter().map(|s| s.seconds).fold(0.0, f32::max);
    let threads = json!(shards.iter().map(|s| s.threads).collect::<Vec<_>>());
    write_manifest(out, &first.plan, &cfg, threads, &summaries, secs)
}

fn stats(s: &[ObjectSummary], secs: f32) -> serde_json::Value {
    let n = s.len().max(1) as f32;
    let grasps: usize = s.iter().map(|x| x.n_grasps).sum();
    let pairs: usize = s.iter().map(|x| x.n_pairs).sum();
    let fc: usize = s.iter().map(|x| x.n_pairs_fc).sum();
    let hull: usize = s.iter().map(|x| x.n_pairs_hull).sum();
    let pts: Vec<usize> = s.iter().flat_map(|x| x.points_per_view.clone()).collect();
    let vis: usize = s.iter().flat_map(|x| x.visible_pairs_per_view.clone()).sum();
    let nv = pts.len().max(1) as f32;
    json!({
        "objects": s.len(),
        "objects_without_grasps": s.iter().filter(|x| x.n_grasps == 0).count(),
        "grasps_per_object": grasps as f32 / n,
        "pairs_per_object": pairs as f32 / n,
        "fc_positive_fraction": fc as f32 / pairs.max(1) as f32,
        "hull_fc_fraction": hull as f32 / pairs.max(1) as f32,
        "points_per_view_mean": pts.iter().sum::<usize>() as f32 / nv,
        "points_per_view_min": pts.iter().min().copied().unwrap_or(0),
        "points_per_view_max": pts.iter().max().copied().unwrap_or(0),
        "visible_pairs_per_view": vis as f32 / nv,
        "seconds_per_object_mean": s.iter().map(|x| x.seconds).sum::<f32>() / n,
        "total_seconds": secs,
    })
}
