//! Known answers for the CPU reference itself (the oracle must be right too).
use partialbigrasp::kernels::*;
use partialbigrasp::model::rng::SplitMix64;

use crate::common::rand_vec;
use crate::parity::rand_rot;

#[test]
fn conv_with_a_delta_kernel_copies_or_shifts() {
    let (h, w) = (5usize, 6usize);
    let x: Vec<f32> = (0..h * w).map(|i| i as f32 + 1.0).collect();
    let p = conv2d::Conv2dParams { batch: 1, cin: 1, cout: 1, h: h as u32, w: w as u32, ksize: 3, relu: 0, _pad: 0 };
    let mut k = vec![0.0; 9];
    k[4] = 1.0;
    let mut y = vec![0.0; h * w];
    conv2d::forward(&p, &x, &k, &[0.5], &mut y);
    assert!(y.iter().zip(&x).all(|(a, b)| *a == b + 0.5), "centre delta + bias copies the input");
    // delta at (ky=0, kx=1): y[i][j] = x[i-1][j], zero-padded on the first row
    let mut k = vec![0.0; 9];
    k[1] = 1.0;
    conv2d::forward(&p, &x, &k, &[0.0], &mut y);
    for i in 0..h {
        for j in 0..w {
            let want = if i == 0 { 0.0 } else { x[(i - 1) * w + j] };
            assert_eq!(y[i * w + j], want, "shifted delta at ({i},{j})");
        }
    }
}

#[test]
fn transposed_conv_with_unit_weights_upsamples_nearest() {
    let x = vec![1.0, 2.0, 3.0, 4.0];
    let p = conv_transpose::ConvTransposeParams { batch: 1, cin: 1, cout: 1, h: 2, w: 2, _p: [0; 3] };
    let mut y = vec![0.0; 16];
    conv_transpose::forward(&p, &x, &[1.0; 4], &[0.0], &mut y);
    let want = [1., 1., 2., 2., 1., 1., 2., 2., 3., 3., 4., 4., 3., 3., 4., 4.];
    assert_eq!(y, want);
}

#[test]
fn splat_of_one_point_lands_in_the_hand_computed_cells() {
    // (0.2, -0.1, 0.3), R = 8: u = c/1.10001 + 0.5 → x→5, y→3, z→6 (floor(u·8)).
    let pts = [0.2f32, -0.1, 0.3];
    let r = 8usize;
    let pp = plane_index::PlaneIndexParams { n: 1, batch: 1, res: r as u32, _pad: 0 };
    let mut idx = vec![0u32; 3];
    plane_index::forward(&pp, &pts, &mut idx);
    assert_eq!(idx, vec![5 + 8 * 6, 64 + 5 + 8 * 3, 128 + 3 + 8 * 6]);
    let feat = [2.0f32, -3.0];
    let sp = scatter_max::ScatterParams { n: 1, batch: 1, res: r as u32, f: 2 };
    let cb = partialbigrasp::backend::CpuBackend;
    use partialbigrasp::backend::Backend;
    let cells = cb.cells(&pp, &cb.upload(&pts).unwrap()).unwrap();
    let planes = cb.read(&cb.scatter_mean(&cells, 2, &cb.upload(&feat).unwrap()).unwrap()).unwrap();
    assert_eq!(planes.len(), sp.planes_len());
    let mut want = vec![0.0; 3 * 2 * r * r];
    for (pl, cell) in [(0usize, 53usize), (1, 29), (2, 51)] {
        want[(pl * 2) * 64 + cell] = 2.0;
        want[(pl * 2 + 1) * 64 + cell] = -3.0;
    }
    assert_eq!(planes, want);
    // scatter-max of a single point gathers its own feature back from 3 planes
    let mut pooled = vec![0.0; 2];
    scatter_max::forward(&sp, &feat, &idx, &mut pooled);
    assert_eq!(pooled, vec![6.0, -9.0]);
}

#[test]
fn points_outside_the_cube_clamp_to_the_border_cells() {
    let uv = plane_index::plane_uv([5.0, -5.0, 0.0], 1);
    assert_eq!(uv, [1.0 - 1e-5, 0.0]);
    assert_eq!(plane_index::cell(uv, 8), 7);
}

#[test]
fn bilinear_hits_grid_values_at_corners_and_is_exact_on_linear_fields() {
    let (r, c) = (9usize, 1usize);
    // plane 0 (xz) holds f(X, Y) = 2X + 3Y + 1 in pixel units; planes 1, 2 zero.
    let mut planes = vec![0.0f32; 3 * c * r * r];
    for yy in 0..r {
        for xx in 0..r {
            planes[yy * r + xx] = 2.0 * xx as f32 + 3.0 * yy as f32 + 1.0;
        }
    }
    let to_coord = |pix: f32| (pix / (r - 1) as f32 - 0.5) * plane_index::PLANE_PAD;
    let mut pts = Vec::new();
    let mut want = Vec::new();
    for &(px, py) in &[(0.0f32, 0.0f32), (3.0, 5.0), (8.0, 8.0), (2.5, 6.25), (7.9, 0.1)] {
        pts.extend([to_coord(px), 0.0, to_coord(py)]);
        want.push(2.0 * px + 3.0 * py + 1.0);
    }
    let p = triplane_query::TriplaneQueryParams { q: 5, batch: 1, res: r as u32, c: c as u32 };
    let mut out = vec![0.0; 5];
    triplane_query::forward(&p, &planes, &pts, &mut out);
    for (i, (g, w)) in out.iter().zip(&want).enumerate() {
        assert!((g - w).abs() < 1e-3, "query {i}: {g} vs {w}");
    }
}

