//! GPU kernel vs CPU twin, kernel by kernel, on random odd shapes (never a
//! multiple of the workgroup or tile size) with NaN-poisoned output buffers.
//! Every test runs one body on both backends ([`both`]).
use partialbigrasp::gpu::{GpuTensor, Stream};
use partialbigrasp::kernels::csr::{CsrClear, CsrLists, CsrParams};
use partialbigrasp::kernels::scatter_max::ScatterMax;
use partialbigrasp::kernels::scatter_mean::ScatterMean;
use partialbigrasp::kernels::*;
use partialbigrasp::model::rng::SplitMix64;

use crate::common::{assert_close, both, gpu, rand_vec, Out};

fn up(v: &[f32]) -> GpuTensor {
    gpu().upload_f32(v).unwrap()
}

#[test]
fn vn_linear_matches_cpu() {
    let mut rng = SplitMix64::new(1);
    for &(n, cin, cout, add) in &[(37usize, 5usize, 11usize, false), (301, 33, 17, true), (5, 1, 34, false)] {
        let x = rand_vec(&mut rng, n * cin * 3);
        let w = rand_vec(&mut rng, cout * cin);
        let a = rand_vec(&mut rng, n * cout * 3);
        let p = vn_linear::VnLinearParams { n: n as u32, cin: cin as u32, cout: cout as u32, add: add as u32 };
        let [cpu, gpu] = both(&p, &[&x, &w, &a], &[Out::Poison(p.out_len())]);
        assert_close("vn_linear", &gpu[0], &cpu[0], 1e-5, 1e-4);
    }
}

#[test]
fn vn_leaky_relu_matches_cpu() {
    let mut rng = SplitMix64::new(2);
    let count = 1031;
    let x = rand_vec(&mut rng, count * 3);
    let d = rand_vec(&mut rng, count * 3);
    let p = vn_leaky_relu::VnLeakyReluParams { count: count as u32, _p: [0; 3] };
    let [cpu, gpu] = both(&p, &[&x, &d], &[Out::Poison(count * 3)]);
    assert_close("vn_leaky_relu", &gpu[0], &cpu[0], 1e-6, 1e-5);
}

#[test]
fn linear_matches_cpu_for_every_flag() {
    let mut rng = SplitMix64::new(3);
    for (i, &(rows, fin, fout)) in [(67usize, 3usize, 33usize), (129, 45, 1), (1001, 65, 70)].iter().enumerate() {
        for flags in 0..8u32 {
            let x = rand_vec(&mut rng, rows * fin);
            let w = rand_vec(&mut rng, fout * fin);
            let b = rand_vec(&mut rng, fout);
            let a = rand_vec(&mut rng, rows * fout);
            let p = linear::LinearParams { rows: rows as u32, fin: fin as u32, fout: fout as u32, flags };
            let [cpu, gpu] = both(&p, &[&x, &w, &b, &a], &[Out::Poison(p.out_len())]);
            assert_close(&format!("linear case {i} flags {flags}"), &gpu[0], &cpu[0], 1e-5, 1e-4);
        }
    }
}

#[test]
fn conv2d_matches_cpu() {
    let mut rng = SplitMix64::new(4);
    for &(batch, cin, cout, h, w, k, relu) in
        &[(3usize, 5usize, 7usize, 9usize, 11usize, 3usize, 1u32), (2, 17, 33, 13, 13, 3, 0), (5, 9, 3, 7, 5, 1, 0)]
    {
        let x = rand_vec(&mut rng, batch * cin * h * w);
        let wt = rand_vec(&mut rng, cout * cin * k * k);
        let b = rand_vec(&mut rng, cout);
        let p = conv2d::Conv2dParams {
            batch: batch as u32,
            cin: cin as u32,
            cout: cout as u32,
            h: h as u32,
            w: w as u32,
            ksize: k as u32,
            relu,
            _pad: 0,
        };
        let [cpu, gpu] = both(&p, &[&x, &wt, &b], &[Out::Poison(p.out_len())]);
        assert_close("conv2d", &gpu[0], &cpu[0], 1e-5, 1e-4);
    }
}

#[test]
fn conv_transpose_matches_cpu() {
    let mut rng = SplitMix64::new(5);
    for &(batch, cin, cout, h, w) in &[(3usize, 7usize, 5usize, 5usize, 3usize), (2, 33, 17, 8, 9)] {
        let x = rand_vec(&mut rng, batch * cin * h * w);
        let wt = rand_vec(&mut rng, cin * cout * 4);
        let b = rand_vec(&mut rng, cout);
        let p = conv_transpose::ConvTransposeParams {
            batch: batch as u32,
            cin: cin as u32,
            cout: cout as u32,
            h: h as u32,
            w: w as u32,
            _p: [0; 3],
        };
        let [cpu, gpu] = both(&p, &[&x, &wt, &b], &[Out::Poison(p.out_len())]);
        assert_close("conv_transpose", &gpu[0], &cpu[0], 1e-5, 1e-4);
    }
}

