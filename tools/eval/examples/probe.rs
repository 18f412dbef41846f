use partialbigrasp_eval::data::Dataset;
use partialbigrasp_eval::run::sim_object;
use partialbigrasp_eval::sim::{simulate, SimConfig};
fn main() {
    let ds = Dataset::open(std::path::Path::new("/work/data/partialbigrasp-v1")).unwrap();
    for id in std::env::args().skip(1) {
        let obj = ds.object(&id).unwrap();
        let sim = sim_object(&obj);
        println!("{id}: {} shapes, aabb {:?}, com {:?}", sim.shapes.len(), sim.aabb, sim.com);
        for t in [0.0f32, 0.1, 0.5, 1.0, 3.5] {
            let cfg = SimConfig { close_time: t, lift_time: 0.0001, hold_time: 0.0, ..Default::default() };
            let r = simulate(&sim, &obj.gripper, &[], &cfg);
            println!("  no grippers, t = {t}: rise {:.4} tilt {:.2}", r.rise, r.tilt);
        }
    }
}
