//! The pipeline end to end on random weights: GPU vs CPU reference agree,
//! determinism, and the shape of the answer.
use partialbigrasp::model::config::{LocalField, Refine};
use partialbigrasp::model::rng::SplitMix64;
use partialbigrasp::model::weights::random_weights;
use partialbigrasp::{Config, DeviceChoice, Engine, GraspResult};

/// A 0.5 × 0.3 × 0.4 m box's visible faces (top, front, one side), 1500 points.
pub fn box_cloud(seed: u64) -> Vec<[f32; 3]> {
    let mut r = SplitMix64::new(seed);
    let (sx, sy, sz) = (0.5f32, 0.3f32, 0.4f32);
    (0..1500)
        .map(|i| {
            let (u, v) = (r.next_f32(), r.next_f32());
            match i % 3 {
                0 => [(u - 0.5) * sx, (v - 0.5) * sy, sz],
                1 => [(u - 0.5) * sx, -0.5 * sy, v * sz],
                _ => [0.5 * sx, (u - 0.5) * sy, v * sz],
            }
        })
        .collect()
}

/// Small settings: every stage runs, fast on 2 cores.
pub fn small() -> Config {
    let mut c = Config::small();
    c.plane_res = 16;
    c.local.plane_res = 8;
    c.local.n_local = 64;
    let i = &mut c.inference;
    i.n_points = 384;
    i.n_candidates = 24;
    i.k_pairs = 30;
    i.n_pairs_out = 10;
    i.mppi_samples = 4;
    i.mppi_iters = 2;
    // random weights: accept every contact and every pose, so pairs come out
    i.grasp_threshold = 0.0;
    i.max_outer_occ = 1.01;
    i.min_inner_occ = -0.01;
    c
}

/// The shipped demo scene (assets/demo), through the RGB-D reader.
pub fn demo_cloud() -> Vec<[f32; 3]> {
    let d = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/demo");
    partialbigrasp::io::rgbd::cloud_from_rgbd(&d.join("depth.png"), Some(&d.join("mask.png")), &d.join("camera.json")).unwrap()
}

fn run_on(dev: DeviceChoice, cfg: &Config, refine: Refine, field: LocalField, cloud: &[[f32; 3]]) -> GraspResult {
    let w = random_weights(cfg, 5);
    let e = Engine::from_parts(cfg.clone(), &w, dev).unwrap();
    let mut o = cfg.inference.clone();
    o.refine = refine;
    o.local_field = field;
    e.grasp(cloud, Some(&o)).unwrap()
}

fn run(dev: DeviceChoice, cfg: &Config, refine: Refine) -> GraspResult {
    run_on(dev, cfg, refine, LocalField::PerSample, &box_cloud(1))
}

