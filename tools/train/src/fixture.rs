//! The parity fixture (`tests/fixtures/parity/`): a tiny config, weights from
//! the trainer's own init (not the engine's `random_weights`), one small
//! synthetic cloud, and every output of the trainer's burn forward that the
//! engine must reproduce (SPEC §3). Written by `partialbigrasp-train fixture`.

use std::collections::HashMap;
use std::path::Path;

use anyhow::{Context, Result};
use burn::tensor::{Device, Tensor};
use glam::Vec3;
use partialbigrasp::model::config::{Config, LocalConfig, NetConfig};
use safetensors::tensor::{Dtype, TensorView};

use crate::geom::{aabb_center, crop_points, pose_from_heads, Pose};
use crate::model::{local_encode, Crop, Model, Splat};
use crate::rng::{resample_indices, Rng};
use crate::weights_io::{init_model, save_dir, Canon};

/// The tiny config of the fixture: every architectural feature on, small sizes.
pub fn fixture_config() -> Config {
    let mut c = Config::small();
    c.name = "parity-fixture".into();
    c.plane_res = 8;
    c.net = NetConfig { vn_hidden: 4, n_blocks: 3, c_vec: 3, unet_depth: 2, unet_filters: 4, dec_hidden: 8, dec_blocks: 2 };
    c.grasp.g_lat = 2;
    c.grasp.head_hidden = 16;
    c.critic.f_lat = 2;
    c.critic.hidden = [16, 8];
    c.local = LocalConfig { n_local: 32, plane_res: 4, ..c.local };
    c.inference.n_points = 256;
    c
}

/// A partial "tote": points on three faces of a box, plus noise, off the origin.
pub fn synthetic_cloud(n: usize, rng: &mut Rng) -> Vec<Vec3> {
    let off = Vec3::new(0.7, -0.3, 0.45);
    let half = Vec3::new(0.25, 0.18, 0.15);
    (0..n)
        .map(|_| {
            let face = rng.below(3);
            let (u, v) = (rng.range(-1.0, 1.0), rng.range(-1.0, 1.0));
            let p = match face {
                0 => Vec3::new(u * half.x, v * half.y, half.z),
                1 => Vec3::new(half.x, u * half.y, v * half.z),
                _ => Vec3::new(u * half.x, -half.y, v * half.z),
            };
            off + p + Vec3::new(rng.normal(), rng.normal(), rng.normal()) * 0.002
        })
        .collect()
}

fn to_vec<const D: usize>(t: Tensor<D>) -> Vec<f32> {
    t.into_data().convert::<f32>().try_to_vec::<f32>().expect("f32")
}

/// Everything the fixture holds, computed by the burn forward.
pub struct Case {
    /// Named f32 tensors (shape, data).
    pub tensors: Vec<(String, Vec<usize>, Vec<f32>)>,
}

