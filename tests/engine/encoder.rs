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
            .local_encode(
                &cpu.backend.upload(&lpts).unwrap(),
                crops,
                &cpu.backend.upload(&rec).unwrap(),
                &cpu.backend.upload(&scenes).unwrap(),
                &tc,
                None,
            )
            .unwrap();
        let lg = g
            .local_encode(
                &g.backend.upload(&lpts).unwrap(),
                crops,
                &g.backend.upload(&rec).unwrap(),
                &g.backend.upload(&scenes).unwrap(),
                &tg,
                None,
            )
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

#[test]
fn grasp_heads_and_split_critic_match_cpu_and_the_unsplit_mlp() {
    use partialbigrasp::kernels::linear::{LinearParams, RELU_OUT};
    let cfg = test_config();
    let w = random_weights(&cfg, 44);
    let mut rng = SplitMix64::new(16);
    let n = 311usize;
    let pts: Vec<f32> = (0..n * 3).map(|_| (rng.next_f32() - 0.5) * 0.9).collect();
    let scene = [0.05f32, -0.02, 0.4, cfg.scene_size];
    let m = 23usize;
    let contacts: Vec<f32> = (0..m * 3).map(|i| scene[i % 3] + (rng.next_f32() - 0.5) * 0.6).collect();
    let cpu_net = Net::new(CpuBackend, &cfg, &w).unwrap();
    let g = Net::new(GpuBackend::new(gpu()), &cfg, &w).unwrap();
    let (tc, tg) = (
        cpu_net.global_encode(&cpu_net.backend.upload(&pts).unwrap(), 1, n).unwrap(),
        g.global_encode(&g.backend.upload(&pts).unwrap(), 1, n).unwrap(),
    );
    let (sc, sg) = (cpu_net.backend.upload(&scene).unwrap(), g.backend.upload(&scene).unwrap());
    let hc = cpu_net.grasp_heads(&tc, &cpu_net.backend.upload(&contacts).unwrap(), &sc, m).unwrap();
    let hg = g.grasp_heads(&tg, &g.backend.upload(&contacts).unwrap(), &sg, m).unwrap();
    let want = cpu_net.backend.read(&hc).unwrap();
    assert_close("grasp records", &g.backend.read(&hg).unwrap(), &want, 1e-4, 1e-3);

    let poses: Vec<f32> = want.chunks(16).flat_map(|r| r[..12].to_vec()).collect();
    let pairs: Vec<f32> = (0..m).flat_map(|a| (0..m).flat_map(move |b| [a as f32, b as f32])).collect();
    let np = m * m;
    let dc = cpu_net.critic_descriptors(&tc, &cpu_net.backend.upload(&poses).unwrap(), 12, &sc, m).unwrap();
    let dg = g.critic_descriptors(&tg, &g.backend.upload(&poses).unwrap(), 12, &sg, m).unwrap();
    let lc = cpu_net.critic_logits(&dc, m, &cpu_net.backend.upload(&pairs).unwrap(), np).unwrap();
    let lg = g.critic_logits(&dg, m, &g.backend.upload(&pairs).unwrap(), np).unwrap();
    let logits = cpu_net.backend.read(&lc).unwrap();
    assert_close("critic logits", &g.backend.read(&lg).unwrap(), &logits, 1e-4, 1e-3);

    // The split first layer equals the MLP on concat(desc_A, desc_B).
    let desc = cpu_net.backend.read(&dc).unwrap();
    let d = cfg.critic.n_queries * cfg.critic.f_lat;
    let k = &cfg.critic;
    let mut cat = Vec::with_capacity(np * 2 * d);
    for a in 0..m {
        for b in 0..m {
            cat.extend_from_slice(&desc[a * d..(a + 1) * d]);
            cat.extend_from_slice(&desc[b * d..(b + 1) * d]);
        }
    }
    let lin = |x: &[f32], name: &str, rows: usize, fin: usize, fout: usize, flags: u32| {
        let mut y = vec![0.0; rows * fout];
        let p = LinearParams { rows: rows as u32, fin: fin as u32, fout: fout as u32, flags };
        partialbigrasp::kernels::linear::forward(
            &p,
            x,
            &w.get(&format!("{name}.weight")).data,
            &w.get(&format!("{name}.bias")).data,
            None,
            &mut y,
        );
        y
    };
    let h1 = lin(&cat, "critic.mlp.0", np, 2 * d, k.hidden[0], RELU_OUT);
    let h2 = lin(&h1, "critic.mlp.1", np, k.hidden[0], k.hidden[1], RELU_OUT);
    let full = lin(&h2, "critic.mlp.2", np, k.hidden[1], 1, 0);
    assert_close("split critic vs unsplit MLP", &logits, &full, 1e-5, 1e-4);
}
