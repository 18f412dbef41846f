//! Where the control-point error of the grasp heads comes from (issue 30):
//! at every positive contact of a split's views, the predicted pose
//! (approach â, baseline b̂, offset o) is matched to its nearest GT grasp
//! (the same min over the contact's GT grasps and their jaw-swapped twins as
//! [`crate::metrics`]' control-point error), and the error is split into
//! - the angle of â and of b̂ to the matched grasp's axes, and the offset error;
//! - the **floor**: the error left with the GT rotation and the best offset,
//!   because a pose of the heads always puts the contact on the fingers'
//!   closing line at the gripper depth (`t = c − o·b − depth·a`), and a
//!   labelled contact lies up to the label radius off that line;
//! - the error with one head replaced by the GT (**oracle b** keeps â and
//!   takes the GT baseline and offset; **oracle a** keeps b̂ and o and takes
//!   the GT approach), each the min over the contact's GT grasps;
//! - what the observed cloud alone says about the baseline: the angle
//!   between the GT baseline and the PCA normal of the contact's nearest
//!   observed points (sign-free, as is b̂'s here).

use burn::module::Module;
use burn::tensor::{Device, Tensor};
use glam::{Mat3, Vec3};
use partialbigrasp::model::config::Config;
use serde::Serialize;

use crate::data::Dataset;
use crate::geom::{pose_from_heads, Pose};
use crate::inputs::batch_points;
use crate::metrics::cp_distance;
use crate::model::Model;
use crate::rng::Rng;
use crate::weights_io::Canon;

/// Neighbours of the cloud normal's PCA.
pub const NORMAL_K: usize = 16;

/// Medians (and means where said) over the positives.
#[derive(Serialize, Debug, Clone)]
pub struct PoseBreakdown {
    /// Views.
    pub views: usize,
    /// Positive contacts scored.
    pub positives: usize,
    /// Control-point error (mm), mean / median: the metric of [`crate::metrics`].
    pub cp_mm_mean: f32,
    /// … median.
    pub cp_mm_median: f32,
    /// Angle of â to the matched grasp's approach (deg), median.
    pub approach_deg_median: f32,
    /// Angle of b̂ to the matched grasp's baseline (deg, sign-free), median.
    pub baseline_deg_median: f32,
    /// |o − o_gt| (mm), median.
    pub offset_mm_median: f32,
    /// |o_gt| (mm), median: the offset error of a head that always says 0.
    pub offset_gt_mm_median: f32,
    /// Floor (mm): GT rotation, best offset; mean / median.
    pub floor_mm_mean: f32,
    /// … median.
    pub floor_mm_median: f32,
    /// Oracle baseline + offset (mm), mean / median.
    pub oracle_b_mm_mean: f32,
    /// … median.
    pub oracle_b_mm_median: f32,
    /// Oracle offset alone (mm; b̂ and â kept), mean / median.
    pub oracle_o_mm_mean: f32,
    /// … median.
    pub oracle_o_mm_median: f32,
    /// Oracle baseline direction alone (mm; the predicted offset, signed along the GT baseline), mean / median.
    pub oracle_bdir_mm_mean: f32,
    /// … median.
    pub oracle_bdir_mm_median: f32,
    /// Oracle approach (mm), mean / median.
    pub oracle_a_mm_mean: f32,
    /// … median.
    pub oracle_a_mm_median: f32,
    /// Angle of the cloud's PCA normal at the contact to the matched GT baseline (deg, sign-free), median.
    pub cloud_normal_deg_median: f32,
    /// Share of positives whose b̂ is within 15° of the GT baseline.
    pub baseline_15deg: f32,
    /// Share of positives whose cloud normal is within 15° of the GT baseline.
    pub cloud_normal_15deg: f32,
}

fn angle_deg(u: Vec3, v: Vec3, sign_free: bool) -> f32 {
    let c = u.normalize_or_zero().dot(v.normalize_or_zero());
    let c = if sign_free { c.abs() } else { c };
    c.clamp(-1.0, 1.0).acos().to_degrees()
}

