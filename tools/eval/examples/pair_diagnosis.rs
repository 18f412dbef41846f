//! Where the physics pair score loses against the ceiling (issue 10): every
//! candidate pair of a view (as `partialbigrasp-eval ceiling`), ranked by the
//! engine's force-test solver (`cpu::pair_physics::solve`, true centre of mass)
//! on contacts and normals from different sources, each ranking's top-100
//! precision against the ceiling's label (Clarabel on the true closing contacts).
//!
//! ```sh
//! cargo run --release -p partialbigrasp-eval --example pair_diagnosis -- /work/data/partialbigrasp-v1 val 24
//! ```
use std::collections::HashMap;

use anyhow::Result;
use glam::{DVec3, Mat4, Vec3};
use partialbigrasp::kernels::pair_physics::{solve, PairPhysicsParams};
use partialbigrasp::{DeviceChoice, Engine};
use partialbigrasp_data::force::{force_test, Contact};
use partialbigrasp_data::grasps::close_on;
use partialbigrasp_eval::data::{Dataset, View};

/// A grasp's predicted and true contacts.
struct G {
    pred: [Vec3; 2],
    b: Vec3,
    truth: Option<([Vec3; 2], [Vec3; 2])>,
    /// Cloud normal at the observed contact (finger 0 or 1), facing out of the object.
    seen: Option<(usize, Vec3)>,
    /// 2 cm-radius cloud normals at each contact within 5 mm of the cloud, facing its finger.
    own: [Option<Vec3>; 2],
}

