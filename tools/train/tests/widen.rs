//! Widening the grasp heads (`widen::widen_grasp`) keeps what they compute:
//! the widened model's logits, approach, baseline and offset equal the old
//! model's on the tiny fixture config, every other tensor is copied, and a
//! widening that is not one (narrower, other shapes) is refused. Widening the
//! plane channels (`widen::widen_planes`) keeps every output of the fixture's
//! case (occupancy, heads, critic, the local field with its residual) and the
//! old channels of both families' planes.

use burn::tensor::{Device, Tensor};
use glam::Vec3;
use partialbigrasp_train::fixture::compute_case;
use partialbigrasp_train::fixture::{fixture_config, synthetic_cloud};
use partialbigrasp_train::geom::aabb_center;
use partialbigrasp_train::layers::Named;
use partialbigrasp_train::model::{Model, Splat};
use partialbigrasp_train::rng::Rng;
use partialbigrasp_train::weights_io::{init_named, Canon};
use partialbigrasp_train::widen::{heads_wider, planes_wider, widen_grasp, widen_planes};

fn heads(cfg: &partialbigrasp::model::config::Config, named: &Named, cloud: &[Vec3]) -> Vec<Vec<f32>> {
    let dev = Device::flex();
    let model = Model::load(cfg, named, &dev);
    let canon = Canon::from_named(named);
    let center = aabb_center(cloud);
    let pts: Vec<[f32; 3]> = cloud.iter().map(|p| ((*p - center) / cfg.scene_size).to_array()).collect();
    let s = Splat::new(&pts, 1, pts.len(), cfg.plane_res, &[true]);
    let planes = model.global.encode(&pts, &s, &dev);
    let contacts: Vec<Vec3> = cloud.iter().step_by(11).copied().collect();
    let h = model.grasp.forward(&planes, &contacts, &vec![0; contacts.len()], &[center], &canon.query_offsets, cfg.scene_size);
    let v1 = |t: Tensor<1>| t.into_data().convert::<f32>().try_to_vec::<f32>().unwrap();
    let v2 = |t: Tensor<2>| t.into_data().convert::<f32>().try_to_vec::<f32>().unwrap();
    vec![v1(h.logit), v2(h.approach), v2(h.baseline), v1(h.offset)]
}

#[test]
fn widened_heads_compute_what_the_narrow_ones_did() {
    let old_cfg = fixture_config();
    let mut new_cfg = old_cfg.clone();
    new_cfg.grasp.g_lat = 5;
    new_cfg.grasp.head_hidden = 29;
    assert!(heads_wider(&old_cfg, &new_cfg));
    let old = init_named(&old_cfg, 7);
    let new = widen_grasp(&old, &old_cfg, &new_cfg, 8).unwrap();
    assert_eq!(new["grasp.baseline.0.weight"].shape, vec![29, old_cfg.grasp.n_queries * 5]);
    for (n, t) in &old {
        if !n.starts_with("grasp.") || n == "grasp.query_offsets" {
            assert_eq!(&new[n], t, "{n} is copied");
        }
    }
    let cloud = synthetic_cloud(257, &mut Rng::new(5, 2));
    let (a, b) = (heads(&old_cfg, &old, &cloud), heads(&new_cfg, &new, &cloud));
    for (k, (x, y)) in a.iter().zip(&b).enumerate() {
        assert_eq!(x.len(), y.len());
        assert!(x.iter().any(|v| v.abs() > 1e-3), "output {k} is not trivially zero");
        for (u, v) in x.iter().zip(y) {
            assert!((u - v).abs() <= 1e-5 * (1.0 + u.abs()), "output {k}: {u} vs {v}");
        }
    }
    // and the new units are not dead: their weights are the seeded init, not zeros
    let w = &new["grasp.baseline.1.weight"].data;
    assert!(w[28 * 29..].iter().any(|&v| v != 0.0));
}

#[test]
fn a_widening_that_is_not_one_is_refused() {
    let old_cfg = fixture_config();
    let old = init_named(&old_cfg, 7);
    let mut narrow = old_cfg.clone();
    narrow.grasp.head_hidden = 8;
    let e = widen_grasp(&old, &old_cfg, &narrow, 0).unwrap_err().to_string();
    assert!(e.contains("at least"), "{e}");
    let mut other = old_cfg.clone();
    other.grasp.g_lat = 4;
    other.net.dec_hidden = 12;
    let e = widen_grasp(&old, &old_cfg, &other, 0).unwrap_err().to_string();
    assert!(e.contains("global.decoder") && e.contains("differ in shape"), "{e}");
    assert!(!heads_wider(&old_cfg, &old_cfg));
}

