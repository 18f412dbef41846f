//! The pair ranker's stage (`partialbigrasp-train ranker`): its inputs
//! against the independent numpy forward of the frozen fixture, a planted
//! rule it must learn, the engine scoring the written file as the trainer
//! did, and bad input refused before any work.

use std::path::{Path, PathBuf};

use partialbigrasp::kernels::layout::grasp;
use partialbigrasp::kernels::pair_rank::{forward, PairRankParams, FEATURES};
use partialbigrasp_data::pair_dump::{append, DumpGrasp, DumpPair, Header};
use partialbigrasp_train::ranker::{pair_features, read_ranker, run, score_pairs, Pairs, RankerConfig, RankerRun, Select, Subset};
use partialbigrasp_train::rng::Rng;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn close(a: f32, b: f32, tol: f32) -> bool {
    (a - b).abs() <= tol * (1.0 + b.abs())
}

/// `tests/fixtures/ranker.json` was written by numpy code independent of the
/// engine (the retired `tools/train/ranker.py --fixture`, at 601dbc9): dumped
/// val pairs with that code's inputs for both orders and its score. The
/// trainer's inputs come from the engine's `pair_rank::features` through the
/// dump reader; they and the engine's scores must be numpy's.
#[test]
fn the_stages_inputs_and_scores_are_numpys_on_the_fixture_pairs() {
    let text = std::fs::read_to_string(root().join("tests/fixtures/ranker.json")).unwrap();
    let fx: serde_json::Value = serde_json::from_str(&text).unwrap();
    let depth = fx["depth"].as_f64().unwrap() as f32;
    let h = fx["hidden"].as_u64().unwrap() as usize;
    let w: Vec<f32> = fx["weights"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap() as f32).collect();
    let f32s = |v: &serde_json::Value| -> Vec<f32> { v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap() as f32).collect() };
    let mut pairs = Pairs::default();
    let fixture = fx["pairs"].as_array().unwrap();
    assert!(fixture.len() >= 8);
    for (k, p) in fixture.iter().enumerate() {
        let rec = f32s(&p["record"]);
        let com = f32s(&p["com"]);
        let x = pair_features(&DumpPair::from_floats(&rec), [com[0], com[1]], depth);
        for (o, name) in [(0, "features_ab"), (1, "features_ba")] {
            let want = f32s(&p[name]);
            for i in 0..FEATURES {
                assert!(close(x[o][i], want[i], 1e-5), "pair {k} {name}[{i}]: {} vs numpy {}", x[o][i], want[i]);
            }
        }
        pairs.x.push(x);
        pairs.fc.push(rec[29] > 0.5);
        pairs.fc_free.push(rec[30] > 0.5);
        pairs.physics.push(rec[28]);
        pairs.view.push(0);
    }
    let s = score_pairs(&pairs, &w, h);
    for (k, p) in fixture.iter().enumerate() {
        let want = p["score"].as_f64().unwrap() as f32;
        assert!(close(s[k], want, 1e-5), "pair {k}: score {} vs numpy {want}", s[k]);
    }
}

/// A random rotation (row-major) from a random unit quaternion.
fn rotation(rng: &mut Rng) -> [[f32; 3]; 3] {
    let q = glam::Quat::from_xyzw(rng.normal(), rng.normal(), rng.normal(), rng.normal()).normalize();
    let m = glam::Mat3::from_quat(q);
    [0, 1, 2].map(|r| [m.col(0)[r], m.col(1)[r], m.col(2)[r]])
}

fn dump_grasp(rng: &mut Rng, c: u32) -> DumpGrasp {
    DumpGrasp {
        rot: rotation(rng),
        t: [rng.range(-0.4, 0.4), rng.range(-0.4, 0.4), rng.range(0.0, 0.6)],
        width: rng.range(0.01, 0.08),
        graspability: rng.range(0.5, 1.0),
        candidate: c,
        cloud: Some([0, 0]),
    }
}

