//! Analytic checks of the generator's geometry, grasp sampler and force tests.

use glam::{DVec3, Vec3};
use partialbigrasp::geometry::gripper::GripperConfig;
use partialbigrasp_data::force::{force_test, wrench_hull, Contact, ForceConfig};
use partialbigrasp_data::grasps::{close_on, gripper_collides, sample_grasps, swept_boxes, GraspConfig};
use partialbigrasp_data::objects::{build, CATEGORIES};
use partialbigrasp_data::rng::Rng;
use partialbigrasp_data::solid::{PrimSpec, Solid};

fn c(p: [f64; 3], n: [f64; 3]) -> Contact {
    Contact { p: DVec3::from(p), n: DVec3::from(n) }
}

/// A 0.5 × 0.06 × 0.3 board, squeezed across its 6 cm thickness (±y faces) by
/// two grippers at x = ±0.2: each finger pair can hold 60 N with μ = 0.4.
fn squeeze_contacts() -> [Contact; 4] {
    [
        c([-0.2, -0.03, 0.0], [0.0, -1.0, 0.0]),
        c([-0.2, 0.03, 0.0], [0.0, 1.0, 0.0]),
        c([0.2, -0.03, 0.0], [0.0, -1.0, 0.0]),
        c([0.2, 0.03, 0.0], [0.0, 1.0, 0.0]),
    ]
}

#[test]
fn box_squeezed_from_opposite_faces_passes() {
    let cfg = ForceConfig::default();
    let r = force_test(&squeeze_contacts(), DVec3::ZERO, 6.0, &cfg);
    assert!(r.pass, "residual {}", r.residual);
    assert!(r.residual < 1e-7, "residual {} not clearly below 1e-5", r.residual);
    // the forces balance gravity and respect the bounds
    let total: DVec3 = r.forces.iter().copied().sum();
    assert!((total.z - 6.0 * 9.81).abs() < 1e-5, "lift {}", total.z);
    for f in r.forces {
        assert!(f.length() <= 60.0 + 1e-6);
    }
    let hull = wrench_hull(&squeeze_contacts(), DVec3::ZERO, 0.4, 0.3);
    assert!(hull.force_closure && hull.epsilon > 0.0, "{hull:?}");
}

#[test]
fn too_heavy_object_fails_the_squeeze() {
    // 4 contacts × 60 N × sin(atan 0.4) ≈ 89 N of friction: 10 kg (98 N) is too heavy.
    let r = force_test(&squeeze_contacts(), DVec3::ZERO, 10.0, &ForceConfig::default());
    assert!(!r.pass && r.residual > 1.0, "residual {}", r.residual);
}

#[test]
fn four_contacts_on_one_face_fail() {
    let n = [0.0, 1.0, 0.0];
    let cs = [c([-0.2, 0.03, 0.05], n), c([-0.2, 0.03, -0.05], n), c([0.2, 0.03, 0.05], n), c([0.2, 0.03, -0.05], n)];
    let r = force_test(&cs, DVec3::ZERO, 6.0, &ForceConfig::default());
    assert!(!r.pass && r.residual > 1.0, "residual {}", r.residual);
    assert!(!wrench_hull(&cs, DVec3::ZERO, 0.4, 0.3).force_closure);
}

#[test]
fn pair_on_the_same_side_of_a_thin_plate_fails() {
    // 0.6 × 0.4 × 0.01 plate, centre of mass at the origin; both grippers pinch
    // the +x edge (top and bottom faces) at y = ±0.1: the 17.6 N·m gravity
    // torque about y cannot be resisted through a 1 cm pinch.
    let cs = [
        c([0.28, -0.1, 0.005], [0.0, 0.0, 1.0]),
        c([0.28, -0.1, -0.005], [0.0, 0.0, -1.0]),
        c([0.28, 0.1, 0.005], [0.0, 0.0, 1.0]),
        c([0.28, 0.1, -0.005], [0.0, 0.0, -1.0]),
    ];
    let r = force_test(&cs, DVec3::ZERO, 6.0, &ForceConfig::default());
    assert!(!r.pass && r.residual > 1e-2, "residual {}", r.residual);
    // the same pinches on opposite edges (x = ±0.28) hold it
    let mut opp = cs;
    opp[2].p.x = -0.28;
    opp[3].p.x = -0.28;
    let r2 = force_test(&opp, DVec3::ZERO, 6.0, &ForceConfig::default());
    assert!(r2.pass, "opposite edges residual {}", r2.residual);
}

