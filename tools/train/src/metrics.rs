//! Validation metrics on a split (the val split after each stage):
//! occupancy IoU (global and local, logit > 0), graspability precision /
//! recall at p_g > 0.8, control-point error of the predicted poses at
//! positive contacts (mm, min over the GT grasps at that contact and their
//! jaw-swapped twins, mean over the control points), critic accuracy (score > 0.5) and average precision
//! with the inference score (mean of both orders, SPEC §3.5).

use burn::module::Module;
use burn::tensor::{Device, Tensor};
use glam::Vec3;
use partialbigrasp::model::config::Config;
use serde::Serialize;

use crate::contact::{measure_fingers, summarize, Finger, NearSet, Summary, N_GRASPS, SEEN_RADIUS};
use crate::data::{near_surface_query, Dataset, View};
use crate::geom::pose_from_heads;
use crate::inputs::{batch_points, make_crop, PlaneCache};
use crate::model::Model;
use crate::rng::Rng;
use crate::weights_io::Canon;
use partialbigrasp_data::solid::Solid;

/// The metrics JSON.
#[derive(Serialize, Debug, Clone, Default)]
pub struct Metrics {
    /// Views evaluated.
    pub views: usize,
    /// Global occupancy IoU.
    pub occ_iou_global: f32,
    /// Local occupancy IoU (crops around true and perturbed grasps).
    pub occ_iou_local: f32,
    /// Global IoU over the queries drawn uniformly in the scene cube only
    /// (the half of `occ_points` that `near_surface_query` says is not near the surface).
    pub occ_iou_global_uniform: f32,
    /// Global IoU over the near-surface queries only (surface samples + N(0, σ²), σ = 1 cm; the odd half).
    pub occ_iou_global_surface: f32,
    /// Local IoU over the queries uniform in the crop (the even half of each crop's queries).
    pub occ_iou_local_uniform: f32,
    /// Local IoU over the near-surface queries of the crops (the odd half).
    pub occ_iou_local_surface: f32,
    /// Graspability precision at p_g > 0.8.
    pub gsp_precision: f32,
    /// Graspability recall at p_g > 0.8.
    pub gsp_recall: f32,
    /// Fraction of labelled points that are positive (the precision of a constant "yes").
    pub gsp_positive_rate: f32,
    /// Graspability average precision over the labelled points (pooled over the views;
    /// threshold-free, so two heads calibrated differently compare).
    pub gsp_ap: f32,
    /// Graspability AP per view, averaged over the views with both classes
    /// (how well a view's candidates are ranked inside it).
    pub gsp_ap_per_view: f32,
    /// Mean control-point error at positive contacts (mm).
    pub cp_error_mm_mean: f32,
    /// Median control-point error at positive contacts (mm).
    pub cp_error_mm_median: f32,
    /// Critic accuracy (score > 0.5) on visible pairs.
    pub critic_accuracy: f32,
    /// Critic average precision on visible pairs (pooled over the views).
    pub critic_ap: f32,
    /// Critic average precision per view, averaged over the views with both
    /// classes among their scored pairs (what ranking inside one scene needs).
    pub critic_ap_per_view: f32,
    /// Fraction of visible pairs that are force-closure positives.
    pub critic_positive_rate: f32,
    /// Global IoU over the queries within `contact::SEEN_RADIUS` of an observed point.
    pub occ_iou_global_seen: f32,
    /// Global IoU over the other queries.
    pub occ_iou_global_hidden: f32,
    /// Local IoU over the crop queries near an observed point.
    pub occ_iou_local_seen: f32,
    /// Local IoU over the other crop queries.
    pub occ_iou_local_hidden: f32,
    /// The contact-geometry metric ([`crate::contact`]): fingers whose closing line meets the solid, seen.
    pub contact_fingers_seen: usize,
    /// … and hidden.
    pub contact_fingers_hidden: usize,
    /// Median contact error (mm), global field, seen fingers.
    pub contact_mm_global_seen: f32,
    /// … hidden fingers.
    pub contact_mm_global_hidden: f32,
    /// Median contact error (mm), local field, seen fingers.
    pub contact_mm_local_seen: f32,
    /// … hidden fingers.
    pub contact_mm_local_hidden: f32,
    /// Share of fingers within 5 mm, global field, seen.
    pub contact_5mm_global_seen: f32,
    /// … hidden.
    pub contact_5mm_global_hidden: f32,
    /// Share within 5 mm, local field, seen.
    pub contact_5mm_local_seen: f32,
    /// … hidden.
    pub contact_5mm_local_hidden: f32,
    /// Median normal error (degrees), global field, seen fingers.
    pub normal_deg_global_seen: f32,
    /// … hidden.
    pub normal_deg_global_hidden: f32,
    /// Median normal error (degrees), local field, seen.
    pub normal_deg_local_seen: f32,
    /// … hidden.
    pub normal_deg_local_hidden: f32,
    /// Share of normals within 15°, global field, seen.
    pub normal_15deg_global_seen: f32,
    /// … hidden.
    pub normal_15deg_global_hidden: f32,
    /// Share within 15°, local field, seen.
    pub normal_15deg_local_seen: f32,
    /// … hidden.
    pub normal_15deg_local_hidden: f32,
    /// Share of the fingers whose closing line crosses the field's surface at all, global field, seen
    /// (the normal figures are over these).
    pub crossing_global_seen: f32,
    /// … hidden.
    pub crossing_global_hidden: f32,
    /// … local field, seen.
    pub crossing_local_seen: f32,
    /// … local field, hidden.
    pub crossing_local_hidden: f32,
}