#[test]
fn max_pool_and_concat_match_cpu() {
    let mut rng = SplitMix64::new(6);
    let (planes, h, w) = (13usize, 9usize, 7usize);
    let x = rand_vec(&mut rng, planes * h * w);
    let p = max_pool::MaxPoolParams { planes: planes as u32, h: h as u32, w: w as u32, _pad: 0 };
    let [cpu, gpu] = both(&p, &[&x], &[Out::Poison(p.out_len())]);
    assert_close("max_pool", &gpu[0], &cpu[0], 0.0, 0.0);

    let (outer, na, nb) = (19usize, 37usize, 5usize);
    let a = rand_vec(&mut rng, outer * na);
    let b = rand_vec(&mut rng, outer * nb);
    let p = concat::ConcatParams { outer: outer as u32, na: na as u32, nb: nb as u32, _pad: 0 };
    let [cpu, gpu] = both(&p, &[&a, &b], &[Out::Poison(p.out_len())]);
    assert_close("concat", &gpu[0], &cpu[0], 0.0, 0.0);
}

/// Points in the normalized cube, some outside (clamped), many sharing cells.
fn cloud(rng: &mut SplitMix64, n: usize) -> Vec<f32> {
    (0..n * 3).map(|_| (rng.next_f32() - 0.5) * 1.3).collect()
}

/// `u32` values carried as `f32` bits, as the kernels hold them.
fn bits(v: &[f32]) -> Vec<u32> {
    v.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn plane_index_cell_lists_and_scatter_kernels_match_cpu() {
    let mut rng = SplitMix64::new(7);
    for &(batch, n, res, f) in &[(1usize, 1237usize, 8usize, 7usize), (3, 301, 5, 12), (2, 2000, 16, 3)] {
        let pts = cloud(&mut rng, batch * n);
        let feat = rand_vec(&mut rng, batch * n * f);
        let pp = plane_index::PlaneIndexParams { n: n as u32, batch: batch as u32, res: res as u32, _pad: 0 };
        let cp = CsrParams::new(pp.batch, pp.n, pp.res);
        let (total, entries) = (cp.total as usize, cp.entries as usize);
        // clear: counts ← 0 (the other buffers untouched)
        let junk: Vec<f32> = (0..total).map(|i| f32::from_bits(i as u32 * 7)).collect();
        let [cpu, gpu] = both(
            &CsrClear(cp),
            &[&vec![0.0; entries]],
            &[
                Out::From(&junk),
                Out::From(&vec![0.0; total + 1]),
                Out::From(&vec![0.0; cp.nblocks as usize]),
                Out::From(&vec![0.0; entries]),
            ],
        );
        assert!(cpu[0].iter().chain(&gpu[0]).all(|&c| c.to_bits() == 0), "csr clear");
        // plane_index: cell ids and per-cell counts
        let zero = vec![0.0f32; total];
        let [cpu, gpu] = both(&pp, &[&pts], &[Out::Poison(entries), Out::From(&zero)]);
        assert_eq!(bits(&gpu[0]), bits(&cpu[0]), "plane_index ids");
        assert_eq!(bits(&gpu[1]), bits(&cpu[1]), "plane_index counts");
        let (idx, counts) = (cpu[0].clone(), cpu[1].clone());
        // the lists: offsets, block starts and every cell's points, ascending
        let outs = [Out::From(&counts), Out::Poison(total + 1), Out::Poison(cp.nblocks as usize), Out::Poison(entries)];
        let [cpu, gpu] = both(&CsrLists(cp), &[&idx], &outs);
        for (k, what) in ["counts", "offsets", "sums", "list"].iter().enumerate() {
            assert_eq!(bits(&gpu[k]), bits(&cpu[k]), "csr {what}");
        }
        assert_eq!(cpu[1][total].to_bits() as usize, entries, "csr total");
        let (offsets, list) = (cpu[1].clone(), cpu[3].clone());

        let sp = scatter_max::ScatterParams { n: n as u32, batch: batch as u32, res: res as u32, f: f as u32 };
        let [cpu, gpu] =
            both(&ScatterMax(sp), &[&feat, &idx, &offsets, &list], &[Out::Poison(sp.planes_len()), Out::Poison(sp.pooled_len())]);
        assert_close("scatter_max", &gpu[1], &cpu[1], 0.0, 0.0);
        let [cpu, gpu] = both(&ScatterMean(sp), &[&feat, &offsets, &list], &[Out::Poison(sp.planes_len())]);
        assert_close("scatter_mean", &gpu[0], &cpu[0], 1e-6, 1e-5);
    }
}

#[test]
fn scatter_mean_is_deterministic_on_the_gpu() {
    use partialbigrasp::backend::{Backend, GpuBackend};
    let mut rng = SplitMix64::new(8);
    let (n, res, f) = (4001usize, 4usize, 5usize);
    let pts = cloud(&mut rng, n);
    let feat = rand_vec(&mut rng, n * f);
    let pp = plane_index::PlaneIndexParams { n: n as u32, batch: 1, res: res as u32, _pad: 0 };
    let run = || {
        let g = GpuBackend::new(gpu());
        let cells = g.cells(&pp, &g.upload(&pts).unwrap()).unwrap();
        let y = g.scatter_mean(&cells, f, &g.upload(&feat).unwrap()).unwrap();
        g.read(&y).unwrap()
    };
    let a = run();
    let b = run();
    assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()), "two runs differ bitwise");
}