/// Writes `views` views of `n` random pairs each to `path`, labelled by a
/// planted rule the physics score knows nothing of: FC when the two grasps'
/// openings sum to more than 9 cm.
fn planted_dump(path: &Path, views: usize, n: usize, seed: u64) {
    let mut rng = Rng::new(seed, 1);
    for v in 0..views {
        let pairs: Vec<DumpPair> = (0..n)
            .map(|k| {
                let (a, b) = (dump_grasp(&mut rng, 2 * k as u32), dump_grasp(&mut rng, 2 * k as u32 + 1));
                let fc = a.width + b.width > 0.09;
                DumpPair { a, b, score: rng.f32(), fc, fc_free: fc && rng.chance(0.5) }
            })
            .collect();
        let h = Header {
            object: format!("planted{v}"),
            category: "box".into(),
            view: 0,
            pairs: 0,
            floats: 0,
            com: Some([rng.range(-0.1, 0.1), rng.range(-0.1, 0.1)]),
            com_fallback: Some(false),
            true_com: [0.0, 0.0, 0.3],
        };
        append(path, &h, &pairs).unwrap();
    }
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pbg-ranker-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The stage learns a rule that ranking by physics cannot see, keeps the
/// best val epoch, and writes weights the engine loads and scores exactly as
/// the trainer's val pass did, through the engine's own record path (the
/// `pair_rank` twin on grasp records). Two runs with one seed write the same weights.
#[test]
fn the_stage_learns_a_planted_rule_and_the_engine_scores_its_file_as_trained() {
    let d = scratch("planted");
    let (tr, va) = (d.join("train.bin"), d.join("val.bin"));
    planted_dump(&tr, 40, 100, 1);
    planted_dump(&va, 8, 100, 2);
    let cfg =
        RankerConfig { hidden: 16, epochs: 8, patience: 8, batch: 128, lr: 3e-3, neg_keep: 1.0, select: Select::Ap, ..Default::default() };
    let job = |out: &str| RankerRun {
        train: vec![tr.clone()],
        val: vec![va.clone()],
        weights: root().join("weights/default"),
        out: d.join(out),
        baseline: None,
    };
    let r = run(&job("a"), &cfg).unwrap();
    let kept = &r.epochs[r.kept_epoch - 1];
    assert!(r.val_physics.ap_fc < 0.6, "physics knows nothing of the rule: AP {}", r.val_physics.ap_fc);
    assert!(kept.val.ap_fc > 0.9, "the ranker learns the planted rule: val AP {} (physics {})", kept.val.ap_fc, r.val_physics.ap_fc);
    assert!(r.epochs.iter().all(|e| e.val.ap_fc <= kept.val.ap_fc), "the kept epoch is the best by --select ap");

    // the engine's loader and its twin on grasp records give the trainer's val scores
    let (w, h) = read_ranker(&d.join("a")).unwrap();
    assert_eq!((h, w.len()), (16, PairRankParams::weights_len(16)));
    let depth = r.depth;
    let max_width = 0.2;
    let va_pairs = Pairs::load(&[va.clone()], Subset::All, depth).unwrap();
    let trained = score_pairs(&va_pairs, &w, h);
    let views = partialbigrasp_data::pair_dump::read(&va).unwrap();
    let mut k = 0;
    for v in &views {
        let mut rec = Vec::new();
        let mut idx = Vec::new();
        let mut phys = Vec::new();
        for (q, p) in v.pairs.iter().enumerate() {
            for g in [&p.a, &p.b] {
                let mut r = vec![0.0f32; grasp::LEN];
                for i in 0..3 {
                    r[grasp::R + 3 * i..grasp::R + 3 * i + 3].copy_from_slice(&g.rot[i]);
                }
                r[grasp::T..grasp::T + 3].copy_from_slice(&g.t);
                r[grasp::GRASPABILITY] = g.graspability;
                r[grasp::OFFSET] = -0.5 * g.width;
                rec.extend(r);
            }
            idx.extend([(2 * q) as f32, (2 * q + 1) as f32]);
            phys.push(p.score);
        }
        let p = PairRankParams { pairs: v.pairs.len() as u32, hidden: h as u32, depth, max_width };
        let mut score = vec![f32::NAN; v.pairs.len()];
        forward(&p, &idx, &rec, &phys, &v.header.com.unwrap(), &w, &mut score);
        for s in score {
            assert!(close(s, trained[k], 1e-5), "pair {k}: engine {s} vs trainer {}", trained[k]);
            k += 1;
        }
    }
    assert_eq!(k, va_pairs.len());

    run(&job("b"), &cfg).unwrap();
    let (wb, hb) = read_ranker(&d.join("b")).unwrap();
    assert!(hb == h && wb == w, "one seed, one ranker: the second run's weights differ");
    std::fs::remove_dir_all(&d).unwrap();
}

/// Bad recipes and missing or one-class dumps are errors that say what is
/// wrong, before any dump is read or any file written.
#[test]
fn bad_input_is_refused_before_any_work() {
    let d = scratch("bad");
    let job = |train: PathBuf, val: PathBuf| RankerRun {
        train: vec![train],
        val: vec![val],
        weights: root().join("weights/default"),
        out: d.join("out"),
        baseline: None,
    };
    let missing = d.join("nothing.bin");
    let e = run(&job(missing.clone(), missing.clone()), &RankerConfig { hidden: 65, ..Default::default() }).unwrap_err().to_string();
    assert!(e.contains("--hidden 65") && e.contains("64"), "{e}");
    let e = run(&job(missing.clone(), missing.clone()), &RankerConfig { neg_keep: 0.0, ..Default::default() }).unwrap_err().to_string();
    assert!(e.contains("--neg-keep"), "{e}");
    let e = run(&job(missing.clone(), missing), &RankerConfig::default()).unwrap_err().to_string();
    assert!(e.contains("nothing.bin") && e.contains("--dump"), "{e}");
    assert!(!d.join("out").exists(), "nothing written on a refused run");

    // a training dump with one class only
    let one = d.join("one.bin");
    let mut rng = Rng::new(3, 1);
    let pairs: Vec<DumpPair> = (0..10)
        .map(|k| DumpPair { a: dump_grasp(&mut rng, k), b: dump_grasp(&mut rng, k + 10), score: 0.5, fc: false, fc_free: false })
        .collect();
    let h = Header {
        object: "o".into(),
        category: "box".into(),
        view: 0,
        pairs: 0,
        floats: 0,
        com: Some([0.0, 0.0]),
        com_fallback: None,
        true_com: [0.0; 3],
    };
    append(&one, &h, &pairs).unwrap();
    let e = run(&job(one.clone(), one), &RankerConfig::default()).unwrap_err().to_string();
    assert!(e.contains("both classes") && e.contains("10 pairs, 0 of them positive"), "{e}");
    assert!(!d.join("out").join("ranker.safetensors").exists());
    std::fs::remove_dir_all(&d).unwrap();
}
