//! Reader of the `tools/data` dataset (`dataset.json`, `objects/<id>/grasps.safetensors`,
//! `objects/<id>/views/view_XXX.safetensors`) into per-view training samples.
//!
//! Each view is resampled once (seeded) to the config's `n_points` exactly as
//! the engine resamples its input (SPEC §4.1); the object frame centre is the
//! AABB midpoint of that resampled cloud (SPEC §1). Labels follow the points.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use glam::Vec3;
use safetensors::{Dtype, SafeTensors};

use crate::geom::{aabb_center, Pose};
use crate::rng::{resample_indices, Rng};

/// A tensor of a safetensors file as f32 / i64 / u8 values.
fn f32s(st: &SafeTensors, name: &str) -> Result<Vec<f32>> {
    let v = st.tensor(name).with_context(|| format!("tensor {name} missing"))?;
    if v.dtype() != Dtype::F32 {
        bail!("tensor {name}: dtype {:?}, expected F32", v.dtype());
    }
    Ok(v.data().chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect())
}
fn i64s(st: &SafeTensors, name: &str) -> Result<Vec<i64>> {
    let v = st.tensor(name).with_context(|| format!("tensor {name} missing"))?;
    if v.dtype() != Dtype::I64 {
        bail!("tensor {name}: dtype {:?}, expected I64", v.dtype());
    }
    Ok(v.data().chunks_exact(8).map(|b| i64::from_le_bytes(b.try_into().unwrap())).collect())
}
fn u8s(st: &SafeTensors, name: &str) -> Result<Vec<u8>> {
    let v = st.tensor(name).with_context(|| format!("tensor {name} missing"))?;
    if v.dtype() != Dtype::U8 {
        bail!("tensor {name}: dtype {:?}, expected U8", v.dtype());
    }
    Ok(v.data().to_vec())
}
fn v3(v: &[f32]) -> Vec<Vec3> {
    v.chunks_exact(3).map(|c| Vec3::new(c[0], c[1], c[2])).collect()
}

/// One object's grasps and pairs.
#[derive(Clone, Debug)]
pub struct Object {
    /// Object id.
    pub id: String,
    /// Valid single grasps (world).
    pub grasps: Vec<Pose>,
    /// Their two contacts.
    pub contacts: Vec<[Vec3; 2]>,
    /// Candidate pairs (grasp indices).
    pub pairs: Vec<[usize; 2]>,
    /// Force-closure label of each pair.
    pub pair_fc: Vec<bool>,
}

/// A positive contact of a view with its ground-truth grasps.
#[derive(Clone, Debug)]
pub struct Positive {
    /// Index in the resampled cloud.
    pub point: usize,
    /// Grasps of the object with a contact at this point (nearest first).
    pub grasps: Vec<usize>,
}

/// One local crop label set.
#[derive(Clone, Debug)]
pub struct LocalCrop {
    /// Crop pose (world; perturbed or true).
    pub pose: Pose,
    /// True when the pose was perturbed.
    pub perturbed: bool,
    /// Query points, local normalized (crop frame / crop_size).
    pub query: Vec<[f32; 3]>,
    /// Occupancy labels.
    pub labels: Vec<bool>,
}

/// Margin (m) around the box of the occupied queries for [`View::occ_box`].
pub const OCC_BOX_MARGIN: f32 = 0.05;

/// Whether occupancy query `i` (global `occ_points`, or a crop's queries) is
/// one of the near-surface half: the generator alternates uniform (even `i`)
/// and surface + noise (odd `i`) queries (`tools/data/src/labels.rs`).
pub fn near_surface_query(i: usize) -> bool {
    i % 2 == 1
}

