//! Stage 1: the global encoder, decoder and grasp heads. Its batch's views
//! moved by the yaw / mirror augmentation ([`augmented`]), its occupancy
//! queries ([`occ_queries`]) and its loss ([`stage1_loss`]: occupancy BCE,
//! graspability BCE (`gsp_weights`), control-point and offset L1).

use burn::tensor::{Device, Tensor, TensorData};
use glam::Vec3;
use partialbigrasp::model::config::Config;

use super::config::TrainConfig;
use super::loss::{bce_logits, bce_terms, scalar, to_vec};
use crate::data::{Dataset, View};
use crate::geom::{Aug, Pose};
use crate::inputs::batch_points;
use crate::model::{pose_tensors, transform_points, Model};
use crate::rng::Rng;
use crate::weights_io::Canon;

/// A copy of `v` (without its local crops) moved by `aug` (a yaw about
/// gravity through its centre, perhaps after a mirror), re-centred like the
/// engine would (AABB midpoint of the moved cloud). Its GT grasps move by
/// [`Aug::grasp`].
pub fn augmented(v: &View, aug: &Aug) -> View {
    let cloud: Vec<Vec3> = v.cloud.iter().map(|p| aug.apply(*p)).collect();
    let center = crate::geom::aabb_center(&cloud);
    let occ_points = v.occ_points.iter().map(|p| aug.apply(*p)).collect();
    View {
        object: v.object,
        cloud,
        center,
        gsp: v.gsp.clone(),
        positives: v.positives.clone(),
        negatives: v.negatives.clone(),
        occ_points,
        occ_labels: v.occ_labels.clone(),
        occ_cube: v.occ_cube.clone(),
        occ_box: v.occ_box.clone(),
        occ_surface: v.occ_surface.clone(),
        pairs_pos: v.pairs_pos.clone(),
        pairs_neg: v.pairs_neg.clone(),
        crops: Vec::new(),
        observed: v.observed.iter().map(|p| aug.apply(*p)).collect(),
    }
}

/// Stage-1 global occupancy query indices of a view (`TrainConfig::occ_mix`).
/// The pools are indices, so they follow a yawed view's points.
pub fn occ_queries(v: &View, tc: &TrainConfig, rng: &mut Rng) -> Vec<usize> {
    let Some(m) = tc.occ_mix else {
        return rng.choose(v.occ_points.len(), tc.n_occ);
    };
    let sum: f32 = m.iter().sum();
    let n_box = (tc.n_occ as f32 * m[1] / sum).round() as usize;
    let n_surf = (tc.n_occ as f32 * m[2] / sum).round() as usize;
    let n_cube = tc.n_occ.saturating_sub(n_box + n_surf);
    let box_pool = if v.occ_box.is_empty() { &v.occ_cube } else { &v.occ_box };
    let mut out = Vec::with_capacity(tc.n_occ);
    for (pool, k) in [(&v.occ_cube, n_cube), (box_pool, n_box), (&v.occ_surface, n_surf)] {
        if pool.is_empty() {
            continue;
        }
        // distinct while the pool lasts, then with repeats
        let mut left = k;
        while left > 0 {
            let take = left.min(pool.len());
            out.extend(rng.choose(pool.len(), take).into_iter().map(|i| pool[i]));
            left -= take;
        }
    }
    out
}

/// Losses of one stage-1 batch (each a scalar tensor).
pub struct Stage1Loss {
    /// Total.
    pub total: Tensor<1>,
    /// Parts: occ, gsp, cp, off.
    pub parts: [f32; 4],
}

