//! `partialbigrasp grasp`: one scene from a cloud file, an RGB-D triple or the demo.
use std::path::PathBuf;
use std::time::Instant;

use anyhow::bail;
use clap::Args;
use partialbigrasp::io::{cloud, html, output, render, rgbd};

use crate::args::{demo_cloud, device, engine, options, Common};

#[derive(Args)]
pub struct GraspArgs {
    /// Point cloud: .ply (ascii/binary), .npy (float32/float64, N×3), .pcd (ascii/binary) or x y z text (.xyz/.txt/.csv/.pts).
    #[arg(long, conflicts_with_all = ["depth", "demo"], help_heading = "Input")]
    pub cloud: Option<PathBuf>,
    /// 16-bit depth PNG (needs --camera; --mask optional).
    #[arg(long, requires = "camera", conflicts_with = "demo", help_heading = "Input")]
    pub depth: Option<PathBuf>,
    /// Mask PNG, non-zero = object.
    #[arg(long, requires = "depth", help_heading = "Input")]
    pub mask: Option<PathBuf>,
    /// Camera JSON: intrinsics, depth scale, cam_to_world.
    #[arg(long, requires = "depth", help_heading = "Input")]
    pub camera: Option<PathBuf>,
    /// Run on the shipped demo scene (assets/demo: depth + mask + camera).
    #[arg(long, help_heading = "Input")]
    pub demo: bool,
    /// Write the grasps JSON here.
    #[arg(long, help_heading = "Output")]
    pub out: Option<PathBuf>,
    /// Write a picture of the cloud and the best pairs here (PNG: camera or 3/4 view beside a top view, legend).
    #[arg(long, help_heading = "Output")]
    pub image: Option<PathBuf>,
    /// Pairs drawn in the picture, each in its own colour by rank (the rest as faint lines).
    #[arg(long, default_value_t = 10, help_heading = "Output")]
    pub image_pairs: usize,
    /// Write the cloud + gripper boxes as PLY (MeshLab, Open3D).
    #[arg(long, help_heading = "Output")]
    pub ply: Option<PathBuf>,
    /// Write an interactive 3D view (one self-contained HTML file, any browser, offline): the cloud and the top --image-pairs pairs.
    #[arg(long, help_heading = "Output")]
    pub html: Option<PathBuf>,
    /// Name of the input cloud's frame, written as the JSON's `frame_id` (e.g. a ROS tf frame).
    #[arg(long, default_value = "world", help_heading = "Output")]
    pub frame_id: String,
    /// Multiply the input cloud's coordinates by this (e.g. 0.01 for a cloud in centimetres).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true, help_heading = "Input")]
    pub scale: f32,
    /// Refuse a cloud whose size says centimetres or millimetres (on), or take it as metres (off).
    #[arg(long, value_enum, default_value = "on", help_heading = "Input")]
    pub units_check: OnOff,
    #[command(flatten)]
    pub common: Common,
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum OnOff {
    On,
    Off,
}

/// Each output's directory is created if missing and must take a new file:
/// checked before any work, so a bad path fails in milliseconds and nothing
/// computed is lost. An existing output is not touched until the run succeeds.
fn check_outputs(a: &GraspArgs) -> anyhow::Result<()> {
    for (flag, p) in [("--out", &a.out), ("--image", &a.image), ("--ply", &a.ply), ("--html", &a.html)] {
        let Some(p) = p else { continue };
        anyhow::ensure!(!p.is_dir(), "{flag} {}: is a directory; give a file name", p.display());
        let dir = match p.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        std::fs::create_dir_all(&dir).map_err(|e| anyhow::anyhow!("{flag} {}: cannot create its directory: {e}", p.display()))?;
        let probe = dir.join(format!(".partialbigrasp-write-test-{}", std::process::id()));
        std::fs::write(&probe, b"").map_err(|e| anyhow::anyhow!("{flag} {}: cannot write in {}: {e}", p.display(), dir.display()))?;
        let _ = std::fs::remove_file(&probe);
    }
    Ok(())
}

pub fn grasp(a: GraspArgs) -> anyhow::Result<()> {
    check_outputs(&a)?;
    anyhow::ensure!(a.scale.is_finite() && a.scale > 0.0, "--scale {}: a positive number (0.01 turns centimetres into metres)", a.scale);
    // the camera's position, where the input has one (the picture's first view looks from it)
    let camera = match (a.demo, &a.camera) {
        (true, _) => Some(crate::args::repo_path("assets/demo").join("camera.json")),
        (false, Some(c)) => Some(c.clone()),
        _ => None,
    }
    .and_then(|p| std::fs::read_to_string(p).ok())
    .and_then(|t| rgbd::parse_camera(&t).ok())
    .map(|c| c.cam_to_world.w_axis.truncate());
    let (mut pts, input) = if a.demo {
        demo_cloud()?
    } else if let Some(p) = &a.cloud {
        (cloud::read_cloud(p)?, p.display().to_string())
    } else if let Some(d) = &a.depth {
        let cam = a.camera.as_ref().expect("clap requires --camera");
        (rgbd::cloud_from_rgbd(d, a.mask.as_deref(), cam)?, d.display().to_string())
    } else {
        bail!("give an input: --cloud FILE, --depth PNG --camera JSON [--mask PNG], or --demo");
    };
    if a.scale != 1.0 {
        pts.iter_mut().for_each(|p| p.iter_mut().for_each(|c| *c *= a.scale));
    }
    if a.units_check == OnOff::On {
        cloud::check_units(&pts).map_err(|e| anyhow::anyhow!("{input}: {e}"))?;
    }
    let e = engine(&a.common, device(a.common.device))?;
    let o = options(e.config(), &a.common)?;
    let t = Instant::now();
    let r = e.grasp(&pts, Some(&o))?;
    let dt = t.elapsed().as_secs_f64();
    outln!("device: {}", r.device);
    // the log shows the stages that ran, with their own counts
    let refined = r.mppi_samples > 0;
    let refine = if refined {
        format!(
            "{} ({} grasps × {} samples × {} iterations = {} MPPI samples)",
            r.refine, r.counts.refined_grasps, o.mppi_samples, o.mppi_iters, r.mppi_samples
        )
    } else {
        format!("{} (no refinement ran)", r.refine)
    };
    outln!("input: {input} ({} points, resampled to {}); refine: {refine}", pts.len(), o.n_points);
    let middle = if refined { format!(" → {} grasps refined", r.counts.refined_grasps) } else { String::new() };
    outln!(
        "stages: {} graspable contacts → {} candidates → {} top pairs{middle} → {} valid pairs → {} returned",
        r.counts.graspable_contacts,
        r.counts.candidates,
        r.counts.top_pairs,
        r.counts.valid_pairs,
        r.pairs.len()
    );
    for (k, s) in &r.timings {
        if !refined && k == "refinement" {
            continue;
        }
        outln!("  {k:<34} {:8.3} s", s);
    }
    outln!("total {dt:.2} s");
    if let Some(why) = &r.reason {
        outln!("note: {why}");
    }
    if let Some(p) = &a.out {
        output::write_json(p, &r, &input, &e.config().gripper, &a.frame_id)?;
        outln!("wrote {}", p.display());
    }
    if let Some(p) = &a.image {
        render::render_png(p, &pts, &r, &e.config().gripper, 1600, 760, a.image_pairs, camera)?;
        outln!("wrote {}", p.display());
    }
    if let Some(p) = &a.ply {
        output::write_ply(p, &pts, &r, &e.config().gripper)?;
        outln!("wrote {}", p.display());
    }
    if let Some(p) = &a.html {
        html::write_html(p, &pts, &r, &e.config().gripper, a.image_pairs, &input, &a.frame_id)?;
        outln!("wrote {}", p.display());
    }
    Ok(())
}