/// Splits a view's global queries into cube, in-box and near-surface pools
/// ([`near_surface_query`] tells the cube and the near-surface ones apart).
pub fn occ_pools(points: &[Vec3], labels: &[bool]) -> (Vec<usize>, Vec<usize>, Vec<usize>) {
    let (surface, cube): (Vec<usize>, Vec<usize>) = (0..points.len()).partition(|&i| near_surface_query(i));
    let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    for (p, _) in points.iter().zip(labels).filter(|(_, &l)| l) {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    let (lo, hi) = (lo - Vec3::splat(OCC_BOX_MARGIN), hi + Vec3::splat(OCC_BOX_MARGIN));
    let in_box = cube.iter().copied().filter(|&i| points[i].cmpge(lo).all() && points[i].cmple(hi).all()).collect();
    (cube, in_box, surface)
}

/// One view, ready for training.
#[derive(Clone, Debug)]
pub struct View {
    /// Index of the object in [`Dataset::objects`].
    pub object: usize,
    /// Resampled cloud (world), `n_points`.
    pub cloud: Vec<Vec3>,
    /// AABB midpoint of `cloud`.
    pub center: Vec3,
    /// Graspability label per resampled point: 1, 0, or 255 (ignore).
    pub gsp: Vec<u8>,
    /// Positives with their GT grasps.
    pub positives: Vec<Positive>,
    /// Indices of negatives.
    pub negatives: Vec<usize>,
    /// Global occupancy queries (world) and labels.
    pub occ_points: Vec<Vec3>,
    /// Labels of `occ_points`.
    pub occ_labels: Vec<bool>,
    /// Indices of the queries drawn uniformly in the scene cube (the even
    /// ones: the generator alternates cube and near-surface queries).
    pub occ_cube: Vec<usize>,
    /// Those of `occ_cube` inside the object's box: the box of the occupied
    /// queries, grown by [`OCC_BOX_MARGIN`].
    pub occ_box: Vec<usize>,
    /// Indices of the near-surface queries (the odd ones).
    pub occ_surface: Vec<usize>,
    /// Visible pairs (indices into the object's pairs) with FC = 1.
    pub pairs_pos: Vec<usize>,
    /// Visible pairs with FC = 0.
    pub pairs_neg: Vec<usize>,
    /// Local crops.
    pub crops: Vec<LocalCrop>,
    /// The whole observed cloud (before resampling; world frame) when loaded
    /// with `LoadParams::keep_observed`, else empty: what "seen" means in the
    /// contact metric ([`crate::contact`]).
    pub observed: Vec<Vec3>,
}

/// A split of the dataset in memory.
#[derive(Clone)]
pub struct Dataset {
    /// Root directory.
    pub root: PathBuf,
    /// Objects of the split.
    pub objects: Vec<Object>,
    /// Views of the split.
    pub views: Vec<View>,
}

/// What the loader needs from the model config.
#[derive(Clone, Debug)]
pub struct LoadParams {
    /// Points per resampled cloud.
    pub n_points: usize,
    /// Crop side (m) to normalize local queries.
    pub crop_size: f32,
    /// Contact-to-point radius for GT grasps of a positive (m).
    pub contact_radius: f32,
    /// Max GT grasps kept per positive.
    pub max_gt: usize,
    /// Seed of the resampling.
    pub seed: u64,
    /// At most this many objects (0 = all).
    pub max_objects: usize,
    /// Keep each view's whole observed cloud (`View::observed`; evaluation only).
    pub keep_observed: bool,
    /// Only objects of these categories (empty: all); applied before `max_objects`.
    pub categories: Vec<String>,
}

/// Object ids of `split` ("train", "val", "test") in `root/dataset.json`.
pub fn split_ids(root: &Path, split: &str) -> Result<Vec<String>> {
    let p = root.join("dataset.json");
    let j: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&p).with_context(|| format!("reading {}", p.display()))?)?;
    let ids = j["splits"][split].as_array().with_context(|| format!("{}: no split {split:?}", p.display()))?;
    Ok(ids.iter().filter_map(|v| v.as_str().map(String::from)).collect())
}

