//! The pipeline kernels (fps, gather_rows, pair_score, topk, unique,
//! mppi_sample, crop, crop_mask, mppi_cost, mppi_update, final_pairs,
//! frame_points, and the physics pair score's grasp_contacts, occupancy_com,
//! pair_physics, and the learned ranker's pair_rank), GPU vs CPU
//! reference, each driven through [`Backend::pipe`] so one generic function runs
//! both sides. Inputs are random but *valid* for the kernel (the layouts of
//! `shaders/<k>.wgsl`), on odd shapes (never a multiple of the workgroup size);
//! every GPU output buffer starts NaN-poisoned, so an element the kernel fails to
//! write fails the comparison. Buffers a kernel reads AND writes (stats, in-place
//! planes, mu / sigma) start with the same real values on both sides. Indices and
//! counts (stored as f32) must match exactly; floats within 1e-5 abs + 1e-4 rel.
//! Each test also asserts that its input reaches the interesting paths (some
//! contacts valid and some not, some pairs rejected, empty crops, ...).
use partialbigrasp::backend::{Backend, CpuBackend, GpuBackend};
use partialbigrasp::bufs;
use partialbigrasp::kernels::crop::Crop;
use partialbigrasp::kernels::occupancy_com::{centres, mode as com_mode};
use partialbigrasp::kernels::{
    crop::CropParams, crop_mask::CropMaskParams, final_pairs::FinalPairsParams, fps::FpsParams, frame_points::FramePointsParams,
    gather_rows::GatherRowsParams, mppi_cost::MppiCostParams, mppi_sample::MppiSampleParams, mppi_update::MppiUpdateParams,
    pair_score::PairScoreParams, topk::TopKParams, unique::UniqueParams,
};
use partialbigrasp::kernels::{
    grasp_contacts::GraspContactsParams, occupancy_com::OccupancyComParams, pair_physics::mode, pair_physics::PairPhysicsParams,
};
use partialbigrasp::model::rng::SplitMix64;

use partialbigrasp::kernels::cloud_hits::CloudHitsParams;
use partialbigrasp::kernels::layout::pair::{CLOUD as PAIR_CLOUD, LEN as PAIR_LEN};
use partialbigrasp::kernels::pair_rank::PairRankParams;

use crate::common::{assert_close, gpu, rand_vec};
use crate::parity::rand_rot;

/// A backend the parity tests run on, with the output allocation each side uses.
trait Side: Backend {
    /// An output buffer of `n` floats: NaN-poisoned on the GPU, zeroed on the CPU.
    fn out(&self, n: usize) -> Self::T;
}

impl Side for CpuBackend {
    fn out(&self, n: usize) -> Self::T {
        self.alloc(n).unwrap()
    }
}

impl Side for GpuBackend {
    fn out(&self, n: usize) -> Self::T {
        self.ctx.poisoned(n).unwrap()
    }
}

fn up<B: Backend>(b: &B, v: &[f32]) -> B::T {
    b.upload(v).unwrap()
}
fn rd<B: Backend>(b: &B, t: &B::T) -> Vec<f32> {
    b.read(t).unwrap()
}
fn gpu_backend() -> GpuBackend {
    GpuBackend::new(gpu())
}

/// Integer-valued outputs (indices, counts, copies): bit-for-bit equal values.
#[track_caller]
fn exact(what: &str, got: &[f32], want: &[f32]) {
    assert_close(what, got, want, 0.0, 0.0);
}
/// Float outputs.
#[track_caller]
fn close(what: &str, got: &[f32], want: &[f32]) {
    assert_close(what, got, want, 1e-5, 1e-4);
}

/// `v` rounded to a multiple of `step`.
fn quant(v: f32, step: f32) -> f32 {
    (v / step).round() * step
}

/// All unordered pairs (i < j) of `k` candidates, as the pipeline builds them.
fn pair_list(k: usize) -> Vec<f32> {
    (0..k).flat_map(|i| (i + 1..k).flat_map(move |j| [i as f32, j as f32])).collect()
}

/// A random permutation of 0..n.
fn shuffled(rng: &mut SplitMix64, n: usize) -> Vec<usize> {
    let mut v: Vec<usize> = (0..n).collect();
    for i in (1..n).rev() {
        v.swap(i, rng.below(i + 1));
    }
    v
}

/// A grasp record [16]: random rotation (row-major) at 0..9, `t` at 9..12, then
/// `tail` at 12..16 (p_g, offset, ...).
fn grasp_record(rng: &mut SplitMix64, t: [f32; 3], tail: [f32; 4]) -> Vec<f32> {
    let mut r = rand_rot(rng).to_vec();
    r.extend(t);
    r.extend(tail);
    r
}

/// Stats slots before a kernel runs: distinct sentinels, so a kernel that writes
/// a slot it should not (or misses one it should) shows up.
fn stats0() -> Vec<f32> {
    (0..partialbigrasp::kernels::layout::stats::LEN).map(|i| 100.0 + i as f32).collect()
}

// ---------------------------------------------------------------- fps

fn fps_on<B: Side>(b: &B, p: FpsParams, records: &[f32], contacts: &[f32]) -> (Vec<f32>, Vec<f32>) {
    let (rec, con, stats) = (up(b, records), up(b, contacts), up(b, &stats0()));
    let (cand, dist) = (b.out(p.k as usize), b.out(p.n as usize));
    b.run(&p, bufs!(records: &rec, contacts: &con => cand: &cand, stats: &stats, dist: &dist)).unwrap();
    (rd(b, &cand), rd(b, &stats))
}

#[test]
fn fps_matches_cpu() {
    let mut rng = SplitMix64::new(101);
    let g = gpu_backend();
    // (n, k, thr, grid): `grid` puts the contacts on a 3×3×3 lattice (many
    // duplicates, so FPS runs out of distinct points and takes its early exit) and
    // p_g on eighths (ties for the first pick). Otherwise contacts sit on a
    // 1/256 grid in [-1, 1]³: squared distances are then exact in f32 on both
    // sides (no FMA-vs-separate rounding to flip an argmax), and ties still occur.
    for &(n, k, thr, grid) in &[(37usize, 7usize, 0.3f32, false), (1001, 64, 0.5, false), (203, 50, 0.2, true), (301, 9, 1.5, false)] {
        let mut records = Vec::with_capacity(16 * n);
        let mut contacts = Vec::with_capacity(3 * n);
        for _ in 0..n {
            let mut r = rand_vec(&mut rng, 16);
            let pg = rng.next_f32();
            r[12] = if grid { quant(pg, 0.125) } else { pg };
            records.extend(r);
            for _ in 0..3 {
                let c = rng.next_f32() * 2.0 - 1.0;
                contacts.push(if grid { quant(c, 1.0) * 0.5 } else { quant(c, 1.0 / 256.0) });
            }
        }
        let p = FpsParams { n: n as u32, k: k as u32, thr, _pad: 0 };
        let (want_c, want_s) = fps_on(&CpuBackend, p, &records, &contacts);
        let (got_c, got_s) = fps_on(&g, p, &records, &contacts);
        let what = format!("fps n {n} k {k} thr {thr} grid {grid}");
        let (valid, taken) = (want_s[0] as usize, want_s[1] as usize);
        if thr >= 1.0 {
            // p_g < 1 everywhere: nothing valid, every candidate -1 (the degenerate path, on purpose)
            assert_eq!((valid, taken), (0, 0), "{what}: stats");
            assert!(want_c.iter().all(|&c| c == -1.0), "{what}: cand");
        } else {
            assert!(valid > 0 && valid < n, "{what}: want some contacts above the threshold and some below, got {valid}/{n}");
            if grid {
                assert!(taken > 1 && taken < k, "{what}: the lattice should exhaust distinct points (taken {taken} of {k})");
            } else {
                assert_eq!(taken, k.min(valid), "{what}: taken");
            }
            assert!(want_c[..taken].iter().all(|&c| c >= 0.0 && records[16 * c as usize + 12] > thr), "{what}: picks valid");
            assert!(want_c[taken..].iter().all(|&c| c == -1.0), "{what}: -1 past the count");
        }
        exact(&format!("{what}: cand"), &got_c, &want_c);
        exact(&format!("{what}: stats"), &got_s, &want_s);
    }
}

// ---------------------------------------------------------------- gather_rows

fn gather_on<B: Side>(b: &B, p: GatherRowsParams, src: &[f32], idx: &[f32]) -> Vec<f32> {
    let (s, i) = (up(b, src), up(b, idx));
    let out = b.out((p.rows * p.width) as usize);
    b.run(&p, bufs!(src: &s, idx: &i => out: &out)).unwrap();
    rd(b, &out)
}

#[test]
fn gather_rows_matches_cpu() {
    let mut rng = SplitMix64::new(102);
    let g = gpu_backend();
    // (source rows, output rows, width): output sizes 203·16, 37·40, 1001·7, 5·3
    for &(n_src, rows, width) in &[(53usize, 203usize, 16usize), (29, 37, 40), (1001, 1001, 7), (3, 5, 3)] {
        let src = rand_vec(&mut rng, n_src * width);
        // every fifth-ish row is -1 (a zero row), the rest index real rows
        let idx: Vec<f32> = (0..rows).map(|r| if r % 5 == 3 { -1.0 } else { rng.below(n_src) as f32 }).collect();
        assert!(idx.iter().any(|&i| i < 0.0), "some negative indices");
        let p = GatherRowsParams { rows: rows as u32, width: width as u32, ..Default::default() };
        let want = gather_on(&CpuBackend, p, &src, &idx);
        exact(&format!("gather_rows {n_src}→{rows}×{width}"), &gather_on(&g, p, &src, &idx), &want);
    }
}

// ---------------------------------------------------------------- pair_score