fn cp_mm(p: &Pose, g: &Pose, canon: &Canon) -> f32 {
    1000.0 * cp_distance(canon, p, g)
}

/// The smallest-eigenvalue eigenvector of the covariance of `pts` (power
/// iteration on `tr·I − C`).
fn pca_normal(pts: &[Vec3]) -> Vec3 {
    let m = pts.iter().copied().sum::<Vec3>() / pts.len().max(1) as f32;
    let mut c = Mat3::ZERO;
    for p in pts {
        let d = *p - m;
        c += Mat3::from_cols(d * d.x, d * d.y, d * d.z);
    }
    let tr = c.x_axis.x + c.y_axis.y + c.z_axis.z;
    let s = Mat3::from_diagonal(Vec3::splat(tr)) - c;
    let mut v = Vec3::new(0.577, 0.577, 0.577);
    for _ in 0..64 {
        v = (s * v).normalize_or_zero();
        if v == Vec3::ZERO {
            return Vec3::Z;
        }
    }
    v
}

fn stats(mut v: Vec<f32>) -> (f32, f32) {
    v.sort_by(|a, b| a.total_cmp(b));
    (v.iter().sum::<f32>() / v.len().max(1) as f32, v.get(v.len() / 2).copied().unwrap_or(f32::NAN))
}

