//! `partialbigrasp grasp`: one scene from a cloud file, an RGB-D triple or the demo.
use std::path::PathBuf;
use std::time::Instant;

use anyhow::bail;
use clap::Args;
use partialbigrasp::io::{cloud, output, render, rgbd};

use crate::args::{demo_cloud, device, engine, options, Common};

#[derive(Args)]
pub struct GraspArgs {
    /// Point cloud: .ply (ascii/binary), .npy (float32/float64, N×3) or x y z text.
    #[arg(long, conflicts_with_all = ["depth", "demo"])]
    pub cloud: Option<PathBuf>,
    /// 16-bit depth PNG (needs --camera; --mask optional).
    #[arg(long, requires = "camera", conflicts_with = "demo")]
    pub depth: Option<PathBuf>,
    /// Mask PNG, non-zero = object.
    #[arg(long, requires = "depth")]
    pub mask: Option<PathBuf>,
    /// Camera JSON: intrinsics, depth scale, cam_to_world.
    #[arg(long, requires = "depth")]
    pub camera: Option<PathBuf>,
    /// Run on the shipped demo scene (weights/demo: depth + mask + camera).
    #[arg(long)]
    pub demo: bool,
    /// Write the grasps JSON here.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Write a picture of the cloud and the pairs here (PNG).
    #[arg(long)]
    pub image: Option<PathBuf>,
    /// Write the cloud + gripper boxes as PLY (MeshLab, Open3D).
    #[arg(long)]
    pub ply: Option<PathBuf>,
    #[command(flatten)]
    pub common: Common,
}

pub fn grasp(a: GraspArgs) -> anyhow::Result<()> {
    let (pts, input) = if a.demo {
        demo_cloud()?
    } else if let Some(p) = &a.cloud {
        (cloud::read_cloud(p)?, p.display().to_string())
    } else if let Some(d) = &a.depth {
        let cam = a.camera.as_ref().expect("clap requires --camera");
        (rgbd::cloud_from_rgbd(d, a.mask.as_deref(), cam)?, d.display().to_string())
    } else {
        bail!("give an input: --cloud FILE, --depth PNG --camera JSON [--mask PNG], or --demo");
    };
    let e = engine(&a.common, device(a.common.device))?;
    let o = options(e.config(), &a.common);
    let t = Instant::now();
    let r = e.grasp(&pts, Some(&o))?;
    let dt = t.elapsed().as_secs_f64();
    println!("device: {}", r.device);
    println!(
        "input: {input} ({} points, resampled to {}); refine: {} ({} grasps × {} samples × {} iterations = {} MPPI samples)",
        pts.len(),
        o.n_points,
        r.refine,
        r.counts.refined_grasps,
        o.mppi_samples,
        o.mppi_iters,
        r.mppi_samples
    );
    println!(
        "stages: {} graspable contacts → {} candidates → {} top pairs → {} grasps refined → {} valid pairs → {} returned",
        r.counts.graspable_contacts,
        r.counts.candidates,
        r.counts.top_pairs,
        r.counts.refined_grasps,
        r.counts.valid_pairs,
        r.pairs.len()
    );
    for (k, s) in &r.timings {
        println!("  {k:<34} {:8.3} s", s);
    }
    println!("total {dt:.2} s");
    if let Some(why) = &r.reason {
        println!("note: {why}");
    }
    if let Some(p) = &a.out {
        output::write_json(p, &r, &input)?;
        println!("wrote {}", p.display());
    }
    if let Some(p) = &a.image {
        render::render_png(p, &pts, &r, &e.config().gripper, 1024, 768)?;
        println!("wrote {}", p.display());
    }
    if let Some(p) = &a.ply {
        output::write_ply(p, &pts, &r, &e.config().gripper)?;
        println!("wrote {}", p.display());
    }
    Ok(())
}