fn pair_score_on<B: Side>(b: &B, p: PairScoreParams, logits: &[f32], pairs: &[f32], rec: &[f32], stats: &[f32]) -> Vec<f32> {
    let (l, pr, r, s) = (up(b, logits), up(b, pairs), up(b, rec), up(b, stats));
    let score = b.out(p.pairs as usize);
    b.run(&p, bufs!(logits: &l, pairs: &pr, rec: &r, stats: &s => score: &score)).unwrap();
    rd(b, &score)
}

#[test]
fn pair_score_matches_cpu() {
    let mut rng = SplitMix64::new(103);
    let g = gpu_backend();
    // (candidate slots k, real candidates nc = stats[1], min distance)
    for &(k, nc, min_dist) in &[(37usize, 29usize, 0.45f32), (23, 23, 0.3), (5, 4, 0.1)] {
        let pairs = pair_list(k);
        let np = pairs.len() / 2;
        let rec: Vec<f32> = (0..k)
            .flat_map(|_| {
                let t = [rng.next_f32() - 0.5, rng.next_f32() - 0.5, rng.next_f32() - 0.5];
                let pg = rng.next_f32();
                grasp_record(&mut rng, t, [pg, 0.02, 0.0, 0.0])
            })
            .collect();
        let logits: Vec<f32> = rand_vec(&mut rng, 2 * np).iter().map(|v| 4.0 * v).collect();
        let mut stats = stats0();
        stats[1] = nc as f32;
        let p = PairScoreParams { pairs: np as u32, depth: 0.1, min_dist, _pad: 0 };
        let want = pair_score_on(&CpuBackend, p, &logits, &pairs, &rec, &stats);
        let what = format!("pair_score k {k} nc {nc}");
        let real = |q: usize| (pairs[2 * q] as usize) < nc && (pairs[2 * q + 1] as usize) < nc;
        let scored = (0..np).filter(|&q| want[q] >= 0.0).count();
        let too_close = (0..np).filter(|&q| real(q) && want[q] < 0.0).count();
        assert!(scored > 0, "{what}: no pair scored");
        if np > 100 {
            assert!(too_close > 0, "{what}: no real pair is too close, the distance test is not exercised");
        }
        assert!((0..np).all(|q| real(q) || want[q] == -1.0), "{what}: pairs past stats[1] are -1");
        assert!(want.iter().all(|&s| s == -1.0 || (s > 0.0 && s < 1.0)), "{what}: scores in (0, 1) or -1");
        // sigmoid through exp: float tolerance; a -1 vs score mismatch is far outside it
        close(&what, &pair_score_on(&g, p, &logits, &pairs, &rec, &stats), &want);
    }
}

// ---------------------------------------------------------------- topk

fn topk_on<B: Side>(b: &B, p: TopKParams, scores: &[f32]) -> (Vec<f32>, Vec<f32>) {
    let (s, stats) = (up(b, scores), up(b, &stats0()));
    let (sel, work) = (b.out(p.k as usize), b.out(p.n as usize));
    b.run(&p, bufs!(scores: &s => sel: &sel, stats: &stats, work: &work)).unwrap();
    (rd(b, &sel), rd(b, &stats))
}

#[test]
fn topk_matches_cpu() {
    let mut rng = SplitMix64::new(104);
    let g = gpu_backend();
    // (n, k, slot, fraction invalid, quantize to sixteenths (many ties, 0.0 included));
    // k over TOPK_CHUNK (128) runs several launches: (203, 150) runs out of scores
    // in the first, (1001, 700) in the fourth, and (19900, 1000) is the pipeline's
    // size (200 candidates, physics.k_pairs) that one long launch got wrong on lavapipe
    for &(n, k, slot, bad, ties) in &[
        (1001usize, 37usize, 2u32, 0.3f32, true),
        (203, 150, 5, 0.4, false),
        (37, 37, 2, 0.1, true),
        (1001, 301, 5, 0.5, false),
        (1001, 700, 5, 0.5, false),
        (19900, 1000, 5, 0.05, false),
    ] {
        let scores: Vec<f32> = (0..n)
            .map(|_| {
                let v = rng.next_f32();
                if rng.next_f32() < bad {
                    -1.0
                } else if ties {
                    quant(v, 1.0 / 16.0)
                } else {
                    v
                }
            })
            .collect();
        let p = TopKParams { n: n as u32, k: k as u32, slot, start: 0 };
        let (want_sel, want_st) = topk_on(&CpuBackend, p, &scores);
        let what = format!("topk n {n} k {k}");
        let nonneg = scores.iter().filter(|&&s| s >= 0.0).count();
        let count = want_st[slot as usize] as usize;
        assert_eq!(count, k.min(nonneg), "{what}: count");
        assert!(want_sel[..count].iter().all(|&i| i >= 0.0), "{what}: selections");
        if ties {
            let vals: Vec<f32> = want_sel[..count].iter().map(|&i| scores[i as usize]).collect();
            assert!(vals.windows(2).any(|w| w[0] == w[1]), "{what}: the tie-break path is not exercised");
        }
        let (got_sel, got_st) = topk_on(&g, p, &scores);
        exact(&format!("{what}: sel"), &got_sel, &want_sel);
        exact(&format!("{what}: stats"), &got_st, &want_st);
    }
    // k beyond the non-negative scores: the -1 tail is written too
    let scores: Vec<f32> = (0..203).map(|i| if i % 7 == 0 { rng.next_f32() } else { -1.0 }).collect();
    let p = TopKParams { n: 203, k: 64, slot: 2, start: 0 };
    let (want_sel, want_st) = topk_on(&CpuBackend, p, &scores);
    assert_eq!(want_st[2], 29.0, "29 non-negative scores");
    assert!(want_sel[29..].iter().all(|&i| i == -1.0));
    let (got_sel, got_st) = topk_on(&g, p, &scores);
    exact("topk short: sel", &got_sel, &want_sel);
    exact("topk short: stats", &got_st, &want_st);
}

// ---------------------------------------------------------------- unique

fn unique_on<B: Side>(b: &B, p: UniqueParams, sel: &[f32], pairs: &[f32]) -> (Vec<f32>, Vec<f32>, Vec<f32>) {
    let (s, pr, stats) = (up(b, sel), up(b, pairs), up(b, &stats0()));
    let (slots, uniq, map) = (b.out(3 * p.k as usize), b.out(p.kc as usize), b.out(p.kc as usize));
    b.run(&p, bufs!(sel: &s, pairs: &pr => slots: &slots, uniq: &uniq, stats: &stats, map: &map)).unwrap();
    (rd(b, &slots), rd(b, &uniq), rd(b, &stats))
}

#[test]
fn unique_matches_cpu() {
    let mut rng = SplitMix64::new(105);
    let g = gpu_backend();
    // (candidates kc, selections k, valid selections, only pairs among the first `lim` candidates)
    for &(kc, k, nsel, lim) in &[(37usize, 64usize, 50usize, 37usize), (37, 203, 203, 37), (29, 37, 11, 13), (67, 5, 5, 67)] {
        let pairs = pair_list(kc);
        let np = pairs.len() / 2;
        // distinct pair indices (as top-k gives them), restricted to pairs within `lim`
        let eligible: Vec<usize> = (0..np).filter(|&q| (pairs[2 * q + 1] as usize) < lim).collect();
        let order = shuffled(&mut rng, eligible.len());
        let mut sel: Vec<f32> = order[..nsel].iter().map(|&o| eligible[o] as f32).collect();
        sel.resize(k, -1.0);
        let p = UniqueParams { k: k as u32, kc: kc as u32, ..Default::default() };
        let (want_sl, want_u, want_st) = unique_on(&CpuBackend, p, &sel, &pairs);
        let what = format!("unique kc {kc} k {k} sel {nsel}");
        let nu = want_st[3] as usize;
        assert!(nu >= 2 && nu <= lim.min(2 * nsel), "{what}: {nu} unique grasps");
        if 2 * nsel > lim {
            assert!(nu < 2 * nsel, "{what}: no candidate is reused, the dedup path is not exercised");
        }
        assert!(want_u[..nu].iter().all(|&c| c >= 0.0) && want_u[nu..].iter().all(|&c| c == -1.0), "{what}: uniq");
        let (got_sl, got_u, got_st) = unique_on(&g, p, &sel, &pairs);
        exact(&format!("{what}: slots"), &got_sl, &want_sl);
        exact(&format!("{what}: uniq"), &got_u, &want_u);
        exact(&format!("{what}: stats"), &got_st, &want_st);
    }
}

// ---------------------------------------------------------------- mppi_sample

struct SampleIn {
    base: Vec<f32>,
    mu: Vec<f32>,
    sigma: Vec<f32>,
    stats: Vec<f32>,
}

fn sample_on<B: Side>(b: &B, p: MppiSampleParams, i: &SampleIn) -> [Vec<f32>; 3] {
    let (base, mu, sigma, stats) = (up(b, &i.base), up(b, &i.mu), up(b, &i.sigma), up(b, &i.stats));
    let c = (p.grasps * p.samples) as usize;
    let (xi, pose, crop) = (b.out(6 * c), b.out(12 * c), b.out(16 * c));
    b.run(&p, bufs!(base: &base, mu: &mu, sigma: &sigma, stats: &stats => xi: &xi, pose: &pose, crop: &crop)).unwrap();
    [rd(b, &xi), rd(b, &pose), rd(b, &crop)]
}

/// A random symmetric positive-definite 6×6 (row-major): s·(M Mᵀ)/6 + d·I.
fn spd6(rng: &mut SplitMix64, s: f32, d: f32) -> Vec<f32> {
    let m = rand_vec(rng, 36);
    let mut a = vec![0f32; 36];
    for i in 0..6 {
        for j in 0..6 {
            let dot: f32 = (0..6).map(|k| m[6 * i + k] * m[6 * j + k]).sum();
            a[6 * i + j] = s * dot / 6.0 + if i == j { d } else { 0.0 };
        }
    }
    a
}

