//! The pairing ceiling (issue 10): every pair of a view's candidate grasps,
//! scored on the true object, against the critic's ranking of the same pairs.
//!
//! The engine runs with `refine = none`, validation off and every candidate
//! pair kept (`k_pairs = n_pairs_out = K(K−1)/2`), so what comes back is each
//! pair of the (up to) 200 FPS candidates that is ≥ `min_pair_distance` apart,
//! with the critic's score. Each distinct grasp is closed on the exact solid
//! and collision-checked once; each pair of closing grasps goes through the
//! dataset's force test. Per view this gives how many candidates close on the
//! object at all, how many pairs are force-closed (and collision-free), the FC
//! share the best possible top-100 would reach, and the critic's AP and
//! precision@100 on this view.
use std::collections::HashMap;

use glam::{DVec3, Mat4, Vec3};
use partialbigrasp_data::force::{force_test, Contact};
use partialbigrasp_data::grasps::{close_on, gripper_collides, swept_boxes};
use partialbigrasp_data::ranking::{average_precision, precision_at};
use serde::{Deserialize, Serialize};

use crate::data::Object;

fn critic() -> String {
    "critic".into()
}

/// Pairs in the ranking the tables report (the paper's top 100).
pub const TOP: usize = 100;

/// One view's ceiling.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct CeilingView {
    /// The ranking the `critic_*` fields measure: `critic`, or another pairing
    /// mode (`physics`, `both`); older records without it are the critic's.
    #[serde(default = "critic")]
    pub ranking: String,
    /// Object id.
    pub object: String,
    /// Category.
    pub category: String,
    /// View index.
    pub view: usize,
    /// Distinct candidate grasps in the pairs.
    pub grasps: usize,
    /// Grasps whose both fingers touch the object when closed.
    pub closed: usize,
    /// Grasps whose open gripper does not intersect the object.
    pub collision_free: usize,
    /// Grasps that close and are collision-free.
    pub closed_free: usize,
    /// Colliding grasps whose fingers intersect the object (older records: 0).
    #[serde(default)]
    pub collide_fingers: usize,
    /// Colliding grasps whose palm or stem intersects the object (older records: 0).
    #[serde(default)]
    pub collide_palm: usize,
    /// How well the engine's max outer occupancy (the field the validation
    /// reads) tells a grasp whose fingers enter the object from a
    /// collision-free one ([`separation`]; None without both kinds, and in
    /// older records).
    #[serde(default)]
    pub fingers_auc_outer_occ: Option<f64>,
    /// The same for the observed points inside the open gripper.
    #[serde(default)]
    pub fingers_auc_cloud_hits: Option<f64>,
    /// Candidate pairs scored.
    pub pairs: usize,
    /// Force-closed pairs.
    pub fc: usize,
    /// Force-closed pairs with neither gripper colliding.
    pub fc_free: usize,
    /// FC share of the critic's top-100 (precision@100).
    pub critic_p100: f64,
    /// Share of FC ∧ collision-free pairs in the critic's top 100.
    pub critic_p100_free: f64,
    /// Average precision of the critic's ranking for FC (None without an FC pair).
    pub critic_ap: Option<f64>,
    /// FC share a perfect ranking's top 100 would reach: min(FC, 100) / min(pairs, 100).
    pub best_p100: f64,
}

/// One grasp closed on the solid.
#[derive(Clone, Copy, Debug)]
pub struct GraspOutcome {
    /// Contacts and outward normals when both fingers touch, else None.
    pub closed: Option<([Vec3; 2], [Vec3; 2])>,
    /// The open gripper intersects the object.
    pub collides: bool,
    /// Its fingers do.
    pub fingers: bool,
    /// Its palm or stem does.
    pub palm: bool,
}

/// A grasp's identity in [`pair_labels`]' outcomes: its pose, bit for bit.
pub type GraspKey = [u32; 16];

/// The [`GraspKey`] of pose `m`.
pub fn grasp_key(m: &Mat4) -> GraspKey {
    m.to_cols_array().map(f32::to_bits)
}

/// Close grasp `m` on the object and test its open gripper (`boxes`:
/// [`swept_boxes`] with no sweep) as a whole and by part.
pub fn grasp_outcome(obj: &Object, boxes: &[(parry3d::math::Pose, parry3d::shape::Cuboid)], m: &Mat4) -> GraspOutcome {
    // `GripperConfig::collision_boxes`: the two fingers first, then the palm and the stem
    let (finger_boxes, palm_boxes) = boxes.split_at(2.min(boxes.len()));
    let collides = gripper_collides(&obj.solid, boxes, *m, false);
    GraspOutcome {
        closed: close_on(&obj.solid, *m, &obj.gripper),
        collides,
        fingers: collides && gripper_collides(&obj.solid, finger_boxes, *m, false),
        palm: collides && gripper_collides(&obj.solid, palm_boxes, *m, false),
    }
}

