//! Output files: grasps JSON (schema in `docs/grasps-json.md`) and a PLY of the
//! cloud plus every gripper as coloured boxes (opens in MeshLab / Open3D).
use std::path::Path;

use serde_json::json;

use super::IoError;
use crate::geometry::gripper::GripperConfig;
use crate::pipeline::{Grasp, GraspResult};

/// Version of the JSON schema written by [`write_json`].
pub const SCHEMA: &str = "partialbigrasp.grasps/1";

/// The grasps JSON document for a result.
pub fn to_json(r: &GraspResult, input: &str) -> serde_json::Value {
    json!({
        "schema": SCHEMA,
        "input": input,
        "frame": "world (input frame, +z up); poses are 4x4 row-major gripper-to-world, gripper frame x = baseline (closing), y = approach, z = x × y, origin at the palm",
        "units": "metres",
        "device": r.device,
        "refine": r.refine,
        "pairing": r.pairing,
        "com": r.com,
        "input_points": r.input_points,
        "counts": r.counts,
        "mppi_samples": r.mppi_samples,
        "reason": r.reason,
        "fallback": r.fallback,
        "timings_s": r.timings.iter().map(|(k, v)| json!({"stage": k, "seconds": v})).collect::<Vec<_>>(),
        "pairs": r.pairs,
    })
}

/// Write the grasps JSON.
pub fn write_json(path: &Path, r: &GraspResult, input: &str) -> Result<(), IoError> {
    let s = serde_json::to_string_pretty(&to_json(r, input)).expect("JSON serializes");
    std::fs::write(path, s).map_err(|e| IoError::file(path, e))
}

/// Score → colour, red (0) through yellow to green (1).
pub fn score_colour(s: f32) -> [u8; 3] {
    let s = s.clamp(0.0, 1.0);
    if s < 0.5 {
        [230, (230.0 * s * 2.0) as u8, 40]
    } else {
        [(230.0 * (1.0 - s) * 2.0) as u8, 200, 40]
    }
}

/// World-frame corner boxes of a gripper at `g`'s pose and opening: (centre, half extents, axes).
pub fn gripper_boxes(cfg: &GripperConfig, g: &Grasp) -> Vec<[glam::Vec3; 8]> {
    let m = crate::geometry::se3::from_row_major(g.pose);
    let opening = cfg.max_width;
    cfg.collision_boxes(opening)
        .into_iter()
        .map(|(p, c)| {
            let h = c.half_extents;
            let t = glam::Vec3::new(p.translation.x, p.translation.y, p.translation.z);
            std::array::from_fn(|k| {
                let s = glam::Vec3::new(
                    if k & 1 == 0 { -1.0 } else { 1.0 },
                    if k & 2 == 0 { -1.0 } else { 1.0 },
                    if k & 4 == 0 { -1.0 } else { 1.0 },
                );
                m.transform_point3(t + s * glam::Vec3::new(h.x, h.y, h.z))
            })
        })
        .collect()
}

/// Write an ascii PLY: the cloud as grey points and each pair's grippers as
/// coloured box meshes (colour = pair score).
pub fn write_ply(path: &Path, cloud: &[[f32; 3]], r: &GraspResult, cfg: &GripperConfig) -> Result<(), IoError> {
    let mut verts: Vec<([f32; 3], [u8; 3])> = cloud.iter().map(|p| (*p, [160, 160, 160])).collect();
    let mut faces: Vec<[usize; 3]> = Vec::new();
    const QUADS: [[usize; 4]; 6] = [[0, 1, 3, 2], [4, 6, 7, 5], [0, 4, 5, 1], [2, 3, 7, 6], [0, 2, 6, 4], [1, 5, 7, 3]];
    for pair in &r.pairs {
        let col = score_colour(pair.score);
        for g in [&pair.a, &pair.b] {
            for corners in gripper_boxes(cfg, g) {
                let base = verts.len();
                verts.extend(corners.iter().map(|c| (c.to_array(), col)));
                for q in QUADS {
                    faces.push([base + q[0], base + q[1], base + q[2]]);
                    faces.push([base + q[0], base + q[2], base + q[3]]);
                }
            }
        }
    }
    let mut s = String::new();
    s.push_str(&format!(
        "ply\nformat ascii 1.0\ncomment partialbigrasp grasps: cloud points + gripper boxes coloured by pair score\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\nelement face {}\nproperty list uchar int vertex_indices\nend_header\n",
        verts.len(),
        faces.len()
    ));
    for (p, c) in &verts {
        s.push_str(&format!("{} {} {} {} {} {}\n", p[0], p[1], p[2], c[0], c[1], c[2]));
    }
    for f in &faces {
        s.push_str(&format!("3 {} {} {}\n", f[0], f[1], f[2]));
    }
    std::fs::write(path, s).map_err(|e| IoError::file(path, e))
}