#[test]
fn mppi_sample_matches_cpu_in_every_mode() {
    let mut rng = SplitMix64::new(106);
    let g = gpu_backend();
    // (grasp slots U, samples S, used slots stats[3]); U·S = 259, 37, 1001: not multiples of 64
    for &(u, s, used) in &[(37usize, 7usize, 30usize), (37, 1, 37), (13, 77, 9)] {
        let base: Vec<f32> = (0..u)
            .flat_map(|_| {
                let t = [rng.next_f32() - 0.5, rng.next_f32() - 0.5, rng.next_f32()];
                let pg = rng.next_f32();
                grasp_record(&mut rng, t, [pg, 0.02, 0.0, 0.0])
            })
            .collect();
        let mu: Vec<f32> = rand_vec(&mut rng, 6 * u).iter().map(|v| 0.05 * v).collect();
        // realistic scales (σ_t ≈ 2 cm, σ_r ≈ 0.1 rad) with full correlations; sampled
        // rotations reach ~0.3 rad, past the Taylor switch of se3_exp
        let sigma: Vec<f32> = (0..u).flat_map(|_| spd6(&mut rng, 0.01, 1e-4)).collect();
        let mut stats = stats0();
        stats[3] = used as f32;
        let inp = SampleIn { base, mu, sigma, stats };
        for (mode, standoff) in (0..4u32).flat_map(|m| [(m, 0.0f32), (m, 0.013)]) {
            let p = MppiSampleParams {
                grasps: u as u32,
                samples: s as u32,
                iter: 3,
                seed: 0x1234_5678 + mode,
                mode,
                d_crop: 0.07,
                crop_size: 0.24,
                standoff,
            };
            let want = sample_on(&CpuBackend, p, &inp);
            let what = format!("mppi_sample U {u} S {s} used {used} mode {mode} standoff {standoff}");
            if standoff > 0.0 {
                // the same ξ and rotations; the translation moves back along the approach (R's column 1)
                let flat = sample_on(&CpuBackend, MppiSampleParams { standoff: 0.0, ..p }, &inp);
                assert_eq!(want[0], flat[0], "{what}: xi");
                for e in 0..u * s {
                    let (q, f) = (&want[1][12 * e..12 * e + 12], &flat[1][12 * e..12 * e + 12]);
                    assert_eq!(q[..9], f[..9], "{what}: rotation of sample {e}");
                    for i in 0..3 {
                        let moved = f[9 + i] - standoff * f[3 * i + 1];
                        assert!((q[9 + i] - moved).abs() < 1e-6, "{what}: sample {e} t[{i}] {} against {moved}", q[9 + i]);
                    }
                }
            }
            let xi_max = want[0].iter().fold(0f32, |a, &b| a.max(b.abs()));
            match mode {
                0 => assert!(xi_max > 0.1, "{what}: samples should spread (max |xi| {xi_max})"),
                1 => assert_eq!(&want[0][..6], &inp.mu[..6], "{what}: xi = mu"),
                2 => assert_eq!(xi_max, 0.0, "{what}: xi = 0"),
                _ => {
                    // sample-then-zero: the last sample of every grasp is the unrefined pose
                    for uu in 0..u {
                        let last = &want[0][6 * (uu * s + s - 1)..6 * (uu * s + s)];
                        assert!(last.iter().all(|&v| v == 0.0), "{what}: grasp {uu}'s last sample must be xi = 0");
                    }
                    assert!(s == 1 || xi_max > 0.1, "{what}: the other samples should spread (max |xi| {xi_max})");
                }
            }
            // the crop key (record slot 15) seeds each crop's resampling: the sample's
            // index, or in mode 3 the index it would have in the unfolded evaluations
            let keys: Vec<f32> = (0..u * s)
                .map(|e| {
                    let (uu, ss) = (e / s, e % s);
                    match (mode, ss + 1 == s) {
                        (3, true) => uu as f32,
                        (3, false) => (uu * (s - 1) + ss) as f32,
                        _ => e as f32,
                    }
                })
                .collect();
            let got_keys: Vec<f32> = (0..u * s).map(|e| want[2][16 * e + 15]).collect();
            assert_eq!(got_keys, keys, "{what}: crop keys");
            if used < u {
                assert!(want[1][12 * s * used + 9] > 9000.0, "{what}: unused slots are moved far away");
            }
            let got = sample_on(&g, p, &inp);
            // Cholesky, Box–Muller (log, cos) and se3_exp (sin, cos) on both sides: float tolerance
            if mode == 2 || (mode == 3 && s == 1) {
                // ξ = 0 is the whole answer (assert_close refuses an all-zero reference);
                // a NaN (unwritten) element fails here too
                assert!(got[0].iter().all(|&v| v == 0.0), "{what}: xi must be all zero");
            } else {
                close(&format!("{what}: xi"), &got[0], &want[0]);
            }
            close(&format!("{what}: pose"), &got[1], &want[1]);
            close(&format!("{what}: crop"), &got[2], &want[2]);
        }
    }
}

// ---------------------------------------------------------------- crop

fn crop_on<B: Side>(b: &B, p: CropParams, crops: usize, cloud: &[f32], rec: &[f32]) -> [Vec<f32>; 3] {
    let (c, r) = (up(b, cloud), up(b, rec));
    let nl = p.n_local as usize;
    let scratch = b.out(crops * p.n as usize);
    let (pts, counts, rec_out) = (b.out(crops * nl * 3), b.out(crops), b.out(crops * 16));
    b.run(&Crop { p: p, crops: crops }, bufs!(cloud: &c, rec: &r => scratch: &scratch, pts: &pts, counts: &counts, rec_out: &rec_out))
        .unwrap();
    [rd(b, &pts), rd(b, &counts), rd(b, &rec_out)]
}

#[test]
fn crop_matches_cpu() {
    let mut rng = SplitMix64::new(107);
    let g = gpu_backend();
    // 23 crop records; the chunk is crops first..first + crops of them
    let (all, n) = (23usize, 1001usize);
    // sizes against a cloud of ~1000 points in [-1, 1]³: ~3, ~64, ~216, ~510 points
    // inside, and a crop centred far away (empty)
    let sizes = [0.3f32, 0.8, 1.2, 1.6, 0.5];
    let rec: Vec<f32> = (0..all)
        .flat_map(|i| {
            let size = sizes[i % sizes.len()];
            let c = if i % sizes.len() == 4 { [10.0, 10.0, 10.0] } else { [0.3 * rand_vec(&mut rng, 1)[0], 0.2, -0.1] };
            // slot 15: the crop key that seeds the resampling offset
            grasp_record(&mut rng, c, [size, 0.0, 0.0, (3 * i) as f32])
        })
        .collect();
    // The cloud, minus points within 1e-4 of a crop's box faces: which side of the
    // boundary such a point falls on depends on the last bit of R^T (p - c), where
    // FMA contraction on one side legitimately differs (the kernel is not wrong).
    let near_face = |q: [f32; 3]| {
        (0..all).any(|k| {
            let b = &rec[16 * k..16 * k + 16];
            let d: Vec<f64> = (0..3).map(|a| q[a] as f64 - b[9 + a] as f64).collect();
            (0..3).any(|a| {
                let l = (0..3).map(|j| b[3 * j + a] as f64 * d[j]).sum::<f64>();
                (l.abs() - 0.5 * b[12] as f64).abs() < 1e-4
            })
        })
    };
    let mut cloud = Vec::with_capacity(3 * n);
    while cloud.len() < 3 * n {
        let q = [rng.next_f32() * 2.0 - 1.0, rng.next_f32() * 2.0 - 1.0, rng.next_f32() * 2.0 - 1.0];
        if !near_face(q) {
            cloud.extend(q);
        }
    }
    // (n_local, first, crops): n_local below and above the workgroup size, a chunk
    // that starts past the first record, and one that is the whole set
    for &(nl, first, crops) in &[(37usize, 5usize, 13usize), (301, 0, all), (64, 17, 6)] {
        let p = CropParams { n: n as u32, n_local: nl as u32, first: first as u32, seed: 0xc0ffee };
        let want = crop_on(&CpuBackend, p, crops, &cloud, &rec);
        let what = format!("crop n_local {nl} first {first} crops {crops}");
        let counts = &want[1];
        assert!(counts.iter().any(|&c| c == 0.0), "{what}: an empty crop");
        assert!(counts.iter().any(|&c| c > 0.0 && (c as usize) < nl), "{what}: a crop with fewer points than n_local");
        assert!(counts.iter().any(|&c| c as usize > nl), "{what}: a crop with more points than n_local");
        assert_eq!(&want[2][..], &rec[16 * first..16 * (first + crops)], "{what}: rec_out");
        let got = crop_on(&g, p, crops, &cloud, &rec);
        exact(&format!("{what}: counts"), &got[1], &want[1]);
        exact(&format!("{what}: rec_out"), &got[2], &want[2]);
        // the same source points (counts and the selection are exact); coordinates
        // through one 3×3 product and a division
        close(&format!("{what}: pts"), &got[0], &want[0]);
    }
}

// ---------------------------------------------------------------- crop_mask

fn crop_mask_on<B: Side>(b: &B, p: CropMaskParams, counts: &[f32], planes: &[f32]) -> Vec<f32> {
    // in place: the planes start with real values on both sides
    let (c, pl) = (up(b, counts), up(b, planes));
    b.run(&p, bufs!(counts: &c => planes: &pl)).unwrap();
    rd(b, &pl)
}

