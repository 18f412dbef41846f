//! `ceiling`: the pairing ceiling, every candidate pair of each view scored on
//! the true object against the ranking (and `--dump`: the pairs for the ranker).

use super::args::{apply_overrides, ModelViews};
use anyhow::{Context, Result};
use glam::Mat4;
use partialbigrasp::geometry::se3::from_row_major;
use partialbigrasp::model::config::{InferenceConfig, Pairing};
use partialbigrasp::Engine;
use partialbigrasp_eval::ceiling;
use partialbigrasp_eval::data::{Object, View};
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
    /// `FILE` gets `partialbigrasp_data::pair_dump::FLOATS` little-endian f32 per pair, `FILE.jsonl`
    /// one line per view (object, category, view, pairs, centre-of-mass estimate).
    /// Ranks by `pairing = physics` whatever the model ships: the score column is
    /// the physics score the ranker reads.
    #[arg(long)]
    dump: Option<PathBuf>,
    /// Also, once per object, the ceiling of grasps sampled on the true solid
    /// (`ceiling::truth_ceiling`) into `OUT.truth.jsonl`, and its table.
    #[arg(long)]
    truth: bool,
}

pub fn run(a: Args) -> Result<()> {
    let Args { views, out, with, set, oracle_com, dump, truth } = a;
    ceiling(&views, &out, &set, oracle_com, dump.as_deref(), truth)?;
    print_table(std::iter::once(&out).chain(&with))?;
    if truth {
        print_table(&[truth_path(&out)])?;
    }
    Ok(())
}

/// Where the truth ceiling of the records in `out` goes: `OUT.truth.jsonl`.
pub(crate) fn truth_path(out: &std::path::Path) -> PathBuf {
    out.with_extension("truth.jsonl")
}

/// The truth ceiling of `obj` ([`ceiling::truth_ceiling`], seeded by its id), appended to
/// [`truth_path`] of `out` unless the object is there already.
pub(crate) fn truth_one(obj: &Object, min_dist: f32, out: &std::path::Path) -> Result<()> {
    let path = truth_path(out);
    if ceiling_done(&path).iter().any(|(o, _)| *o == obj.id) {
        return Ok(());
    }
    // seeded by the object's id (FNV-1a), so a mesh or object gets the same grasps in every run
    let seed = obj.id.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ b as u64).wrapping_mul(0x100_0000_01b3));
    let c = ceiling::truth_ceiling(obj, 0, seed, min_dist);
    eprintln!(
        "{} ({}) truth: {} sampled grasps, {} close, {} free, {} pairs, {} FC, {} FC ∧ free",
        obj.id, c.category, c.grasps, c.closed, c.collision_free, c.pairs, c.fc, c.fc_free
    );
    use std::io::Write;
    let mut f = std::fs::OpenOptions::new().create(true).append(true).open(&path)?;
    writeln!(f, "{}", serde_json::to_string(&c)?)?;
    Ok(())
}

/// Append one view's pairs to the dump `path` (layout: `partialbigrasp_data::pair_dump`).
fn dump_pairs(path: &std::path::Path, obj: &Object, view: usize, r: &partialbigrasp::GraspResult, labels: &[(bool, bool)]) -> Result<()> {
    use partialbigrasp_data::pair_dump::{append, DumpGrasp, DumpPair, Header};
    let grasp = |g: &partialbigrasp::Grasp| DumpGrasp {
        rot: [0, 1, 2].map(|i| [g.pose[i][0], g.pose[i][1], g.pose[i][2]]),
        t: [0, 1, 2].map(|i| g.pose[i][3]),
        width: g.width,
        graspability: g.graspability,
        candidate: g.contact_index as u32,
        cloud: Some([g.cloud_hits as u32, g.cloud_between as u32]),
    };
    let pairs: Vec<DumpPair> = r
        .pairs
        .iter()
        .zip(labels)
        .map(|(p, l)| DumpPair { a: grasp(&p.a), b: grasp(&p.b), score: p.score, fc: l.0, fc_free: l.1 })
        .collect();
    let com = r.com.as_ref();
    let head = Header {
        object: obj.id.clone(),
        category: obj.category.clone(),
        view,
        pairs: pairs.len(),
        floats: partialbigrasp_data::pair_dump::FLOATS,
        com: com.map(|c| c.xy),
        com_fallback: com.map(|c| c.fallback),
        true_com: obj.com.to_array(),
    };
    append(path, &head, &pairs).with_context(|| format!("appending to the dump {}", path.display()))
}

