//! Library use: load the engine once, then ask for grasp pairs on several
//! scenes. Run with `cargo run --release --example grasp_scene [WEIGHTS_DIR]`.
//!
//! The scene is the shipped demo view (depth + mask + camera JSON), read with
//! the same RGB-D reader as the CLI; any `&[[f32; 3]]` world-frame cloud works.
use std::path::PathBuf;

use partialbigrasp::io::rgbd::cloud_from_rgbd;
use partialbigrasp::model::config::Refine;
use partialbigrasp::{DeviceChoice, Engine};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let weights = std::env::args().nth(1).map(PathBuf::from).unwrap_or(root.join("weights/default"));
    let demo = root.join("assets/demo");
    let cloud = cloud_from_rgbd(&demo.join("depth.png"), Some(&demo.join("mask.png")), &demo.join("camera.json"))?;

    // Weights are validated and uploaded once; pipelines and constant buffers are reused.
    let engine = Engine::new(&weights, DeviceChoice::Auto)?;
    println!("running on {}", engine.device());

    // Per-call overrides: a cheaper refinement for a quick look, then the default.
    let mut quick = engine.config().inference.clone();
    quick.refine = Refine::None;
    for (name, opts) in [("no refinement", Some(&quick)), ("default (local MPPI)", None)] {
        let r = engine.grasp(&cloud, opts)?;
        println!("{name}: {} pairs, {:.2} s", r.pairs.len(), r.timings.iter().map(|t| t.1).sum::<f64>());
        if let Some(why) = &r.reason {
            println!("  fewer than requested: {why}");
        }
        if let Some(best) = r.pairs.first() {
            let t = |g: &partialbigrasp::Grasp| [g.pose[0][3], g.pose[1][3], g.pose[2][3]];
            println!("  best pair: score {:.3}, palms at {:?} and {:?} (m, world)", best.score, t(&best.a), t(&best.b));
        }
    }
    Ok(())
}