/// Mean distance (m) between the control points of two poses: the
/// control-point error of one pose against one GT grasp.
pub fn cp_distance(canon: &Canon, a: &crate::geom::Pose, b: &crate::geom::Pose) -> f32 {
    canon.control_points.iter().map(|c| a.apply(*c).distance(b.apply(*c))).sum::<f32>() / canon.control_points.len() as f32
}

fn to_vec<const D: usize>(t: Tensor<D>) -> Vec<f32> {
    t.into_data().convert::<f32>().try_to_vec::<f32>().expect("f32")
}

fn iou(tp: usize, fp: usize, fne: usize) -> f32 {
    tp as f32 / (tp + fp + fne).max(1) as f32
}

/// True positive, false positive and false negative counts of a thresholded
/// prediction, in two halves by the query's kind (uniform / near-surface).
#[derive(Default)]
struct IouCounts {
    c: [[usize; 3]; 2],
}

impl IouCounts {
    fn add(&mut self, surface: bool, pred: bool, label: bool) {
        let c = &mut self.c[surface as usize];
        match (pred, label) {
            (true, true) => c[0] += 1,
            (true, false) => c[1] += 1,
            (false, true) => c[2] += 1,
            _ => {}
        }
    }
    /// IoU over both halves, over the uniform half, over the near-surface half.
    fn ious(&self) -> (f32, f32, f32) {
        let [u, s] = self.c;
        (iou(u[0] + s[0], u[1] + s[1], u[2] + s[2]), iou(u[0], u[1], u[2]), iou(s[0], s[1], s[2]))
    }
}

/// Average precision of `scores` against `labels` (0 without a positive):
/// `partialbigrasp_data::ranking`, the one definition.
pub fn average_precision(scores: &[f32], labels: &[bool]) -> f32 {
    use partialbigrasp_data::ranking::{average_precision, ranked};
    average_precision(&ranked(scores, labels)).unwrap_or(0.0) as f32
}

fn sig(x: f32) -> f32 {
    1.0 / (1.0 + (-x).exp())
}