/// Stage 1 loss on a batch; `aug[b]` moves view `b`'s GT grasps (the
/// identity without augmentation, see [`augmented`]).
#[allow(clippy::too_many_arguments)]
pub fn stage1_loss(
    model: &Model,
    cfg: &Config,
    tc: &TrainConfig,
    canon: &Canon,
    ds: &Dataset,
    views: &[&View],
    aug: &[Aug],
    rng: &mut Rng,
    dev: &Device,
) -> Stage1Loss {
    use crate::profile::phase;
    let (pts, s, centers) = phase("host: batch + splat cells", || batch_points(cfg, views));
    // = model.global.encode, in its three parts
    let feat = phase("VN encoder", || model.global.encoder.forward(&pts, &s, dev));
    let pre = phase("splat", || crate::model::splat(feat, &s));
    let planes = phase("U-Net", || model.global.unet.forward(pre));
    // occupancy
    let mut q = Vec::new();
    let mut qb = Vec::new();
    let mut y = Vec::new();
    phase("host: occupancy queries", || {
        for (b, v) in views.iter().enumerate() {
            for i in occ_queries(v, tc, rng) {
                q.push(((v.occ_points[i] - v.center) / cfg.scene_size).to_array());
                qb.push(b);
                y.push(v.occ_labels[i] as u8 as f32);
            }
        }
    });
    let l_occ = phase("occupancy decoder + BCE", || bce_logits(model.global.decode(&planes, &q, &qb), &y));
    let g = grasp_terms(model, cfg, tc, canon, ds, views, aug, &planes, &centers, rng, dev);
    let (l_gsp, mut total) = (g.l_gsp.clone(), l_occ.clone() * tc.lambda[0] + g.l_gsp * tc.lambda[1]);
    let (mut cp_v, mut off_v) = (0.0, 0.0);
    if let Some((l_cp, l_off)) = g.pose {
        cp_v = scalar(&l_cp);
        off_v = scalar(&l_off);
        total = total + l_cp * tc.lambda[2] + l_off * tc.lambda[3];
    }
    Stage1Loss { parts: [scalar(&l_occ), scalar(&l_gsp), cp_v, off_v], total }
}

/// Per-point weights (mean 1) of the graspability BCE over the drawn points
/// `gy` (1 positive, 0 negative): with `prior`, `pw` (how many of its view's
/// points of its class each stands for, positives times the odds) normalised;
/// otherwise each class half the weight. None: one class only, plain BCE.
pub fn gsp_loss_weights(gy: &[f32], pw: &[f32], prior: bool) -> Option<Vec<f32>> {
    let n = gy.len();
    if prior && n > 0 {
        let s: f32 = pw.iter().sum();
        return Some(pw.iter().map(|&x| x * n as f32 / s).collect());
    }
    let npos = gy.iter().filter(|&&x| x == 1.0).count();
    let nneg = n - npos;
    (npos > 0 && nneg > 0).then(|| gy.iter().map(|&t| if t == 1.0 { 0.5 / npos as f32 } else { 0.5 / nneg as f32 } * n as f32).collect())
}

/// `gsp_hard`'s pick from a pool of negatives drawn at random, given the
/// head's logits there: the first ⌈keep/2⌉ of the pool (a random sample, as
/// the pool's order is), then the ⌊keep/2⌋ highest-scored of the rest.
/// Indices into the pool.
pub fn pick_hard_negatives(pool_logits: &[f32], keep: usize) -> Vec<usize> {
    let keep = keep.min(pool_logits.len());
    let r = keep.div_ceil(2);
    let mut rest: Vec<usize> = (r..pool_logits.len()).collect();
    rest.sort_by(|&i, &j| pool_logits[j].total_cmp(&pool_logits[i]).then(i.cmp(&j)));
    (0..r).chain(rest.into_iter().take(keep - r)).collect()
}

/// The grasp heads' loss terms of a batch (stage 1's, and the heads-only
/// probe's on frozen planes, `heads_probe`).
pub struct GraspTerms {
    /// Graspability BCE, weighted as `gsp_weights` says.
    pub l_gsp: Tensor<1>,
    /// (control-point L1, offset L1) at the positives whose pose is scored; None without positives.
    pub pose: Option<(Tensor<1>, Tensor<1>)>,
}

