//! The trainer's tests: losses, schedule, occupancy mix, augmentation,
//! cached planes, stop and exact resume, the overfit check, sharded steps.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::Result;
use burn::module::Module;
use burn::optim::GradientsParams;
use burn::tensor::{Device, Tensor, TensorData};
use glam::Vec3;
use partialbigrasp::model::config::Config;

use super::batch::{batch_loss, Frozen};
use super::checkpoint::{Interrupted, State};
use super::config::TrainConfig;
use super::loss::{bce_logits, bce_logits_weighted, scalar, to_vec};
use super::shards::step_grads;
use super::stage1::{augmented, grasp_terms, gsp_loss_weights, occ_queries, pick_hard_negatives};
use super::stages::{run, run_with_hook};
use crate::data::{occ_pools, Positive};
use crate::data::{Dataset, View};
use crate::fixture::fixture_config;
use crate::geom::{Aug, Pose};
use crate::inputs::{frozen_planes, PlaneCache};
use crate::model::Model;
use crate::rng::Rng;
use crate::weights_io::init_model;

/// A synthetic view of `cfg.inference.n_points` random points and 200
/// queries (even: cube, odd: near a 0.2 m cube, occupied inside it).
fn view(cfg: &Config, seed: u64) -> View {
    let mut r = Rng::new(seed, 5);
    let c = Vec3::new(r.range(-0.2, 0.2), r.range(-0.2, 0.2), 0.3);
    let cloud: Vec<Vec3> =
        (0..cfg.inference.n_points).map(|_| c + 0.2 * Vec3::new(r.range(-1.0, 1.0), r.range(-1.0, 1.0), r.range(-1.0, 1.0))).collect();
    let occ_points: Vec<Vec3> = (0..200)
        .map(|q| {
            if q % 2 == 0 {
                c + 0.8 * Vec3::new(r.range(-1.0, 1.0), r.range(-1.0, 1.0), r.range(-1.0, 1.0))
            } else {
                cloud[q] + 0.01 * Vec3::X
            }
        })
        .collect();
    let occ_labels: Vec<bool> = occ_points.iter().map(|p| (*p - c).abs().max_element() < 0.2).collect();
    let (occ_cube, occ_box, occ_surface) = occ_pools(&occ_points, &occ_labels);
    View {
        object: 0,
        center: crate::geom::aabb_center(&cloud),
        gsp: vec![0; cloud.len()],
        positives: vec![Positive { point: 3, grasps: vec![0] }],
        negatives: vec![1, 2],
        cloud,
        occ_points,
        occ_labels,
        occ_cube,
        occ_box,
        occ_surface,
        pairs_pos: Vec::new(),
        pairs_neg: Vec::new(),
        crops: Vec::new(),
        observed: Vec::new(),
    }
}

#[test]
fn bce_matches_the_formula() {
    let dev = Device::flex();
    let x = [-3.0f32, -0.5, 0.0, 2.0, 40.0];
    let y = [0.0f32, 1.0, 1.0, 0.0, 1.0];
    let got = bce_logits(Tensor::<1>::from_data(TensorData::new(x.to_vec(), [5]), &dev), &y)
        .into_data()
        .convert::<f32>()
        .try_to_vec::<f32>()
        .unwrap()[0];
    let want: f32 = x
        .iter()
        .zip(&y)
        .map(|(&x, &y)| {
            let p = 1.0 / (1.0 + (-x as f64).exp());
            -(y as f64 * p.max(1e-300).ln() + (1.0 - y as f64) * (1.0 - p).max(1e-300).ln())
        })
        .sum::<f64>() as f32
        / 5.0;
    assert!((got - want).abs() < 1e-5, "{got} vs {want}");
    // weights: the weighted mean of the per-item terms
    let w = [1.0f32, 3.0, 0.5, 2.0, 1.5];
    let got_w = scalar(&bce_logits_weighted(Tensor::<1>::from_data(TensorData::new(x.to_vec(), [5]), &dev), &y, &w));
    let terms: Vec<f32> =
        x.iter().zip(&y).map(|(&x, &y)| scalar(&bce_logits(Tensor::<1>::from_data(TensorData::new(vec![x], [1]), &dev), &[y]))).collect();
    let want_w = terms.iter().zip(&w).map(|(t, w)| t * w).sum::<f32>() / w.iter().sum::<f32>();
    assert!((got_w - want_w).abs() < 1e-5, "{got_w} vs {want_w}");
}