#[test]
fn crop_mask_matches_cpu() {
    let mut rng = SplitMix64::new(108);
    let g = gpu_backend();
    for &(crops, per) in &[(13usize, 203usize), (37, 1), (3, 1001)] {
        let counts: Vec<f32> = (0..crops).map(|k| if k % 3 == 1 { 0.0 } else { 1.0 + rng.below(500) as f32 }).collect();
        let planes: Vec<f32> = rand_vec(&mut rng, crops * per).iter().map(|v| v + 2.0).collect(); // never 0
        let p = CropMaskParams { crops: crops as u32, per: per as u32, ..Default::default() };
        let want = crop_mask_on(&CpuBackend, p, &counts, &planes);
        let what = format!("crop_mask {crops}×{per}");
        assert!(want.iter().any(|&v| v == 0.0) && want.iter().any(|&v| v != 0.0), "{what}: some crops zeroed, some kept");
        exact(&what, &crop_mask_on(&g, p, &counts, &planes), &want);
    }
}

// ---------------------------------------------------------------- mppi_cost

/// Costs of `all` crops, written chunk by chunk (`chunks` = (first, crops) with
/// each chunk's own logits) into one poisoned buffer: together they cover it.
fn cost_on<B: Side>(b: &B, p: MppiCostParams, all: usize, chunks: &[(usize, usize)], logits: &[Vec<f32>], xi: &[f32]) -> Vec<f32> {
    let xi = up(b, xi);
    let cost = b.out(4 * all);
    let ls: Vec<B::T> = logits.iter().map(|l| up(b, l)).collect();
    for (&(first, crops), l) in chunks.iter().zip(&ls) {
        let p = MppiCostParams { first: first as u32, crops: crops as u32, ..p };
        b.run(&p, bufs!(logits: l, xi: &xi => cost: &cost)).unwrap();
    }
    rd(b, &cost)
}

#[test]
fn mppi_cost_matches_cpu() {
    let mut rng = SplitMix64::new(109);
    let g = gpu_backend();
    // (all crops, chunk boundaries, outer points, inner points, k_top, logits on halves (ties))
    for &(all, ref cuts, no, ni, k_top, ties) in &[
        (203usize, vec![0usize, 128, 203], 13usize, 29usize, 7usize, false),
        (37, vec![0, 37], 5, 4, 1, true),
        (301, vec![0, 1, 257, 301], 21, 43, 10, true),
    ] {
        let chunks: Vec<(usize, usize)> = cuts.windows(2).map(|w| (w[0], w[1] - w[0])).collect();
        let logits: Vec<Vec<f32>> = chunks
            .iter()
            .map(|&(_, c)| rand_vec(&mut rng, c * (no + ni)).iter().map(|&v| if ties { quant(4.0 * v, 0.5) } else { 4.0 * v }).collect())
            .collect();
        let xi: Vec<f32> = rand_vec(&mut rng, 6 * all).iter().map(|v| 0.2 * v).collect();
        let p = MppiCostParams {
            crops: 0,
            first: 0,
            n_outer: no as u32,
            n_inner: ni as u32,
            k_top: k_top as u32,
            w_free: 1.3,
            w_contact: 0.7,
            w_reg: 0.5,
            // the collision term: the mean of the k_outer most occupied outer points
            // (1 = max; more than n_outer = all of them)
            k_outer: [1, 3, 50][no % 3],
            w_collide: 0.9,
            _p0: 0,
            _p1: 0,
        };
        let want = cost_on(&CpuBackend, p, all, &chunks, &logits, &xi);
        // analytic: with only the collision term and k_outer = 1, J is the max outer occupancy
        let only = MppiCostParams { w_free: 0.0, w_contact: 0.0, w_reg: 0.0, k_outer: 1, w_collide: 1.0, ..p };
        let max_only = cost_on(&CpuBackend, only, all, &chunks, &logits, &xi);
        assert!(max_only.chunks(4).all(|c| c[0] == c[1]), "mppi_cost: the collision term with k_outer = 1 is the max outer occupancy");
        let what = format!("mppi_cost all {all} chunks {chunks:?} no {no} ni {ni} k_top {k_top} k_outer {}", p.k_outer);
        for c in want.chunks(4) {
            assert!(c[3] > 0.0 && c[3] <= c[2] && c[1] > 0.0, "{what}: kth / max occupancies {c:?}");
        }
        // sigmoid through exp, then sums: float tolerance
        close(&what, &cost_on(&g, p, all, &chunks, &logits, &xi), &want);
    }
}

// ---------------------------------------------------------------- mppi_update

fn update_on<B: Side>(b: &B, p: MppiUpdateParams, cost: &[f32], xi: &[f32], stats: &[f32], mu0: &[f32], sigma0: &[f32]) -> [Vec<f32>; 2] {
    let (c, x, s) = (up(b, cost), up(b, xi), up(b, stats));
    // read and written: real starting values on both sides (slots >= stats[3] keep them)
    let (mu, sigma) = (up(b, mu0), up(b, sigma0));
    b.run(&p, bufs!(cost: &c, xi: &x, stats: &s => mu: &mu, sigma: &sigma)).unwrap();
    [rd(b, &mu), rd(b, &sigma)]
}

#[test]
fn mppi_update_matches_cpu() {
    let mut rng = SplitMix64::new(110);
    let g = gpu_backend();
    // (slots U, samples S, stride T ≥ S (0 = S), used slots, lambda); U = 67 spans two
    // workgroups of 64; a stride reads the first S of every T samples (the folded first iteration)
    for &(u, s, t, used, lambda) in
        &[(37usize, 29usize, 0usize, 30usize, 0.3f32), (67, 7, 0, 67, 1.0), (5, 203, 0, 3, 0.05), (41, 12, 13, 40, 0.05)]
    {
        let n = u * t.max(s);
        let cost: Vec<f32> = (0..4 * n).map(|i| if i % 4 == 0 { 2.0 * rng.next_f32() } else { rng.next_f32() }).collect();
        let xi: Vec<f32> = rand_vec(&mut rng, 6 * n).iter().map(|v| 0.1 * v).collect();
        let mut stats = stats0();
        stats[3] = used as f32;
        let mu0: Vec<f32> = rand_vec(&mut rng, 6 * u);
        let sigma0: Vec<f32> = (0..u).flat_map(|_| spd6(&mut rng, 0.01, 1e-4)).collect();
        let p = MppiUpdateParams {
            grasps: u as u32,
            samples: s as u32,
            lambda,
            decay: 0.9,
            floor: 1e-4,
            stride: t as u32,
            ..Default::default()
        };
        let [want_mu, want_sg] = update_on(&CpuBackend, p, &cost, &xi, &stats, &mu0, &sigma0);
        let what = format!("mppi_update U {u} S {s} T {t} used {used} lambda {lambda}");
        if t > s {
            // the samples past S in each stride must not count: poisoning them changes nothing
            let mut c2 = cost.clone();
            for e in (0..n).filter(|e| e % t >= s) {
                c2[4 * e] = -1.0e3;
            }
            let [mu2, _] = update_on(&CpuBackend, p, &c2, &xi, &stats, &mu0, &sigma0);
            assert_eq!(mu2, want_mu, "{what}: samples past S in the stride are ignored");
        }
        assert!(want_mu[..6 * used].iter().zip(&mu0).all(|(a, b)| a != b), "{what}: used slots updated");
        assert_eq!(&want_mu[6 * used..], &mu0[6 * used..], "{what}: unused slots kept");
        assert_eq!(&want_sg[36 * used..], &sigma0[36 * used..], "{what}: unused slots kept");
        let [got_mu, got_sg] = update_on(&g, p, &cost, &xi, &stats, &mu0, &sigma0);
        // softmax through exp and weighted sums over S samples: float tolerance
        close(&format!("{what}: mu"), &got_mu, &want_mu);
        close(&format!("{what}: sigma"), &got_sg, &want_sg);
    }
}

// ---------------------------------------------------------------- final_pairs

#[derive(Clone)]
struct FinalIn {
    slots: Vec<f32>,
    scores: Vec<f32>,
    poses: Vec<f32>,
    cand: Vec<f32>,
    uniq: Vec<f32>,
    evals: Vec<f32>,
    hits: Vec<f32>,
}

fn final_on<B: Side>(b: &B, p: FinalPairsParams, i: &FinalIn) -> [Vec<f32>; 2] {
    let (sl, sc, po) = (up(b, &i.slots), up(b, &i.scores), up(b, &i.poses));
    let (ca, un, ev, hi) = (up(b, &i.cand), up(b, &i.uniq), up(b, &i.evals), up(b, &i.hits));
    let (out, fscore) = (b.out(PAIR_LEN * p.k as usize), b.out(p.k as usize));
    b.run(&p, bufs!(slots: &sl, scores: &sc, poses: &po, cand: &ca, uniq: &un, evals: &ev, hits: &hi => out: &out, fscore: &fscore))
        .unwrap();
    [rd(b, &out), rd(b, &fscore)]
}

