//! Autodiff through the whole composed forward (VN layers, scatter-max
//! pooling as gathered winners, scatter-mean splat, U-Net, bilinear taps,
//! decoder, grasp heads, Gram–Schmidt pose) agrees with central finite
//! differences on the tiny fixture config.

use burn::tensor::{Device, Tensor};
use glam::Vec3;
use partialbigrasp_train::fixture::{fixture_config, synthetic_cloud};
use partialbigrasp_train::geom::aabb_center;
use partialbigrasp_train::layers::Named;
use partialbigrasp_train::model::{pose_tensors, transform_points, Model, Splat};
use partialbigrasp_train::rng::Rng;
use partialbigrasp_train::weights_io::{init_named, Canon};

fn loss(model: &Model, cloud: &[Vec3], canon: &Canon, dev: &Device, pre_only: bool) -> Tensor<1> {
    let cfg = fixture_config();
    let center = aabb_center(cloud);
    let pts: Vec<[f32; 3]> = cloud.iter().map(|p| ((*p - center) / cfg.scene_size).to_array()).collect();
    let s = Splat::new(&pts, 1, pts.len(), cfg.plane_res, &[true]);
    if pre_only {
        // the point encoder alone (VN layers, scatter-max pooling, splat): a loss on the pre-U-Net planes
        return (model.global.encode_pre(&pts, &s, dev) * 20.0).sin().sum().reshape([1]);
    }
    let planes = model.global.encode(&pts, &s, dev);
    let q: Vec<[f32; 3]> = pts.iter().step_by(7).map(|p| [p[0] + 0.01, p[1] - 0.02, p[2] + 0.015]).collect();
    let occ = model.global.decode(&planes, &q, &vec![0; q.len()]);
    let contacts: Vec<Vec3> = cloud.iter().step_by(37).copied().collect();
    let m = contacts.len();
    let h = model.grasp.forward(&planes, &contacts, &vec![0; m], &[center], &canon.query_offsets, cfg.scene_size);
    let ct = Tensor::<2>::from_data(
        burn::tensor::TensorData::new(contacts.iter().flat_map(|c| c.to_array()).collect::<Vec<f32>>(), [m, 3]),
        dev,
    );
    let (cols, t) = pose_tensors(&h, &ct, cfg.gripper.depth);
    let cp = transform_points(&cols, &t, &canon.control_points);
    (occ.sin().sum() + h.logit.sum() * 0.5 + cp.abs().sum() * 2.0).reshape([1])
}

fn value(model: &Model, cloud: &[Vec3], canon: &Canon, dev: &Device, pre_only: bool) -> f64 {
    loss(model, cloud, canon, dev, pre_only).into_data().convert::<f32>().try_to_vec::<f32>().unwrap()[0] as f64
}

#[test]
fn gradients_match_finite_differences() {
    let cfg = fixture_config();
    let named: Named = init_named(&cfg, 3);
    let canon = Canon::from_named(&named);
    let cloud = synthetic_cloud(128, &mut Rng::new(3, 1));
    let ad = Device::flex().autodiff();
    let model = Model::load(&cfg, &named, &ad);
    let gpre = loss(&model, &cloud, &canon, &ad, true).backward();
    let grads = loss(&model, &cloud, &canon, &ad, false).backward();
    let cases: [(&str, Tensor<2>, bool); 5] = [
        ("global.encoder.fc_pos.weight", model.global.encoder.fc_pos.weight.val().grad(&gpre).unwrap(), true),
        ("global.encoder.blocks.1.act_0.weight", model.global.encoder.blocks[1].act_0.dir.weight.val().grad(&gpre).unwrap(), true),
        ("global.encoder.blocks.2.fc_0.weight", model.global.encoder.blocks[2].fc_0.weight.val().grad(&gpre).unwrap(), true),
        ("global.decoder.fc_c.0.weight", model.global.decoder.fc_c[0].weight.val().grad(&grads).unwrap(), false),
        ("grasp.baseline.2.weight", model.grasp.baseline.l2.weight.val().grad(&grads).unwrap(), false),
    ];
    let dev = Device::flex();
    let mut checked = 0;
    for (name, g, pre) in cases {
        let g = g.into_data().convert::<f32>().try_to_vec::<f32>().unwrap();
        let n = g.len();
        let gmax = g.iter().fold(0f32, |a, x| a.max(x.abs()));
        eprintln!("{name}: max |grad| {gmax}");
        assert!(gmax > 1e-2, "{name}: gradient is ~0, the check would prove nothing");
        for &i in &[0, n / 2, n - 1] {
            let eps = if pre { 5e-4f32 } else { 1e-2 };
            let mut plus = named.clone();
            plus.get_mut(name).unwrap().data[i] += eps;
            let mut minus = named.clone();
            minus.get_mut(name).unwrap().data[i] -= eps;
            let fd = (value(&Model::load(&cfg, &plus, &dev), &cloud, &canon, &dev, pre)
                - value(&Model::load(&cfg, &minus, &dev), &cloud, &canon, &dev, pre))
                / (2.0 * eps as f64);
            let an = g[i] as f64;
            assert!((fd - an).abs() <= 2e-2 * gmax as f64 + 2e-2 * an.abs(), "{name}[{i}]: autodiff {an} vs finite difference {fd}");
            checked += 1;
        }
    }
    assert_eq!(checked, 15);
}
