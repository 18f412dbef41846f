//! Probes the simulator on a dataset object: an untouched object must not
//! move; then the first FC-positive pairs of the labels, with rise and tilt.
//! `cargo run --release -p partialbigrasp-eval --example probe -- obj_00012 ...`
use partialbigrasp_eval::data::{label_pairs, Dataset};
use partialbigrasp_eval::run::sim_object;
use partialbigrasp_eval::score::score_pair;
use partialbigrasp_eval::sim::{simulate, SimConfig};
fn main() {
    {
        use glam::Vec3;
        use partialbigrasp::geometry::gripper::GripperConfig;
        use partialbigrasp::geometry::se3::grasp_pose;
        use partialbigrasp_data::solid::PrimSpec;
        use partialbigrasp_eval::sim::SimObject;
        let g = GripperConfig::default();
        for t in [0.02f32, 0.01, 0.005, 0.002] {
            let half = |x: f32| PrimSpec::Cuboid { center: [x, 0.0, 0.15], half_extents: [0.15, t, 0.15], rotation: [0.0, 0.0, 0.0, 1.0] };
            let o = SimObject::from_prims(&[half(-0.15), half(0.15)], Vec3::new(0.0, 0.0, 0.15), 6.0, 0.4);
            let pinch = |x: f32| grasp_pose(Vec3::new(x, -t, 0.29), Vec3::Y, -Vec3::Z, -t, g.depth).unwrap();
            let r = simulate(&o, &g, &[pinch(-0.2), pinch(0.2)], &SimConfig::default());
            println!("board half-thickness {t}: rise {:.3} tilt {:.1}", r.rise, r.tilt);
        }
    }
    let ds = Dataset::open(std::path::Path::new("/work/data/partialbigrasp-v1")).unwrap();
    for id in std::env::args().skip(1) {
        let obj = ds.object(&id).unwrap();
        let sim = sim_object(&obj);
        let cfg = SimConfig::default();
        let r = simulate(&sim, &obj.gripper, &[], &cfg);
        println!("{id} ({}): {} shapes; untouched: rise {:.4} tilt {:.2}", obj.category, sim.shapes.len(), r.rise, r.tilt);
        for v in 0..4 {
            for (a, b) in label_pairs(&ds.root.join("objects").join(&id), v, 3).unwrap() {
                let s = score_pair(&obj, a, b);
                let r = simulate(&sim, &obj.gripper, &[a, b], &cfg);
                println!("  view {v}: fc {} pc {} → success {} rise {:.3} tilt {:.1}", s.fc, s.pc, r.success, r.rise, r.tilt);
            }
        }
    }
}

#[allow(dead_code)]
pub fn thin() {}
