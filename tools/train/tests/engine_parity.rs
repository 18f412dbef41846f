//! The engine (CPU reference, and the GPU path on whatever adapter wgpu
//! finds — lavapipe in CI) against the trainer's fixture. Both sides read the
//! same `tests/fixtures/parity` weights; the expected values come from the
//! trainer's burn forward, so a convention change on either side fails here
//! (flipping the xz plane's axis order in the trainer fails `global_planes`).
//! Like the engine's tests, the GPU test fails (never skips) without an adapter.

use std::path::PathBuf;

use partialbigrasp::model::config::Config;
use std::sync::Arc;

use partialbigrasp::gpu::GpuContext;
use partialbigrasp::model::{Backend, CpuBackend, GpuBackend, Net, Weights};
use safetensors::SafeTensors;

fn dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/fixtures/parity")
}

#[track_caller]
fn close(what: &str, got: &[f32], want: &[f32]) {
    assert_eq!(got.len(), want.len(), "{what}: length");
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(g.is_finite(), "{what}[{i}] = {g}");
        assert!((g - w).abs() <= 1e-4 + 1e-3 * w.abs(), "{what}[{i}]: engine {g} vs trainer {w}");
    }
    assert!(want.iter().any(|x| *x != 0.0), "{what}: all zeros");
}

#[test]
fn engine_cpu_matches_trainer_fixture() {
    check(CpuBackend);
}

#[test]
fn engine_gpu_matches_trainer_fixture() {
    let ctx = GpuContext::from_env().unwrap_or_else(|e| {
        panic!("the GPU parity test needs a wgpu adapter and found none: {e}. Install lavapipe (apt-get install -y mesa-vulkan-drivers libvulkan1).")
    });
    eprintln!("GPU parity on: {}", ctx.describe());
    check(GpuBackend::new(&Arc::new(ctx)));
}

fn check<B: Backend>(backend: B) {
    let d = dir();
    let cfg: Config = serde_json::from_str(&std::fs::read_to_string(d.join("config.json")).unwrap()).unwrap();
    let w = Weights::load(&cfg, &d.join("model.safetensors")).expect("weights");
    let bytes = std::fs::read(d.join("case.safetensors")).unwrap();
    let st = SafeTensors::deserialize(&bytes).unwrap();
    let get = |n: &str| -> Vec<f32> {
        st.tensor(n)
            .unwrap_or_else(|_| panic!("{n}"))
            .data()
            .chunks_exact(4)
            .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
            .collect()
    };
    let net = Net::new(backend, &cfg, &w).expect("net");
    let be = &net.backend;
    let cloud = get("cloud");
    let center = get("center");
    let n = cloud.len() / 3;
    let c3 = [center[0], center[1], center[2]];
    let ss = cfg.scene_size;
    let norm: Vec<f32> = cloud.chunks_exact(3).flat_map(|p| (0..3).map(move |k| (p[k] - c3[k]) / ss)).collect();
    let planes = net.global_encode(&be.upload(&norm).unwrap(), 1, n).unwrap();
    close("global_planes", &be.read(&planes).unwrap(), &get("global_planes"));
    let occ = get("occ_points");
    let lg = net.decode(partialbigrasp::model::Family::Global, &planes, &be.upload(&occ).unwrap(), 1, occ.len() / 3).unwrap();
    close("occ_logits", &be.read(&lg).unwrap(), &get("occ_logits"));
    let contacts = get("contacts");
    let m = contacts.len() / 3;
    let scene = be.upload(&[center[0], center[1], center[2], cfg.scene_size]).unwrap();
    let rec = be.read(&net.grasp_heads(&planes, &be.upload(&contacts).unwrap(), &scene, m).unwrap()).unwrap();
    let (rot, tr, lgt, off) = (get("rotations"), get("translations"), get("graspability_logit"), get("offset"));
    for i in 0..m {
        let r = &rec[16 * i..16 * i + 16];
        close(&format!("rotation {i}"), &r[0..9], &rot[9 * i..9 * i + 9]);
        close(&format!("translation {i}"), &r[9..12], &tr[3 * i..3 * i + 3]);
        close(&format!("graspability logit {i}"), &r[14..15], &lgt[i..i + 1]);
        close(&format!("offset {i}"), &r[13..14], &off[i..i + 1]);
    }
    let poses: Vec<f32> =
        (0..m).flat_map(|i| rot[9 * i..9 * i + 9].iter().chain(&tr[3 * i..3 * i + 3]).copied().collect::<Vec<_>>()).collect();
    let desc = net.critic_descriptors(&planes, &be.upload(&poses).unwrap(), 12, &scene, m).unwrap();
    let pairs: Vec<f32> = (0..m * m).flat_map(|k| [(k / m) as f32, (k % m) as f32]).collect();
    let cl = net.critic_logits(&desc, m, &be.upload(&pairs).unwrap(), m * m).unwrap();
    close("critic_logits", &be.read(&cl).unwrap(), &get("critic_logits"));
    // local encoder
    let lposes = get("local_poses");
    let k = lposes.len() / 16;
    let mut rec = Vec::new();
    for c in 0..k {
        let p = &lposes[16 * c..16 * c + 16];
        let rr = [p[0], p[1], p[2], p[4], p[5], p[6], p[8], p[9], p[10]];
        let (a, t) = ([p[1], p[5], p[9]], [p[3], p[7], p[11]]);
        let cc: Vec<f32> = (0..3).map(|j| t[j] + cfg.local.d_crop * a[j]).collect();
        rec.extend_from_slice(&rr);
        rec.extend_from_slice(&cc);
        rec.extend_from_slice(&[cfg.local.crop_size, 0.0, 0.0, 0.0]);
    }
    let valid = get("local_valid");
    let counts: Vec<f32> = valid.iter().map(|v| if *v > 0.5 { cfg.local.n_local as f32 } else { 0.0 }).collect();
    let lp = net
        .local_encode(
            &be.upload(&get("local_points")).unwrap(),
            k,
            &be.upload(&rec).unwrap(),
            &scene,
            &planes,
            Some(&be.upload(&counts).unwrap()),
        )
        .unwrap();
    close("local_planes", &be.read(&lp).unwrap(), &get("local_planes"));
    let lq = get("local_query");
    let ll = net.decode(partialbigrasp::model::Family::Local, &lp, &be.upload(&lq).unwrap(), k, lq.len() / 3 / k).unwrap();
    close("local_logits", &be.read(&ll).unwrap(), &get("local_logits"));
}