#[test]
fn cosine_schedule_warms_up_then_decays_to_the_floor() {
    let tc = TrainConfig { steps: [1000, 10, 10], lr: [1e-3, 5e-4, 1e-3], ..TrainConfig::sharp() };
    assert_eq!(TrainConfig::small().lr_at(1, 777), 1e-3);
    let w = (tc.warmup * 1000.0).round() as usize; // 20
    assert!((tc.lr_at(1, 0) - 1e-3 / w as f64).abs() < 1e-12);
    assert!((tc.lr_at(1, w - 1) - 1e-3).abs() < 1e-12);
    assert!((tc.lr_at(1, w) - 1e-3).abs() < 1e-12);
    assert!((tc.lr_at(1, 999) - 1e-3 * tc.lr_min as f64).abs() < 1e-9);
    let mid = tc.lr_at(1, w + (999 - w) / 2);
    assert!((mid - 1e-3 * (1.0 + tc.lr_min as f64) / 2.0).abs() < 2e-6, "{mid}");
    for s in w..999 {
        assert!(tc.lr_at(1, s + 1) <= tc.lr_at(1, s));
    }
    assert!(TrainConfig { lr_schedule: "step".into(), ..TrainConfig::sharp() }.validate().is_err());
    assert!(TrainConfig { occ_mix: Some([0.0, 0.0, 0.0]), ..TrainConfig::sharp() }.validate().is_err());
}

#[test]
fn occupancy_mix_draws_from_its_pools() {
    let cfg = fixture_config();
    let v = view(&cfg, 1);
    assert!(!v.occ_box.is_empty() && v.occ_box.len() < v.occ_cube.len(), "{} of {}", v.occ_box.len(), v.occ_cube.len());
    let tc = TrainConfig { n_occ: 400, occ_mix: Some([0.25, 0.25, 0.5]), ..TrainConfig::sharp() };
    let q = occ_queries(&v, &tc, &mut Rng::new(0, 0));
    assert_eq!(q.len(), 400);
    let in_box = q.iter().filter(|i| v.occ_box.contains(i)).count();
    let surf = q.iter().filter(|&&i| i % 2 == 1).count();
    assert_eq!(surf, 200);
    // box draws are cube queries too: at least the box share is in the box
    assert!(in_box >= 100, "{in_box}");
    // v1: uniform over the stored queries, distinct
    let q1 = occ_queries(&v, &TrainConfig { n_occ: 150, ..TrainConfig::small() }, &mut Rng::new(0, 0));
    let mut d = q1.clone();
    d.sort_unstable();
    d.dedup();
    assert_eq!(d.len(), 150);
}

#[test]
fn a_yawed_view_moves_cloud_queries_and_grasps_rigidly() {
    let cfg = fixture_config();
    let v = view(&cfg, 2);
    let t = Aug::yaw_mirror_about(v.center, 0.7, false);
    let y = augmented(&v, &t);
    let g = Pose { r: glam::Mat3::from_rotation_x(0.3), t: Vec3::new(0.1, -0.2, 0.4) };
    let moved = t.grasp(&g);
    for p in [Vec3::ZERO, Vec3::X, Vec3::new(0.02, 0.05, -0.01)] {
        assert!((moved.apply(p) - t.apply(g.apply(p))).length() < 1e-6);
    }
    for (a, b) in [(0, 5), (7, 100), (3, 42)] {
        let d0 = v.cloud[a].distance(v.cloud[b]);
        assert!((y.cloud[a].distance(y.cloud[b]) - d0).abs() < 1e-5);
        assert!((y.cloud[a].z - v.cloud[a].z).abs() < 1e-6, "a yaw keeps heights");
    }
    assert!((y.occ_points[9] - t.apply(v.occ_points[9])).length() < 1e-6);
    assert_eq!(y.occ_labels, v.occ_labels);
    assert_eq!(y.center, crate::geom::aabb_center(&y.cloud));
    assert!((moved.r.determinant() - 1.0).abs() < 1e-5);
}

