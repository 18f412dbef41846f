//! Output files: grasps JSON (schema in `docs/grasps-json.md`) and a PLY of the
//! cloud plus every gripper as coloured boxes (opens in MeshLab / Open3D).
use std::path::Path;

use schemars::JsonSchema;
use serde::Serialize;

use super::IoError;
use crate::geometry::gripper::GripperConfig;
use crate::pipeline::{Grasp, GraspResult};

/// Version of the JSON schema written by [`write_json`] (2: per grasp position,
/// quaternion and centre, per file `frame_id`, the gripper and the arm rule).
pub const SCHEMA: &str = "partialbigrasp.grasps/2";

/// The arm rule of every pair ([`crate::pipeline::GraspPair`] order), as the JSON states it.
pub const ARM_RULE: &str =
    "a is the grasp whose centre (tcp) has the smaller y in frame_id: the right arm of a robot facing +x; b the left";

/// One grasp as the JSON has it: the engine's [`Grasp`] fields, plus what a
/// robot needs beside the 4×4 pose.
#[derive(Serialize, JsonSchema)]
#[schemars(deny_unknown_fields)]
pub struct GraspOut {
    /// The engine's grasp.
    #[serde(flatten)]
    pub grasp: Grasp,
    /// The palm origin (the pose's translation), m.
    pub position: [f32; 3],
    /// The pose's rotation as a unit quaternion `[x, y, z, w]` (ROS order).
    pub quaternion_xyzw: [f32; 4],
    /// The grasp centre (TCP): the pose applied to the gripper point `(0, depth, 0)`, m.
    pub tcp: [f32; 3],
}

/// One pair as the JSON has it.
#[derive(Serialize, JsonSchema)]
#[schemars(deny_unknown_fields)]
pub struct PairOut {
    /// The pair's score ([`crate::pipeline::GraspPair::score`]).
    pub score: f32,
    /// The right arm's grasp (smaller tcp y; [`ARM_RULE`]).
    pub a: GraspOut,
    /// The left arm's grasp.
    pub b: GraspOut,
}

/// One timed stage.
#[derive(Serialize, JsonSchema)]
#[schemars(deny_unknown_fields)]
pub struct StageTime {
    /// Stage name (`total` when the stages were not timed one by one).
    pub stage: String,
    /// Wall time, s.
    pub seconds: f64,
}

/// The grasps JSON document, schema [`SCHEMA`]; its JSON Schema is
/// [`json_schema`], committed as `docs/grasps.schema.json`.
#[derive(Serialize, JsonSchema)]
#[schemars(deny_unknown_fields)]
pub struct GraspsFile {
    /// Always [`SCHEMA`].
    pub schema: String,
    /// The input (a file path, or `demo`).
    pub input: String,
    /// The frame of every pose: the input cloud's (`world` unless the caller names it).
    pub frame_id: String,
    /// The pose convention in words.
    pub frame: String,
    /// Always `metres`.
    pub units: String,
    /// Which grasp of a pair goes to which arm ([`ARM_RULE`]).
    pub arms: String,
    /// The gripper the grasps are for.
    pub gripper: GripperConfig,
    /// What produced the result: engine version, weights hash, effective inference settings.
    pub settings: Option<crate::pipeline::Settings>,
    /// What ran (adapter, or the CPU path).
    pub device: String,
    /// Refinement mode that ran.
    pub refine: String,
    /// Pairing mode that ran.
    pub pairing: String,
    /// The physics pair score's centre-of-mass estimate, when it ran.
    pub com: Option<crate::pipeline::ComEstimate>,
    /// Points in the input cloud.
    pub input_points: usize,
    /// Per-stage counts.
    pub counts: crate::pipeline::StageCounts,
    /// MPPI samples evaluated.
    pub mppi_samples: usize,
    /// Why fewer pairs than requested came out, or that they are the unrefined fallback.
    pub reason: Option<String>,
    /// The pairs are the unrefined fallback.
    pub fallback: bool,
    /// Wall time per stage.
    pub timings_s: Vec<StageTime>,
    /// Pairs, best first.
    pub pairs: Vec<PairOut>,
}

/// One grasp with its palm position, orientation as a unit quaternion
/// `[x, y, z, w]` (ROS order; glam's matrix-to-quaternion), and the grasp
/// centre (TCP) `depth` along the approach.
pub fn grasp_out(g: &Grasp, gripper: &GripperConfig) -> GraspOut {
    let m = crate::geometry::se3::from_row_major(g.pose);
    let (_, q, t) = m.to_scale_rotation_translation();
    let q = q.normalize();
    GraspOut { grasp: g.clone(), position: t.to_array(), quaternion_xyzw: [q.x, q.y, q.z, q.w], tcp: g.tcp(gripper.depth) }
}

/// The grasps document for a result, in frame `frame_id`.
pub fn document(r: &GraspResult, input: &str, gripper: &GripperConfig, frame_id: &str) -> GraspsFile {
    GraspsFile {
        schema: SCHEMA.into(),
        input: input.into(),
        frame_id: frame_id.into(),
        frame: FRAME.into(),
        units: "metres".into(),
        arms: ARM_RULE.into(),
        gripper: *gripper,
        settings: r.settings.clone(),
        device: r.device.clone(),
        refine: r.refine.clone(),
        pairing: r.pairing.clone(),
        com: r.com.clone(),
        input_points: r.input_points,
        counts: r.counts.clone(),
        mppi_samples: r.mppi_samples,
        reason: r.reason.clone(),
        fallback: r.fallback,
        timings_s: r.timings.iter().map(|(k, v)| StageTime { stage: k.clone(), seconds: *v }).collect(),
        pairs: r.pairs.iter().map(|p| PairOut { score: p.score, a: grasp_out(&p.a, gripper), b: grasp_out(&p.b, gripper) }).collect(),
    }
}