#[test]
fn final_pairs_matches_cpu() {
    let mut rng = SplitMix64::new(111);
    let g = gpu_backend();
    // (selected pairs k, of them real, grasp slots U, candidates kc, all pairs)
    for &(k, real, u, kc, np) in &[(37usize, 30usize, 23usize, 29usize, 61usize), (67, 67, 41, 53, 203), (5, 2, 3, 7, 11)] {
        let mut slots = Vec::with_capacity(3 * k);
        for q in 0..k {
            if q < real {
                let a = rng.below(u);
                let b = (a + 1 + rng.below(u - 1)) % u;
                slots.extend([rng.below(np) as f32, a as f32, b as f32]);
            } else {
                slots.extend([-1.0; 3]);
            }
        }
        let uniq: Vec<f32> = shuffled(&mut rng, kc)[..u].iter().map(|&c| c as f32).collect();
        let cand: Vec<f32> = (0..kc)
            .flat_map(|_| {
                let t = rand_vec(&mut rng, 3);
                // p_g at 12; offset at 13: 2|offset| is clamped to max_width 0.08 for |offset| > 0.04
                let tail = [rng.next_f32(), 0.06 * (rng.next_f32() * 2.0 - 1.0), 0.0, 0.0];
                grasp_record(&mut rng, [t[0], t[1], t[2]], tail)
            })
            .collect();
        let inp = FinalIn {
            slots,
            scores: (0..np).map(|_| rng.next_f32()).collect(),
            poses: rand_vec(&mut rng, 12 * u),
            cand,
            uniq,
            // [2][U][4] (before, after): J, max o_outer, max o_inner, kth
            evals: (0..8 * u).map(|_| rng.next_f32()).collect(),
            // [2][U][2] observed points in the body (0..4), in the closing region: at the
            // final poses, then at the unrefined ones (read only with validate = 2)
            hits: (0..2 * u).flat_map(|_| [rng.below(5) as f32, rng.below(40) as f32]).collect(),
        };
        // validate 2 checks twice the occupancies and counts: looser thresholds keep some pairs
        for (validate, max_hits, max_outer, min_inner) in [
            (1u32, -1.0f32, 0.7, 0.3),
            (0, -1.0, 0.7, 0.3),
            (1, 2.0, 0.7, 0.3),
            (0, 0.0, 0.7, 0.3),
            (2, -1.0, 0.9, 0.1),
            (2, 3.0, 0.9, 0.1),
        ] {
            let p = FinalPairsParams {
                k: k as u32,
                validate,
                max_outer,
                min_inner,
                max_width: 0.08,
                grasps: u as u32,
                max_hits,
                ..Default::default()
            };
            let [want_out, want_fs] = final_on(&CpuBackend, p, &inp);
            let what = format!("final_pairs k {k} real {real} U {u} validate {validate} max_hits {max_hits}");
            // the cloud check only removes pairs: every pair it keeps passes the occupancy check too
            if validate == 1 && max_hits >= 0.0 {
                let [_, occ_fs] = final_on(&CpuBackend, FinalPairsParams { max_hits: -1.0, ..p }, &inp);
                for q in 0..real {
                    let r = &want_out[PAIR_LEN * q..PAIR_LEN * (q + 1)];
                    let cloud_ok = r[PAIR_CLOUD] <= max_hits && r[PAIR_CLOUD + 2] <= max_hits;
                    let want = if cloud_ok { occ_fs[q] } else { -1.0 };
                    assert_eq!(want_fs[q], want, "{what}: pair {q} kept iff it passes both checks");
                }
                if real >= 20 {
                    let cut = (0..real).filter(|&q| occ_fs[q] >= 0.0 && want_fs[q] < 0.0).count();
                    assert!(cut > 0, "{what}: the cloud check removes some pairs the occupancy check keeps");
                }
            }
            if validate == 2 {
                // the pair must pass at its final poses (validate 1) and at its unrefined
                // poses: validate 1 on the inputs with the before evals and the unrefined
                // counts moved into the final poses' places
                let [_, fin_fs] = final_on(&CpuBackend, FinalPairsParams { validate: 1, ..p }, &inp);
                let mut unref = inp.clone();
                unref.evals.copy_within(..4 * u, 4 * u);
                unref.hits.copy_within(2 * u.., 0);
                let [_, unref_fs] = final_on(&CpuBackend, FinalPairsParams { validate: 1, ..p }, &unref);
                for q in 0..k {
                    let want = if fin_fs[q] >= 0.0 && unref_fs[q] >= 0.0 { fin_fs[q] } else { -1.0 };
                    assert_eq!(want_fs[q], want, "{what}: pair {q} kept iff it passes at both poses");
                }
                if real >= 20 {
                    let cut = (0..real).filter(|&q| fin_fs[q] >= 0.0 && want_fs[q] < 0.0).count();
                    assert!(cut > 0, "{what}: the unrefined check removes some pairs the final one keeps");
                }
            }
            let kept = want_fs[..real].iter().filter(|&&s| s >= 0.0).count();
            if validate == 0 {
                assert_eq!(kept, real, "{what}: every real pair kept");
            } else if real >= 20 {
                assert!(kept > 0 && kept < real, "{what}: want pairs passing and failing validation, {kept} of {real} kept");
            }
            if real >= 20 {
                let w: Vec<f32> = want_out.chunks(PAIR_LEN).take(real).flat_map(|r| [r[24], r[25]]).collect();
                assert!(w.iter().any(|&v| v == 0.08) && w.iter().any(|&v| v > 0.0 && v < 0.08), "{what}: clamped and unclamped widths");
            }
            assert!(want_fs[real..].iter().all(|&s| s == -1.0), "{what}: -1 past the real pairs");
            let [got_out, got_fs] = final_on(&g, p, &inp);
            // copies, min and abs only: exact
            exact(&format!("{what}: out"), &got_out, &want_out);
            exact(&format!("{what}: fscore"), &got_fs, &want_fs);
        }
    }
}

// ---------------------------------------------------------------- cloud_hits

fn cloud_hits_on<B: Side>(b: &B, p: CloudHitsParams, poses: &[f32], cloud: &[f32], boxes: &[f32], cost: &[f32]) -> [Vec<f32>; 2] {
    let (po, cl, bx, co) = (up(b, poses), up(b, cloud), up(b, boxes), up(b, cost));
    let hits = b.out(2 * p.m as usize);
    b.run(&p, bufs!(poses: &po, cloud: &cl, boxes: &bx => hits: &hits, cost: &co)).unwrap();
    [rd(b, &hits), rd(b, &co)]
}

#[test]
fn cloud_hits_matches_cpu() {
    let mut rng = SplitMix64::new(131);
    let g = gpu_backend();
    let gripper = partialbigrasp::geometry::gripper::GripperConfig::default();
    // (poses, cloud points given, points counted, record stride)
    for &(m, n_all, n, stride) in &[(37usize, 1999usize, 1999usize, 12usize), (3, 70, 41, 16), (131, 517, 517, 12)] {
        let margin = [0.0f32, -0.003, 0.01][m % 3];
        let (nb, boxes) = CloudHitsParams::boxes(&gripper, margin, [0.0, 0.01, 0.0][m % 3]);
        // gripper poses whose fingers are near the origin
        let poses: Vec<f32> = (0..m)
            .flat_map(|_| {
                // the palm 9 cm behind the origin along the approach (R's y column), ± 5 cm
                let mut r = grasp_record(&mut rng, [0.0; 3], [0.0; 4]);
                for a in 0..3 {
                    r[9 + a] = -0.09 * r[3 * a + 1] + 0.1 * (rng.next_f32() - 0.5);
                }
                r.truncate(12);
                r.resize(stride, 0.5);
                r
            })
            .collect();
        // a cube sized so that a gripper (≈ 3·10⁻⁴ m³) holds about one point: some empty, some not
        // (ten times denser for the few-pose case, so that its grippers hold some)
        let side = (n as f32 * if m > 10 { 3e-4 } else { 3e-5 }).cbrt();
        let cloud: Vec<f32> = (0..3 * n_all).map(|_| side * (rng.next_f32() - 0.5)).collect();
        let cost: Vec<f32> = (0..4 * m).map(|_| rng.next_f32()).collect();
        for w in [0.0f32, 0.25] {
            let p = CloudHitsParams { m: m as u32, n: n as u32, nb, stride: stride as u32, w, ..Default::default() };
            let [want_h, want_c] = cloud_hits_on(&CpuBackend, p, &poses, &cloud, &boxes, &cost);
            let what = format!("cloud_hits m {m} n {n} stride {stride} w {w}");
            let (body, seen): (Vec<f32>, Vec<f32>) = want_h.chunks(2).map(|h| (h[0], h[1])).unzip();
            assert!(body.iter().any(|&h| h > 0.0) && seen.iter().any(|&h| h > 0.0), "{what}: some points inside");
            if m > 10 {
                assert!(body.iter().any(|&h| h == 0.0), "{what}: some grippers free");
            }
            for i in 0..m {
                let want = if w == 0.0 { cost[4 * i] } else { cost[4 * i] + w * body[i] };
                assert_eq!(want_c[4 * i], want, "{what}: cost of pose {i} gains w · hits only");
                assert_eq!(&want_c[4 * i + 1..4 * i + 4], &cost[4 * i + 1..4 * i + 4], "{what}: the other cost fields untouched");
            }
            let [got_h, got_c] = cloud_hits_on(&g, p, &poses, &cloud, &boxes, &cost);
            exact(&format!("{what}: hits"), &got_h, &want_h);
            close(&format!("{what}: cost"), &got_c, &want_c);
        }
    }
}

