//! Scoring on analytic cases: an upright board pinched from opposite faces
//! passes the force test, is collision-free and covers the contacts'
//! positives; a gripper whose finger sits in the board collides; a gripper
//! beside the board closes on nothing; two pinches on the same end fail.

use glam::{Mat4, Vec3};
use partialbigrasp::geometry::gripper::GripperConfig;
use partialbigrasp::geometry::se3::grasp_pose;
use partialbigrasp_data::solid::PrimSpec;
use partialbigrasp_eval::data::Object;
use partialbigrasp_eval::score::{coverage, score_pair};

fn board(contacts: &[Vec3]) -> Object {
    let prims = vec![PrimSpec::Cuboid { center: [0.0, 0.0, 0.15], half_extents: [0.3, 0.02, 0.15], rotation: [0.0, 0.0, 0.0, 1.0] }];
    Object::from_prims(prims, Vec3::new(0.0, 0.0, 0.15), 6.0, contacts, 0.005).unwrap()
}

fn pinch(x: f32, z: f32) -> Mat4 {
    grasp_pose(Vec3::new(x, -0.02, z), Vec3::Y, -Vec3::Z, -0.02, GripperConfig::default().depth).unwrap()
}

#[test]
fn opposite_pinches_pass_and_cover_their_contacts() {
    let contacts: Vec<Vec3> = [-0.2f32, 0.2].iter().flat_map(|&x| [Vec3::new(x, -0.02, 0.29), Vec3::new(x, 0.02, 0.29)]).collect();
    let obj = board(&contacts);
    let (a, b) = (pinch(-0.2, 0.29), pinch(0.2, 0.29));
    let s = score_pair(&obj, a, b);
    assert!(s.closed && s.fc && !s.pc, "{s:?}");
    assert!(s.residual < 1e-7, "{s:?}");
    let (enc, tot) = coverage(&obj, &[(a, b)]);
    assert!(tot > 0, "no positives");
    assert!(enc as f64 > 0.5 * tot as f64, "{enc}/{tot}");
    // no FC-valid pair → nothing covered
    assert_eq!(coverage(&obj, &[]).0, 0);
}

#[test]
fn finger_in_the_board_collides() {
    let obj = board(&[]);
    // shifted 3 cm along the baseline: the −x finger's pad is inside the 4 cm board
    let a = Mat4::from_translation(Vec3::new(0.0, 0.03, 0.0)) * pinch(-0.2, 0.29);
    let s = score_pair(&obj, a, pinch(0.2, 0.29));
    assert!(s.pc, "{s:?}");
}

#[test]
fn grasp_beside_the_board_closes_on_nothing() {
    let obj = board(&[]);
    let beside = Mat4::from_translation(Vec3::new(0.0, 0.2, 0.0));
    let s = score_pair(&obj, beside * pinch(-0.2, 0.29), pinch(0.2, 0.29));
    assert!(!s.closed && !s.fc && !s.pc, "{s:?}");
}

#[test]
fn same_end_pinches_fail() {
    let obj = board(&[]);
    let s = score_pair(&obj, pinch(0.28, 0.29), pinch(0.16, 0.29));
    assert!(s.closed && !s.fc && !s.pc, "{s:?}");
}
