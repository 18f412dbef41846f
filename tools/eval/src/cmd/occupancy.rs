//! `occupancy`: the global occupancy on a grid over each view's scene cube.

use super::args::ModelViews;
use anyhow::{bail, Result};
use partialbigrasp_eval::data::View;
use std::path::PathBuf;
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    views: ModelViews,
    /// Grid points per axis.
    #[arg(long, default_value_t = 32)]
    grid: usize,
    #[arg(long)]
    out: PathBuf,
}

pub fn run(a: Args) -> Result<()> {
    let Args { views, grid, out } = a;
    occupancy_grid(&views, grid, &out)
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