/// Critic scores `½(σ(l(A,B)) + σ(l(B,A)))` and labels of up to 256 of a
/// view's visible pairs (GT poses; seeded subsample), with its `planes`.
#[allow(clippy::too_many_arguments)]
pub fn critic_view_scores(
    model: &Model,
    cfg: &Config,
    canon: &Canon,
    ds: &Dataset,
    v: &View,
    planes: &Tensor<4>,
    centers: &[Vec3],
    rng: &mut Rng,
) -> (Vec<f32>, Vec<bool>) {
    let obj = &ds.objects[v.object];
    let mut prs: Vec<(usize, bool)> = v.pairs_pos.iter().map(|&p| (p, true)).chain(v.pairs_neg.iter().map(|&p| (p, false))).collect();
    if prs.len() > 256 {
        let keep = rng.choose(prs.len(), 256);
        prs = keep.into_iter().map(|k| prs[k]).collect();
    }
    if prs.is_empty() {
        return (Vec::new(), Vec::new());
    }
    let poses: Vec<_> = prs.iter().flat_map(|&(p, _)| [obj.grasps[obj.pairs[p][0]], obj.grasps[obj.pairs[p][1]]]).collect();
    let desc = model.critic.descriptors(planes, &poses, &vec![0; poses.len()], centers, &canon.critic_points, cfg.scene_size);
    let a: Vec<usize> = (0..prs.len()).map(|k| 2 * k).collect();
    let b: Vec<usize> = (0..prs.len()).map(|k| 2 * k + 1).collect();
    let ab = to_vec(model.critic.pair_logits(&desc, &a, &b));
    let ba = to_vec(model.critic.pair_logits(&desc, &b, &a));
    (prs.iter().enumerate().map(|(k, _)| 0.5 * (sig(ab[k]) + sig(ba[k]))).collect(), prs.iter().map(|p| p.1).collect())
}

/// Scores of the views seen so far (critic pairs, graspability points):
/// pooled, and the per-view APs of the views with both classes.
#[derive(Default)]
struct ApAcc {
    scores: Vec<f32>,
    labels: Vec<bool>,
    per_view: Vec<f32>,
}

impl ApAcc {
    fn add(&mut self, (vs, vl): (Vec<f32>, Vec<bool>)) {
        if vl.iter().any(|&l| l) && vl.iter().any(|&l| !l) {
            self.per_view.push(average_precision(&vs, &vl));
        }
        self.scores.extend(vs);
        self.labels.extend(vl);
    }
    /// (pooled AP, mean per-view AP).
    fn aps(&self) -> (f32, f32) {
        (average_precision(&self.scores, &self.labels), self.per_view.iter().sum::<f32>() / self.per_view.len().max(1) as f32)
    }
}

/// Pooled and per-view critic AP of `ds` with its planes from `cache`
/// (the early-stopping signal of stage 2; same pair subsample rule as [`evaluate`]).
pub fn critic_ap(model: &Model, cfg: &Config, canon: &Canon, ds: &Dataset, cache: &PlaneCache, dev: &Device) -> (f32, f32) {
    let model = model.valid();
    let dev = dev.clone().without_autodiff();
    let mut rng = Rng::new(1234, 98);
    let mut acc = ApAcc::default();
    for (i, v) in ds.views.iter().enumerate() {
        let planes = cache.planes(&[i], &dev);
        acc.add(critic_view_scores(&model, cfg, canon, ds, v, &planes, &[v.center], &mut rng));
    }
    acc.aps()
}

