//! The ceiling table on hand-counted cases (the ranking metrics themselves:
//! `partialbigrasp_data::ranking`'s tests).
use partialbigrasp_eval::ceiling::{table, CeilingView};

#[test]
fn the_table_pools_counts_and_averages_shares_per_view() {
    let v = |cat: &str, grasps, closed, fc, p100, best| CeilingView {
        object: "o".into(),
        category: cat.into(),
        grasps,
        closed,
        fc,
        critic_p100: p100,
        best_p100: best,
        critic_ap: (fc > 0).then_some(0.5),
        ..Default::default()
    };
    let tray = CeilingView { fingers_auc_outer_occ: Some(0.8), ..v("tray", 100, 100, 30, 0.1, 0.3) };
    let t = table(&[v("crate", 100, 50, 0, 0.0, 0.0), tray]);
    let all = t.lines().nth(2).unwrap();
    // 150 of 200 grasps close = 75.0 %; best top-100 mean of 0 and 30 % = 15.0; critic mean of 0 and 10 % = 5.0; AP over 1 view
    assert!(all.starts_with("| all | 2 | 200 | 75.0 |"), "{all}");
    assert!(all.contains("| 15.0 | 5.0 |"), "{all}");
    // AP over 1 view; the separation's mean over the views that have it (one), the cloud's over none
    assert!(all.ends_with("| 0.500 (1) | 0.80 / — (1) |"), "{all}");
    assert_eq!(t.lines().count(), 5, "header, rule, all, one row per category");
}

/// A 6 kg board, 0.6 × 0.04 × 0.3 m, upright on the floor: x ∈ ±0.3, y ∈ ±0.02, z ∈ [0, 0.3].
fn board() -> partialbigrasp_eval::data::Object {
    use partialbigrasp_data::solid::PrimSpec;
    let prims = vec![PrimSpec::Cuboid { center: [0.0, 0.0, 0.15], half_extents: [0.3, 0.02, 0.15], rotation: [0.0, 0.0, 0.0, 1.0] }];
    partialbigrasp_eval::data::Object::from_prims(prims, glam::Vec3::new(0.0, 0.0, 0.15), 6.0, &[], 0.01).unwrap()
}

/// Approached from above, centred at (x, 0, z): baseline along y pinches the board's faces (the
/// palm clears the top edge by 1 cm at z = 0.29, and is 1 cm into it at z = 0.27); baseline along
/// x puts both fingers through the board.
fn from_above(x: f32, z: f32, baseline: glam::Vec3) -> glam::Mat4 {
    let g = partialbigrasp::geometry::gripper::GripperConfig::default();
    partialbigrasp::geometry::se3::grasp_pose(glam::Vec3::new(x, 0.0, z), baseline, -glam::Vec3::Z, 0.0, g.depth).unwrap()
}

/// The three grasps the tests use: `clear` pinches the board's faces, `palm`
/// does too with its palm 1 cm into the top edge, `fingers` puts both fingers through it.
fn three_grasps() -> [glam::Mat4; 3] {
    use glam::Vec3;
    [from_above(-0.2, 0.29, Vec3::Y), from_above(0.2, 0.27, Vec3::Y), from_above(0.2, 0.29, Vec3::X)]
}

#[test]
fn the_ceiling_says_which_part_of_a_colliding_gripper_hits() {
    use partialbigrasp_eval::ceiling::{ceiling_view, pair_labels};
    let obj = board();
    let [clear, palm, fingers] = three_grasps();
    let pairs = [(1.0, clear, palm), (0.5, clear, fingers)];
    let (_, outcomes) = pair_labels(&obj, &pairs);
    assert_eq!(outcomes.len(), 3, "three distinct grasps");
    let c = ceiling_view(&obj, 0, &pairs);
    assert_eq!((c.grasps, c.collision_free, c.collide_palm, c.collide_fingers), (3, 1, 1, 1), "{c:?}");
    // the pinch with its palm in the board still closes on it; the crossed one does too (its fingers are inside)
    assert!(outcomes.values().filter(|o| !o.collides).all(|o| o.closed.is_some() && !o.fingers && !o.palm));
}

#[test]
fn the_truth_ceiling_pairs_sampled_grasps_that_all_close_free_and_repeat() {
    use partialbigrasp_eval::ceiling::{truth_ceiling, TRUTH_GRASPS};
    let obj = board();
    let a = truth_ceiling(&obj, 0, 5, 0.1);
    assert_eq!(a.ranking, "truth");
    assert!(a.grasps > 10 && a.grasps <= TRUTH_GRASPS, "{a:?}");
    // the sampler's grasps are antipodal and collision-free on the solid, and the labeller agrees
    assert_eq!((a.closed, a.collision_free, a.collide_fingers, a.collide_palm), (a.grasps, a.grasps, 0, 0), "{a:?}");
    assert!(a.pairs > 0 && a.pairs < a.grasps * (a.grasps - 1) / 2, "pairs closer than 0.1 m are left out: {a:?}");
    assert!(a.fc > 0 && a.fc_free == a.fc, "pinches on both faces of a board hold it: {a:?}");
    let b = truth_ceiling(&obj, 0, 5, 0.1);
    assert_eq!((a.grasps, a.pairs, a.fc), (b.grasps, b.pairs, b.fc), "seeded");
}

#[test]
fn separation_is_the_share_of_ordered_pairs_with_ties_at_half() {
    use partialbigrasp_eval::ceiling::separation;
    assert_eq!(separation(&[0.9, 0.8], &[0.1, 0.2]), Some(1.0));
    assert_eq!(separation(&[0.1], &[0.9]), Some(0.0));
    // 0.5 beats 0.1, ties 0.5, loses to 0.9: (1 + 0.5 + 0) / 3
    assert_eq!(separation(&[0.5], &[0.1, 0.5, 0.9]), Some(0.5));
    assert_eq!(separation(&[], &[0.1]), None);
}

#[test]
fn fingers_separation_scores_the_finger_colliding_grasps_against_the_free_ones() {
    use partialbigrasp_eval::ceiling::{fingers_separation, grasp_outcome};
    let obj = board();
    let boxes = partialbigrasp_data::grasps::swept_boxes(&obj.gripper, 0.0);
    let [clear, palm, fingers] = three_grasps().map(|m| grasp_outcome(&obj, &boxes, &m));
    // figure 0 ranks the finger collision above the free grasp, figure 1 below; the palm-only grasp is in neither set
    let [a, b] = fingers_separation(&[(clear, [0.1, 5.0]), (palm, [0.0, 9.0]), (fingers, [0.9, 1.0])]);
    assert_eq!((a, b), (Some(1.0), Some(0.0)));
    assert_eq!(fingers_separation(&[(clear, [0.1])]), [None], "no finger collision to separate");
}