/// Known cases: a wall through the closing region is between the fingers, not
/// in the body; the same wall moved onto a finger, the palm or the stem is in
/// the body; a margin grows the boxes.
#[test]
fn cloud_hits_analytic() {
    let g = partialbigrasp::geometry::gripper::GripperConfig::default();
    let identity = [1.0f32, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0];
    // a pose: rotate 90° about z (x → y) and translate; the cloud is moved the same way
    let rot = [0.0f32, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.3, -0.2, 0.5];
    let to_world = |q: [f32; 3]| [-q[1] + 0.3, q[0] - 0.2, q[2] + 0.5];
    // a 5 × 5 patch of points in the plane x = x0, around (y0, 0), 2 mm apart
    let patch = |x0: f32, y0: f32| -> Vec<[f32; 3]> {
        (0..25).map(|i| [x0, y0 + 0.002 * ((i % 5) as f32 - 2.0), 0.002 * ((i / 5) as f32 - 2.0)]).collect()
    };
    let h = 0.5 * g.max_width;
    // a patch 4–12 mm in front of the palm face (y − finger_base in 4, 6, 8, 10, 12 mm)
    let front = || patch(0.0, g.finger_base() + 0.008);
    let cases: [(&str, Vec<[f32; 3]>, f32, f32, [f32; 2]); 9] = [
        ("wall between the fingers", patch(0.0, g.depth), 0.0, 0.0, [0.0, 25.0]),
        ("wall on a finger", patch(h + 0.5 * g.finger_thickness, g.depth), 0.0, 0.0, [25.0, 0.0]),
        ("wall in the palm", patch(0.0, g.finger_base() - 0.5 * g.palm_depth), 0.0, 0.0, [25.0, 0.0]),
        ("wall in the stem", patch(0.0, 0.03), 0.0, 0.0, [25.0, 0.0]),
        ("wall 3 mm outside a finger", patch(h + g.finger_thickness + 0.003, g.depth), 0.0, 0.0, [0.0, 0.0]),
        ("... inside it with a 5 mm margin", patch(h + g.finger_thickness + 0.003, g.depth), 0.005, 0.0, [25.0, 0.0]),
        ("wall 4-12 mm in front of the palm", front(), 0.0, 0.0, [0.0, 25.0]),
        ("... its 4 and 6 mm rows in a 7 mm palm margin", front(), 0.0, 0.007, [10.0, 25.0]),
        ("... all of it in a 15 mm palm margin", front(), 0.0, 0.015, [25.0, 25.0]),
    ];
    let gpu = gpu_backend();
    for (what, pts, margin, palm, want) in cases {
        let (nb, boxes) = CloudHitsParams::boxes(&g, margin, palm);
        for (pose, map) in [(&identity, false), (&rot, true)] {
            let cloud: Vec<f32> = pts.iter().flat_map(|&q| if map { to_world(q) } else { q }).collect();
            let p = CloudHitsParams { m: 1, n: pts.len() as u32, nb, stride: 12, w: 0.0, ..Default::default() };
            let [h_cpu, _] = cloud_hits_on(&CpuBackend, p, pose, &cloud, &boxes, &[0.0; 4]);
            let [h_gpu, _] = cloud_hits_on(&gpu, p, pose, &cloud, &boxes, &[0.0; 4]);
            assert_eq!(h_cpu, want.to_vec(), "{what} (rotated pose {map}): CPU (body, between)");
            assert_eq!(h_gpu, want.to_vec(), "{what} (rotated pose {map}): GPU (body, between)");
        }
    }
}

// ---------------------------------------------------------------- frame_points

fn frame_on<B: Side>(b: &B, p: FramePointsParams, poses: &[f32], crops: &[f32], pts: &[f32]) -> Vec<f32> {
    let (po, cr, q) = (up(b, poses), up(b, crops), up(b, pts));
    let out = b.out(p.out_len());
    b.run(&p, bufs!(poses: &po, crops: &cr, pts: &q => out: &out)).unwrap();
    rd(b, &out)
}

#[test]
fn frame_points_matches_cpu_and_maps_the_mean_pose_to_the_canonical_crop_frame() {
    let mut rng = SplitMix64::new(120);
    let g = gpu_backend();
    // (grasps, samples, gripper points): 41 × 13 × 105 = 55 965 points, not a multiple of 256
    for &(u, s, nq) in &[(41usize, 13usize, 105usize), (3, 1, 7), (7, 29, 37)] {
        let (d_crop, size) = (0.1f32, 0.24f32);
        // the mean pose of each grasp, and its crop record: centre t + d_crop · approach (R's y column)
        let means: Vec<Vec<f32>> = (0..u)
            .map(|_| {
                let t = [rng.next_f32(), rng.next_f32(), rng.next_f32()];
                grasp_record(&mut rng, t, [0.0; 4])
            })
            .collect();
        let crops: Vec<f32> = means
            .iter()
            .flat_map(|m| {
                let c = [m[9] + d_crop * m[1], m[10] + d_crop * m[4], m[11] + d_crop * m[7]];
                m[..9].iter().copied().chain(c).chain([size, 0.0, 0.0, 0.0]).collect::<Vec<f32>>()
            })
            .collect();
        // samples: the mean itself (s = 0) and random poses near it
        let poses: Vec<f32> = (0..u * s)
            .flat_map(|e| {
                let m = &means[e / s];
                if e % s == 0 {
                    m[..12].to_vec()
                } else {
                    let mut r = grasp_record(&mut rng, [0.0; 3], [0.0; 4])[..12].to_vec();
                    for (k, v) in r[9..12].iter_mut().enumerate() {
                        *v = m[9 + k] + 0.05 * (rng.next_f32() - 0.5);
                    }
                    r
                }
            })
            .collect();
        let pts: Vec<f32> = rand_vec(&mut rng, 3 * nq).iter().map(|v| 0.06 * v).collect();
        let p = FramePointsParams { grasps: u as u32, samples: s as u32, nq: nq as u32, _pad: 0 };
        let want = frame_on(&CpuBackend, p, &poses, &crops, &pts);
        let what = format!("frame_points U {u} S {s} nq {nq}");
        // analytic: a sample at its mean pose lands on the canonical crop-frame points (q − d_crop·y) / size
        for uu in 0..u {
            for j in 0..nq {
                let o = 3 * ((uu * s) * nq + j);
                let canon = [pts[3 * j] / size, (pts[3 * j + 1] - d_crop) / size, pts[3 * j + 2] / size];
                for k in 0..3 {
                    assert!((want[o + k] - canon[k]).abs() < 1e-5, "{what}: grasp {uu} point {j}: {} vs {}", want[o + k], canon[k]);
                }
            }
        }
        // rotation products and a division on both sides: float tolerance
        close(&what, &frame_on(&g, p, &poses, &crops, &pts), &want);
    }
}

// ---------------------------------------------------------------- physics pair score

/// Candidate contact records (`pair_physics::CONTACT_RECORD` layout) squeezing a 0.4 m box
/// centred at the origin across its x or y faces at random heights and offsets;
/// every `invalid`-th one has `valid = 0`.
fn box_contacts(rng: &mut SplitMix64, k: usize, invalid: usize) -> Vec<f32> {
    (0..k)
        .flat_map(|i| {
            let ax = rng.below(2);
            let (u, h) = (0.3 * (rng.next_f32() - 0.5), 0.3 * (rng.next_f32() - 0.5));
            let (mut p0, mut p1, mut n0) = ([0.0f32; 3], [0.0f32; 3], [0.0f32; 3]);
            p0[ax] = -0.2;
            p1[ax] = 0.2;
            p0[1 - ax] = u;
            p1[1 - ax] = u;
            p0[2] = h;
            p1[2] = h;
            n0[ax] = -1.0;
            let n1 = n0.map(|v| -v);
            let valid = if invalid > 0 && i % invalid == invalid - 1 { 0.0 } else { 1.0 };
            p0.into_iter().chain(n0).chain(p1).chain(n1).chain([valid, 0.0, 0.0, 0.0]).collect::<Vec<f32>>()
        })
        .collect()
}

fn pair_physics_on<B: Side>(b: &B, p: PairPhysicsParams, pairs: &[f32], contacts: &[f32], coms: &[f32], critic: &[f32]) -> Vec<f32> {
    let (pr, ct, cm, cr) = (up(b, pairs), up(b, contacts), up(b, coms), up(b, critic));
    let score = b.out(p.pairs as usize);
    b.run(&p, bufs!(pairs: &pr, contacts: &ct, coms: &cm, critic: &cr => score: &score)).unwrap();
    rd(b, &score)
}

#[test]
fn pair_physics_matches_cpu() {
    use partialbigrasp::kernels::pair_physics::solve;
    let mut rng = SplitMix64::new(130);
    let g = gpu_backend();
    // (candidates, centres, mode, softness, iterations)
    for &(k, ncom, mode, soft, iters) in
        &[(23usize, 5u32, mode::PHYSICS, 0.0f32, 64u32), (19, 1, mode::BOTH, 0.05, 48), (7, 5, mode::BOTH, 0.0, 33)]
    {
        let pairs = pair_list(k);
        let np = pairs.len() / 2;
        let contacts = box_contacts(&mut rng, k, 6);
        let w = 1.0 / ncom as f32;
        let coms: Vec<f32> = (0..ncom).flat_map(|c| [0.04 * c as f32 - 0.05, 0.02, 0.1, w]).collect();
        let critic: Vec<f32> = (0..np).map(|q| if q % 9 == 4 { -1.0 } else { 0.05 + 0.9 * rng.next_f32() }).collect();
        let p =
            PairPhysicsParams { pairs: np as u32, ncom, iters, mode, mu: 0.4, fmax: 60.0, weight: 58.86, tau: 1e-2, soft, _pad: [0; 3] };
        let want = pair_physics_on(&CpuBackend, p, &pairs, &contacts, &coms, &critic);
        let got = pair_physics_on(&g, p, &pairs, &contacts, &coms, &critic);
        let what = format!("pair_physics k {k} ncom {ncom} mode {mode}");
        // the share of each pair, undoing the mode's combination
        let share = |s: f32, q: usize| if mode == mode::BOTH { s / critic[q] } else { s - 1e-3 * critic[q] };
        let shares: Vec<f32> = (0..np).filter(|&q| critic[q] >= 0.0).map(|q| share(want[q], q)).collect();
        assert!(shares.iter().any(|&s| s > 0.99), "{what}: no pair holds under every centre");
        assert!(shares.iter().any(|&s| s < 0.01), "{what}: every pair holds somewhere");
        assert!((0..np).all(|q| (critic[q] < 0.0) == (want[q] == -1.0)), "{what}: -1 exactly where the critic's is");
        // a pass/fail flip between the two float paths is allowed only where the
        // CPU residual is within 2 % of the threshold for some centre
        let v = |r: &[f32], o: usize| [r[o], r[o + 1], r[o + 2]];
        let mut flips = 0;
        for q in 0..np {
            if (got[q] - want[q]).abs() <= 1e-5 + 1e-4 * want[q].abs() {
                continue;
            }
            let (i, j) = (pairs[2 * q] as usize * 16, pairs[2 * q + 1] as usize * 16);
            let pts = [v(&contacts, i), v(&contacts, i + 6), v(&contacts, j), v(&contacts, j + 6)];
            let nrm = [v(&contacts, i + 3), v(&contacts, i + 9), v(&contacts, j + 3), v(&contacts, j + 9)];
            let near = (0..ncom as usize).any(|c| {
                let r = solve(&pts, &nrm, v(&coms, 4 * c), &p).upper;
                (r - p.tau * p.weight).abs() < 0.02 * p.tau * p.weight
            });
            assert!(near, "{what}: pair {q}: GPU {} vs CPU {}, not a borderline case", got[q], want[q]);
            flips += 1;
        }
        assert!(flips * 100 <= np, "{what}: {flips} of {np} pairs flipped");
    }
}

