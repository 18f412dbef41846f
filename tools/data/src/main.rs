//! `partialbigrasp-data`: generate a DG16M-style dual-arm grasp dataset,
//! import real meshes, and draw a view with its labels.

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use partialbigrasp_data::dataset::{generate_object, GenConfig, ObjectSummary, Source};
use partialbigrasp_data::objects::{build, CATEGORIES};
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
        /// Number of objects (categories cycle).
        #[arg(long, default_value_t = 200)]
        objects: usize,
        /// Views per object.
        #[arg(long, default_value_t = 4)]
        views: usize,
        /// Seed: the same seed and config give the same dataset.
        #[arg(long, default_value_t = 0)]
        seed: u64,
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
        Cmd::Generate { out, objects, views, seed, threads, categories, config, meshes, mesh_unit } => {
            let cfg: GenConfig = match config {
                Some(p) => serde_json::from_str(&std::fs::read_to_string(&p).with_context(|| format!("reading {}", p.display()))?)
                    .with_context(|| format!("parsing {} as a generation config", p.display()))?,
                None => GenConfig::default(),
            };
            cfg.gripper.validate().map_err(anyhow::Error::msg)?;
            let cats: Vec<String> = match categories {
                Some(s) => s.split(',').map(|c| c.trim().to_string()).filter(|c| !c.is_empty()).collect(),
                None => CATEGORIES.iter().map(|c| c.to_string()).collect(),
            };
            for c in &cats {
                if !CATEGORIES.contains(&c.as_str()) {
                    bail!("unknown category {c:?}; known: {}", CATEGORIES.join(", "));
                }
            }
            generate(&out, objects, views, seed, threads, &cats, &meshes, &mesh_unit, &cfg)
        }
        Cmd::Show { object, view, out, pairs } => partialbigrasp_data::show::show(&object, view, &out, pairs),
    }
}

#[allow(clippy::too_many_arguments)]
fn generate(
    out: &Path,
    n: usize,
    views: usize,
    seed: u64,
    threads: usize,
    cats: &[String],
    meshes: &[PathBuf],
    unit: &str,
    cfg: &GenConfig,
) -> Result<()> {
    if cats.is_empty() && meshes.is_empty() {
        bail!("nothing to generate: no categories and no meshes");
    }
    std::fs::create_dir_all(out.join("objects")).with_context(|| format!("creating {}", out.display()))?;
    // import meshes up front so a bad file fails before hours of work
    let mut mesh_sources = Vec::new();
    for m in meshes {
        let (verts, tris) = partialbigrasp_data::mesh_import::load(m, unit).with_context(|| format!("importing {}", m.display()))?;
        mesh_sources.push((m.display().to_string(), verts, tris));
    }
    let total = if cats.is_empty() { 0 } else { n } + mesh_sources.len();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads.max(1)).build()?;
    let pb = ProgressBar::new(total as u64);
    // without a terminal the bar is hidden: print a line every ~5 % instead
    let tty = std::io::IsTerminal::is_terminal(&std::io::stderr());
    let done = std::sync::atomic::AtomicUsize::new(0);
    let step = (total / 20).max(1);
    pb.set_style(ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {pos}/{len} objects, eta {eta} {msg}")?.progress_chars("=> "));
    let t0 = Instant::now();
    let jobs: Vec<usize> = (0..total).collect();
    let n_proc = if cats.is_empty() { 0 } else { n };
    let results: Vec<Result<ObjectSummary>> = pool.install(|| {
        jobs.par_iter()
            .map(|&i| {
                let id = format!("obj_{i:05}");
                let source = if i < n_proc {
                    let cat = &cats[i % cats.len()];
                    let mut r = Rng::new(seed, 0xC0FFEE + i as u64);
                    Source::Prims { category: cat.clone(), prims: build(cat, &mut r).map_err(anyhow::Error::msg)? }
                } else {
                    let (path, verts, tris) = mesh_sources[i - n_proc].clone();
                    Source::Mesh { category: "mesh".into(), path, verts, tris }
                };
                let r = generate_object(&id, &out.join("objects").join(&id), source, views, seed, i as u64, cfg);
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
    // seeded splits by object: 80 / 10 / 10
    let mut ids: Vec<String> = summaries.iter().map(|s| s.id.clone()).collect();
    Rng::new(seed, 0x5B117).shuffle(&mut ids);
    let n_val = (ids.len() as f32 * 0.1).round() as usize;
    let n_test = n_val;
    let test: Vec<String> = ids[..n_test].to_vec();
    let val: Vec<String> = ids[n_test..n_test + n_val].to_vec();
    let mut train: Vec<String> = ids[n_test + n_val..].to_vec();
    train.sort();
    let (mut val, mut test) = (val, test);
    val.sort();
    test.sort();
    let stats = stats(&summaries, secs);
    let manifest = json!({
        "format": "partialbigrasp-data v1",
        "seed": seed, "views_per_object": views, "threads": threads,
        "config": cfg,
        "splits": {"train": train, "val": val, "test": test},
        "objects": summaries,
        "stats": stats,
    });
    std::fs::write(out.join("dataset.json"), serde_json::to_string_pretty(&manifest)?)?;
    println!("{}", serde_json::to_string_pretty(&stats)?);
    Ok(())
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