/// Graspability and pose terms of `views` on their `planes` (`centers[b]` =
/// view `b`'s centre; `aug[b]` moves its GT grasps).
#[allow(clippy::too_many_arguments)]
pub fn grasp_terms(
    model: &Model,
    cfg: &Config,
    tc: &TrainConfig,
    canon: &Canon,
    ds: &Dataset,
    views: &[&View],
    aug: &[Aug],
    planes: &Tensor<4>,
    centers: &[Vec3],
    rng: &mut Rng,
    dev: &Device,
) -> GraspTerms {
    use crate::profile::phase;
    // graspability: as many negatives as positives per view, or `gsp_negatives`
    let mut contacts = Vec::new();
    let mut cb = Vec::new();
    let mut gy = Vec::new();
    let mut pose_of = Vec::new(); // (contact row, view, positive index)
    let prior = tc.gsp_weights == "prior";
    let odds = if prior { ds.graspable_odds() } else { 1.0 };
    let mut pw = Vec::new(); // "prior": view points of its class each drawn point stands for
    let mut pools = Vec::new(); // `gsp_hard`: (first row, rows, negatives kept) per view
    for (b, v) in views.iter().enumerate() {
        let np = v.positives.len().min(tc.n_gsp);
        let pos = rng.choose(v.positives.len(), np);
        for (k, &pi) in pos.iter().enumerate() {
            if k < tc.n_pose {
                pose_of.push((contacts.len(), b, pi));
            }
            contacts.push(v.cloud[v.positives[pi].point]);
            cb.push(b);
            gy.push(1.0);
            pw.push(odds * v.positives.len() as f32 / np as f32);
        }
        let nn = match (tc.gsp_negatives, np) {
            (0, 0) => tc.n_gsp / 4,
            (0, np) => np,
            (n, _) => n,
        };
        // with `gsp_hard` K, a pool of K·nn: its rows are scored, then cut to nn below
        let drawn = rng.choose(v.negatives.len(), nn * tc.gsp_hard.max(1));
        let keep = nn.min(drawn.len());
        if tc.gsp_hard > 0 {
            pools.push((contacts.len(), drawn.len(), keep));
        }
        for &ni in &drawn {
            contacts.push(v.cloud[v.negatives[ni]]);
            cb.push(b);
            gy.push(0.0);
            pw.push(v.negatives.len() as f32 / keep as f32);
        }
    }
    let h = phase("grasp heads", || model.grasp.forward(planes, &contacts, &cb, centers, &canon.query_offsets, cfg.scene_size));
    let _pose_phase = crate::profile::Scope::new("graspability + pose losses");
    // the rows the graspability loss reads: all of them, or the positives and each pool's picks
    let (logit, gy, pw) = if pools.is_empty() {
        (h.logit.clone(), gy, pw)
    } else {
        let lv = to_vec(h.logit.clone());
        let mut rows: Vec<usize> = Vec::with_capacity(contacts.len());
        let mut at = 0;
        for &(start, len, keep) in &pools {
            rows.extend(at..start); // the view's positives (and anything before its pool)
            rows.extend(pick_hard_negatives(&lv[start..start + len], keep).into_iter().map(|i| start + i));
            at = start + len;
        }
        rows.extend(at..contacts.len());
        let idx: Vec<i64> = rows.iter().map(|&r| r as i64).collect();
        let it = Tensor::<1, burn::tensor::Int>::from_data(TensorData::new(idx, [rows.len()]), dev);
        (h.logit.clone().select(0, it), rows.iter().map(|&r| gy[r]).collect(), rows.iter().map(|&r| pw[r]).collect())
    };
    let l_gsp = match gsp_loss_weights(&gy, &pw, prior) {
        Some(w) => {
            let wt = Tensor::<1>::from_data(TensorData::new(w, [gy.len()]), &logit.device());
            (bce_terms(logit, &gy) * wt).mean()
        }
        None => bce_logits(logit, &gy),
    };
    let mut pose = None;
    if !pose_of.is_empty() {
        let rows: Vec<i64> = pose_of.iter().map(|x| x.0 as i64).collect();
        let mp = rows.len();
        let ridx = Tensor::<1, burn::tensor::Int>::from_data(TensorData::new(rows, [mp]), dev);
        let sub = crate::model::HeadOut {
            logit: h.logit.clone().select(0, ridx.clone()),
            approach: h.approach.clone().select(0, ridx.clone()),
            baseline: h.baseline.clone().select(0, ridx.clone()),
            offset: h.offset.clone().select(0, ridx),
        };
        let cvec: Vec<f32> = pose_of.iter().flat_map(|&(r, _, _)| contacts[r].to_array()).collect();
        let ct = Tensor::<2>::from_data(TensorData::new(cvec, [mp, 3]), dev);
        let (cols, t) = pose_tensors(&sub, &ct, cfg.gripper.depth);
        let pred = transform_points(&cols, &t, &canon.control_points); // [mp, nc, 3]
        let nc = canon.control_points.len();
        // GT candidates of each positive: its grasps and their jaw-symmetric twins
        // G·diag(−1, 1, −1) (the same physical parallel-jaw grasp, b → −b).
        let cands: Vec<Vec<Pose>> = pose_of
            .iter()
            .map(|&(_, b, pi)| {
                let obj = &ds.objects[views[b].object];
                views[b].positives[pi]
                    .grasps
                    .iter()
                    .flat_map(|&g| {
                        let p = aug[b].grasp(&obj.grasps[g]);
                        [p, p.jaw_flipped()]
                    })
                    .collect()
            })
            .collect();
        let kmax = cands.iter().map(|c| c.len()).max().unwrap_or(1);
        let mut gt = vec![0f32; mp * kmax * nc * 3];
        let mut pen = vec![0f32; mp * kmax];
        for (m, cs) in cands.iter().enumerate() {
            for k in 0..kmax {
                let Some(g) = cs.get(k) else {
                    pen[m * kmax + k] = 1e3;
                    continue;
                };
                for (i, cpt) in canon.control_points.iter().enumerate() {
                    let w = g.apply(*cpt);
                    gt[((m * kmax + k) * nc + i) * 3..][..3].copy_from_slice(&w.to_array());
                }
            }
        }
        let gt_t = Tensor::<4>::from_data(TensorData::new(gt, [mp, kmax, nc, 3]), dev);
        let pen_t = Tensor::<2>::from_data(TensorData::new(pen, [mp, kmax]), dev);
        let d = (pred.unsqueeze_dim::<4>(1) - gt_t).abs().sum_dim(3).mean_dim(2).reshape([mp, kmax]) + pen_t;
        let dv = to_vec(d.clone());
        let l_cp = d.min_dim(1).mean();
        // offset target of the matched GT grasp, signed along the predicted baseline
        let bv = to_vec(sub.baseline.clone());
        let mut tgt = Vec::with_capacity(mp);
        for (m, &(r, _, _)) in pose_of.iter().enumerate() {
            let cs = &cands[m];
            let kbest = (0..cs.len()).min_by(|&i, &j| dv[m * kmax + i].total_cmp(&dv[m * kmax + j])).unwrap_or(0);
            let g: Pose = cs[kbest];
            let (bg, ag) = (g.r.x_axis, g.r.y_axis);
            let o = (contacts[r] - g.t - cfg.gripper.depth * ag).dot(bg);
            let sgn = if Vec3::from_slice(&bv[3 * m..]).dot(bg) >= 0.0 { 1.0 } else { -1.0 };
            tgt.push(sgn * o);
        }
        let tt = Tensor::<1>::from_data(TensorData::new(tgt, [mp]), dev);
        let l_off = (sub.offset - tt).abs().mean();
        pose = Some((l_cp, l_off));
    }
    GraspTerms { l_gsp, pose }
}