#[test]
fn a_mirrored_grasp_is_a_rotation_that_holds_the_mirrored_contacts() {
    // a grasp closing on two contacts, with the contacts off the
    // gripper's axes so that a wrong sign would show
    let g = Pose { r: glam::Mat3::from_euler(glam::EulerRot::ZYX, 0.4, -0.9, 0.25), t: Vec3::new(0.12, -0.3, 0.45) };
    let local = [Vec3::new(-0.031, 0.128, 0.004), Vec3::new(0.027, 0.131, -0.003)];
    let contacts = local.map(|q| g.apply(q));
    let c = Vec3::new(0.05, 0.02, 0.3);
    for (yaw, mirror) in [(0.0, true), (1.1, true), (2.3, false), (0.0, false)] {
        let a = Aug::yaw_mirror_about(c, yaw, mirror);
        let h = a.grasp(&g);
        assert!((h.r.determinant() - 1.0).abs() < 1e-5, "yaw {yaw} mirror {mirror}: det {}", h.r.determinant());
        assert!((h.r.transpose() * h.r - glam::Mat3::IDENTITY).abs_diff_eq(glam::Mat3::ZERO, 1e-5));
        // each moved contact sits where the grasp's frame puts it: the
        // same depth and height, the jaw side swapped by a mirror
        let flip = if mirror { Vec3::new(-1.0, 1.0, 1.0) } else { Vec3::ONE };
        for (q, p) in local.iter().zip(contacts) {
            let got = h.r.transpose() * (a.apply(p) - h.t);
            assert!((got - *q * flip).length() < 1e-5, "yaw {yaw} mirror {mirror}: {got} vs {}", *q * flip);
        }
        // gravity stays down, the centre stays put
        assert!((a.m * Vec3::Z - Vec3::Z).length() < 1e-6);
        assert!((a.apply(c) - c).length() < 1e-6);
        assert_eq!(a.m.determinant() < 0.0, mirror);
    }
    // a mirrored view: distances and labels kept, heights kept, x reflected through the centre
    let cfg = fixture_config();
    let v = view(&cfg, 4);
    let a = Aug::yaw_mirror_about(v.center, 0.0, true);
    let m = augmented(&v, &a);
    for i in [0, 11, 57] {
        assert!((m.cloud[i].x - (2.0 * v.center.x - v.cloud[i].x)).abs() < 1e-5);
        assert_eq!((m.cloud[i].y, m.cloud[i].z), (v.cloud[i].y, v.cloud[i].z));
    }
    assert_eq!(m.occ_labels, v.occ_labels);
    assert!((m.center - v.center).length() < 1e-5, "the AABB midpoint is mirror-symmetric");
}

#[test]
fn cached_planes_equal_the_frozen_encoder() {
    let cfg = fixture_config();
    let (model, _) = init_model(&cfg, 3, &Device::flex());
    let frozen = model.global.valid();
    let views: Vec<View> = (0..5).map(|s| view(&cfg, 10 + s)).collect();
    let cache = PlaneCache::build(&frozen, &cfg, &views, 2, &Device::flex());
    let idx = [4, 0, 3];
    let refs: Vec<&View> = idx.iter().map(|&i| &views[i]).collect();
    let a = to_vec(cache.planes(&idx, &Device::flex()));
    let b = to_vec(frozen_planes(&frozen, &cfg, &refs, &Device::flex()));
    assert_eq!(a.len(), b.len());
    let err = a.iter().zip(&b).map(|(x, y)| (x - y).abs()).fold(0.0f32, f32::max);
    let scale = b.iter().map(|x| x.abs()).fold(0.0f32, f32::max);
    assert!(scale > 0.0 && err <= 1e-5 * scale, "max |cache − encode| = {err} (scale {scale})");
}

/// Stage 1 on two synthetic views of one object with one grasp.
pub(crate) fn tiny_dataset(cfg: &Config) -> Dataset {
    let g = Pose { r: glam::Mat3::IDENTITY, t: Vec3::new(0.0, 0.0, 0.3) };
    let object = crate::data::Object {
        id: "tiny".into(),
        grasps: vec![g],
        contacts: vec![[Vec3::new(-0.02, 0.0, 0.43), Vec3::new(0.02, 0.0, 0.43)]],
        pairs: Vec::new(),
        pair_fc: Vec::new(),
    };
    Dataset { root: PathBuf::new(), objects: vec![object], views: vec![view(cfg, 7), view(cfg, 8)] }
}