fn one(spec: PrimSpec) -> Solid {
    Solid::from_prims(&[spec]).unwrap()
}

#[test]
fn primitive_containment_and_rays() {
    let cub = one(PrimSpec::Cuboid { center: [1.0, 0.0, 0.0], half_extents: [0.1, 0.2, 0.3], rotation: [0.0, 0.0, 0.0, 1.0] });
    assert!(cub.contains(Vec3::new(1.05, 0.15, -0.25)));
    assert!(!cub.contains(Vec3::new(1.15, 0.0, 0.0)));
    let (t, n) = cub.first_hit(Vec3::new(0.0, 0.0, 0.0), Vec3::X, 10.0).unwrap();
    assert!((t - 0.9).abs() < 1e-5 && (n - (-Vec3::X)).length() < 1e-5);
    let s = cub.spans(Vec3::new(0.0, 0.0, 0.0), Vec3::X, 10.0);
    assert_eq!(s.len(), 1);
    assert!((s[0].t_out - 1.1).abs() < 1e-5 && (s[0].n_out - Vec3::X).length() < 1e-5);

    let cyl = one(PrimSpec::Cylinder { center: [0.0; 3], axis: [0.0, 0.0, 1.0], radius: 0.1, half_height: 0.2 });
    assert!(cyl.contains(Vec3::new(0.07, 0.07, 0.19)));
    assert!(!cyl.contains(Vec3::new(0.08, 0.08, 0.0)));
    assert!(!cyl.contains(Vec3::new(0.0, 0.0, 0.21)));
    let (t, n) = cyl.first_hit(Vec3::new(0.0, 0.0, 1.0), -Vec3::Z, 10.0).unwrap();
    assert!((t - 0.8).abs() < 1e-5 && (n - Vec3::Z).length() < 1e-4);

    let capsule = one(PrimSpec::Capsule { a: [0.0, 0.0, 0.0], b: [0.0, 0.5, 0.0], radius: 0.05 });
    assert!(capsule.contains(Vec3::new(0.0, 0.54, 0.0)));
    assert!(!capsule.contains(Vec3::new(0.04, 0.54, 0.04)));
    let (t, _) = capsule.first_hit(Vec3::new(0.0, -1.0, 0.0), Vec3::Y, 10.0).unwrap();
    assert!((t - 0.95).abs() < 1e-5);
    let (t, _) = capsule.first_hit(Vec3::new(1.0, 0.25, 0.0), -Vec3::X, 10.0).unwrap();
    assert!((t - 0.95).abs() < 1e-5);
}

#[test]
fn union_spans_merge_overlaps_and_keep_gaps() {
    // two overlapping boxes and one separate box along x
    let b = |x: f32, h: f32| PrimSpec::Cuboid { center: [x, 0.0, 0.0], half_extents: [h, 0.1, 0.1], rotation: [0.0, 0.0, 0.0, 1.0] };
    let s = Solid::from_prims(&[b(0.0, 0.1), b(0.15, 0.1), b(0.6, 0.05)]).unwrap();
    let sp = s.spans(Vec3::new(-1.0, 0.0, 0.0), Vec3::X, 5.0);
    assert_eq!(sp.len(), 2, "{sp:?}");
    assert!((sp[0].t_in - 0.9).abs() < 1e-5 && (sp[0].t_out - 1.25).abs() < 1e-5);
    assert!((sp[1].t_in - 1.55).abs() < 1e-5 && (sp[1].t_out - 1.65).abs() < 1e-5);
    // surface samples never lie inside the overlap
    let mut rng = Rng::new(1, 2);
    for (p, n) in s.sample_surface(&mut rng, 2000) {
        assert!(!(p.x > 0.051 && p.x < 0.099 && p.y.abs() < 0.099 && p.z.abs() < 0.099), "{p}");
        assert!(s.distance_to_surface(p) < 1e-4);
        assert!((n.length() - 1.0).abs() < 1e-4);
    }
}