/// The breakdown over the first `max_views` views of `ds` (0 = all).
pub fn pose_breakdown(model: &Model, cfg: &Config, canon: &Canon, ds: &Dataset, max_views: usize, dev: &Device) -> PoseBreakdown {
    let model = model.valid();
    let mut rng = Rng::new(1234, 97);
    let depth = cfg.gripper.depth;
    let (mut cp, mut ang_a, mut ang_b, mut off, mut floor, mut orb, mut ora, mut cn) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let (mut oro, mut orbd, mut ogt) = (Vec::new(), Vec::new(), Vec::new());
    let nviews = ds.views.len().min(if max_views == 0 { usize::MAX } else { max_views });
    for v in ds.views.iter().take(nviews) {
        let (pts, s, centers) = batch_points(cfg, &[v]);
        let planes = model.global.encode(&pts, &s, dev);
        let pick = rng.choose(v.positives.len(), 256);
        if pick.is_empty() {
            continue;
        }
        let contacts: Vec<Vec3> = pick.iter().map(|&k| v.cloud[v.positives[k].point]).collect();
        let h = model.grasp.forward(&planes, &contacts, &vec![0; contacts.len()], &centers, &canon.query_offsets, cfg.scene_size);
        let to_vec = |t: Tensor<2>| t.into_data().convert::<f32>().try_to_vec::<f32>().expect("f32");
        let (ap, bs) = (to_vec(h.approach), to_vec(h.baseline));
        let of = h.offset.into_data().convert::<f32>().try_to_vec::<f32>().expect("f32");
        let obj = &ds.objects[v.object];
        for (k, &pi) in pick.iter().enumerate() {
            let c = contacts[k];
            let (a, b, o) = (Vec3::from_slice(&ap[3 * k..]), Vec3::from_slice(&bs[3 * k..]), of[k]);
            let pose = pose_from_heads(c, a, b, o, depth);
            let gts: Vec<Pose> = v.positives[pi].grasps.iter().flat_map(|&g| [obj.grasps[g], obj.grasps[g].jaw_flipped()]).collect();
            let Some((e, best)) = gts.iter().map(|g| (cp_mm(&pose, g, canon), g)).min_by(|x, y| x.0.total_cmp(&y.0)) else {
                continue;
            };
            cp.push(e);
            let (bg, ag) = (best.r.x_axis, best.r.y_axis);
            ang_a.push(angle_deg(pose.r.y_axis, ag, false));
            ang_b.push(angle_deg(pose.r.x_axis, bg, true));
            let o_gt = (c - best.t - depth * ag).dot(bg);
            let o_pred = if pose.r.x_axis.dot(bg) >= 0.0 { o } else { -o };
            off.push(1000.0 * (o_pred - o_gt).abs());
            ogt.push(1000.0 * o_gt.abs());
            let mut fl = f32::INFINITY;
            let (mut eb, mut ea, mut eo, mut ebd) = (f32::INFINITY, f32::INFINITY, f32::INFINITY, f32::INFINITY);
            for g in &gts {
                let l = g.r.transpose() * (c - g.t);
                fl = fl.min(1000.0 * ((l.y - depth).powi(2) + l.z.powi(2)).sqrt());
                let og = (c - g.t - depth * g.r.y_axis).dot(g.r.x_axis);
                eb = eb.min(cp_mm(&pose_from_heads(c, a, g.r.x_axis, og, depth), g, canon));
                ea = ea.min(cp_mm(&pose_from_heads(c, g.r.y_axis, b, o, depth), g, canon));
                // the GT offset along the predicted baseline, with its sign
                let s = if pose.r.x_axis.dot(g.r.x_axis) >= 0.0 { 1.0 } else { -1.0 };
                eo = eo.min(cp_mm(&pose_from_heads(c, a, b, s * og, depth), g, canon));
                ebd = ebd.min(cp_mm(&pose_from_heads(c, a, s * g.r.x_axis, o, depth), g, canon));
            }
            floor.push(fl);
            orb.push(eb);
            ora.push(ea);
            oro.push(eo);
            orbd.push(ebd);
            // the cloud's normal at the contact
            let mut d: Vec<(f32, usize)> = v.cloud.iter().enumerate().map(|(i, p)| (p.distance_squared(c), i)).collect();
            let kk = NORMAL_K.min(d.len());
            d.select_nth_unstable_by(kk.saturating_sub(1), |x, y| x.0.total_cmp(&y.0));
            let nb: Vec<Vec3> = d[..kk].iter().map(|&(_, i)| v.cloud[i]).collect();
            cn.push(angle_deg(pca_normal(&nb), bg, true));
        }
    }
    let share = |v: &[f32], t: f32| v.iter().filter(|&&x| x <= t).count() as f32 / v.len().max(1) as f32;
    let (b15, c15) = (share(&ang_b, 15.0), share(&cn, 15.0));
    let n = cp.len();
    let (cp_mean, cp_med) = stats(cp);
    let (fl_mean, fl_med) = stats(floor);
    let (ob_mean, ob_med) = stats(orb);
    let (oa_mean, oa_med) = stats(ora);
    let (oo_mean, oo_med) = stats(oro);
    let (obd_mean, obd_med) = stats(orbd);
    PoseBreakdown {
        views: nviews,
        positives: n,
        cp_mm_mean: cp_mean,
        cp_mm_median: cp_med,
        approach_deg_median: stats(ang_a).1,
        baseline_deg_median: stats(ang_b).1,
        offset_mm_median: stats(off).1,
        offset_gt_mm_median: stats(ogt).1,
        floor_mm_mean: fl_mean,
        floor_mm_median: fl_med,
        oracle_b_mm_mean: ob_mean,
        oracle_b_mm_median: ob_med,
        oracle_o_mm_mean: oo_mean,
        oracle_o_mm_median: oo_med,
        oracle_bdir_mm_mean: obd_mean,
        oracle_bdir_mm_median: obd_med,
        oracle_a_mm_mean: oa_mean,
        oracle_a_mm_median: oa_med,
        cloud_normal_deg_median: stats(cn).1,
        baseline_15deg: b15,
        cloud_normal_15deg: c15,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pca_normal_of_a_plane_is_its_normal() {
        let pts: Vec<Vec3> = (0..25).map(|i| Vec3::new((i % 5) as f32 * 0.01, 0.002 * (i / 5) as f32, (i / 5) as f32 * 0.01)).collect();
        // the plane spanned by x and (0, 0.2, 1): normal ∝ (0, 1, −0.2)
        let n = pca_normal(&pts);
        assert!(angle_deg(n, Vec3::new(0.0, 1.0, -0.2), true) < 0.5, "{n:?}");
    }
}