fn grasp_contacts_on<B: Side>(b: &B, p: GraspContactsParams, cand: &[f32], occ: &[f32], stats: &[f32]) -> Vec<f32> {
    let (c, o, s) = (up(b, cand), up(b, occ), up(b, stats));
    let out = b.out(16 * p.k as usize);
    b.run(&p, bufs!(cand: &c, occ: &o, stats: &s => contacts: &out)).unwrap();
    rd(b, &out)
}

#[test]
fn grasp_contacts_matches_cpu() {
    let mut rng = SplitMix64::new(131);
    let g = gpu_backend();
    // (slots, candidates, samples, fallback, threshold)
    for &(k, nc, s, fallback, thr) in &[(41usize, 37usize, 24usize, 1u32, 0.0f32), (13, 13, 7, 0, -0.5), (9, 5, 31, 2, 0.0)] {
        let cand: Vec<f32> = (0..k)
            .flat_map(|_| {
                let t = [rng.next_f32(), rng.next_f32(), rng.next_f32()];
                let o = 0.06 * (rng.next_f32() - 0.5);
                grasp_record(&mut rng, t, [0.9, o, 1.0, 0.0])
            })
            .collect();
        // per line: empty (all free), one occupied run, or occupied at an end
        let occ: Vec<f32> = (0..k)
            .flat_map(|i| {
                let (a, len) = (rng.below(s), 1 + rng.below(s / 2));
                let kind = i % 3;
                (0..s)
                    .map(|j| {
                        let inside = match kind {
                            0 => false,
                            1 => j >= a && j < a + len,
                            _ => j < len,
                        };
                        if inside {
                            0.2 + 2.0 * rng.next_f32()
                        } else {
                            -0.6 - 2.0 * rng.next_f32()
                        }
                    })
                    .collect::<Vec<f32>>()
            })
            .collect();
        let mut stats = stats0();
        stats[1] = nc as f32;
        let p = GraspContactsParams { k: k as u32, samples: s as u32, fallback, _pad: 0, depth: 0.13, half: 0.0425, thr, _pad2: 0.0 };
        let want = grasp_contacts_on(&CpuBackend, p, &cand, &occ, &stats);
        let what = format!("grasp_contacts k {k} samples {s} fallback {fallback}");
        let valid = want.chunks(16).filter(|c| c[12] == 1.0).count();
        assert!(valid > 0, "{what}: no valid contacts");
        if fallback == 0 {
            assert!(valid < nc, "{what}: the empty lines did not come out invalid");
        } else {
            assert_eq!(valid, nc, "{what}: every candidate gets contacts with a fallback");
        }
        assert!(want.chunks(16).skip(nc).all(|c| c.iter().all(|&v| v == 0.0)), "{what}: slots past the candidates are zero");
        close(&what, &grasp_contacts_on(&g, p, &cand, &occ, &stats), &want);
    }
}

fn occupancy_com_on<B: Side>(
    b: &B,
    p: OccupancyComParams,
    logits: &[f32],
    pts: &[f32],
    cloud: &[f32],
    scene: &[f32],
) -> (Vec<f32>, Vec<f32>) {
    let (l, q, c, sc, st) = (up(b, logits), up(b, pts), up(b, cloud), up(b, scene), up(b, &stats0()));
    let coms = b.out(4 * p.ncom as usize);
    b.run(&p, bufs!(logits: &l, pts: &q, cloud: &c, scene: &sc => coms: &coms, stats: &st)).unwrap();
    (rd(b, &coms), rd(b, &st))
}

#[test]
fn occupancy_com_matches_cpu_and_falls_back_to_the_cloud_mean() {
    use partialbigrasp::kernels::layout::stats as slot;
    let mut rng = SplitMix64::new(132);
    let g = gpu_backend();
    // (grid points, cloud points, centres, fraction occupied (0 = none: the fallback))
    for &(q, n, ncom, occupied) in &[(13usize.pow(3), 777usize, 5u32, 0.1f32), (1001, 301, 1, 0.5), (343, 129, 5, 0.0)] {
        let pts = rand_vec(&mut rng, 3 * q).iter().map(|v| 0.5 * v).collect::<Vec<f32>>();
        let logits: Vec<f32> =
            (0..q).map(|_| if rng.next_f32() < occupied { 0.1 + rng.next_f32() } else { -0.1 - rng.next_f32() }).collect();
        let cloud = rand_vec(&mut rng, 3 * n);
        let scene = [0.3, -0.2, 0.5, 1.6];
        let p = OccupancyComParams {
            q: q as u32,
            n: n as u32,
            ncom,
            mode: com_mode::OCCUPANCY,
            offset: 0.03,
            weight: 0.2,
            thr: 0.0,
            _pad2: 0.0,
        };
        let (want, wst) = occupancy_com_on(&CpuBackend, p, &logits, &pts, &cloud, &scene);
        let (got, gst) = occupancy_com_on(&g, p, &logits, &pts, &cloud, &scene);
        let what = format!("occupancy_com q {q} n {n} ncom {ncom}");
        let cnt = logits.iter().filter(|&&v| v > 0.0).count();
        assert_eq!(wst[slot::COM] as usize, cnt, "{what}: occupied count");
        assert_eq!(wst[slot::COM + 1], (cnt == 0) as u32 as f32, "{what}: fallback flag");
        if cnt == 0 {
            let mean: Vec<f32> = (0..3).map(|a| (0..n).map(|i| cloud[3 * i + a]).sum::<f32>() / n as f32).collect();
            assert_close(&format!("{what}: fallback is the cloud mean"), &want[..3], &mean, 1e-5, 1e-4);
        }
        let wsum: f32 = want.chunks(4).map(|c| c[3]).sum();
        assert!((wsum - 1.0).abs() < 1e-6, "{what}: weights sum to {wsum}");
        exact(&format!("{what} stats"), &gst[..slot::COM], &wst[..slot::COM]);
        close(&format!("{what} stats"), &gst[slot::COM..], &wst[slot::COM..]);
        close(&what, &got, &want);
    }
}

#[test]
fn occupancy_com_box_mode_is_the_scene_centre_on_both_paths() {
    use partialbigrasp::kernels::layout::stats as slot;
    let g = gpu_backend();
    let scene = [0.3, -0.2, 0.5, 1.6];
    // poisoned inputs the box mode must not read: every logit occupied, a far cloud
    let (q, n) = (343usize, 129usize);
    let logits = vec![5.0f32; q];
    let pts = vec![0.4f32; 3 * q];
    let cloud = vec![9.0f32; 3 * n];
    for ncom in [1u32, 5] {
        let p = OccupancyComParams { q: q as u32, n: n as u32, ncom, mode: com_mode::BOX, offset: 0.03, weight: 0.2, thr: 0.0, _pad2: 0.0 };
        let want = centres([0.3, -0.2, 0.5], ncom as usize, 0.03, 0.2);
        for (side, (got, st)) in [
            ("cpu", occupancy_com_on(&CpuBackend, p, &logits, &pts, &cloud, &scene)),
            ("gpu", occupancy_com_on(&g, p, &logits, &pts, &cloud, &scene)),
        ] {
            let what = format!("occupancy_com box ncom {ncom} ({side})");
            assert_close(&what, &got, &want, 1e-6, 1e-6);
            assert_eq!(&st[slot::COM..slot::COM + 4], &[0.0, 0.0, 0.3, -0.2], "{what}: stats (occupied, fallback, x, y)");
        }
    }
}

fn pair_rank_on<B: Side>(b: &B, p: PairRankParams, pairs: &[f32], rec: &[f32], phys: &[f32], coms: &[f32], w: &[f32]) -> Vec<f32> {
    let (pr, rc, ph, cm, wt) = (up(b, pairs), up(b, rec), up(b, phys), up(b, coms), up(b, w));
    let score = b.out(p.pairs as usize);
    b.run(&p, bufs!(pairs: &pr, rec: &rc, phys: &ph, coms: &cm, weights: &wt => score: &score)).unwrap();
    rd(b, &score)
}

/// Random ranker weights of hidden width `h` (std > 0, scaled so that the
/// logits spread over a few units).
fn ranker_weights(rng: &mut SplitMix64, h: usize) -> Vec<f32> {
    use partialbigrasp::kernels::pair_rank::{PairRankParams, FEATURES};
    let n = PairRankParams::weights_len(h);
    let mut w: Vec<f32> = rand_vec(rng, n).iter().map(|x| 0.6 * x).collect();
    for s in &mut w[FEATURES..2 * FEATURES] {
        *s = 0.05 + s.abs();
    }
    w
}