#[test]
fn a_stop_request_checkpoints_the_step_it_ends_and_resume_goes_on_from_it() {
    let cfg = fixture_config();
    let dev = Device::flex().autodiff();
    let ds = tiny_dataset(&cfg);
    let tc = TrainConfig { steps: [6, 0, 0], batch: 1, ckpt_every: 1000, ..TrainConfig::small() };
    let out = std::env::temp_dir().join(format!("pbg-stop-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let (model, canon) = init_model(&cfg, 4, &dev);
    let st = State::at_stage(1);
    // a stop already requested: the first step runs, is checkpointed, and the run ends
    let stop = AtomicBool::new(true);
    let err = run(&out, &cfg, &tc, &canon, &ds, model, st, Some(1), &dev, &stop).err().expect("the run must stop");
    assert_eq!(err.downcast_ref::<Interrupted>(), Some(&Interrupted { stage: 1, step: 1 }), "{err}");
    let saved: State = serde_json::from_str(&std::fs::read_to_string(out.join("checkpoint/state.json")).unwrap()).unwrap();
    assert_eq!((saved.stage, saved.step), (1, 1), "the checkpoint holds the step reached, not the last periodic one");
    let rows = std::fs::read_to_string(out.join("logs/stage1.csv")).unwrap().lines().count();
    assert_eq!(rows, 2, "header + one step logged");
    // resume from the checkpoint: the remaining five steps, appended to the same log
    let (_, m2, c2) = crate::weights_io::load_dir(&out.join("checkpoint"), &dev).unwrap();
    let stop = AtomicBool::new(false);
    let (_, done) = run(&out, &cfg, &tc, &c2, &ds, m2, saved, Some(1), &dev, &stop).unwrap();
    assert_eq!((done.stage, done.step), (2, 0), "stage 1 completed");
    let rows = std::fs::read_to_string(out.join("logs/stage1.csv")).unwrap().lines().count();
    assert_eq!(rows, 7, "header + six steps, none repeated");
    let _ = std::fs::remove_dir_all(&out);
}

/// The learning path's regression check (issue 30): stage 1 trained on
/// one view must fit it. From the seeded init the occupancy BCE is 0.70
/// and the total stage-1 loss 5.0; 300 steps of the shipped recipe (Adam
/// 1e-3, batch 1) on that one view must bring the mean of the last 20
/// logged steps below [`OVERFIT_OCC_BCE`] and [`OVERFIT_TOTAL`]. Measured
/// 2026-12-22: 0.0001 and 0.87 (the pose terms, λ = 10, fall slower). A
/// broken gradient, optimizer step or label path leaves the losses near
/// their start.
const OVERFIT_OCC_BCE: f32 = 0.01;
const OVERFIT_TOTAL: f32 = 1.5;

#[test]
fn stage_one_overfits_a_single_view() {
    let cfg = Config::small();
    let dev = Device::flex().autodiff();
    let mut ds = tiny_dataset(&cfg);
    ds.views.truncate(1);
    let tc = TrainConfig { steps: [300, 0, 0], batch: 1, ckpt_every: 100_000, ..TrainConfig::small() };
    let out = std::env::temp_dir().join(format!("pbg-overfit-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let (model, canon) = init_model(&cfg, 0, &dev);
    let never = AtomicBool::new(false);
    run(&out, &cfg, &tc, &canon, &ds, model, State::at_stage(1), Some(1), &dev, &never).unwrap();
    let csv = std::fs::read_to_string(out.join("logs/stage1.csv")).unwrap();
    let rows: Vec<Vec<f32>> = csv.lines().skip(1).map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), 300);
    // columns: step, loss, occ, gsp, cp, off, seconds; the mean of the last 20 steps
    let tail = |c: usize| rows[280..].iter().map(|r| r[c]).sum::<f32>() / 20.0;
    let (first_occ, occ, total) = (rows[0][2], tail(2), tail(1));
    eprintln!("overfit: occ BCE {first_occ:.3} -> {occ:.4}, total {:.3} -> {total:.4}", rows[0][1]);
    assert!(first_occ > 0.5, "the init starts near ln 2, got {first_occ}");
    assert!(occ < OVERFIT_OCC_BCE, "occupancy BCE after 300 steps on one view: {occ} (bound {OVERFIT_OCC_BCE})");
    assert!(total < OVERFIT_TOTAL, "total stage-1 loss after 300 steps on one view: {total} (bound {OVERFIT_TOTAL})");
    let _ = std::fs::remove_dir_all(&out);
}

/// Every learned tensor of a model, by name, as bits.
fn bits(m: &Model) -> Vec<(String, Vec<u32>)> {
    m.save().into_iter().map(|(n, t)| (n, t.data.iter().map(|x| x.to_bits()).collect())).collect()
}

#[test]
fn an_interrupted_and_resumed_run_equals_the_uninterrupted_one_bit_for_bit() {
    for threads in [1, 2] {
        exact_resume(threads);
    }
}

fn exact_resume(threads: usize) {
    let cfg = fixture_config();
    let dev = Device::flex().autodiff();
    let ds = tiny_dataset(&cfg);
    // stage 1 and stage 3 (the two per-step stages with an optimizer), two checkpoints inside stage 1
    let tc = TrainConfig { steps: [7, 0, 3], batch: 2, ckpt_every: 3, threads, ..TrainConfig::small() };
    let dir = |k: &str| std::env::temp_dir().join(format!("pbg-exact-{k}-{threads}-{}", std::process::id()));
    let (a, b) = (dir("a"), dir("b"));
    let _ = (std::fs::remove_dir_all(&a), std::fs::remove_dir_all(&b));
    let (m0, canon) = init_model(&cfg, 4, &dev);
    let never = AtomicBool::new(false);
    let (straight, st_a) = run(&a, &cfg, &tc, &canon, &ds, m0.clone(), State::at_stage(1), None, &dev, &never).unwrap();
    // the same run stopped after step 4 of stage 1 (between periodic checkpoints), then resumed as a new
    // process would: the model and the optimizer state come back from the files only
    // a fresh run into `b`, asked to stop by the hook at step 3's checkpoint: it ends after step 4
    let interrupted = || -> anyhow::Error {
        let _ = std::fs::remove_dir_all(&b);
        let (m0, _) = init_model(&cfg, 4, &dev);
        let stop = AtomicBool::new(false);
        let mut stopper = |_: &Model, s: &State| -> Result<()> {
            if s.stage == 1 && s.step == 3 {
                stop.store(true, Ordering::SeqCst);
            }
            Ok(())
        };
        run_with_hook(&b, &cfg, &tc, &canon, &ds, m0, State::at_stage(1), None, &dev, &stop, &mut stopper).err().unwrap()
    };
    let err = interrupted();
    assert_eq!(err.downcast_ref::<Interrupted>(), Some(&Interrupted { stage: 1, step: 4 }), "{err}");
    assert!(b.join("checkpoint/optim.bpk").exists(), "a mid-stage checkpoint holds the optimizer state");
    let saved: State = serde_json::from_str(&std::fs::read_to_string(b.join("checkpoint/state.json")).unwrap()).unwrap();
    assert!(!saved.param_ids.is_empty());
    let (_, m_ck, c_ck) = crate::weights_io::load_dir(&b.join("checkpoint"), &dev).unwrap();
    let stop = AtomicBool::new(false);
    let (resumed, st_b) = run(&b, &cfg, &tc, &c_ck, &ds, m_ck, saved, None, &dev, &stop).unwrap();
    assert_eq!((st_a.stage, st_a.step), (st_b.stage, st_b.step));
    assert_eq!(st_a.final_loss, st_b.final_loss, "the running losses agree");
    assert!(bits(&straight) == bits(&resumed), "the resumed run's weights differ from the uninterrupted run's");
    // the logged losses agree step for step
    let strip = |p: &Path| -> Vec<String> {
        std::fs::read_to_string(p).unwrap().lines().map(|l| l.rsplit_once(',').map(|x| x.0.to_string()).unwrap_or_default()).collect()
    };
    for f in ["logs/stage1.csv", "logs/stage3.csv"] {
        assert_eq!(strip(&a.join(f)), strip(&b.join(f)), "{f}");
    }
    // without the optimizer state the resume is not exact (so the test above can see a difference)
    let _ = interrupted();
    std::fs::remove_file(b.join("checkpoint/optim.bpk")).unwrap();
    let saved: State = serde_json::from_str(&std::fs::read_to_string(b.join("checkpoint/state.json")).unwrap()).unwrap();
    let (_, m_ck, c_ck) = crate::weights_io::load_dir(&b.join("checkpoint"), &dev).unwrap();
    let stop = AtomicBool::new(false);
    let (restarted, _) = run(&b, &cfg, &tc, &c_ck, &ds, m_ck, saved, None, &dev, &stop).unwrap();
    assert!(bits(&straight) != bits(&restarted), "a resume that restarts Adam must differ");
    let _ = (std::fs::remove_dir_all(&a), std::fs::remove_dir_all(&b));
}

/// Every gradient `g` holds for `model`'s parameters, in visiting order.
fn grad_values(model: &Model, g: &GradientsParams) -> Vec<f32> {
    struct V<'a>(&'a GradientsParams, Vec<f32>);
    impl burn::module::ModuleVisitor for V<'_> {
        fn visit_float<const D: usize>(&mut self, p: &burn::module::Param<Tensor<D>>) {
            if let Some(t) = self.0.get::<D>(p.id) {
                self.1.extend(t.into_data().convert::<f32>().try_to_vec::<f32>().unwrap());
            }
        }
    }
    let mut v = V(g, Vec::new());
    model.visit(&mut v);
    v.1
}