/// Runs the trainer's forward on `cloud` for the parity case.
pub fn compute_case(cfg: &Config, model: &Model, canon: &Canon, cloud: &[Vec3], seed: u64, dev: &Device) -> Case {
    let mut rng = Rng::new(seed, 77);
    let n = cloud.len();
    let center = aabb_center(cloud);
    let pts: Vec<[f32; 3]> = cloud.iter().map(|p| ((*p - center) / cfg.scene_size).to_array()).collect();
    let s = Splat::new(&pts, 1, n, cfg.plane_res, &[true]);
    let planes = model.global.encode(&pts, &s, dev);
    let mut out: Vec<(String, Vec<usize>, Vec<f32>)> = Vec::new();
    out.push(("cloud".into(), vec![n, 3], cloud.iter().flat_map(|p| p.to_array()).collect()));
    out.push(("center".into(), vec![3], center.to_array().to_vec()));
    out.push(("global_planes".into(), planes.dims().to_vec(), to_vec(planes.clone())));
    // occupancy: queries in and beyond the unit cube (exercises the clamp)
    let q = 64;
    let occ: Vec<[f32; 3]> = (0..q).map(|_| [rng.range(-0.6, 0.6), rng.range(-0.6, 0.6), rng.range(-0.6, 0.6)]).collect();
    let logits = model.global.decode(&planes, &occ, &vec![0; q]);
    out.push(("occ_points".into(), vec![q, 3], occ.iter().flatten().copied().collect()));
    out.push(("occ_logits".into(), vec![q], to_vec(logits)));
    // grasp heads at m contacts (a subset of the cloud)
    let m = 16;
    let ci = rng.choose(n, m);
    let contacts: Vec<Vec3> = ci.iter().map(|&i| cloud[i]).collect();
    let h = model.grasp.forward(&planes, &contacts, &vec![0; m], &[center], &canon.query_offsets, cfg.scene_size);
    let lg = to_vec(h.logit.clone());
    let ap = to_vec(h.approach.clone());
    let bs = to_vec(h.baseline.clone());
    let of = to_vec(h.offset.clone());
    let poses: Vec<Pose> = (0..m)
        .map(|i| pose_from_heads(contacts[i], Vec3::from_slice(&ap[3 * i..]), Vec3::from_slice(&bs[3 * i..]), of[i], cfg.gripper.depth))
        .collect();
    out.push(("contacts".into(), vec![m, 3], contacts.iter().flat_map(|p| p.to_array()).collect()));
    out.push(("contact_indices".into(), vec![m], ci.iter().map(|&i| i as f32).collect()));
    out.push(("graspability_logit".into(), vec![m], lg));
    out.push(("approach_raw".into(), vec![m, 3], ap));
    out.push(("baseline_raw".into(), vec![m, 3], bs));
    out.push(("offset".into(), vec![m], of));
    out.push((
        "rotations".into(),
        vec![m, 3, 3],
        poses
            .iter()
            .flat_map(|p| {
                let r = p.to_row_major();
                [r[0], r[1], r[2], r[4], r[5], r[6], r[8], r[9], r[10]]
            })
            .collect(),
    ));
    out.push(("translations".into(), vec![m, 3], poses.iter().flat_map(|p| p.t.to_array()).collect()));
    // critic on every ordered pair of the predicted poses
    let desc = model.critic.descriptors(&planes, &poses, &vec![0; m], &[center], &canon.critic_points, cfg.scene_size);
    let (a, b): (Vec<usize>, Vec<usize>) = (0..m * m).map(|k| (k / m, k % m)).unzip();
    let cl = to_vec(model.critic.pair_logits(&desc, &a, &b));
    out.push(("critic_logits".into(), vec![m, m], cl));
    // local encoder on k crops around the first predicted grasps
    let k = 4;
    let nl = cfg.local.n_local;
    let mut crops = Vec::new();
    for p in poses.iter().take(k) {
        let inside = crop_points(cloud, p, cfg.local.d_crop, cfg.local.crop_size);
        let idx = resample_indices(inside.len(), nl, &mut rng);
        crops.push(Crop { pose: *p, batch: 0, pts: idx.iter().map(|&i| inside[i].to_array()).collect() });
    }
    let ql = 32;
    let lq: Vec<[f32; 3]> = (0..k * ql).map(|_| [rng.range(-0.55, 0.55), rng.range(-0.55, 0.55), rng.range(-0.55, 0.55)]).collect();
    let lplanes = local_encode(&model.local, cfg, &crops, &planes, &[center], cfg.local.residual, dev);
    let lb: Vec<usize> = (0..k * ql).map(|i| i / ql).collect();
    let ll = to_vec(model.local.decode(&lplanes, &lq, &lb));
    out.push(("local_poses".into(), vec![k, 4, 4], crops.iter().flat_map(|c| c.pose.to_row_major()).collect()));
    out.push((
        "local_points".into(),
        vec![k, nl, 3],
        crops.iter().flat_map(|c| if c.pts.is_empty() { vec![0.0; 3 * nl] } else { c.pts.iter().flatten().copied().collect() }).collect(),
    ));
    out.push(("local_valid".into(), vec![k], crops.iter().map(|c| if c.pts.is_empty() { 0.0 } else { 1.0 }).collect()));
    out.push(("local_query".into(), vec![k, ql, 3], lq.iter().flatten().copied().collect()));
    out.push(("local_planes".into(), lplanes.dims().to_vec(), to_vec(lplanes)));
    out.push(("local_logits".into(), vec![k, ql], ll));
    Case { tensors: out }
}

/// Writes the fixture: `config.json`, `model.safetensors`, `case.safetensors`.
pub fn write_fixture(out: &Path, seed: u64) -> Result<()> {
    let dev = Device::flex();
    let cfg = fixture_config();
    cfg.validate().map_err(anyhow::Error::msg)?;
    let (model, canon) = init_model(&cfg, seed, &dev);
    save_dir(out, &cfg, &model)?;
    let mut rng = Rng::new(seed, 5);
    let cloud = synthetic_cloud(cfg.inference.n_points, &mut rng);
    let case = compute_case(&cfg, &model, &canon, &cloud, seed, &dev);
    let bytes: Vec<(String, Vec<usize>, Vec<u8>)> =
        case.tensors.into_iter().map(|(n, s, d)| (n, s, d.iter().flat_map(|x| x.to_le_bytes()).collect())).collect();
    let views: Vec<(String, TensorView)> =
        bytes.iter().map(|(n, s, b)| (n.clone(), TensorView::new(Dtype::F32, s.clone(), b).expect("view"))).collect();
    let meta = HashMap::from([("made_by".to_string(), format!("partialbigrasp-train fixture --out {} --seed {seed}", out.display()))]);
    safetensors::serialize_to_file(views, Some(meta), &out.join("case.safetensors")).with_context(|| "writing case.safetensors")?;
    Ok(())
}