#[test]
fn pair_rank_matches_cpu() {
    let mut rng = SplitMix64::new(140);
    let g = gpu_backend();
    // (candidates, hidden width)
    for &(k, h) in &[(23usize, 32usize), (17, 7), (6, 64)] {
        let pairs = pair_list(k);
        let np = pairs.len() / 2;
        let rec: Vec<f32> = (0..k)
            .flat_map(|_| {
                let t = [rng.next_f32() - 0.5, rng.next_f32() - 0.5, 0.3 * rng.next_f32()];
                let (pg, off) = (rng.next_f32(), 0.06 * (rng.next_f32() - 0.5));
                grasp_record(&mut rng, t, [pg, off, 0.0, 0.0])
            })
            .collect();
        // physics scores in [0, 1], some exactly 0, some pairs marked none (-1)
        let phys: Vec<f32> = (0..np)
            .map(|q| {
                if q % 7 == 3 {
                    -1.0
                } else if q % 5 == 1 {
                    0.0
                } else {
                    rng.next_f32()
                }
            })
            .collect();
        let coms = [0.03, -0.02, 0.2, 1.0];
        let w = ranker_weights(&mut rng, h);
        let p = PairRankParams { pairs: np as u32, hidden: h as u32, depth: 0.13, max_width: 0.085 };
        let want = pair_rank_on(&CpuBackend, p, &pairs, &rec, &phys, &coms, &w);
        let got = pair_rank_on(&g, p, &pairs, &rec, &phys, &coms, &w);
        let what = format!("pair_rank k {k} h {h}");
        assert!((0..np).all(|q| (phys[q] < 0.0) == (want[q] == -1.0)), "{what}: -1 exactly where the physics score is");
        let valid: Vec<f32> = want.iter().copied().filter(|s| *s >= 0.0).collect();
        let (lo, hi) = valid.iter().fold((1.0f32, 0.0f32), |(a, b), &s| (a.min(s), b.max(s)));
        assert!(hi - lo > 0.2, "{what}: scores barely spread ({lo}..{hi}): the test would not see a wrong weight");
        assert_close(&what, &got, &want, 1e-5, 1e-4);
    }
}

#[test]
fn pair_rank_features_invariances() {
    use partialbigrasp::kernels::pair_rank::{features, forward, RankGrasp};
    let mut rng = SplitMix64::new(141);
    let rot = |v: [f32; 3], c: f32, s: f32| [c * v[0] - s * v[1], s * v[0] + c * v[1], v[2]];
    for _ in 0..20 {
        let mut g = || {
            let t = [rng.next_f32() - 0.5, rng.next_f32() - 0.5, 0.4 * rng.next_f32()];
            let r = grasp_record(&mut rng, t, [0.7, 0.02, 0.0, 0.0]);
            RankGrasp::from_record(&r, 0.13, 0.085)
        };
        let (a, b) = (g(), g());
        let com = [0.05, -0.1];
        let f0 = features(&a, &b, 0.4, com);
        // yaw about gravity (and any horizontal shift) of the whole scene: same features
        let (th, sh) = (1.234f32, [0.3, -0.7]);
        let (c, s) = (th.cos(), th.sin());
        let m = |x: &RankGrasp| RankGrasp {
            centre: {
                let p = rot(x.centre, c, s);
                [p[0] + sh[0], p[1] + sh[1], p[2]]
            },
            baseline: rot(x.baseline, c, s),
            approach: rot(x.approach, c, s),
            ..*x
        };
        let cm = rot([com[0], com[1], 0.0], c, s);
        let f1 = features(&m(&a), &m(&b), 0.4, [cm[0] + sh[0], cm[1] + sh[1]]);
        for i in 0..f0.len() {
            assert!((f0[i] - f1[i]).abs() < 1e-4, "feature {i} changes under yaw: {} vs {}", f0[i], f1[i]);
        }
        // the gripper's symmetry (baseline → −baseline) does not change them either
        let flip = RankGrasp { baseline: a.baseline.map(|x| -x), ..a };
        let f2 = features(&flip, &b, 0.4, com);
        for i in 0..f0.len() {
            assert!((f0[i] - f2[i]).abs() < 1e-5, "feature {i} changes with the baseline's sign");
        }
        // known entries: widths, graspabilities, score, distance
        assert_eq!((f0[18], f0[20], f0[22]), (a.width, a.graspability, 0.4));
        let d = ((a.centre[0] - b.centre[0]).powi(2) + (a.centre[1] - b.centre[1]).powi(2) + (a.centre[2] - b.centre[2]).powi(2)).sqrt();
        assert!((f0[24] - d).abs() < 1e-6);
        // B's centre lies on +x of the pair frame, A's y equals B's y
        assert!(f0[3] > f0[0] && (f0[1] - f0[4]).abs() < 1e-5);
    }
    // the score of a pair does not depend on the order in the pair list
    let w = ranker_weights(&mut rng, 9);
    let rec: Vec<f32> = (0..2).flat_map(|i| grasp_record(&mut rng, [0.2 * i as f32, 0.1, 0.0], [0.5, 0.03, 0.0, 0.0])).collect();
    let p = PairRankParams { pairs: 1, hidden: 9, depth: 0.13, max_width: 0.085 };
    let (mut s0, mut s1) = ([0.0f32], [0.0f32]);
    forward(&p, &[0.0, 1.0], &rec, &[0.3], &[0.0, 0.0, 0.0, 1.0], &w, &mut s0);
    forward(&p, &[1.0, 0.0], &rec, &[0.3], &[0.0, 0.0, 0.0, 1.0], &w, &mut s1);
    assert!((s0[0] - s1[0]).abs() < 1e-6 && s0[0] > 0.0 && s0[0] < 1.0);
}

/// The CPU twin of the ranker against an independent numpy forward
/// (`tests/fixtures/ranker.json`, frozen: written at 601dbc9 by the numpy
/// trainer `tools/train/ranker.py --fixture`, since replaced by
/// `partialbigrasp-train ranker`, with the shipped ranker's weights): the same features for both orders of
/// dumped val pairs, the same logits and scores; and the shipped
/// `weights/v2-small/ranker.safetensors` (the default until 2026-12-23) holds exactly the fixture's weights.
#[test]
fn pair_rank_cpu_twin_matches_the_trainers_numpy_forward() {
    use partialbigrasp::kernels::pair_rank::{features, forward, logit, RankGrasp};
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join("tests/fixtures/ranker.json")).unwrap();
    let fx: serde_json::Value = serde_json::from_str(&text).unwrap();
    let fl = |v: &serde_json::Value| -> Vec<f32> { v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap() as f32).collect() };
    let (w, h) = (fl(&fx["weights"]), fx["hidden"].as_u64().unwrap() as usize);
    let depth = fx["depth"].as_f64().unwrap() as f32;
    let pairs = fx["pairs"].as_array().unwrap();
    assert!(pairs.len() >= 12);
    let mut labels = [0usize; 2];
    for (n, p) in pairs.iter().enumerate() {
        let r = fl(&p["record"]);
        let com = fl(&p["com"]);
        labels[(r[29] > 0.0) as usize] += 1;
        let g = |e: usize| {
            let o = 12 * e;
            RankGrasp {
                centre: [r[o + 9] + depth * r[o + 1], r[o + 10] + depth * r[o + 4], r[o + 11] + depth * r[o + 7]],
                baseline: [r[o], r[o + 3], r[o + 6]],
                approach: [r[o + 1], r[o + 4], r[o + 7]],
                width: r[24 + e],
                graspability: r[26 + e],
            }
        };
        let (a, b) = (g(0), g(1));
        for (fa, fb, key, lkey) in [(&a, &b, "features_ab", "logit_ab"), (&b, &a, "features_ba", "logit_ba")] {
            let got = features(fa, fb, r[28], [com[0], com[1]]);
            assert_close(&format!("pair {n} {key}"), &got, &fl(&p[key]), 2e-5, 1e-4);
            let l = logit(&got, &w, h);
            let want = p[lkey].as_f64().unwrap() as f32;
            assert!((l - want).abs() < 1e-3 + 1e-4 * want.abs(), "pair {n} {lkey}: {l} vs numpy {want}");
        }
        // through the kernel's CPU twin on grasp records built from the dumped poses
        let rec: Vec<f32> = (0..2)
            .flat_map(|e| {
                let o = 12 * e;
                let mut v = r[o..o + 12].to_vec();
                v.extend([r[26 + e], 0.5 * r[24 + e], 0.0, 0.0]);
                v
            })
            .collect();
        let p_ = PairRankParams { pairs: 1, hidden: h as u32, depth, max_width: 0.085 };
        let mut s = [0.0f32];
        forward(&p_, &[0.0, 1.0], &rec, &[r[28]], &[com[0], com[1], 0.0, 1.0], &w, &mut s);
        let want = p["score"].as_f64().unwrap() as f32;
        assert!((s[0] - want).abs() < 1e-4, "pair {n}: score {} vs numpy {want}", s[0]);
    }
    assert!(labels[0] > 0 && labels[1] > 0, "the fixture holds both classes: {labels:?}");
    let mut wt = partialbigrasp::model::weights::random_weights(&crate::pipeline::small(), 1);
    wt.load_ranker(&root.join("weights/v2-small/ranker.safetensors")).unwrap();
    assert_eq!(wt.ranker_hidden(), Some(h));
    assert_eq!(wt.tensors[partialbigrasp::model::weights::RANKER].data, w, "v2-small's ranker is the fixture's");
}