/// The probability that a score of `pos` exceeds one of `neg` (ties count ½):
/// the area under the ROC curve of the score for telling them apart; None
/// when either is empty.
pub fn separation(pos: &[f32], neg: &[f32]) -> Option<f64> {
    if pos.is_empty() || neg.is_empty() {
        return None;
    }
    let wins: f64 = pos
        .iter()
        .map(|p| {
            neg.iter()
                .map(|n| {
                    if p > n {
                        1.0
                    } else if p == n {
                        0.5
                    } else {
                        0.0
                    }
                })
                .sum::<f64>()
        })
        .sum();
    Some(wins / (pos.len() * neg.len()) as f64)
}

/// [`separation`] of the grasps whose fingers enter the object from the
/// collision-free ones, for each per-grasp figure of `grasps` `(outcome,
/// figures)` (distinct grasps; the figures are higher where the engine expects
/// a collision).
pub fn fingers_separation<const F: usize>(grasps: &[(GraspOutcome, [f32; F])]) -> [Option<f64>; F] {
    std::array::from_fn(|f| {
        let pick = |keep: fn(&GraspOutcome) -> bool| -> Vec<f32> { grasps.iter().filter(|(o, _)| keep(o)).map(|g| g.1[f]).collect() };
        separation(&pick(|o| o.fingers), &pick(|o| !o.collides))
    })
}

/// Label every pair `(score, A, B)` of one view on the true object, in input
/// order: (force-closed, force-closed with neither gripper colliding), and the
/// outcome of each distinct grasp, by its [`grasp_key`].
pub fn pair_labels(obj: &Object, pairs: &[(f32, Mat4, Mat4)]) -> (Vec<(bool, bool)>, HashMap<GraspKey, GraspOutcome>) {
    let boxes = swept_boxes(&obj.gripper, 0.0);
    let mut grasps: HashMap<GraspKey, GraspOutcome> = HashMap::new();
    let mut outcome = |m: &Mat4| -> GraspOutcome { *grasps.entry(grasp_key(m)).or_insert_with(|| grasp_outcome(obj, &boxes, m)) };
    let mut labels = Vec::with_capacity(pairs.len());
    for (_, a, b) in pairs {
        let (oa, ob) = (outcome(a), outcome(b));
        let (ca, pa, cb, pb) = (oa.closed, oa.collides, ob.closed, ob.collides);
        let fc = match (ca, cb) {
            (Some((pa_, na)), Some((pb_, nb))) => {
                let c = |p: Vec3, n: Vec3| Contact { p: p.as_dvec3(), n: n.as_dvec3() };
                let contacts = [c(pa_[0], na[0]), c(pa_[1], na[1]), c(pb_[0], nb[0]), c(pb_[1], nb[1])];
                force_test(&contacts, DVec3::from(obj.com.as_dvec3()), obj.mass as f64, &obj.force).pass
            }
            _ => false,
        };
        labels.push((fc, fc && !pa && !pb));
    }
    (labels, grasps)
}

/// Score every pair `(ranking score, A, B)` of one view on the true object.
pub fn ceiling_view(obj: &Object, view: usize, pairs: &[(f32, Mat4, Mat4)]) -> CeilingView {
    let (l, outcomes) = pair_labels(obj, pairs);
    ceiling_from_labels(obj, view, pairs, &l, &outcomes)
}

/// The ceiling of one view from its pairs' labels ([`pair_labels`]).
pub fn ceiling_from_labels(
    obj: &Object,
    view: usize,
    pairs: &[(f32, Mat4, Mat4)],
    l: &[(bool, bool)],
    outcomes: &HashMap<GraspKey, GraspOutcome>,
) -> CeilingView {
    let scores: Vec<f32> = pairs.iter().map(|p| p.0).collect();
    let labels = partialbigrasp_data::ranking::ranked(&scores, l);
    let top = labels.len().min(TOP);
    let fc = labels.iter().filter(|l| l.0).count();
    let share = |n: usize| if top == 0 { 0.0 } else { n as f64 / top as f64 };
    let (ranked, ranked_free): (Vec<bool>, Vec<bool>) = labels.iter().copied().unzip();
    CeilingView {
        ranking: critic(),
        object: obj.id.clone(),
        category: obj.category.clone(),
        view,
        grasps: outcomes.len(),
        closed: outcomes.values().filter(|o| o.closed.is_some()).count(),
        collision_free: outcomes.values().filter(|o| !o.collides).count(),
        closed_free: outcomes.values().filter(|o| o.closed.is_some() && !o.collides).count(),
        collide_fingers: outcomes.values().filter(|o| o.fingers).count(),
        collide_palm: outcomes.values().filter(|o| o.palm).count(),
        fingers_auc_outer_occ: None,
        fingers_auc_cloud_hits: None,
        pairs: labels.len(),
        fc,
        fc_free: labels.iter().filter(|l| l.1).count(),
        critic_p100: precision_at(&ranked, TOP),
        critic_p100_free: precision_at(&ranked_free, TOP),
        critic_ap: average_precision(&ranked),
        best_p100: share(fc.min(top)),
    }
}

/// Grasps the truth ceiling pairs up ([`truth_ceiling`]): the engine's candidate count.
pub const TRUTH_GRASPS: usize = 200;