/// Evaluates `model` on every view of `ds` (no gradients; seeded subsampling).
pub fn evaluate(model: &Model, cfg: &Config, canon: &Canon, ds: &Dataset, max_views: usize, dev: &Device) -> Metrics {
    let model = model.valid();
    let mut rng = Rng::new(1234, 99);
    let (mut occ_g, mut occ_l) = (IouCounts::default(), IouCounts::default());
    let (mut seen_g, mut seen_l) = (IouCounts::default(), IouCounts::default());
    let mut fingers: [Vec<Finger>; 2] = [Vec::new(), Vec::new()];
    let mut solids: Vec<Option<Solid>> = Vec::new();
    let mut warned = false;
    let (mut gtp, mut gfp, mut gfn, mut gpos, mut glab) = (0, 0, 0, 0, 0);
    let mut cp_err = Vec::new();
    let mut critic = ApAcc::default();
    let mut gsp = ApAcc::default();
    let thr = (0.8f32 / 0.2).ln();
    let nviews = ds.views.len().min(if max_views == 0 { usize::MAX } else { max_views });
    for v in ds.views.iter().take(nviews) {
        let views: Vec<&View> = vec![v];
        let (pts, s, centers) = batch_points(cfg, &views);
        let planes = model.global.encode(&pts, &s, dev);
        // global occupancy
        let oi = rng.choose(v.occ_points.len(), 4096);
        let q: Vec<[f32; 3]> = oi.iter().map(|&i| ((v.occ_points[i] - v.center) / cfg.scene_size).to_array()).collect();
        let lg = to_vec(model.global.decode(&planes, &q, &vec![0; q.len()]));
        let near = NearSet::new(if v.observed.is_empty() { &v.cloud } else { &v.observed }, SEEN_RADIUS);
        for (k, &i) in oi.iter().enumerate() {
            occ_g.add(near_surface_query(i), lg[k] > 0.0, v.occ_labels[i]);
            seen_g.add(near.near(v.occ_points[i]), lg[k] > 0.0, v.occ_labels[i]);
        }
        // contact geometry of the predicted grasps, against the object's exact solid
        if solids.is_empty() {
            solids = ds
                .objects
                .iter()
                .map(|o| {
                    let dir = ds.root.join("objects").join(&o.id);
                    Solid::load_object(&dir)
                        .map_err(|e| {
                            if !warned {
                                eprintln!("warning: no contact-geometry metric for {} ({e:#}); its fields are NaN", dir.display());
                                warned = true;
                            }
                        })
                        .ok()
                })
                .collect();
        }
        if let Some(Some(solid)) = solids.get(v.object) {
            let [fg, fl] = &mut fingers;
            contact_fingers(&model, cfg, canon, v, &planes, &centers, solid, &near, &mut rng, dev, fg, fl);
        }
        // graspability on labelled points, and poses at positives
        let labelled: Vec<usize> = (0..v.cloud.len()).filter(|&i| v.gsp[i] != 255).collect();
        let pick: Vec<usize> = rng.choose(labelled.len(), 1024).into_iter().map(|k| labelled[k]).collect();
        let contacts: Vec<Vec3> = pick.iter().map(|&i| v.cloud[i]).collect();
        if !contacts.is_empty() {
            let h = model.grasp.forward(&planes, &contacts, &vec![0; contacts.len()], &centers, &canon.query_offsets, cfg.scene_size);
            let (l, ap, bs, of) = (to_vec(h.logit), to_vec(h.approach), to_vec(h.baseline), to_vec(h.offset));
            gsp.add((l.clone(), pick.iter().map(|&i| v.gsp[i] == 1).collect()));
            for (k, &i) in pick.iter().enumerate() {
                let pos = v.gsp[i] == 1;
                glab += 1;
                gpos += pos as usize;
                match (l[k] > thr, pos) {
                    (true, true) => gtp += 1,
                    (true, false) => gfp += 1,
                    (false, true) => gfn += 1,
                    _ => {}
                }
            }
            let obj = &ds.objects[v.object];
            for p in &v.positives {
                if let Some(k) = pick.iter().position(|&i| i == p.point) {
                    let pose = pose_from_heads(
                        contacts[k],
                        Vec3::from_slice(&ap[3 * k..]),
                        Vec3::from_slice(&bs[3 * k..]),
                        of[k],
                        cfg.gripper.depth,
                    );
                    let e = p
                        .grasps
                        .iter()
                        .flat_map(|&g| [obj.grasps[g], obj.grasps[g].jaw_flipped()])
                        .map(|gt| cp_distance(canon, &pose, &gt))
                        .fold(f32::INFINITY, f32::min);
                    cp_err.push(e * 1000.0);
                }
            }
        }
        // critic on visible pairs (GT poses)
        critic.add(critic_view_scores(&model, cfg, canon, ds, v, &planes, &centers, &mut rng));
        // local occupancy
        let ci = rng.choose(v.crops.len(), 8);
        if !ci.is_empty() {
            let crops: Vec<_> = ci.iter().map(|&c| make_crop(cfg, v, &v.crops[c].pose, 0, &mut rng)).collect();
            let lp = crate::model::local_encode(&model.local, cfg, &crops, &planes, &centers, cfg.local.residual, dev);
            let (mut q, mut qb, mut y) = (Vec::new(), Vec::new(), Vec::new());
            for (k, &c) in ci.iter().enumerate() {
                for (j, (p, l)) in v.crops[c].query.iter().zip(&v.crops[c].labels).enumerate() {
                    q.push(*p);
                    qb.push(k);
                    y.push((near_surface_query(j), *l));
                }
            }
            let ll = to_vec(model.local.decode(&lp, &q, &qb));
            for (k, &(surface, t)) in y.iter().enumerate() {
                occ_l.add(surface, ll[k] > 0.0, t);
                let pose = &v.crops[ci[qb[k]]].pose;
                let world = pose.crop_centre(cfg.local.d_crop) + pose.r * (Vec3::from(q[k]) * cfg.local.crop_size);
                seen_l.add(near.near(world), ll[k] > 0.0, t);
            }
        }
    }
    cp_err.sort_by(|a, b| a.total_cmp(b));
    let (cs, cl) = (&critic.scores, &critic.labels);
    let acc = cs.iter().zip(cl).filter(|(s, l)| (**s > 0.5) == **l).count() as f32 / cs.len().max(1) as f32;
    let (critic_ap, critic_ap_per_view) = critic.aps();
    let (gsp_ap, gsp_ap_per_view) = gsp.aps();
    let ((og, ogu, ogs), (ol, olu, ols)) = (occ_g.ious(), occ_l.ious());
    // IouCounts' second half is the "true" side of the split: here, seen
    let ((_, ogh, ogn), (_, olh, oln)) = (seen_g.ious(), seen_l.ious());
    let sm = |f: usize, seen: bool| if solids.iter().any(Option::is_some) { summarize(&fingers[f], seen) } else { Summary::nan() };
    let (gs, gh, ls, lh) = (sm(0, true), sm(0, false), sm(1, true), sm(1, false));
    Metrics {
        occ_iou_global_seen: ogn,
        occ_iou_global_hidden: ogh,
        occ_iou_local_seen: oln,
        occ_iou_local_hidden: olh,
        contact_fingers_seen: gs.n,
        contact_fingers_hidden: gh.n,
        contact_mm_global_seen: gs.contact_mm_median,
        contact_mm_global_hidden: gh.contact_mm_median,
        contact_mm_local_seen: ls.contact_mm_median,
        contact_mm_local_hidden: lh.contact_mm_median,
        contact_5mm_global_seen: gs.within_5mm,
        contact_5mm_global_hidden: gh.within_5mm,
        contact_5mm_local_seen: ls.within_5mm,
        contact_5mm_local_hidden: lh.within_5mm,
        normal_deg_global_seen: gs.normal_deg_median,
        normal_deg_global_hidden: gh.normal_deg_median,
        normal_deg_local_seen: ls.normal_deg_median,
        normal_deg_local_hidden: lh.normal_deg_median,
        normal_15deg_global_seen: gs.within_15deg,
        normal_15deg_global_hidden: gh.within_15deg,
        normal_15deg_local_seen: ls.within_15deg,
        normal_15deg_local_hidden: lh.within_15deg,
        crossing_global_seen: gs.crossing,
        crossing_global_hidden: gh.crossing,
        crossing_local_seen: ls.crossing,
        crossing_local_hidden: lh.crossing,
        views: nviews,
        occ_iou_global: og,
        occ_iou_local: ol,
        occ_iou_global_uniform: ogu,
        occ_iou_global_surface: ogs,
        occ_iou_local_uniform: olu,
        occ_iou_local_surface: ols,
        gsp_precision: gtp as f32 / (gtp + gfp).max(1) as f32,
        gsp_recall: gtp as f32 / (gtp + gfn).max(1) as f32,
        gsp_positive_rate: gpos as f32 / glab.max(1) as f32,
        gsp_ap,
        gsp_ap_per_view,
        cp_error_mm_mean: cp_err.iter().sum::<f32>() / cp_err.len().max(1) as f32,
        cp_error_mm_median: cp_err.get(cp_err.len() / 2).copied().unwrap_or(f32::NAN),
        critic_accuracy: acc,
        critic_ap,
        critic_ap_per_view,
        critic_positive_rate: cl.iter().filter(|&&l| l).count() as f32 / cl.len().max(1) as f32,
    }
}

