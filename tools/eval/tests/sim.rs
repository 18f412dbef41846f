//! Simulator sanity: a board (40 mm, or a 4 mm wall) squeezed from opposite sides by two grippers
//! lifts; two grippers on the same side, or grippers closing on nothing, drop
//! it; two runs give identical results.

use glam::{Mat4, Vec3};
use partialbigrasp::geometry::gripper::GripperConfig;
use partialbigrasp::geometry::se3::grasp_pose;
use partialbigrasp_data::solid::PrimSpec;
use partialbigrasp_eval::sim::{simulate, SimConfig, SimObject};

/// A 6 kg board, 0.6 × 0.04 × 0.3 m, standing upright on the floor:
/// x ∈ ±0.3, y ∈ ±0.02, z ∈ [0, 0.3].
fn board() -> SimObject {
    // two halves: the object body has several colliders, like the dataset's
    let half = |x: f32| PrimSpec::Cuboid { center: [x, 0.0, 0.15], half_extents: [0.15, 0.02, 0.15], rotation: [0.0, 0.0, 0.0, 1.0] };
    let prims = vec![half(-0.15), half(0.15)];
    SimObject::from_prims(&prims, Vec3::new(0.0, 0.0, 0.15), 6.0, 0.4)
}

/// A gripper pinching the board's faces y = ±0.02 at (x, z = 0.29; the palm clears the top edge by 1 cm), approaching from above.
fn pinch(x: f32, g: &GripperConfig) -> Mat4 {
    let c = Vec3::new(x, -0.02, 0.29);
    grasp_pose(c, Vec3::Y, -Vec3::Z, -0.02, g.depth).unwrap()
}

#[test]
fn opposite_pinches_lift_the_board() {
    let g = GripperConfig::default();
    let r = simulate(&board(), &g, &[pinch(-0.2, &g), pinch(0.2, &g)], &SimConfig::default());
    assert!(r.success, "rise {}", r.rise);
    assert!(r.rise > 0.15, "rise {}", r.rise);
}

#[test]
fn one_side_or_empty_drops_it() {
    let g = GripperConfig::default();
    let cfg = SimConfig::default();
    // one gripper alone: 2 · 0.4 · 60 N = 48 N < 58.9 N
    let r = simulate(&board(), &g, &[pinch(0.2, &g)], &cfg);
    assert!(!r.success, "single pinch lifted: rise {}", r.rise);
    // empty grasps: both grippers 0.2 m beside the board
    let far = Mat4::from_translation(Vec3::new(0.0, 0.3, 0.0));
    let r = simulate(&board(), &g, &[far * pinch(-0.2, &g), far * pinch(0.2, &g)], &cfg);
    assert!(!r.success && r.rise.abs() < 0.01, "empty grasp moved it: rise {}", r.rise);
}

#[test]
fn same_side_grippers_drop_it() {
    // both grippers on one end, contacts 0.1 m apart at x = 0.25 and 0.15 near
    // the top: the board pivots about them and slips (its centre of mass is far away)
    let g = GripperConfig::default();
    let r = simulate(&board(), &g, &[pinch(0.28, &g), pinch(0.18, &g)], &SimConfig::default());
    assert!(!r.success, "same-side pinches lifted: rise {}, tilt {}°", r.rise, r.tilt);
    // it does not fall out: it swings down about the contacts (≈ 22°)
    assert!(r.tilt > SimConfig::default().max_tilt_deg, "tilt {}", r.tilt);
}

#[test]
fn deterministic() {
    let g = GripperConfig::default();
    let poses = [pinch(-0.2, &g), pinch(0.2, &g)];
    let a = simulate(&board(), &g, &poses, &SimConfig::default());
    let b = simulate(&board(), &g, &poses, &SimConfig::default());
    assert_eq!(a.rise.to_bits(), b.rise.to_bits());
}

#[test]
fn thin_wall_pinches_lift() {
    // a 4 mm wall (the thinnest parts of the dataset): the pads must not sink through it
    let g = GripperConfig::default();
    let t = 0.002;
    let prims = vec![PrimSpec::Cuboid { center: [0.0, 0.0, 0.15], half_extents: [0.3, t, 0.15], rotation: [0.0, 0.0, 0.0, 1.0] }];
    let obj = SimObject::from_prims(&prims, Vec3::new(0.0, 0.0, 0.15), 6.0, 0.4);
    let pinch = |x: f32| grasp_pose(Vec3::new(x, -t, 0.29), Vec3::Y, -Vec3::Z, -t, g.depth).unwrap();
    let r = simulate(&obj, &g, &[pinch(-0.2), pinch(0.2)], &SimConfig::default());
    assert!(r.success && r.rise > 0.18, "rise {} tilt {}", r.rise, r.tilt);
}