#[test]
fn sampled_grasps_touch_the_surface_and_do_not_collide() {
    let gripper = GripperConfig::default();
    let cfg = GraspConfig { n_surface: 1500, ..GraspConfig::default() };
    let boxes = swept_boxes(&gripper, 0.0);
    let mut total = 0;
    let mut closed_same = 0;
    for (i, cat) in ["crate", "stool", "bucket_handle", "table"].iter().enumerate() {
        let mut rng = Rng::new(3, i as u64);
        let solid = Solid::from_prims(&build(cat, &mut rng).unwrap()).unwrap();
        let grasps = sample_grasps(&solid, &gripper, &cfg, &mut rng);
        assert!(!grasps.is_empty(), "{cat}: no grasps");
        total += grasps.len();
        for g in &grasps {
            if let Some((c, _)) = close_on(&solid, g.pose, &gripper) {
                if c[0].distance(g.contacts[0]) < 1e-3 && c[1].distance(g.contacts[1]) < 1e-3 {
                    closed_same += 1;
                }
            }
            for k in 0..2 {
                let d = solid.distance_to_surface(g.contacts[k]);
                assert!(d < 1e-3, "{cat}: contact {k} is {d} m off the surface");
            }
            assert!(g.width <= gripper.max_width);
            assert!(!gripper_collides(&solid, &boxes, g.pose, false), "{cat}: gripper body intersects the object");
            // contacts lie between the fingers, on the baseline
            let inv = g.pose.inverse();
            for k in 0..2 {
                let p = inv.transform_point3(g.contacts[k]);
                assert!(gripper.in_closing_region(p, gripper.max_width), "{cat}: contact {p} not in the closing region");
                assert!(p.z.abs() < 1e-4 && (p.y - gripper.depth).abs() < 1e-4);
            }
        }
    }
    assert!(total > 100, "only {total} grasps");
    assert!(closed_same * 100 >= total * 95, "closing the gripper found the sampled contacts for {closed_same}/{total}");
    let _ = CATEGORIES;
}

#[test]
fn collinear_pinches_are_not_force_closure_but_can_lift() {
    // Two pinches whose four contacts lie on the x axis through the centre of
    // mass: no contact can make a torque about x, so the wrench hull is not
    // full-dimensional (not force closure), but gravity needs no x torque, so
    // DG16M's test passes. The two tests measure different things.
    let cs = [
        c([-0.25, 0.0, 0.0], [-1.0, 0.0, 0.0]),
        c([-0.2, 0.0, 0.0], [1.0, 0.0, 0.0]),
        c([0.2, 0.0, 0.0], [-1.0, 0.0, 0.0]),
        c([0.25, 0.0, 0.0], [1.0, 0.0, 0.0]),
    ];
    let hull = wrench_hull(&cs, DVec3::ZERO, 0.4, 0.3);
    assert!(!hull.force_closure && hull.epsilon == 0.0, "{hull:?}");
    let r = force_test(&cs, DVec3::ZERO, 6.0, &ForceConfig::default());
    assert!(r.pass, "residual {}", r.residual);
}

#[test]
fn rim_pinches_hold_a_crate_only_with_the_com_in_their_plane() {
    // Point contacts have no torsional friction: two pinches on the 10 mm rims
    // of opposite walls hold a 6 kg crate when its centre of mass lies in the
    // vertical plane through both grasps, and fail when it is 5 cm off it.
    let pinch = |x: f64, y: f64| [c([x - 0.005, y, 0.29], [-1.0, 0.0, 0.0]), c([x + 0.005, y, 0.29], [1.0, 0.0, 0.0])];
    let (a, b) = (pinch(-0.245, 0.0), pinch(0.245, 0.0));
    let com = DVec3::new(0.0, 0.0, 0.1);
    let r = force_test(&[a[0], a[1], b[0], b[1]], com, 6.0, &ForceConfig::default());
    assert!(r.pass, "residual {}", r.residual);
    let b2 = pinch(0.245, 0.1);
    let a2 = pinch(-0.245, 0.1);
    let r = force_test(&[a2[0], a2[1], b2[0], b2[1]], com, 6.0, &ForceConfig::default());
    assert!(!r.pass && r.residual > 1e-3, "residual {}", r.residual);
}
