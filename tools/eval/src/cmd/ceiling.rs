//! `ceiling`: the pairing ceiling, every candidate pair of each view scored on
//! the true object against the ranking (and `--dump`: the pairs for the ranker).

use super::args::{apply_overrides, ModelViews};
use anyhow::{Context, Result};
use glam::Mat4;
use partialbigrasp::geometry::se3::from_row_major;
use partialbigrasp::model::config::Pairing;
use partialbigrasp_eval::ceiling;
use partialbigrasp_eval::data::View;
use std::path::PathBuf;
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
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
}

pub fn run(a: Args) -> Result<()> {
    let Args { views, out, with, set, oracle_com, dump } = a;
    ceiling(&views, &out, &set, oracle_com, dump.as_deref())?;
    let mut views = Vec::new();
    for f in std::iter::once(&out).chain(&with) {
        let text = std::fs::read_to_string(f).with_context(|| format!("reading {}", f.display()))?;
        views.extend(text.lines().filter_map(|l| serde_json::from_str::<ceiling::CeilingView>(l).ok()));
    }
    print!("{}", ceiling::table(&views));
    Ok(())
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