/// The objects [`Dataset::load`] loads: `(index in the split, id)` of the ids
/// whose category in `manifest` (`dataset.json`) is in `wanted` (every id when
/// `wanted` is empty; `partialbigrasp_data::dataset::select_categories`), at
/// most `max_objects` of them (0 = all). The index seeds each view's
/// resampling, so an object's views are the same with or without a filter.
pub fn select_ids(manifest: &serde_json::Value, ids: Vec<String>, wanted: &[String], max_objects: usize) -> Result<Vec<(usize, String)>> {
    let mut out = partialbigrasp_data::dataset::select_categories(manifest, ids, wanted)?;
    if max_objects > 0 {
        out.truncate(max_objects);
    }
    Ok(out)
}

impl Dataset {
    /// Graspability negatives per positive over every view of the split (1
    /// when it has no positives): the positives' weight of `gsp_weights`
    /// "prior" ([`TrainConfig`](crate::train::config::TrainConfig)).
    pub fn graspable_odds(&self) -> f32 {
        let (p, n) = self.views.iter().fold((0usize, 0usize), |(p, n), v| (p + v.positives.len(), n + v.negatives.len()));
        if p == 0 {
            1.0
        } else {
            n as f32 / p as f32
        }
    }
    /// Loads every view of `split`.
    pub fn load(root: &Path, split: &str, lp: &LoadParams) -> Result<Self> {
        let p = root.join("dataset.json");
        let manifest: serde_json::Value = if lp.categories.is_empty() {
            serde_json::Value::Null
        } else {
            serde_json::from_str(&std::fs::read_to_string(&p).with_context(|| format!("reading {}", p.display()))?)?
        };
        let ids = select_ids(&manifest, split_ids(root, split)?, &lp.categories, lp.max_objects)
            .with_context(|| format!("selecting from {}", p.display()))?;
        let mut objects = Vec::new();
        let mut views = Vec::new();
        for (oi, (si, id)) in ids.iter().enumerate() {
            let dir = root.join("objects").join(id);
            let bytes =
                std::fs::read(dir.join("grasps.safetensors")).with_context(|| format!("reading {}/grasps.safetensors", dir.display()))?;
            let st = SafeTensors::deserialize(&bytes)?;
            let poses = f32s(&st, "grasps")?;
            let grasps: Vec<Pose> = poses.chunks_exact(16).map(Pose::from_row_major).collect();
            let c = v3(&f32s(&st, "contacts")?);
            let contacts: Vec<[Vec3; 2]> = c.chunks_exact(2).map(|x| [x[0], x[1]]).collect();
            let pairs: Vec<[usize; 2]> = i64s(&st, "pairs")?.chunks_exact(2).map(|x| [x[0] as usize, x[1] as usize]).collect();
            let pair_fc: Vec<bool> = u8s(&st, "pair_fc")?.into_iter().map(|x| x == 1).collect();
            let obj = Object { id: id.clone(), grasps, contacts, pairs, pair_fc };
            let mut vnames: Vec<PathBuf> = std::fs::read_dir(dir.join("views"))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|e| e == "safetensors"))
                .collect();
            vnames.sort();
            for (vi, vp) in vnames.iter().enumerate() {
                let v = load_view(vp, oi, &obj, lp, (si * 1000 + vi) as u64).with_context(|| format!("loading {}", vp.display()))?;
                if let Some(v) = v {
                    views.push(v);
                }
            }
            objects.push(obj);
        }
        Ok(Self { root: root.to_path_buf(), objects, views })
    }
}