/// `threads` = 2: each shard on its own thread against a fork of the
/// model gives the mean of the shards' gradients computed one after the
/// other on the model itself; the step is the same every time it runs;
/// and the shards are different draws (shard 0 is the one-thread batch's
/// stream).
#[test]
fn a_sharded_step_averages_its_shards_gradients_deterministically() {
    let cfg = fixture_config();
    let dev = Device::flex().autodiff();
    let ds = tiny_dataset(&cfg);
    let (model, canon) = init_model(&cfg, 4, &dev);
    let tc = TrainConfig { batch: 2, threads: 2, yaw_aug: true, ..TrainConfig::small() };
    tc.validate().unwrap();
    let frozen = Frozen::new(&model, &cfg, &tc, 1, &ds, &dev);
    let (g1, c1) = step_grads(1, 3, &model, &frozen, &cfg, &tc, &canon, &ds, &dev);
    let (g2, c2) = step_grads(1, 3, &model, &frozen, &cfg, &tc, &canon, &ds, &dev);
    let (v1, v2) = (grad_values(&model, &g1.unwrap()), grad_values(&model, &g2.unwrap()));
    assert!(!v1.is_empty());
    assert_eq!(v1.iter().map(|x| x.to_bits()).collect::<Vec<_>>(), v2.iter().map(|x| x.to_bits()).collect::<Vec<_>>(), "not deterministic");
    assert_eq!(c1, c2);
    // the same two shards one after the other, on the model itself
    let mut acc = burn::optim::GradientsAccumulator::<Model>::new();
    let mut cols = Vec::new();
    for k in 0..2 {
        let (l, c) = batch_loss(1, 3, k, &model, &frozen, &cfg, &tc, &canon, &ds, &dev);
        acc.accumulate(&model, GradientsParams::from_grads((l.unwrap() / 2.0).backward(), &model));
        cols.push(c);
    }
    assert_ne!(cols[0], cols[1], "the two shards drew the same batch");
    let seq = grad_values(&model, &acc.grads());
    assert_eq!(seq.len(), v1.len());
    let scale = seq.iter().fold(0f32, |m, x| m.max(x.abs()));
    let diff = seq.iter().zip(&v1).fold(0f32, |m, (a, b)| m.max((a - b).abs()));
    assert!(diff <= 1e-5 * scale, "threaded vs sequential gradients differ by {diff} (scale {scale})");
    let mean: Vec<f32> = cols[0].iter().zip(&cols[1]).map(|(a, b)| (a + b) / 2.0).collect();
    assert_eq!(c1, mean, "the logged columns are the shards' mean");
    // threads must divide the batch
    assert!(TrainConfig { batch: 3, threads: 2, ..TrainConfig::small() }.validate().is_err());
}

