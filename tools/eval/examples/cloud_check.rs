//! How much of the collision rate (PC) the observed cloud can see: the engine's
//! returned pairs (validation off), each grasp's count of observed points
//! inside its open gripper's boxes (shrunk by a margin) and inside its closing
//! region, against its outcome on the true object; then the pipeline's last
//! step re-applied offline with a cloud check beside the occupancy check.
//!
//! ```sh
//! cargo run --release -p partialbigrasp-eval --example cloud_check -- /work/data/partialbigrasp-v1 val 24 none
//! ```
use std::collections::HashMap;

use anyhow::Result;
use glam::{DVec3, Mat4, Vec3};
use partialbigrasp::model::config::Refine;
use partialbigrasp::{DeviceChoice, Engine};
use partialbigrasp_data::force::{force_test, Contact};
use partialbigrasp_data::grasps::{close_on, gripper_collides, swept_boxes};
use partialbigrasp_eval::data::{Dataset, View};
use partialbigrasp_eval::score::in_closing_region;

/// The shipped validation's max outer occupancy.
const MAX_OUTER: f32 = 0.3;
const MARGINS: [f32; 4] = [-0.004, -0.002, 0.0, 0.002];

struct G {
    pc: bool,
    truth: Option<([Vec3; 2], [Vec3; 2])>,
    /// Cloud points inside the boxes, per margin.
    hits: [usize; MARGINS.len()],
    inner: usize,
    outer_occ: f32,
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let ds = Dataset::open(std::path::Path::new(args.get(1).map(String::as_str).unwrap_or("/work/data/partialbigrasp-v1")))?;
    let split = args.get(2).map(String::as_str).unwrap_or("val");
    let n_obj: usize = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(24);
    let refine = args.get(4).map(String::as_str).unwrap_or("none");
    let model = args.get(5).map(String::as_str).unwrap_or("weights/default");
    let engine = Engine::new(std::path::Path::new(model), DeviceChoice::Cpu)?;
    let mut o = engine.config().inference.clone();
    o.refine = match refine {
        "local" => Refine::Local,
        "global" => Refine::Global,
        _ => Refine::None,
    };
    let nout = o.physics.k_pairs.max(o.k_pairs);
    o.n_pairs_out = nout;
    o.max_outer_occ = f32::INFINITY;
    o.min_inner_occ = f32::NEG_INFINITY;
    let gcfg = engine.config().gripper;
    let boxes: Vec<_> = MARGINS
        .iter()
        .map(|&m| {
            swept_boxes(&gcfg, 0.0)
                .into_iter()
                .map(|(p, c)| (p, (c.half_extents + Vec3::splat(m)).max(Vec3::splat(1e-4))))
                .collect::<Vec<_>>()
        })
        .collect();
    // the evaluator's PC boxes (open gripper, no margin)
    let open_boxes = swept_boxes(&gcfg, 0.0);
    // per view: pairs (score, ga, gb) and the grasps
    let mut views: Vec<(Vec<(f32, usize, usize)>, Vec<G>, Vec<bool>)> = Vec::new();
    for id in ds.split(split)?.iter().take(n_obj) {
        let obj = ds.object(id)?;
        let view = View::load(&ds.root.join("objects").join(id), 0)?;
        let r = engine.grasp(&view.cloud, Some(&o))?;
        let mut key_of: HashMap<[u32; 16], usize> = HashMap::new();
        let mut gs: Vec<G> = Vec::new();
        let mut pairs = Vec::new();
        for p in &r.pairs {
            let mut ids = [0usize; 2];
            for (e, g) in [&p.a, &p.b].into_iter().enumerate() {
                let m = Mat4::from_cols_array_2d(&g.pose).transpose();
                let key: [u32; 16] = m.to_cols_array().map(f32::to_bits);
                ids[e] = *key_of.entry(key).or_insert_with(|| {
                    let inv = m.inverse();
                    let local: Vec<Vec3> = view.cloud.iter().map(|c| inv.transform_point3(Vec3::from(*c))).collect();
                    let hits = [0, 1, 2, 3].map(|k| {
                        local
                            .iter()
                            .filter(|q| {
                                boxes[k].iter().any(|(bp, h)| {
                                    let d = *q - bp.translation;
                                    d.x.abs() <= h.x && d.y.abs() <= h.y && d.z.abs() <= h.z
                                })
                            })
                            .count()
                    });
                    let inner = view.cloud.iter().filter(|c| in_closing_region(&gcfg, inv, Vec3::from(**c))).count();
                    gs.push(G {
                        pc: gripper_collides(&obj.solid, &open_boxes, m, false),
                        truth: close_on(&obj.solid, m, &gcfg),
                        hits,
                        inner,
                        outer_occ: g.max_outer_occupancy,
                    });
                    gs.len() - 1
                });
            }
            pairs.push((p.score, ids[0], ids[1]));
        }
        let fc_of = |a: usize, b: usize| match (gs[a].truth, gs[b].truth) {
            (Some((pa, na)), Some((pb, nb))) => {
                let c = |p: Vec3, n: Vec3| Contact { p: p.as_dvec3(), n: n.as_dvec3() };
                let contacts = [c(pa[0], na[0]), c(pa[1], na[1]), c(pb[0], nb[0]), c(pb[1], nb[1])];
                force_test(&contacts, DVec3::from(obj.com.as_dvec3()), obj.mass as f64, &obj.force).pass
            }
            _ => false,
        };
        let fcs: Vec<bool> = pairs.iter().map(|&(_, a, b)| fc_of(a, b)).collect();
        eprintln!("{id}: {} pairs, {} grasps", pairs.len(), gs.len());
        views.push((pairs, gs, fcs));
    }
    // per-grasp detection of PC
    println!("grasp-level: PC grasps detected by cloud hits > t (margin)");
    let all: Vec<&G> = views.iter().flat_map(|(_, g, _)| g.iter()).collect();
    let npc = all.iter().filter(|g| g.pc).count();
    println!("grasps {} PC {} ({:.1} %)", all.len(), npc, 100.0 * npc as f64 / all.len() as f64);
    for (k, m) in MARGINS.iter().enumerate() {
        for t in [0usize, 2, 5] {
            let flagged: Vec<&&G> = all.iter().filter(|g| g.hits[k] > t).collect();
            let tp = flagged.iter().filter(|g| g.pc).count();
            println!(
                "margin {:+.3} hits>{t}: flagged {} ({:.1} % of grasps), precision {:.1} %, recall {:.1} %",
                m,
                flagged.len(),
                100.0 * flagged.len() as f64 / all.len() as f64,
                100.0 * tp as f64 / flagged.len().max(1) as f64,
                100.0 * tp as f64 / npc.max(1) as f64
            );
        }
    }
    let occ_flag = all.iter().filter(|g| !(g.outer_occ < MAX_OUTER)).count();
    let occ_tp = all.iter().filter(|g| !(g.outer_occ < MAX_OUTER) && g.pc).count();
    println!(
        "occupancy max outer >= {}: flagged {} precision {:.1} % recall {:.1} %",
        MAX_OUTER,
        occ_flag,
        100.0 * occ_tp as f64 / occ_flag.max(1) as f64,
        100.0 * occ_tp as f64 / npc.max(1) as f64
    );
    let closed_in = |min_in: usize| {
        let f: Vec<&&G> = all.iter().filter(|g| g.inner >= min_in).collect();
        let c = f.iter().filter(|g| g.truth.is_some()).count();
        (f.len(), 100.0 * c as f64 / f.len().max(1) as f64)
    };
    let c_all = all.iter().filter(|g| g.truth.is_some()).count();
    println!("closing on the object: all {:.1} %", 100.0 * c_all as f64 / all.len() as f64);
    for mi in [1usize, 3, 10] {
        let (n, s) = closed_in(mi);
        println!("  with >= {mi} cloud points in the closing region: {n} grasps, closing {s:.1} %");
    }
    // pipeline's last step offline
    println!("\n| filter | views with pairs | pairs | FC % | PC % | closed % | scene success % |\n|---|---|---|---|---|---|---|");
    let mut rows: Vec<(String, Box<dyn Fn(&G) -> bool>)> =
        vec![("none".into(), Box::new(|_g: &G| true)), ("occ < 0.3 (shipped)".into(), Box::new(|g: &G| g.outer_occ < 0.3))];
    for (k, m) in MARGINS.iter().enumerate() {
        for t in [0usize, 1, 3] {
            rows.push((
                format!("occ < 0.3, cloud hits <= {t} (margin {m:+.3})"),
                Box::new(move |g: &G| g.outer_occ < 0.3 && g.hits[k] <= t),
            ));
            rows.push((format!("cloud hits <= {t} (margin {m:+.3})"), Box::new(move |g: &G| g.hits[k] <= t)));
        }
    }
    for mi in [1usize, 3] {
        rows.push((
            format!("occ < 0.3, hits <= 0 (-0.002), inner >= {mi}"),
            Box::new(move |g: &G| g.outer_occ < 0.3 && g.hits[1] == 0 && g.inner >= mi),
        ));
        rows.push((format!("hits <= 0 (-0.002), inner >= {mi}"), Box::new(move |g: &G| g.hits[1] == 0 && g.inner >= mi)));
    }
    for (name, keep) in &rows {
        let (mut vw, mut np, mut nfc, mut npc, mut ncl, mut ss) = (0usize, 0usize, 0usize, 0usize, 0usize, 0.0f64);
        for (pairs, g, fc) in &views {
            let mut kept: Vec<(f32, usize)> =
                pairs.iter().enumerate().filter(|(_, p)| keep(&g[p.1]) && keep(&g[p.2])).map(|(i, p)| (p.0, i)).collect();
            kept.sort_by(|a, b| b.0.total_cmp(&a.0));
            kept.truncate(100);
            if kept.is_empty() {
                continue;
            }
            vw += 1;
            let mut good = 0;
            for &(_, i) in &kept {
                let (_, a, b) = pairs[i];
                let pc = g[a].pc || g[b].pc;
                let cl = g[a].truth.is_some() && g[b].truth.is_some();
                np += 1;
                nfc += fc[i] as usize;
                npc += pc as usize;
                ncl += cl as usize;
                good += (fc[i] && !pc) as usize;
            }
            ss += good as f64 / kept.len() as f64;
        }
        let pct = |x: usize| 100.0 * x as f64 / np.max(1) as f64;
        println!("| {name} | {vw} | {np} | {:.1} | {:.1} | {:.1} | {:.2} |", pct(nfc), pct(npc), pct(ncl), 100.0 * ss / views.len() as f64);
    }
    Ok(())
}