/// The pose convention, as the JSON's `frame` states it.
pub const FRAME: &str = "frame_id is the input cloud's frame (+z up); poses are 4x4 row-major gripper-to-frame, gripper frame x = baseline (closing), y = approach, z = x × y, origin at the palm; position = the palm origin, tcp = the grasp centre (0, depth, 0)";

/// The grasps JSON document for a result ([`document`]) as a JSON value.
pub fn to_json(r: &GraspResult, input: &str, gripper: &GripperConfig, frame_id: &str) -> serde_json::Value {
    serde_json::to_value(document(r, input, gripper, frame_id)).expect("JSON serializes")
}

/// The JSON Schema (draft 2020-12) of [`GraspsFile`] as written: every field
/// required, derived from the output types (schemars).
pub fn json_schema() -> serde_json::Value {
    let g = schemars::generate::SchemaSettings::draft2020_12().for_serialize().into_generator();
    serde_json::to_value(g.into_root_schema_for::<GraspsFile>()).expect("schema serializes")
}

/// Write the grasps JSON ([`to_json`]).
pub fn write_json(path: &Path, r: &GraspResult, input: &str, gripper: &GripperConfig, frame_id: &str) -> Result<(), IoError> {
    let s = serde_json::to_string_pretty(&to_json(r, input, gripper, frame_id)).expect("JSON serializes");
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

/// World-frame corners of the boxes of a gripper at `g`'s pose, fully open
/// (the collision model's opening).
pub fn gripper_boxes(cfg: &GripperConfig, g: &Grasp) -> Vec<[glam::Vec3; 8]> {
    gripper_boxes_open(cfg, g, cfg.max_width)
}

/// World-frame corners of the boxes of a gripper at `g`'s pose with its
/// fingers `opening` apart (the picture draws the predicted opening).
pub fn gripper_boxes_open(cfg: &GripperConfig, g: &Grasp, opening: f32) -> Vec<[glam::Vec3; 8]> {
    let m = crate::geometry::se3::from_row_major(g.pose);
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

#[cfg(test)]
mod tests {
    use super::*;

    /// `docs/grasps.schema.json` is what the output types derive today.
    #[test]
    fn the_committed_schema_is_the_one_the_output_types_derive() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/grasps.schema.json");
        let committed: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).expect("docs/grasps.schema.json")).unwrap();
        assert!(committed == json_schema(), "docs/grasps.schema.json is stale: cargo run --release -- schema > docs/grasps.schema.json");
        assert_eq!(committed["title"], "GraspsFile");
        let req: Vec<&str> = committed["required"].as_array().unwrap().iter().map(|v| v.as_str().unwrap()).collect();
        for k in ["schema", "frame_id", "gripper", "settings", "pairs"] {
            assert!(req.contains(&k), "{k} is required");
        }
    }

    #[test]
    fn a_grasp_carries_its_position_quaternion_and_centre() {
        // rotation with columns b = y, a = −z, b×a = −x (a proper rotation), palm at (0.1, 0.2, 0.9)
        let g = Grasp {
            pose: [[0.0, 0.0, -1.0, 0.1], [1.0, 0.0, 0.0, 0.2], [0.0, -1.0, 0.0, 0.9], [0.0, 0.0, 0.0, 1.0]],
            width: 0.04,
            graspability: 0.9,
            cost_before: 1.0,
            cost_after: 0.5,
            max_outer_occupancy: 0.1,
            max_inner_occupancy: 0.8,
            cloud_hits: 0,
            cloud_between: 12,
            contact_index: 7,
        };
        let gr = GripperConfig::default();
        let v = serde_json::to_value(grasp_out(&g, &gr)).unwrap();
        let f = |k: &str| -> Vec<f32> { v[k].as_array().unwrap().iter().map(|x| x.as_f64().unwrap() as f32).collect() };
        assert_eq!(f("position"), [0.1, 0.2, 0.9]);
        let tcp = f("tcp");
        let want = [0.1, 0.2, 0.9 - gr.depth];
        assert!((0..3).all(|k| (tcp[k] - want[k]).abs() < 1e-6), "the centre is depth along the approach (−z): {tcp:?}");
        // the quaternion turns the gripper axes into the pose's columns
        let q = f("quaternion_xyzw");
        let q = glam::Quat::from_xyzw(q[0], q[1], q[2], q[3]);
        assert!((q.length() - 1.0).abs() < 1e-5);
        for (axis, col) in [(glam::Vec3::X, [0.0, 1.0, 0.0]), (glam::Vec3::Y, [0.0, 0.0, -1.0]), (glam::Vec3::Z, [-1.0, 0.0, 0.0])] {
            let r = q * axis;
            assert!((r - glam::Vec3::from(col)).length() < 1e-5, "{axis} → {r}");
        }
        // the other fields are kept
        assert_eq!(v["contact_index"], 7);
        assert_eq!(v["cloud_between"], 12);
    }
}