#[test]
fn triplane_query_matches_cpu() {
    let mut rng = SplitMix64::new(9);
    for &(batch, q, res, c) in &[(1usize, 777usize, 13usize, 9usize), (3, 129, 32, 24)] {
        let planes = rand_vec(&mut rng, batch * 3 * c * res * res);
        let pts = cloud(&mut rng, batch * q);
        let p = triplane_query::TriplaneQueryParams { q: q as u32, batch: batch as u32, res: res as u32, c: c as u32 };
        let [cpu, gpu] = both(&p, &[&planes, &pts], &[Out::Poison(p.out_len())]);
        assert_close("triplane_query", &gpu[0], &cpu[0], 1e-5, 1e-4);
    }
}

/// A random rotation (from a random unit quaternion) as row-major 3×3.
pub fn rand_rot(rng: &mut SplitMix64) -> [f32; 9] {
    let q = glam::Quat::from_xyzw(rng.normal(), rng.normal(), rng.normal(), rng.normal()).normalize();
    glam::Mat3::from_quat(q).transpose().to_cols_array()
}

#[test]
fn local_residual_matches_cpu() {
    let mut rng = SplitMix64::new(10);
    let (crops, scenes, rl, rg, c) = (7usize, 2usize, 5usize, 9usize, 6usize);
    let global = rand_vec(&mut rng, scenes * 3 * c * rg * rg);
    let sc: Vec<f32> = (0..scenes).flat_map(|s| [0.1 * s as f32, -0.2, 0.3, 1.6]).collect();
    let mut rec = Vec::new();
    for k in 0..crops {
        rec.extend(rand_rot(&mut rng));
        rec.extend([rng.next_f32() - 0.5, rng.next_f32() - 0.5, rng.next_f32() - 0.2]);
        rec.extend([0.24, (k % scenes) as f32, 0.0, 0.0]);
    }
    let local0 = rand_vec(&mut rng, crops * 3 * c * rl * rl);
    let p = local_residual::LocalResidualParams { crops: crops as u32, res_l: rl as u32, c: c as u32, res_g: rg as u32 };
    let [cpu, gpu] = both(&p, &[&rec, &sc, &global], &[Out::From(&local0)]);
    assert_close("local_residual", &gpu[0], &cpu[0], 1e-5, 1e-4);
    assert!(cpu[0].iter().zip(&local0).any(|(a, b)| (a - b).abs() > 1e-3), "residual changed nothing");
}