#[test]
fn gpu_and_cpu_paths_select_the_same_pairs_with_close_poses_on_the_demo_scene() {
    crate::common::gpu();
    let cfg = small();
    let demo = demo_cloud();
    let fields = [
        (Refine::Local, LocalField::PerSample),
        (Refine::Local, LocalField::PerIteration),
        (Refine::Global, LocalField::PerSample),
        (Refine::None, LocalField::PerSample),
    ];
    for (refine, field) in fields {
        let g = run_on(DeviceChoice::Gpu, &cfg, refine, field, &demo);
        let c = run_on(DeviceChoice::Cpu, &cfg, refine, field, &demo);
        let refine = format!("{refine:?}/{field:?}");
        assert_eq!(g.counts, c.counts, "{refine:?}: stage counts");
        assert_eq!(g.pairs.len(), cfg.inference.n_pairs_out, "{refine:?}: {:?}", g.reason);
        for (i, (pg, pc)) in g.pairs.iter().zip(&c.pairs).enumerate() {
            assert_eq!((pg.a.contact_index, pg.b.contact_index), (pc.a.contact_index, pc.b.contact_index), "{refine:?} pair {i}");
            assert!((pg.score - pc.score).abs() < 1e-3, "{refine:?} pair {i} score {} vs {}", pg.score, pc.score);
            for (x, y) in [(&pg.a, &pc.a), (&pg.b, &pc.b)] {
                for r in 0..3 {
                    for k in 0..4 {
                        let tol = if k == 3 { 2e-3 } else { 1e-2 };
                        assert!(
                            (x.pose[r][k] - y.pose[r][k]).abs() < tol,
                            "{refine:?} pair {i} pose[{r}][{k}]: {} vs {}",
                            x.pose[r][k],
                            y.pose[r][k]
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn the_same_input_and_seed_give_identical_results_and_orthonormal_poses() {
    crate::common::gpu();
    let cfg = small();
    let a = run(DeviceChoice::Gpu, &cfg, Refine::Local);
    let b = run(DeviceChoice::Gpu, &cfg, Refine::Local);
    assert_eq!(serde_json::to_string(&a.pairs).unwrap(), serde_json::to_string(&b.pairs).unwrap());
    assert!(a.mppi_samples > 0);
    for p in &a.pairs {
        assert!(p.score >= 0.0 && p.score <= 1.0);
        for g in [&p.a, &p.b] {
            let m = glam::Mat3::from_cols_array(&[
                g.pose[0][0],
                g.pose[1][0],
                g.pose[2][0],
                g.pose[0][1],
                g.pose[1][1],
                g.pose[2][1],
                g.pose[0][2],
                g.pose[1][2],
                g.pose[2][2],
            ]);
            assert!((m.determinant() - 1.0).abs() < 1e-4);
            assert!((m.transpose() * m - glam::Mat3::IDENTITY).to_cols_array().iter().all(|e| e.abs() < 1e-4));
        }
        let ca = glam::Vec3::new(p.a.pose[0][3], p.a.pose[1][3], p.a.pose[2][3]);
        let cb = glam::Vec3::new(p.b.pose[0][3], p.b.pose[1][3], p.b.pose[2][3]);
        assert!(ca.is_finite() && cb.is_finite());
    }
    // refinement moved the grasps
    assert!(a.pairs.iter().any(|p| (p.a.cost_before - p.a.cost_after).abs() > 1e-6));
}

#[test]
fn physics_pairing_agrees_between_gpu_and_cpu_and_reranks_the_critics_pairs() {
    use partialbigrasp::model::config::{Pairing, PhysicsContacts};
    crate::common::gpu();
    let cfg = small();
    let demo = demo_cloud();
    let w = random_weights(&cfg, 5);
    let (eg, ec) =
        (Engine::from_parts(cfg.clone(), &w, DeviceChoice::Gpu).unwrap(), Engine::from_parts(cfg.clone(), &w, DeviceChoice::Cpu).unwrap());
    let mut o = cfg.inference.clone();
    o.refine = Refine::None;
    // the occupancy estimate: its grid decode and occupied count are compared below
    o.physics.com_estimate = partialbigrasp::model::config::ComEstimateSource::Occupancy;
    let critic = ec.grasp(&demo, Some(&o)).unwrap();
    assert_eq!(critic.pairing, "critic");
    assert!(critic.com.is_none(), "the critic does not estimate a centre of mass");
    for (pairing, contacts) in
        [(Pairing::Physics, PhysicsContacts::Field), (Pairing::Both, PhysicsContacts::Width), (Pairing::Physics, PhysicsContacts::Width)]
    {
        o.pairing = pairing;
        o.physics.contacts = contacts;
        let what = format!("{pairing:?}/{contacts:?}");
        let (g, c) = (eg.grasp(&demo, Some(&o)).unwrap(), ec.grasp(&demo, Some(&o)).unwrap());
        assert_eq!(g.counts, c.counts, "{what}: stage counts");
        let (cg, cc) = (g.com.clone().unwrap(), c.com.clone().unwrap());
        assert_eq!((cg.occupied_points, cg.fallback), (cc.occupied_points, cc.fallback), "{what}: occupied grid points");
        assert!((cg.xy[0] - cc.xy[0]).abs() < 1e-4 && (cg.xy[1] - cc.xy[1]).abs() < 1e-4, "{what}: centre {:?} vs {:?}", cg.xy, cc.xy);
        // a pass/fail flip on a borderline centre moves a share by its weight (≥ 0.2):
        // allow one such pair, none elsewhere
        let far = g.pairs.iter().zip(&c.pairs).filter(|(a, b)| (a.score - b.score).abs() > 1e-3).count();
        assert!(far <= 1, "{what}: {far} pairs differ in score between GPU and CPU");
        if pairing == Pairing::Physics {
            assert!(c.pairs.iter().any(|p| p.score > 0.01), "{what}: no pair holds under any centre, the solver is not exercised");
        }
        let key = |r: &GraspResult| r.pairs.iter().map(|p| (p.a.contact_index, p.b.contact_index)).collect::<Vec<_>>();
        assert_ne!(key(&c), key(&critic), "{what}: the same pairs as the critic's");
    }
}

/// `pairing = learned`: without ranker weights a clear error; with random
/// ones the GPU and the CPU path rank the same pairs, and each returned pair's
/// score is the ranker's MLP on that pair's features recomputed here from the
/// returned poses, the physics-pairing run's score and the centre estimate.
#[test]
fn learned_pairing_needs_its_weights_and_scores_each_pair_by_the_ranker() {
    use partialbigrasp::kernels::pair_rank::{features, logit, RankGrasp};
    use partialbigrasp::kernels::pair_rank::{PairRankParams, FEATURES};
    use partialbigrasp::model::config::Pairing;
    use partialbigrasp::model::weights::{HostTensor, RANKER};
    crate::common::gpu();
    let cfg = small();
    let demo = demo_cloud();
    let mut w = random_weights(&cfg, 5);
    let mut o = cfg.inference.clone();
    o.refine = Refine::None;
    o.pairing = Pairing::Learned;
    o.n_pairs_out = 400;
    o.physics.k_pairs = 400;
    o.max_outer_occ = f32::INFINITY;
    o.min_inner_occ = f32::NEG_INFINITY;
    let e = Engine::from_parts(cfg.clone(), &w, DeviceChoice::Cpu).unwrap();
    let err = e.grasp(&demo, Some(&o)).unwrap_err().to_string();
    assert!(err.contains("ranker.safetensors"), "{err}");
    let h = 6;
    let mut rng = SplitMix64::new(9);
    let mut flat: Vec<f32> = (0..PairRankParams::weights_len(h)).map(|_| 1.2 * (rng.next_f32() - 0.5)).collect();
    flat[..FEATURES].fill(0.0);
    for s in &mut flat[FEATURES..2 * FEATURES] {
        *s = 0.1 + s.abs();
    }
    w.tensors.insert(RANKER.into(), HostTensor { shape: vec![flat.len()], data: flat.clone() });
    let (eg, ec) =
        (Engine::from_parts(cfg.clone(), &w, DeviceChoice::Gpu).unwrap(), Engine::from_parts(cfg.clone(), &w, DeviceChoice::Cpu).unwrap());
    let (g, c) = (eg.grasp(&demo, Some(&o)).unwrap(), ec.grasp(&demo, Some(&o)).unwrap());
    assert_eq!(c.pairing, "learned");
    assert!(c.pairs.len() > 20, "only {} pairs", c.pairs.len());
    assert_eq!(g.counts, c.counts, "stage counts");
    let far = g.pairs.iter().zip(&c.pairs).filter(|(a, b)| (a.score - b.score).abs() > 1e-3).count();
    assert!(far <= 1, "{far} pairs differ in score between GPU and CPU");
    // the physics scores of the same candidates, from the physics run
    let mut op = o.clone();
    op.pairing = Pairing::Physics;
    op.n_pairs_out = 10_000;
    op.physics.k_pairs = 10_000;
    let phys = ec.grasp(&demo, Some(&op)).unwrap();
    let key = |p: &partialbigrasp::GraspPair| (p.a.contact_index.min(p.b.contact_index), p.a.contact_index.max(p.b.contact_index));
    let s_of: std::collections::HashMap<_, f32> = phys.pairs.iter().map(|p| (key(p), p.score)).collect();
    let com = c.com.clone().unwrap().xy;
    let rg = |q: &partialbigrasp::Grasp| {
        let m = q.pose;
        RankGrasp {
            centre: [m[0][3] + 0.13 * m[0][1], m[1][3] + 0.13 * m[1][1], m[2][3] + 0.13 * m[2][1]],
            baseline: [m[0][0], m[1][0], m[2][0]],
            approach: [m[0][1], m[1][1], m[2][1]],
            width: q.width,
            graspability: q.graspability,
        }
    };
    let sig = |x: f32| 1.0 / (1.0 + (-x).exp());
    let mut spread = (1.0f32, 0.0f32);
    for p in &c.pairs {
        let s = *s_of.get(&key(p)).expect("the pair is among the physics run's");
        let (a, b) = (rg(&p.a), rg(&p.b));
        let want = 0.5 * (sig(logit(&features(&a, &b, s, com), &flat, h)) + sig(logit(&features(&b, &a, s, com), &flat, h)));
        assert!((p.score - want).abs() < 1e-4, "pair {:?}: score {} vs recomputed {want}", key(p), p.score);
        spread = (spread.0.min(want), spread.1.max(want));
    }
    assert!(spread.1 - spread.0 > 0.05, "scores barely spread: {spread:?}");
    // ranked best first
    assert!(c.pairs.windows(2).all(|x| x[0].score >= x[1].score));
}

/// The cloud check on the CPU path and the GPU: each returned grasp's
/// `cloud_hits` equals an independent count (parry's cuboids at the grasp's
/// pose) over the resampled cloud; `max_cloud_hits = 0` keeps exactly the
/// unvalidated run's pairs with no seen collision, in order; `w_cloud` adds
/// `w · hits` to the reported cost.
#[test]
fn the_cloud_check_counts_observed_points_inside_each_gripper_and_validates_by_them() {
    use parry3d::query::PointQuery;
    crate::common::gpu();
    let mut cfg = small();
    cfg.inference.n_pairs_out = cfg.inference.k_pairs;
    let cloud = box_cloud(1);
    let w = random_weights(&cfg, 5);
    let mut o = cfg.inference.clone();
    o.refine = Refine::None;
    let pts = partialbigrasp::pipeline::resample(&cloud, o.n_points, o.seed);
    let g = cfg.gripper;
    for dev in [DeviceChoice::Cpu, DeviceChoice::Gpu] {
        let e = Engine::from_parts(cfg.clone(), &w, dev).unwrap();
        let all = e.grasp(&cloud, Some(&o)).unwrap();
        assert!(all.pairs.len() >= 10, "{dev:?}: the unvalidated run returns pairs");
        let mut seen = [0usize; 2];
        for p in &all.pairs {
            for gr in [&p.a, &p.b] {
                let m = glam::Mat4::from_cols_array_2d(&gr.pose).transpose();
                let pose = partialbigrasp::geometry::gripper::mat4_to_pose(m);
                let boxes = g.collision_boxes(g.max_width);
                let inside =
                    pts.iter().filter(|q| boxes.iter().any(|(bp, c)| c.contains_point(&(pose * *bp), glam::Vec3::from(**q)))).count();
                assert_eq!(gr.cloud_hits, inside, "{dev:?}: cloud_hits of the grasp at contact {}", gr.contact_index);
                seen[(inside > 0) as usize] += 1;
            }
        }
        assert!(seen[0] > 0 && seen[1] > 0, "{dev:?}: grasps with and without seen collisions ({seen:?})");
        let mut oc = o.clone();
        oc.max_cloud_hits = Some(0);
        let kept = e.grasp(&cloud, Some(&oc)).unwrap();
        let want: Vec<_> = all.pairs.iter().filter(|p| p.a.cloud_hits == 0 && p.b.cloud_hits == 0).collect();
        assert!(!want.is_empty() && want.len() < all.pairs.len(), "{dev:?}: the check keeps some pairs and removes some");
        assert_eq!(kept.pairs.iter().collect::<Vec<_>>(), want, "{dev:?}: max_cloud_hits = 0 keeps the collision-free pairs, in order");
        assert!(kept.reason.as_deref().is_some_and(|r| r.contains("observed points")), "{dev:?}: the reason names the cloud check");
        let mut ow = o.clone();
        ow.w_cloud = 0.5;
        let costed = e.grasp(&cloud, Some(&ow)).unwrap();
        for (a, b) in all.pairs.iter().zip(&costed.pairs) {
            for (x, y) in [(&a.a, &b.a), (&a.b, &b.b)] {
                let want = x.cost_before + 0.5 * x.cloud_hits as f32;
                assert!((y.cost_before - want).abs() < 1e-4 && (y.cost_after - want).abs() < 1e-4, "{dev:?}: cost with w_cloud 0.5");
            }
        }
    }
}

/// The small config with every top pair returned, validation off, on box cloud
/// `seed` with random weights: `(cfg, cloud, weights, options with refine none)`.
fn unrefined_unvalidated(
    seed: u64,
) -> (Config, Vec<[f32; 3]>, partialbigrasp::model::weights::Weights, partialbigrasp::model::config::InferenceConfig) {
    crate::common::gpu();
    let mut cfg = small();
    cfg.inference.n_pairs_out = cfg.inference.k_pairs;
    cfg.inference.max_outer_occ = 1.01;
    cfg.inference.min_inner_occ = -1.0;
    cfg.inference.max_cloud_hits = None;
    let w = random_weights(&cfg, seed + 4);
    let mut o = cfg.inference.clone();
    o.refine = Refine::None;
    (cfg, box_cloud(seed), w, o)
}

/// `k_inner` is the K of the contact term: with only that term (`w_free = 0`,
/// no cloud term, `refine = none` so ξ = 0) and K = 1, each grasp's cost is
/// `1 − max inner occupancy`, which the output reports on its own; K = 0 is
/// SPEC §5's `N_i / 4` (15 of the 60 inner points); K = 60 (the least
/// occupied point) costs at least as much as K = 1. CPU path and GPU.
#[test]
fn k_inner_sets_which_inner_point_the_contact_term_reads() {
    let (cfg, cloud, w, mut o) = unrefined_unvalidated(3);
    o.w_free = 0.0;
    o.w_cloud = 0.0;
    for dev in [DeviceChoice::Cpu, DeviceChoice::Gpu] {
        let e = Engine::from_parts(cfg.clone(), &w, dev).unwrap();
        let with = |k: usize| {
            let mut ok = o.clone();
            ok.k_inner = k;
            e.grasp(&cloud, Some(&ok)).unwrap()
        };
        let (k1, k0, k15, k60) = (with(1), with(0), with(15), with(60));
        assert!(k1.pairs.len() >= 10, "{dev:?}: pairs to check");
        for p in &k1.pairs {
            for g in [&p.a, &p.b] {
                let want = 1.0 - g.max_inner_occupancy;
                assert!((g.cost_before - want).abs() < 1e-5, "{dev:?}: K = 1 cost {} against 1 − max inner {want}", g.cost_before);
            }
        }
        assert_eq!(k0.pairs, k15.pairs, "{dev:?}: k_inner = 0 is N_i / 4 = 15");
        let mut higher = 0;
        for (a, b) in k1.pairs.iter().zip(&k60.pairs) {
            for (x, y) in [(&a.a, &b.a), (&a.b, &b.b)] {
                assert!(y.cost_before >= x.cost_before - 1e-6, "{dev:?}: the 60th most occupied point is no more occupied than the first");
                higher += (y.cost_before > x.cost_before + 1e-4) as usize;
            }
        }
        assert!(higher > 0, "{dev:?}: K = 60 changes some costs");
    }
    let mut bad = o.clone();
    bad.k_inner = 61;
    let e = Engine::from_parts(cfg.clone(), &w, DeviceChoice::Cpu).unwrap();
    let m = e.grasp(&cloud, Some(&bad)).unwrap_err().to_string();
    assert!(m.contains("k_inner = 61") && m.contains("60 inner points"), "{m}");
}

/// `standoff` moves every final pose back along its approach: with
/// `refine = none` and validation off the same pairs come out, each grasp's
/// rotation unchanged and its position `standoff · approach` behind the one
/// without it; out-of-range values are refused. CPU path and GPU.
#[test]
fn standoff_backs_every_final_pose_off_along_its_approach() {
    let (cfg, cloud, w, o) = unrefined_unvalidated(4);
    let d = 0.012f32;
    for dev in [DeviceChoice::Cpu, DeviceChoice::Gpu] {
        let e = Engine::from_parts(cfg.clone(), &w, dev).unwrap();
        let flat = e.grasp(&cloud, Some(&o)).unwrap();
        let mut ob = o.clone();
        ob.standoff = d;
        let back = e.grasp(&cloud, Some(&ob)).unwrap();
        assert!(flat.pairs.len() >= 10 && flat.pairs.len() == back.pairs.len(), "{dev:?}: the same pairs");
        for (p, q) in flat.pairs.iter().zip(&back.pairs) {
            for (x, y) in [(&p.a, &q.a), (&p.b, &q.b)] {
                assert_eq!(x.contact_index, y.contact_index, "{dev:?}: the same candidates");
                for i in 0..3 {
                    assert_eq!(x.pose[i][..3], y.pose[i][..3], "{dev:?}: rotation unchanged");
                    let want = x.pose[i][3] - d * x.pose[i][1];
                    assert!((y.pose[i][3] - want).abs() < 1e-5, "{dev:?}: t[{i}] {} against {want}", y.pose[i][3]);
                }
            }
        }
    }
    let mut bad = o.clone();
    bad.standoff = 0.2;
    let e = Engine::from_parts(cfg.clone(), &w, DeviceChoice::Cpu).unwrap();
    let m = e.grasp(&cloud, Some(&bad)).unwrap_err().to_string();
    assert!(m.contains("standoff = 0.2"), "{m}");
}

/// `physics.com_estimate = box`: the estimate is the centre of the resampled
/// cloud's bounding box, computed here independently, on both paths; the
/// occupancy estimate gives another centre and stats.
#[test]
fn the_box_centre_of_mass_estimate_is_the_resampled_clouds_bounding_box_centre() {
    use partialbigrasp::model::config::{ComEstimateSource, Pairing};
    crate::common::gpu();
    let cfg = small();
    let demo = demo_cloud();
    let w = random_weights(&cfg, 5);
    let mut o = cfg.inference.clone();
    o.refine = Refine::None;
    o.pairing = Pairing::Physics;
    let pts = partialbigrasp::pipeline::resample(&demo, o.n_points, o.seed);
    let (mut lo, mut hi) = ([f32::MAX; 2], [f32::MIN; 2]);
    for p in &pts {
        for a in 0..2 {
            lo[a] = lo[a].min(p[a]);
            hi[a] = hi[a].max(p[a]);
        }
    }
    let want = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])];
    for dev in [DeviceChoice::Cpu, DeviceChoice::Gpu] {
        let e = Engine::from_parts(cfg.clone(), &w, dev).unwrap();
        o.physics.com_estimate = ComEstimateSource::Box;
        let b = e.grasp(&demo, Some(&o)).unwrap();
        let c = b.com.clone().unwrap();
        assert_eq!((c.source, c.occupied_points, c.fallback), (ComEstimateSource::Box, 0, false), "{dev:?}");
        assert!((c.xy[0] - want[0]).abs() < 1e-6 && (c.xy[1] - want[1]).abs() < 1e-6, "{dev:?}: {:?} vs the box centre {want:?}", c.xy);
        assert!(!b.pairs.is_empty(), "{dev:?}: no pairs");
        o.physics.com_estimate = ComEstimateSource::Occupancy;
        let occ = e.grasp(&demo, Some(&o)).unwrap().com.unwrap();
        assert_eq!(occ.source, ComEstimateSource::Occupancy);
        assert!((occ.xy[0] - c.xy[0]).hypot(occ.xy[1] - c.xy[1]) > 1e-4, "{dev:?}: the two estimates coincide, {:?}", occ.xy);
    }
}

/// `Engine::occupancy`: the global field at world points, the same on both
/// paths; empty queries give nothing, non-finite ones an error naming the point.
#[test]
fn engine_occupancy_agrees_between_gpu_and_cpu_and_rejects_non_finite_queries() {
    crate::common::gpu();
    let cfg = small();
    let w = random_weights(&cfg, 7);
    let cloud = box_cloud(3);
    let mut rng = SplitMix64::new(11);
    let q: Vec<[f32; 3]> = (0..301).map(|_| [rng.next_f32() - 0.5, rng.next_f32() * 0.4 - 0.2, rng.next_f32() * 0.5]).collect();
    let (g, c) =
        (Engine::from_parts(cfg.clone(), &w, DeviceChoice::Gpu).unwrap(), Engine::from_parts(cfg.clone(), &w, DeviceChoice::Cpu).unwrap());
    let (lg, lc) = (g.occupancy(&cloud, &q, None).unwrap(), c.occupancy(&cloud, &q, None).unwrap());
    assert_eq!(lg.len(), q.len());
    crate::common::assert_close("occupancy logits, GPU vs CPU", &lg, &lc, 1e-3, 1e-3);
    assert!(lc.iter().any(|&v| v != lc[0]), "every query got the same logit");
    assert!(c.occupancy(&cloud, &[], None).unwrap().is_empty());
    let mut bad = q.clone();
    bad[17][1] = f32::NAN;
    let e = c.occupancy(&cloud, &bad, None).unwrap_err().to_string();
    assert!(e.contains("query point 17"), "{e}");
    assert!(c.occupancy(&[], &q, None).is_err(), "an empty cloud is an error");
}

/// `fallback = unrefined`: when no pair passes validation at its refined
/// poses, the pairs that pass it at their unrefined poses come back, flagged
/// and said, and they are the pairs `refine = none` returns under the same
/// validation (same candidates, poses and order; occupancies to float
/// rounding: the refinement scores the unrefined pose in the crop at its
/// mean). The case is made from the numbers, with the shipped weights on the
/// demo scene (random weights give near-constant fields): the refined poses
/// backed off 5 cm (`standoff` moves only the refined poses) hold less
/// between their fingers, and the inner threshold is put between the best
/// refined pair's and the best unrefined pair's smaller inner occupancy. With
/// refined pairs passing, the fallback changes nothing; with nothing passing
/// anywhere, it says so. CPU path and GPU.
#[test]
fn the_unrefined_fallback_returns_what_refine_none_validates_when_no_refined_pair_passes() {
    use partialbigrasp::model::config::Fallback;
    crate::common::gpu();
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("weights/default");
    let cloud = demo_cloud();
    let pair_inner = |p: &partialbigrasp::GraspPair| p.a.max_inner_occupancy.min(p.b.max_inner_occupancy);
    let best = |r: &GraspResult| r.pairs.iter().map(pair_inner).fold(f32::NEG_INFINITY, f32::max);
    for dev in [DeviceChoice::Cpu, DeviceChoice::Gpu] {
        let e = Engine::new(&dir, dev).unwrap();
        let mut o = e.config().inference.clone();
        (o.n_candidates, o.physics.k_pairs, o.n_pairs_out, o.mppi_samples, o.mppi_iters) = (40, 60, 60, 4, 2);
        (o.max_outer_occ, o.min_inner_occ, o.max_cloud_hits) = (1.01, -1.0, None);
        // the shipped config has the fallback on; the rows without it switch it off here
        o.fallback = Fallback::None;
        o.refine = Refine::None;
        let none = e.grasp(&cloud, Some(&o)).unwrap();
        o.refine = Refine::Local;
        o.standoff = 0.05;
        let refined = e.grasp(&cloud, Some(&o)).unwrap();
        let (r, u) = (best(&refined), best(&none));
        assert!(none.pairs.len() >= 20 && u > r + 0.01, "{dev:?}: backed off 5 cm the best pair holds less (refined {r}, unrefined {u})");
        let tau = 0.5 * (r + u);
        let mut ov = o.clone();
        ov.min_inner_occ = tau;
        let plain = e.grasp(&cloud, Some(&ov)).unwrap();
        assert!(plain.pairs.is_empty() && !plain.fallback, "{dev:?}: no refined pair passes inner > {tau}");
        assert!(plain.reason.as_deref().is_some_and(|r| r.contains("0 of")), "{dev:?}: {:?}", plain.reason);
        let mut of = ov.clone();
        of.fallback = Fallback::Unrefined;
        let fb = e.grasp(&cloud, Some(&of)).unwrap();
        let mut on = ov.clone();
        (on.refine, on.standoff) = (Refine::None, 0.0);
        let want = e.grasp(&cloud, Some(&on)).unwrap();
        assert!(fb.fallback && !want.pairs.is_empty(), "{dev:?}: the fallback ran and refine none keeps pairs");
        assert!(
            fb.reason.as_deref().is_some_and(|r| r.contains("unrefined poses") && r.contains("fallback = unrefined")),
            "{:?}",
            fb.reason
        );
        assert_eq!(fb.pairs.len(), want.pairs.len(), "{dev:?}: as many pairs as refine none keeps");
        for (p, q) in fb.pairs.iter().zip(&want.pairs) {
            assert_eq!(p.score, q.score, "{dev:?}: same order");
            for (x, y) in [(&p.a, &q.a), (&p.b, &q.b)] {
                assert_eq!((x.contact_index, x.cloud_hits, x.cloud_between), (y.contact_index, y.cloud_hits, y.cloud_between), "{dev:?}");
                for i in 0..3 {
                    for j in 0..4 {
                        assert!((x.pose[i][j] - y.pose[i][j]).abs() < 1e-5, "{dev:?}: pose");
                    }
                }
                assert!((x.max_inner_occupancy - y.max_inner_occupancy).abs() < 1e-4, "{dev:?}: inner occupancy");
                assert!((x.max_outer_occupancy - y.max_outer_occupancy).abs() < 1e-4, "{dev:?}: outer occupancy");
                assert!((x.cost_after - x.cost_before).abs() < 1e-6, "{dev:?}: a fallback grasp's cost after is its cost before");
            }
        }
        // refined pairs pass: the fallback changes nothing
        let mut idle = o.clone();
        idle.fallback = Fallback::Unrefined;
        let b = e.grasp(&cloud, Some(&idle)).unwrap();
        assert!(!refined.pairs.is_empty() && !b.fallback && refined.pairs == b.pairs, "{dev:?}: with refined pairs the fallback is idle");
        // nothing passes anywhere
        let mut never = of.clone();
        never.max_outer_occ = -1.0;
        let n = e.grasp(&cloud, Some(&never)).unwrap();
        assert!(n.pairs.is_empty() && n.fallback, "{dev:?}");
        assert!(n.reason.as_deref().is_some_and(|r| r.contains("nor at its unrefined poses")), "{:?}", n.reason);
    }
}

/// `validate_unrefined`: after a local refinement a pair is kept only if it
/// also passes validation at its unrefined poses. The kept pairs are those
/// that pass at their refined poses (the run without the option: same
/// poses, same order), less those that fail at their unrefined poses; the
/// unrefined check is recomputed here from a `refine none` run with the
/// validation off (its occupancies are read in the crop at the unrefined
/// pose, as the refinement's costs before are, to float rounding: a pair
/// within 1e-3 of a threshold may fall either way). Shipped weights, demo
/// scene, CPU path and GPU.
#[test]
fn validate_unrefined_keeps_the_refined_pairs_that_also_pass_at_their_unrefined_poses() {
    use partialbigrasp::model::config::Fallback;
    crate::common::gpu();
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("weights/default");
    let cloud = demo_cloud();
    // a pair is its two contacts, in either order: the arm rule orders a and b by the centres' y,
    // which refinement can swap
    let key = |p: &partialbigrasp::GraspPair| (p.a.contact_index.min(p.b.contact_index), p.a.contact_index.max(p.b.contact_index));
    for dev in [DeviceChoice::Cpu, DeviceChoice::Gpu] {
        let e = Engine::new(&dir, dev).unwrap();
        let mut o = e.config().inference.clone();
        (o.n_candidates, o.physics.k_pairs, o.n_pairs_out, o.mppi_samples, o.mppi_iters) = (40, 60, 60, 4, 2);
        (o.fallback, o.validate_unrefined, o.refine) = (Fallback::None, false, Refine::Local);
        let (mo, mi, mh) = (o.max_outer_occ, o.min_inner_occ, o.max_cloud_hits.map(|h| h as f32));
        let refined = e.grasp(&cloud, Some(&o)).unwrap();
        let mut all = o.clone();
        (all.refine, all.max_outer_occ, all.min_inner_occ, all.max_cloud_hits) = (Refine::None, 1.01, -1.0, None);
        let none = e.grasp(&cloud, Some(&all)).unwrap();
        // the unrefined check, by hand: (passes, near a threshold) per pair
        let check = |p: &partialbigrasp::GraspPair| {
            let ok = |g: &partialbigrasp::Grasp| {
                g.max_outer_occupancy < mo && g.max_inner_occupancy > mi && mh.is_none_or(|h| g.cloud_hits as f32 <= h)
            };
            let near = |g: &partialbigrasp::Grasp| (g.max_outer_occupancy - mo).abs() < 1e-3 || (g.max_inner_occupancy - mi).abs() < 1e-3;
            (ok(&p.a) && ok(&p.b), near(&p.a) || near(&p.b))
        };
        let unref: std::collections::HashMap<_, _> = none.pairs.iter().map(|p| (key(p), check(p))).collect();
        let mut ob = o.clone();
        ob.validate_unrefined = true;
        let both = e.grasp(&cloud, Some(&ob)).unwrap();
        let want: Vec<_> = refined.pairs.iter().filter(|p| unref.get(&key(p)).is_some_and(|c| c.0)).collect();
        assert!(
            !want.is_empty() && want.len() < refined.pairs.len(),
            "{dev:?}: the unrefined check keeps some refined pairs ({}) and removes some ({})",
            want.len(),
            refined.pairs.len()
        );
        assert!(refined.pairs.len() < o.n_pairs_out, "{dev:?}: no pair cut by n_pairs_out");
        let near = |k| unref.get(&k).is_some_and(|c: &(bool, bool)| c.1);
        let got: Vec<_> = both.pairs.iter().map(key).collect();
        let wk: Vec<_> = want.iter().map(|p| key(p)).collect();
        let odd: Vec<_> = got.iter().filter(|k| !wk.contains(k)).chain(wk.iter().filter(|k| !got.contains(k))).collect();
        assert!(odd.iter().all(|&&k| near(k)), "{dev:?}: pairs kept or removed away from a threshold: {odd:?}");
        assert!(odd.len() <= 1, "{dev:?}: {odd:?}");
        for p in &both.pairs {
            let q = refined.pairs.iter().find(|q| key(q) == key(p)).expect("a kept pair passes at its refined poses");
            assert_eq!(p, q, "{dev:?}: the pair at its refined poses, as the run without the option returns it");
        }
        assert!(
            !both.fallback && both.reason.as_deref().is_some_and(|r| r.contains("at the refined and the unrefined poses")),
            "{dev:?}: {:?}",
            both.reason
        );
    }
}