fn load_view(path: &Path, oi: usize, obj: &Object, lp: &LoadParams, stream: u64) -> Result<Option<View>> {
    let bytes = std::fs::read(path)?;
    let st = SafeTensors::deserialize(&bytes)?;
    let cloud_all = v3(&f32s(&st, "cloud")?);
    if cloud_all.len() < 16 {
        return Ok(None);
    }
    let gsp_all = u8s(&st, "gsp_labels")?;
    let mut rng = Rng::new(lp.seed, stream);
    let idx = resample_indices(cloud_all.len(), lp.n_points, &mut rng);
    let cloud: Vec<Vec3> = idx.iter().map(|&i| cloud_all[i]).collect();
    let gsp: Vec<u8> = idx.iter().map(|&i| gsp_all[i]).collect();
    let center = aabb_center(&cloud);
    let r2 = lp.contact_radius * lp.contact_radius;
    let mut positives = Vec::new();
    let mut negatives = Vec::new();
    for (i, p) in cloud.iter().enumerate() {
        match gsp[i] {
            1 => {
                let mut near: Vec<(f32, usize)> = obj
                    .contacts
                    .iter()
                    .enumerate()
                    .filter_map(|(g, c)| {
                        let d = c[0].distance_squared(*p).min(c[1].distance_squared(*p));
                        (d <= r2).then_some((d, g))
                    })
                    .collect();
                near.sort_by(|a, b| a.0.total_cmp(&b.0));
                near.truncate(lp.max_gt);
                if !near.is_empty() {
                    positives.push(Positive { point: i, grasps: near.into_iter().map(|x| x.1).collect() });
                }
            }
            0 => negatives.push(i),
            _ => {}
        }
    }
    let occ_points = v3(&f32s(&st, "occ_points")?);
    let occ_labels: Vec<bool> = u8s(&st, "occ_labels")?.into_iter().map(|x| x == 1).collect();
    if occ_labels.len() != occ_points.len() {
        bail!("occ_labels has {} entries for {} occ_points", occ_labels.len(), occ_points.len());
    }
    let (occ_cube, occ_box, occ_surface) = occ_pools(&occ_points, &occ_labels);
    let pv = u8s(&st, "pair_visible")?;
    let (mut pairs_pos, mut pairs_neg) = (Vec::new(), Vec::new());
    for (k, &v) in pv.iter().enumerate() {
        if v == 1 {
            if obj.pair_fc[k] {
                pairs_pos.push(k);
            } else {
                pairs_neg.push(k);
            }
        }
    }
    let lposes = f32s(&st, "local_poses")?;
    let lpert = u8s(&st, "local_perturbed")?;
    let lpts = v3(&f32s(&st, "local_points")?);
    let llab = u8s(&st, "local_labels")?;
    let l = lpert.len();
    let mut crops = Vec::with_capacity(l);
    if l > 0 {
        let k = lpts.len() / l;
        for c in 0..l {
            crops.push(LocalCrop {
                pose: Pose::from_row_major(&lposes[16 * c..16 * c + 16]),
                perturbed: lpert[c] == 1,
                query: lpts[c * k..(c + 1) * k].iter().map(|p| (*p / lp.crop_size).to_array()).collect(),
                labels: llab[c * k..(c + 1) * k].iter().map(|&x| x == 1).collect(),
            });
        }
    }
    Ok(Some(View {
        object: oi,
        cloud,
        center,
        gsp,
        positives,
        negatives,
        occ_points,
        occ_labels,
        occ_cube,
        occ_box,
        occ_surface,
        pairs_pos,
        pairs_neg,
        crops,
        observed: if lp.keep_observed { cloud_all } else { Vec::new() },
    }))
}

#[cfg(test)]
mod select_tests {
    use super::select_ids;

    #[test]
    fn a_category_filter_keeps_each_objects_index_in_the_split() {
        let ids: Vec<String> = ["a", "b", "c", "d"].map(String::from).to_vec();
        let manifest = serde_json::json!({"objects": [
            {"id": "a", "category": "box"}, {"id": "b", "category": "tray"},
            {"id": "c", "category": "box"}, {"id": "d", "category": "chair"}]});
        let s = |w: &[&str], max| select_ids(&manifest, ids.clone(), &w.iter().map(|x| x.to_string()).collect::<Vec<_>>(), max);
        assert_eq!(s(&["box"], 0).unwrap(), vec![(0, "a".to_string()), (2, "c".to_string())]);
        assert_eq!(s(&["box", "chair"], 2).unwrap(), vec![(0, "a".to_string()), (2, "c".to_string())], "max after the filter");
        assert_eq!(s(&[], 3).unwrap().len(), 3, "no filter: the first 3");
        let e = s(&["lamp"], 0).unwrap_err().to_string();
        assert!(e.contains("lamp"), "{e}");
    }
}