/// The fixture case of `named` (config `cfg`) on one synthetic cloud.
fn case(cfg: &partialbigrasp::model::config::Config, named: &Named) -> Vec<(String, Vec<usize>, Vec<f32>)> {
    let dev = Device::flex();
    let model = Model::load(cfg, named, &dev);
    let canon = Canon::from_named(named);
    let cloud = synthetic_cloud(cfg.inference.n_points, &mut Rng::new(5, 3));
    compute_case(cfg, &model, &canon, &cloud, 11, &dev).tensors
}

#[test]
fn widened_planes_compute_what_the_narrow_ones_did() {
    for residual in [true, false] {
        let mut old_cfg = fixture_config();
        old_cfg.local.residual = residual;
        let mut new_cfg = old_cfg.clone();
        new_cfg.net.c_vec = old_cfg.net.c_vec + 3;
        assert!(planes_wider(&old_cfg, &new_cfg) && !heads_wider(&old_cfg, &new_cfg));
        let old = init_named(&old_cfg, 7);
        let new = widen_planes(&old, &old_cfg, &new_cfg, 8).unwrap();
        let (co, cn) = (old_cfg.net.c_dim(), new_cfg.net.c_dim());
        assert_eq!(new["global.unet.final.weight"].shape[0], cn);
        let (a, b) = (case(&old_cfg, &old), case(&new_cfg, &new));
        let mut compared = 0;
        for ((na, sa, xa), (nb, sb, xb)) in a.iter().zip(&b) {
            assert_eq!(na, nb);
            let close = |u: f32, v: f32| (u - v).abs() <= 1e-4 * (1.0 + u.abs());
            if na.ends_with("planes") {
                // [n, c, R, R]: the old channels are the same; the new ones are features of their own
                let (n, rr) = (sa[0], sa[2] * sa[3]);
                assert_eq!((sb[0], sb[1]), (n, cn), "{na}");
                for i in 0..n {
                    for c in 0..co {
                        for k in 0..rr {
                            let (u, v) = (xa[(i * co + c) * rr + k], xb[(i * cn + c) * rr + k]);
                            assert!(close(u, v), "{na} (residual {residual}) [{i}, {c}, {k}]: {u} vs {v}");
                        }
                    }
                }
                assert!(xb.iter().any(|v| v.abs() > 1e-4), "{na} is not trivially zero");
            } else {
                assert_eq!(sa, sb, "{na}");
                assert!(!na.ends_with("logits") || xa.iter().any(|v| v.abs() > 1e-3), "{na} is not trivially zero");
                for (u, v) in xa.iter().zip(xb) {
                    assert!(close(*u, *v), "{na} (residual {residual}): {u} vs {v}");
                }
            }
            compared += 1;
        }
        assert!(compared >= 10 && b.iter().any(|(n, ..)| n == "local_logits") && b.iter().any(|(n, ..)| n == "critic_logits"));
        // the new channels are alive: unet.final's new rows are the init, and the first convolution
        // reads them with the init where its input is 0 (global; local without the residual)
        let fin = &new["global.unet.final.weight"].data;
        assert!(fin[fin.len() / cn * co..].iter().any(|&v| v != 0.0));
        let c1 = &new["local.unet.down.0.conv1.weight"];
        let per = c1.shape[2] * c1.shape[3];
        let new_cols: Vec<f32> = (0..c1.shape[0]).flat_map(|j| c1.data[(j * cn + co) * per..(j + 1) * cn * per].to_vec()).collect();
        assert_eq!(new_cols.iter().all(|&v| v == 0.0), residual, "local conv1's new input channels (residual {residual})");
    }
}

#[test]
fn a_plane_widening_that_is_not_one_is_refused() {
    let old_cfg = fixture_config();
    let old = init_named(&old_cfg, 7);
    let mut narrow = old_cfg.clone();
    narrow.net.c_vec -= 1;
    let e = widen_planes(&old, &old_cfg, &narrow, 0).unwrap_err().to_string();
    assert!(e.contains("at least"), "{e}");
    let mut other = old_cfg.clone();
    other.net.c_vec += 2;
    other.net.dec_hidden += 4;
    assert!(!planes_wider(&old_cfg, &other));
    let e = widen_planes(&old, &old_cfg, &other, 0).unwrap_err().to_string();
    assert!(e.contains("decoder") && e.contains("differ"), "{e}");
    assert!(!planes_wider(&old_cfg, &old_cfg));
}