/// The graspability loss of `tc` (validated) on [`tiny_dataset`]'s two views
/// (1 positive and 2 negatives each), seeded planes, the same draw every call.
fn tiny_gsp_loss(tc: &TrainConfig) -> f32 {
    tc.validate().unwrap();
    let cfg = fixture_config();
    let dev = Device::flex();
    let ds = tiny_dataset(&cfg);
    let (model, canon) = init_model(&cfg, 4, &dev);
    let views: Vec<&View> = ds.views.iter().collect();
    let planes = frozen_planes(&model.global, &cfg, &views, &dev);
    let centers: Vec<Vec3> = views.iter().map(|v| v.center).collect();
    let aug = vec![Aug::IDENTITY; views.len()];
    let mut rng = Rng::new(3, 9);
    scalar(&grasp_terms(&model, &cfg, tc, &canon, &ds, &views, &aug, &planes, &centers, &mut rng, &dev).l_gsp)
}

/// `gsp_weights` "prior": a view keeps its own share of graspable points in
/// the loss, scaled by the training set's odds; "balanced" halves each class.
#[test]
fn prior_graspability_weights_keep_each_views_share_and_balance_the_average_view() {
    // a closed view: 1 positive of 1 drawn, 3 of its 99 negatives drawn; odds 10
    let gy = [1.0, 0.0, 0.0, 0.0];
    let pw = [10.0 * 1.0 / 1.0, 99.0 / 3.0, 99.0 / 3.0, 99.0 / 3.0];
    let w = gsp_loss_weights(&gy, &pw, true).unwrap();
    assert!((w.iter().sum::<f32>() - 4.0).abs() < 1e-5, "mean 1: {w:?}");
    let pos_share = w[0] / w.iter().sum::<f32>();
    assert!((pos_share - 10.0 / 109.0).abs() < 1e-6, "positive share {pos_share}: odds × 1 against 99 negatives");
    let b = gsp_loss_weights(&gy, &pw, false).unwrap();
    assert!((b[0] - 2.0).abs() < 1e-6 && b[1..].iter().all(|x| (x - 2.0 / 3.0).abs() < 1e-6), "balanced: {b:?}");
    assert_eq!(gsp_loss_weights(&[0.0, 0.0], &[1.0, 1.0], false), None, "one class: plain BCE");
}