/// The settings of a ceiling run: the model's own, with every candidate pair
/// kept and no pair filtered (`refine` is `none` from the caller), ranked by
/// the model's pairing, or by `physics` with `dump` (the ranker's input).
pub(crate) fn ceiling_options(o: InferenceConfig, set: &[String], dump: bool) -> Result<InferenceConfig> {
    let mut o = apply_overrides(o, set)?;
    if dump && o.pairing != Pairing::Physics {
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
    Ok(o)
}

/// One view's ceiling: every candidate pair of `cloud` scored on `obj`, one
/// line in the log and one record appended to `out`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn ceiling_one(
    engine: &Engine,
    o: &InferenceConfig,
    obj: &Object,
    cloud: &[[f32; 3]],
    v: usize,
    oracle_com: bool,
    dump: Option<&std::path::Path>,
    out: &std::path::Path,
    t0: Instant,
) -> Result<ceiling::CeilingView> {
    let r = engine.grasp(cloud, Some(o))?;
    let pairs: Vec<(f32, Mat4, Mat4)> = r.pairs.iter().map(|p| (p.score, from_row_major(p.a.pose), from_row_major(p.b.pose))).collect();
    let (labels, outcomes) = ceiling::pair_labels(obj, &pairs);
    let mut c = ceiling::ceiling_from_labels(obj, v, &pairs, &labels, &outcomes);
    // each distinct grasp's outcome (labelled once, above) beside the engine's own figures for it
    let mut seen = std::collections::HashSet::new();
    let figures: Vec<(ceiling::GraspOutcome, [f32; 2])> = r
        .pairs
        .iter()
        .flat_map(|p| [&p.a, &p.b])
        .filter_map(|g| {
            let k = ceiling::grasp_key(&from_row_major(g.pose));
            seen.insert(k).then(|| (outcomes[&k], [g.max_outer_occupancy, g.cloud_hits as f32]))
        })
        .collect();
    [c.fingers_auc_outer_occ, c.fingers_auc_cloud_hits] = ceiling::fingers_separation(&figures);
    if let Some(path) = dump {
        dump_pairs(path, obj, v, &r, &labels)?;
    }
    c.ranking = format!("{:?}{}", o.pairing, if oracle_com { " (true centre of mass)" } else { "" }).to_lowercase();
    eprintln!(
        "{} ({}) view {v}: {} grasps, {} close, {} pairs, {} FC, ranking p@100 {:.2}, best {:.2} (elapsed {:.0} s)",
        obj.id,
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
    Ok(c)
}

/// The (object, view) keys already in the ceiling records of `out`.
pub(crate) fn ceiling_done(out: &std::path::Path) -> std::collections::HashSet<(String, usize)> {
    let mut done = std::collections::HashSet::new();
    if let Ok(text) = std::fs::read_to_string(out) {
        for v in text.lines().filter_map(|l| serde_json::from_str::<ceiling::CeilingView>(l).ok()) {
            done.insert((v.object, v.view));
        }
    }
    done
}

/// Print the ceiling table of the records in `files`.
pub(crate) fn print_table<'a>(files: impl IntoIterator<Item = &'a PathBuf>) -> Result<()> {
    let mut views = Vec::new();
    for f in files {
        let text = std::fs::read_to_string(f).with_context(|| format!("reading {}", f.display()))?;
        views.extend(text.lines().filter_map(|l| serde_json::from_str::<ceiling::CeilingView>(l).ok()));
    }
    print!("{}", ceiling::table(&views));
    Ok(())
}

/// `ceiling`: every candidate pair of every view, scored on the true object.
fn ceiling(
    views: &ModelViews,
    out: &std::path::Path,
    set: &[String],
    oracle_com: bool,
    dump: Option<&std::path::Path>,
    truth: bool,
) -> Result<()> {
    let (ds, ids, nv, engine, o) = views.open("the ceiling")?;
    let mut o = ceiling_options(o, set, dump.is_some())?;
    let done = ceiling_done(out);
    let t0 = Instant::now();
    for id in &ids {
        let obj = ds.object(id)?;
        if truth {
            truth_one(&obj, o.min_pair_distance, out)?;
        }
        for v in 0..nv {
            if done.contains(&(id.clone(), v)) {
                continue;
            }
            let view = View::load(&ds.root.join("objects").join(id), v)?;
            if oracle_com {
                o.physics.com = Some(obj.com.to_array());
            }
            ceiling_one(&engine, &o, &obj, &view.cloud, v, oracle_com, dump, out, t0)?;
        }
    }
    Ok(())
}