fn rotate(v: &[f32], r: &[f32; 9]) -> Vec<f32> {
    v.chunks(3).flat_map(|x| (0..3).map(move |i| r[3 * i] * x[0] + r[3 * i + 1] * x[1] + r[3 * i + 2] * x[2])).collect()
}

#[test]
fn vn_linear_and_vn_leaky_relu_are_rotation_equivariant() {
    let mut rng = SplitMix64::new(11);
    let (n, cin, cout) = (23usize, 6usize, 5usize);
    let x = rand_vec(&mut rng, n * cin * 3);
    let w = rand_vec(&mut rng, cout * cin);
    let wd = rand_vec(&mut rng, cin * cin);
    let r = rand_rot(&mut rng);
    let xr = rotate(&x, &r);
    let p = vn_linear::VnLinearParams { n: n as u32, cin: cin as u32, cout: cout as u32, add: 0 };
    let (mut y, mut yr) = (vec![0.0; n * cout * 3], vec![0.0; n * cout * 3]);
    vn_linear::forward(&p, &x, &w, None, &mut y);
    vn_linear::forward(&p, &xr, &w, None, &mut yr);
    crate::common::assert_close("VNLinear(Rx) = R VNLinear(x)", &yr, &rotate(&y, &r), 1e-5, 1e-4);

    let pd = vn_linear::VnLinearParams { n: n as u32, cin: cin as u32, cout: cin as u32, add: 0 };
    let act = |x: &[f32]| {
        let mut d = vec![0.0; n * cin * 3];
        vn_linear::forward(&pd, x, &wd, None, &mut d);
        let mut y = vec![0.0; n * cin * 3];
        vn_leaky_relu::forward(x, &d, &mut y);
        y
    };
    let (a, ar) = (act(&x), act(&xr));
    crate::common::assert_close("VNLeakyReLU(Rx) = R VNLeakyReLU(x)", &ar, &rotate(&a, &r), 1e-5, 1e-4);
    // and it is not the identity: some channel was projected
    assert!(a.iter().zip(&x).any(|(p, q)| (p - q).abs() > 1e-3));
}

#[test]
fn vn_leaky_relu_keeps_aligned_and_projects_opposed_vectors() {
    // <x,d> ≥ 0 → y = x; d = −x → q = 0, y = 0.2 x
    let x = [1.0f32, 2.0, -1.0, 1.0, 2.0, -1.0];
    let d = [1.0f32, 0.0, 0.0, -1.0, -2.0, 1.0];
    let mut y = [0.0; 6];
    vn_leaky_relu::forward(&x, &d, &mut y);
    assert_eq!(&y[..3], &x[..3]);
    for a in 0..3 {
        assert!((y[3 + a] - 0.2 * x[3 + a]).abs() < 1e-5);
    }
}

#[test]
fn linear_with_identity_weights_and_relus() {
    let x = [1.0f32, -2.0, 3.0, -4.0];
    let w = [1.0f32, 0.0, 0.0, 1.0];
    let p = linear::LinearParams { rows: 2, fin: 2, fout: 2, flags: linear::RELU_IN };
    let mut y = [0.0; 4];
    linear::forward(&p, &x, &w, &[0.5, 0.5], None, &mut y);
    assert_eq!(y, [1.5, 0.5, 3.5, 0.5]);
}

#[test]
fn grasp_pose_is_a_right_handed_rotation_with_the_spec_translation() {
    let mut rng = SplitMix64::new(15);
    let m = 50usize;
    let heads = rand_vec(&mut rng, m * 8);
    let contacts = rand_vec(&mut rng, m * 3);
    let p = grasp_pose::GraspPoseParams { m: m as u32, depth: 0.13, _p: [0; 2] };
    let mut out = vec![0.0; m * 16];
    grasp_pose::forward(&p, &contacts, &heads, &mut out);
    for i in 0..m {
        let r = &out[16 * i..16 * i + 16];
        let rm = glam::Mat3::from_cols_array(&[r[0], r[3], r[6], r[1], r[4], r[7], r[2], r[5], r[8]]);
        assert!((rm.determinant() - 1.0).abs() < 1e-5, "det R = {}", rm.determinant());
        assert!((rm.transpose() * rm - glam::Mat3::IDENTITY).to_cols_array().iter().all(|e| e.abs() < 1e-5));
        let (b, a) = (rm.x_axis, rm.y_axis);
        let bh = glam::Vec3::new(heads[8 * i + 4], heads[8 * i + 5], heads[8 * i + 6]).normalize();
        assert!((b - bh).length() < 1e-5, "x axis = normalized baseline");
        let c = glam::Vec3::from_slice(&contacts[3 * i..3 * i + 3]);
        let t = glam::Vec3::from_slice(&r[9..12]);
        let o = heads[8 * i + 7];
        assert!((t - (c - o * b - 0.13 * a)).length() < 1e-5, "t = c - o b - d a");
        // the contact lies on the finger line: c = t + d a + o b
        assert!(((t + 0.13 * a + o * b) - c).length() < 1e-5);
        assert!((r[12] - 1.0 / (1.0 + (-heads[8 * i]).exp())).abs() < 1e-6);
    }
}