/// When every view has the training set's share of positives, "prior"
/// is "balanced": the same loss from the same draw.
#[test]
fn prior_graspability_loss_equals_balanced_when_every_view_has_the_average_share() {
    let loss = |weights: &str| tiny_gsp_loss(&TrainConfig { gsp_weights: weights.into(), ..TrainConfig::sharp() });
    let (p, b) = (loss("prior"), loss("balanced"));
    assert!(p.is_finite() && p > 0.0, "{p}");
    assert!((p - b).abs() <= 1e-6 * b.abs(), "prior {p} against balanced {b}");
    assert!(TrainConfig { gsp_weights: "natural".into(), ..TrainConfig::sharp() }.validate().is_err());
}

/// `gsp_hard`: half of the kept negatives are the pool's first (random)
/// draws, the other half the highest-scored of the rest.
#[test]
fn hard_negatives_keep_a_random_half_and_the_highest_scored_of_the_rest() {
    let logits = [0.1, 5.0, -3.0, 2.0, 7.0, 0.0];
    assert_eq!(pick_hard_negatives(&logits, 4), vec![0, 1, 4, 3]);
    assert_eq!(pick_hard_negatives(&logits, 3), vec![0, 1, 4], "⌈3/2⌉ random, then the best of the rest");
    assert_eq!(pick_hard_negatives(&logits, 1), vec![0]);
    assert_eq!(pick_hard_negatives(&logits, 9), vec![0, 1, 2, 4, 3, 5], "keep clamped to the pool");
    assert!(pick_hard_negatives(&logits, 0).is_empty());
    assert!(TrainConfig { gsp_hard: 1, ..TrainConfig::sharp() }.validate().is_err(), "a pool of 1 is the random draw: say 0");
    // on a batch: the loss reads the picks only
    let l = tiny_gsp_loss(&TrainConfig { gsp_hard: 4, ..TrainConfig::sharp() });
    assert!(l.is_finite() && l > 0.0, "{l}");
}