fn pca_normal(cloud: &[[f32; 3]], p: Vec3, r: f32) -> Option<Vec3> {
    let nb: Vec<Vec3> = cloud.iter().map(|c| Vec3::from(*c)).filter(|c| c.distance(p) < r).collect();
    if nb.len() < 6 {
        return None;
    }
    let m = nb.iter().copied().sum::<Vec3>() / nb.len() as f32;
    let mut cov = glam::Mat3::ZERO;
    for q in &nb {
        let d = *q - m;
        cov += glam::Mat3::from_cols(d * d.x, d * d.y, d * d.z);
    }
    // smallest eigenvector by inverse power iteration on cov + εI
    let inv = (cov + glam::Mat3::IDENTITY * 1e-7).inverse();
    let mut v = Vec3::new(0.3, 0.5, 0.8).normalize();
    for _ in 0..30 {
        v = (inv * v).normalize_or_zero();
    }
    (v != Vec3::ZERO).then_some(v)
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let ds = Dataset::open(std::path::Path::new(args.get(1).map(String::as_str).unwrap_or("/work/data/partialbigrasp-v1")))?;
    let split = args.get(2).map(String::as_str).unwrap_or("val");
    let n_obj: usize = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(24);
    let engine = Engine::new(std::path::Path::new("weights/default"), DeviceChoice::Cpu)?;
    let mut o = engine.config().inference.clone();
    o.refine = partialbigrasp::model::config::Refine::None;
    let all = o.n_candidates * (o.n_candidates - 1) / 2;
    o.k_pairs = all;
    o.n_pairs_out = all;
    o.max_outer_occ = f32::INFINITY;
    o.min_inner_occ = f32::NEG_INFINITY;
    let (cfg, w) = partialbigrasp::pipeline::load_dir(std::path::Path::new("weights/default"))?;
    let net = partialbigrasp::model::Net::new(partialbigrasp::backend::CpuBackend, &cfg, &w)?;
    let names = [
        "A pred contacts, normals ∓b",
        "B true contacts, normals ∓b",
        "C true contacts, true normals",
        "D pred contacts, true normals",
        "F pred contacts, cloud normal at the seen one",
        "G A, pairs with a non-closing grasp last",
        "H B, pairs with a non-closing grasp last",
        "E pred contacts, global-field normals h 2 cm",
        "E4 pred contacts, global-field normals h 4 cm",
        "F2 pred contacts, cloud normal at the seen one (2 cm), the other parallel",
        "F3 as F2, both contacts' own cloud normal when seen",
        "best",
    ];
    let mut sums = vec![0.0f64; names.len()];
    let mut views = 0;
    let depth = engine.config().gripper.depth;
    for id in ds.split(split)?.iter().take(n_obj) {
        let obj = ds.object(id)?;
        let view = View::load(&ds.root.join("objects").join(id), 0)?;
        let r = engine.grasp(&view.cloud, Some(&o))?;
        // the engine's global encoding, replicated: resample, normalize by the bbox centre
        let pts = partialbigrasp::pipeline::resample(&view.cloud, o.n_points, o.seed);
        let (mut lo, mut hi) = (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN));
        for p in &pts {
            lo = lo.min(Vec3::from(*p));
            hi = hi.max(Vec3::from(*p));
        }
        let sc = 0.5 * (lo + hi);
        let size = cfg.scene_size;
        let norm: Vec<f32> = pts.iter().flat_map(|p| ((Vec3::from(*p) - sc) / size).to_array()).collect();
        use partialbigrasp::backend::Backend;
        let bk = &net.backend;
        let planes = net.global_encode(&bk.upload(&norm)?, 1, pts.len())?;
        // outward normals from the decoded occupancy's gradient at q (∓ facing fallback)
        let field_normals = |qs: &[(Vec3, Vec3)], h: f32| -> Vec<Vec3> {
            let mut probe = Vec::new();
            for (q, _) in qs {
                for a in 0..3 {
                    for sg in [1.0f32, -1.0] {
                        let mut d = Vec3::ZERO;
                        d[a] = sg * h;
                        probe.extend(((*q + d - sc) / size).to_array());
                    }
                }
            }
            let l = bk
                .read(&net.decode(partialbigrasp::model::Family::Global, &planes, &bk.upload(&probe).unwrap(), 1, probe.len() / 3).unwrap())
                .unwrap();
            qs.iter()
                .enumerate()
                .map(|(i, (_, facing))| {
                    let g = Vec3::new(l[6 * i] - l[6 * i + 1], l[6 * i + 2] - l[6 * i + 3], l[6 * i + 4] - l[6 * i + 5]);
                    let n = (-g).normalize_or_zero();
                    if n.dot(*facing) > 0.0 {
                        n
                    } else {
                        *facing
                    }
                })
                .collect()
        };
        let mut gs: HashMap<[u32; 16], G> = HashMap::new();
        let mut pairs = Vec::new();
        for p in &r.pairs {
            let mut keys = [[0u32; 16]; 2];
            for (e, g) in [&p.a, &p.b].into_iter().enumerate() {
                let m = Mat4::from_cols_array_2d(&g.pose).transpose();
                let key: [u32; 16] = m.to_cols_array().map(f32::to_bits);
                keys[e] = key;
                gs.entry(key).or_insert_with(|| {
                    let b = m.x_axis.truncate();
                    let centre = m.w_axis.truncate() + depth * m.y_axis.truncate();
                    let pred = [centre - 0.5 * g.width * b, centre + 0.5 * g.width * b];
                    let near = |q: Vec3| view.cloud.iter().map(|c| Vec3::from(*c).distance(q)).fold(f32::MAX, f32::min);
                    let e0 = if near(pred[0]) <= near(pred[1]) { 0 } else { 1 };
                    let seen = pca_normal(&view.cloud, pred[e0], 0.015).map(|n| {
                        // outward normal faces the finger: finger 0 sits at −b
                        let want = if e0 == 0 { -b } else { b };
                        (e0, if n.dot(want) >= 0.0 { n } else { -n })
                    });
                    let own = [0, 1].map(|e| {
                        let want = if e == 0 { -b } else { b };
                        (near(pred[e]) < 0.005).then(|| pca_normal(&view.cloud, pred[e], 0.02)).flatten().map(|n| {
                            if n.dot(want) >= 0.0 {
                                n
                            } else {
                                -n
                            }
                        })
                    });
                    G { pred, b, truth: close_on(&obj.solid, m, &obj.gripper), seen, own }
                });
            }
            pairs.push(keys);
        }
        let prm = PairPhysicsParams { iters: 64, mu: obj.friction, fmax: 60.0, weight: obj.mass * 9.81, tau: 1e-2, ..Default::default() };
        let com = obj.com.to_array();
        let res = |p: [Vec3; 4], n: [Vec3; 4]| solve(&p.map(|v| v.to_array()), &n.map(|v| v.to_array()), com, &prm).upper;
        let keys: Vec<[u32; 16]> = gs.keys().copied().collect();
        let qs: Vec<(Vec3, Vec3)> = keys
            .iter()
            .flat_map(|k| {
                let g = &gs[k];
                [(g.pred[0], -g.b), (g.pred[1], g.b)]
            })
            .collect();
        let fn2 = field_normals(&qs, 0.02);
        let fn4 = field_normals(&qs, 0.04);
        let slot: HashMap<[u32; 16], usize> = keys.iter().enumerate().map(|(i, k)| (*k, i)).collect();
        let mut scored: Vec<(Vec<f32>, bool)> = Vec::new();
        for [ka, kb] in &pairs {
            let (a, b) = (&gs[ka], &gs[kb]);
            let label = match (a.truth, b.truth) {
                (Some((pa, na)), Some((pb, nb))) => {
                    let c = |p: Vec3, n: Vec3| Contact { p: p.as_dvec3(), n: n.as_dvec3() };
                    force_test(
                        &[c(pa[0], na[0]), c(pa[1], na[1]), c(pb[0], nb[0]), c(pb[1], nb[1])],
                        DVec3::from(obj.com.as_dvec3()),
                        obj.mass as f64,
                        &obj.force,
                    )
                    .pass
                }
                _ => false,
            };
            let pc = [a.pred[0], a.pred[1], b.pred[0], b.pred[1]];
            let bn = [-a.b, a.b, -b.b, b.b];
            let closing = a.truth.is_some() && b.truth.is_some();
            let (tc, tn) = match (a.truth, b.truth) {
                (Some((pa, na)), Some((pb, nb))) => ([pa[0], pa[1], pb[0], pb[1]], [na[0], na[1], nb[0], nb[1]]),
                _ => (pc, bn),
            };
            let mut sn = bn;
            for (g, off) in [(a, 0), (b, 2)] {
                if let Some((e, n)) = g.seen {
                    sn[off + e] = n;
                }
            }
            let big = 1e6f32;
            let mut par = bn;
            let mut own = bn;
            for (g, off) in [(a, 0), (b, 2)] {
                let seen2 = [0usize, 1].into_iter().find_map(|e| g.own[e].map(|n| (e, n)));
                if let Some((e, n)) = seen2 {
                    par[off + e] = n;
                    par[off + 1 - e] = -n;
                    own[off + e] = n;
                    own[off + 1 - e] = g.own[1 - e].unwrap_or(-n);
                }
            }
            let (ia, ib) = (slot[ka], slot[kb]);
            let en = |f: &[Vec3]| [f[2 * ia], f[2 * ia + 1], f[2 * ib], f[2 * ib + 1]];
            let sa = -res(pc, bn);
            let sb = if closing { -res(tc, bn) } else { -big };
            let s = vec![
                sa,
                sb,
                if closing { -res(tc, tn) } else { -big },
                if closing { -res(pc, tn) } else { -big },
                -res(pc, sn),
                if closing { sa } else { sa - big },
                sb,
                -res(pc, en(&fn2)),
                -res(pc, en(&fn4)),
                -res(pc, par),
                -res(pc, own),
                if label { 1.0 } else { 0.0 },
            ];
            scored.push((s, label));
        }
        if scored.is_empty() {
            continue;
        }
        views += 1;
        let mut line = format!("{id} ({}): {} pairs, {} FC;", obj.category, scored.len(), scored.iter().filter(|x| x.1).count());
        for (k, sum) in sums.iter_mut().enumerate() {
            let mut v: Vec<(f32, bool)> = scored.iter().map(|(s, l)| (s[k], *l)).collect();
            v.sort_by(|x, y| y.0.total_cmp(&x.0));
            let top = v.len().min(100);
            let p = v[..top].iter().filter(|x| x.1).count() as f64 / top as f64;
            *sum += p;
            line += &format!(" {:.2}", p);
        }
        eprintln!("{line}");
    }
    println!("views {views}: top-100 FC precision (mean over views), true centre of mass");
    for (n, s) in names.iter().zip(&sums) {
        println!("  {n}: {:.1} %", 100.0 * s / views.max(1) as f64);
    }
    Ok(())
}