/// The ceiling of grasps sampled on the true solid, not predicted: the
/// dataset's own antipodal, collision-free sampler
/// (`partialbigrasp_data::grasps::sample_grasps`, default settings, at most
/// [`TRUTH_GRASPS`] of them), every pair whose centres are at least `min_dist`
/// apart, labelled as the candidates are ([`pair_labels`]). What a candidate
/// set on the true surface could reach on this object, whatever the view
/// (`view` is the record's view field); `ranking` is `truth`, and its ranking
/// fields are those of the sampler's order (no ranking).
pub fn truth_ceiling(obj: &Object, view: usize, seed: u64, min_dist: f32) -> CeilingView {
    use partialbigrasp_data::grasps::{sample_grasps, GraspConfig};
    let mut rng = partialbigrasp_data::rng::Rng::new(seed, 0x7_2075);
    let gs = sample_grasps(&obj.solid, &obj.gripper, &GraspConfig::default(), &mut rng);
    let poses: Vec<Mat4> = gs.iter().take(TRUTH_GRASPS).map(|g| g.pose).collect();
    let centre = |m: &Mat4| partialbigrasp::geometry::se3::grasp_centre(*m, obj.gripper.depth);
    let mut pairs = Vec::new();
    for (i, a) in poses.iter().enumerate() {
        for b in &poses[i + 1..] {
            if centre(a).distance(centre(b)) >= min_dist {
                pairs.push((0.0, *a, *b));
            }
        }
    }
    let mut c = ceiling_view(obj, view, &pairs);
    c.ranking = "truth".into();
    c
}

/// The ceiling table over views (markdown), pooled and per category.
pub fn table(views: &[CeilingView]) -> String {
    let mut by_cat: Vec<(String, Vec<&CeilingView>)> = Vec::new();
    for v in views {
        match by_cat.iter_mut().find(|(c, _)| *c == v.category) {
            Some(e) => e.1.push(v),
            None => by_cat.push((v.category.clone(), vec![v])),
        }
    }
    by_cat.sort_by(|a, b| a.0.cmp(&b.0));
    let mut names: Vec<&str> = views.iter().map(|v| v.ranking.as_str()).collect();
    names.dedup();
    let r = if names.is_empty() { "critic".to_string() } else { names.join(" + ") };
    let mut s = format!(
        "| subset | views | candidate grasps | close on the object % | collision-free % | fingers collide % | palm or stem collides % | close ∧ collision-free % | candidate pairs | FC pairs | FC ∧ collision-free pairs | views with an FC pair | best possible top-100 FC % | {r} top-100 FC % | {r} top-100 FC ∧ ¬PC % | {r} per-view AP (views with FC) | fingers inside vs free, AUC: outer occupancy / cloud hits (views) |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    let mut row = |name: &str, vs: &[&CeilingView]| {
        let sum = |f: fn(&CeilingView) -> usize| vs.iter().map(|v| f(v)).sum::<usize>();
        let g = sum(|v| v.grasps).max(1) as f64;
        let mean = |f: fn(&CeilingView) -> f64| 100.0 * vs.iter().map(|v| f(v)).sum::<f64>() / vs.len().max(1) as f64;
        let aps: Vec<f64> = vs.iter().filter_map(|v| v.critic_ap).collect();
        let ap =
            if aps.is_empty() { "—".to_string() } else { format!("{:.3} ({})", aps.iter().sum::<f64>() / aps.len() as f64, aps.len()) };
        let mean_of = |f: fn(&CeilingView) -> Option<f64>| -> (String, usize) {
            let xs: Vec<f64> = vs.iter().filter_map(|v| f(v)).collect();
            (if xs.is_empty() { "—".into() } else { format!("{:.2}", xs.iter().sum::<f64>() / xs.len() as f64) }, xs.len())
        };
        let ((occ, n_occ), (hits, _)) = (mean_of(|v| v.fingers_auc_outer_occ), mean_of(|v| v.fingers_auc_cloud_hits));
        s.push_str(&format!(
            "| {name} | {} | {} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {} | {} | {} | {} | {:.1} | {:.1} | {:.1} | {ap} | {occ} / {hits} ({n_occ}) |\n",
            vs.len(),
            sum(|v| v.grasps),
            100.0 * sum(|v| v.closed) as f64 / g,
            100.0 * sum(|v| v.collision_free) as f64 / g,
            100.0 * sum(|v| v.collide_fingers) as f64 / g,
            100.0 * sum(|v| v.collide_palm) as f64 / g,
            100.0 * sum(|v| v.closed_free) as f64 / g,
            sum(|v| v.pairs),
            sum(|v| v.fc),
            sum(|v| v.fc_free),
            vs.iter().filter(|v| v.fc > 0).count(),
            mean(|v| v.best_p100),
            mean(|v| v.critic_p100),
            mean(|v| v.critic_p100_free),
        ));
    };
    let all: Vec<&CeilingView> = views.iter().collect();
    row("all", &all);
    for (c, vs) in &by_cat {
        row(c, vs);
    }
    s
}