/// The fingers of a view's [`N_GRASPS`] most graspable predicted grasps on
/// the global field (`fg`) and on each grasp's local field (`fl`); see
/// [`crate::contact`].
#[allow(clippy::too_many_arguments)]
fn contact_fingers(
    model: &Model,
    cfg: &Config,
    canon: &Canon,
    v: &View,
    planes: &Tensor<4>,
    centers: &[Vec3],
    solid: &Solid,
    near: &NearSet,
    rng: &mut Rng,
    dev: &Device,
    fg: &mut Vec<Finger>,
    fl: &mut Vec<Finger>,
) {
    let n = v.cloud.len();
    let h = model.grasp.forward(planes, &v.cloud, &vec![0; n], centers, &canon.query_offsets, cfg.scene_size);
    let (l, ap, bs, of) = (to_vec(h.logit), to_vec(h.approach), to_vec(h.baseline), to_vec(h.offset));
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| l[b].total_cmp(&l[a]));
    order.truncate(N_GRASPS);
    let g = &cfg.gripper;
    let poses: Vec<_> = order
        .iter()
        .map(|&i| pose_from_heads(v.cloud[i], Vec3::from_slice(&ap[3 * i..]), Vec3::from_slice(&bs[3 * i..]), of[i], g.depth))
        .collect();
    let grasps: Vec<(glam::Mat3, Vec3)> = poses.iter().map(|p| (p.r, p.t)).collect();
    // the two fields as functions of world points (with the grasp each belongs to)
    let global = |pts: &[(usize, Vec3)]| -> Vec<f32> {
        let q: Vec<[f32; 3]> = pts.iter().map(|(_, p)| ((*p - v.center) / cfg.scene_size).to_array()).collect();
        to_vec(model.global.decode(planes, &q, &vec![0; q.len()]))
    };
    let gf = measure_fingers(&grasps, g.depth, g.max_width, solid, near, &global);
    if gf.is_empty() {
        return; // no closing line meets the solid (as before: no crop is drawn)
    }
    fg.extend(gf);
    let crops: Vec<_> = poses.iter().map(|p| make_crop(cfg, v, p, 0, rng)).collect();
    let lp = crate::model::local_encode(&model.local, cfg, &crops, planes, centers, cfg.local.residual, dev);
    let local = |pts: &[(usize, Vec3)]| -> Vec<f32> {
        let q: Vec<[f32; 3]> = pts
            .iter()
            .map(|(k, p)| {
                let pose = &poses[*k];
                (pose.r.transpose() * (*p - pose.crop_centre(cfg.local.d_crop)) / cfg.local.crop_size).to_array()
            })
            .collect();
        let qb: Vec<usize> = pts.iter().map(|(k, _)| *k).collect();
        to_vec(model.local.decode(&lp, &q, &qb))
    };
    fl.extend(measure_fingers(&grasps, g.depth, g.max_width, solid, near, &local));
}