#[test]
fn pose_points_grasp_pose_and_critic_pairs_match_cpu() {
    let mut rng = SplitMix64::new(14);
    let (m, nq) = (37usize, 29usize);
    let scene = [0.1f32, -0.2, 0.3, 1.6];
    let pts = rand_vec(&mut rng, nq * 3);
    let mut poses = Vec::new();
    for _ in 0..m {
        poses.extend(rand_rot(&mut rng));
        poses.extend(rand_vec(&mut rng, 3));
    }
    let trans = rand_vec(&mut rng, m * 3);
    for (mode, pz) in [(pose_points::MODE_POSE, &poses), (pose_points::MODE_TRANSLATE, &trans)] {
        let p = pose_points::PosePointsParams { m: m as u32, nq: nq as u32, mode, stride: if mode == 0 { 12 } else { 3 } };
        let [cpu, gpu] = both(&p, &[pz, &pts, &scene], &[Out::Poison(p.out_len())]);
        assert_close(&format!("pose_points mode {mode}"), &gpu[0], &cpu[0], 1e-6, 1e-5);
    }
    let heads = rand_vec(&mut rng, m * 8);
    let p = grasp_pose::GraspPoseParams { m: m as u32, depth: 0.13, _p: [0; 2] };
    let [cpu, gpu] = both(&p, &[&trans, &heads], &[Out::Poison(p.out_len())]);
    assert_close("grasp_pose", &gpu[0], &cpu[0], 1e-5, 1e-4);

    let (np, hid) = (301usize, 67usize);
    let pairs: Vec<f32> = (0..np * 2).map(|_| rng.below(m) as f32).collect();
    let (u, v) = (rand_vec(&mut rng, m * hid), rand_vec(&mut rng, m * hid));
    let p = critic_pairs::CriticPairsParams { pairs: np as u32, hid: hid as u32, _p: [0; 2] };
    let [cpu, gpu] = both(&p, &[&pairs, &u, &v], &[Out::Poison(p.out_len())]);
    assert_close("critic_pairs", &gpu[0], &cpu[0], 0.0, 0.0);
}

#[test]
fn dispatches_past_65535_workgroups_are_split_and_cover_every_element() {
    use partialbigrasp::gpu::split_groups;
    for g in [1u32, 65_535, 65_536, 1_000_003] {
        let [x, y, z] = split_groups(g);
        assert!(x <= 65_535 && y <= 65_535 && z == 1 && x * y >= g, "{g} → {x}×{y}");
    }
    // crop_mask over 2 × 8.5 M floats: 66 407 workgroups of 256, more than one dimension allows
    let (crops, per) = (2usize, 8_500_001usize);
    let planes: Vec<f32> = (0..crops * per).map(|i| (i % 97) as f32 + 1.0).collect();
    let counts = [0.0f32, 3.0];
    let p = crop_mask::CropMaskParams { crops: crops as u32, per: per as u32, ..Default::default() };
    let mut want = planes.clone();
    crop_mask::forward(&p, &counts, &mut want);
    assert!(p.groups()[1] > 1, "the dispatch must need a second dimension");
    let [_, gpu] = both(&p, &[&counts], &[Out::From(&planes)]);
    let got = &gpu[0];
    assert!(got[..per].iter().all(|&v| v == 0.0), "empty crop zeroed");
    assert_eq!(&got[per..], &want[per..], "the last element of the last workgroup row too");
}

/// Regression: the scratch pool used to be shared by every stream of a context.
/// Stream A could drop a scratch buffer whose write was still unsubmitted, stream
/// B reuse it and read its own result back, and A's late submission overwrite it
/// (parallel tests on one context read another test's integers as floats). Now
/// every stream has its own pool; this replays that interleaving.
#[test]
fn streams_do_not_share_scratch_buffers() {
    let mut rng = SplitMix64::new(21);
    let (outer, na, nb) = (3usize, 5usize, 4usize);
    let p = concat::ConcatParams { outer: outer as u32, na: na as u32, nb: nb as u32, _pad: 0 };
    let n = outer * (na + nb);
    let (a1, b1) = (rand_vec(&mut rng, outer * na), rand_vec(&mut rng, outer * nb));
    let (a2, b2) = (rand_vec(&mut rng, outer * na), rand_vec(&mut rng, outer * nb));
    let (sa, sb) = (Stream::new(gpu()), Stream::new(gpu()));
    // A records a write into a scratch buffer and drops it, unsubmitted.
    {
        let x = sa.scratch(n).unwrap();
        sa.run(&p, &[&up(&a1), &up(&b1), &x]).unwrap();
    }
    // B takes a scratch buffer of the same size class, writes and submits.
    let y = sb.scratch(n).unwrap();
    sb.run(&p, &[&up(&a2), &up(&b2), &y]).unwrap();
    sb.flush();
    // A's work is submitted last; it must not land in B's buffer.
    sa.flush();
    let mut want = vec![0.0; n];
    concat::forward(&p, &a2, &b2, &mut want);
    assert_close("B's scratch after A's late submission", &gpu().read_f32(&y).unwrap(), &want, 0.0, 0.0);
    // Within one stream, reuse is still in order: a reused buffer holds the new result.
    let z = {
        let x = sb.scratch(n).unwrap();
        sb.run(&p, &[&up(&a1), &up(&b1), &x]).unwrap();
        drop(x);
        let z = sb.scratch(n).unwrap();
        sb.run(&p, &[&up(&a2), &up(&b2), &z]).unwrap();
        z
    };
    sb.flush();
    assert_close("in-stream reuse", &gpu().read_f32(&z).unwrap(), &want, 0.0, 0.0);
}
