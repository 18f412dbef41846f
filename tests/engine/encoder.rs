//! Whole-network parity: the global encoder + decoder and the batched local
//! encoder with the global residual, GPU vs the CPU reference, on random weights.
use partialbigrasp::model::rng::SplitMix64;
use partialbigrasp::model::weights::random_weights;
use partialbigrasp::model::{Backend, Config, CpuBackend, Family, GpuBackend, Net};

use crate::common::{assert_close, gpu, rand_vec};
use crate::parity::rand_rot;

fn test_config() -> Config {
    let mut c = Config::small();
    c.plane_res = 16;
    c.local.plane_res = 8;
    c.local.n_local = 67;
    c
}

#[test]
fn global_encoder_and_decoder_match_cpu() {
    let cfg = test_config();
    let w = random_weights(&cfg, 42);
    let cpu = Net::new(CpuBackend, &cfg, &w).unwrap();
    let gpu_net = Net::new(GpuBackend::new(gpu()), &cfg, &w).unwrap();
    let mut rng = SplitMix64::new(12);
    let (scenes, n, q) = (2usize, 523usize, 301usize);
    let pts: Vec<f32> = (0..scenes * n * 3).map(|_| (rng.next_f32() - 0.5) * 0.9).collect();
    let qp: Vec<f32> = (0..scenes * q * 3).map(|_| rng.next_f32() - 0.5).collect();

    let pc = cpu.backend.upload(&pts).unwrap();
    let pg = gpu_net.backend.upload(&pts).unwrap();
    let tc = cpu.global_encode(&pc, scenes, n).unwrap();
    let tg = gpu_net.global_encode(&pg, scenes, n).unwrap();
    let want = cpu.backend.read(&tc).unwrap();
    assert_close("T_global_post", &gpu_net.backend.read(&tg).unwrap(), &want, 1e-4, 1e-3);

    let lc = cpu.decode(Family::Global, &tc, &cpu.backend.upload(&qp).unwrap(), scenes, q).unwrap();
    let lg = gpu_net.decode(Family::Global, &tg, &gpu_net.backend.upload(&qp).unwrap(), scenes, q).unwrap();
    assert_close("occupancy logits", &gpu_net.backend.read(&lg).unwrap(), &cpu.backend.read(&lc).unwrap(), 1e-4, 1e-3);
}

#[test]
fn local_encoder_with_residual_matches_cpu_and_the_residual_matters() {
    let mut cfg = test_config();
    let w = random_weights(&cfg, 43);
    let mut rng = SplitMix64::new(13);
    let (crops, n) = (5usize, cfg.local.n_local);
    let gpts: Vec<f32> = (0..cfg.inference.n_points.min(400) * 3).map(|_| (rng.next_f32() - 0.5) * 0.9).collect();
    let lpts: Vec<f32> = (0..crops * n * 3).map(|_| rng.next_f32() - 0.5).collect();
    let mut rec = Vec::new();
    for _ in 0..crops {
        rec.extend(rand_rot(&mut rng));
        rec.extend([(rng.next_f32() - 0.5) * 0.5, (rng.next_f32() - 0.5) * 0.5, (rng.next_f32() - 0.5) * 0.5]);
        rec.extend([cfg.local.crop_size, 0.0, 0.0, 0.0]);
    }
    let scenes = [0.0f32, 0.0, 0.0, cfg.scene_size];
    let ng = gpts.len() / 3;
    let run = |cfg: &Config| {
        let cpu = Net::new(CpuBackend, cfg, &w).unwrap();
        let g = Net::new(GpuBackend::new(gpu()), cfg, &w).unwrap();
        let tc = cpu.global_encode(&cpu.backend.upload(&gpts).unwrap(), 1, ng).unwrap();
        let tg = g.global_encode(&g.backend.upload(&gpts).unwrap(), 1, ng).unwrap();
        let lc = cpu
            .local_encode(&cpu.backend.upload(&lpts).unwrap(), crops, &cpu.backend.upload(&rec).unwrap(), &cpu.backend.upload(&scenes).unwrap(), &tc)
            .unwrap();
        let lg = g
            .local_encode(&g.backend.upload(&lpts).unwrap(), crops, &g.backend.upload(&rec).unwrap(), &g.backend.upload(&scenes).unwrap(), &tg)
            .unwrap();
        (cpu.backend.read(&lc).unwrap(), g.backend.read(&lg).unwrap())
    };
    let (want, got) = run(&cfg);
    assert_close("T_local_post (residual)", &got, &want, 1e-4, 1e-3);
    cfg.local.residual = false;
    let (want2, got2) = run(&cfg);
    assert_close("T_local_post (no residual)", &got2, &want2, 1e-4, 1e-3);
    let diff = want.iter().zip(&want2).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
    assert!(diff > 1e-3, "the residual changed nothing (max diff {diff})");
    let _ = rand_vec;
}