#[cfg(test)]
mod tests {
    use super::{average_precision, IouCounts};

    #[test]
    fn iou_counts_split_by_query_kind() {
        let mut c = IouCounts::default();
        // uniform half: 2 TP, 1 FP, 1 FN, 3 TN -> 2/4
        for (p, l) in [(true, true), (true, true), (true, false), (false, true), (false, false), (false, false), (false, false)] {
            c.add(false, p, l);
        }
        // near-surface half: 1 TP, 2 FN -> 1/3
        for (p, l) in [(true, true), (false, true), (false, true)] {
            c.add(true, p, l);
        }
        let (all, u, s) = c.ious();
        assert!((u - 0.5).abs() < 1e-6, "{u}");
        assert!((s - 1.0 / 3.0).abs() < 1e-6, "{s}");
        // pooled: 3 TP over 3 + 1 + 3
        assert!((all - 3.0 / 7.0).abs() < 1e-6, "{all}");
        // no positive anywhere: 0, not NaN
        assert_eq!(IouCounts::default().ious(), (0.0, 0.0, 0.0));
    }

    #[test]
    fn average_precision_of_known_rankings() {
        // perfect ranking
        assert!((average_precision(&[0.9, 0.8, 0.1], &[true, true, false]) - 1.0).abs() < 1e-6);
        // positives at ranks 1 and 3: (1/1 + 2/3) / 2
        let ap = average_precision(&[0.9, 0.8, 0.7], &[true, false, true]);
        assert!((ap - (1.0 + 2.0 / 3.0) / 2.0).abs() < 1e-6, "{ap}");
        // no positives
        assert_eq!(average_precision(&[0.5], &[false]), 0.0);
    }
}
