//! Widening the grasp heads (`widen::widen_grasp`) keeps what they compute:
//! the widened model's logits, approach, baseline and offset equal the old
//! model's on the tiny fixture config, every other tensor is copied, and a
//! widening that is not one (narrower, other shapes) is refused.

use burn::tensor::{Device, Tensor};
use glam::Vec3;
use partialbigrasp_train::fixture::{fixture_config, synthetic_cloud};
use partialbigrasp_train::geom::aabb_center;
use partialbigrasp_train::layers::Named;
use partialbigrasp_train::model::{Model, Splat};
use partialbigrasp_train::rng::Rng;
use partialbigrasp_train::weights_io::{init_named, Canon};
use partialbigrasp_train::widen::{heads_wider, widen_grasp};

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
