//! One record per evaluated view (JSON lines): the method's pairs with their
//! outcomes on the true object, the scene's coverage and its latency.
//! Runs append and resume: a view already in the file is skipped.

use crate::data::Object;
use crate::score::{coverage, score_pair, PairScore};
use crate::sim::{simulate, SimConfig, SimObject};
use anyhow::{Context, Result};
use glam::Mat4;
use partialbigrasp::geometry::se3::to_row_major;
use serde::{Deserialize, Serialize};
use std::collections::HashSet;
use std::io::{BufRead, Write};
use std::path::Path;

/// One predicted pair and its outcomes.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PairRecord {
    /// The method's score (rank order).
    pub score: f32,
    /// Gripper poses, row-major 4×4, world.
    pub a: [[f32; 4]; 4],
    /// Second gripper.
    pub b: [[f32; 4]; 4],
    /// FC / PC outcome.
    #[serde(flatten)]
    pub outcome: PairScore,
    /// Simulated lift-and-hold succeeded (`None`: not simulated).
    pub gs: Option<bool>,
    /// Rise of the object in the trial (m).
    pub rise: Option<f32>,
    /// Rotation of the object over the trial (degrees).
    #[serde(default)]
    pub tilt: Option<f32>,
    /// The engine's occupancy validation inputs at the final poses: max outer
    /// and max inner occupancy of grasp A, then of grasp B (model runs only;
    /// `sweep` re-applies thresholds from them).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub occ: Option<[f32; 4]>,
    /// The engine's refinement cost J before and after, of grasp A then of
    /// grasp B (model runs only); "after" is always scored in a crop re-encoded
    /// at the final pose, whatever `local_field` the refinement used.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cost: Option<[f32; 4]>,
    /// Observed points inside the body and between the fingers of grasp A,
    /// then of grasp B, at the final poses (model runs only; `cloud_hits`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cloud: Option<[usize; 4]>,
    /// The indices in the resampled cloud of the contacts grasps A and B came
    /// from (model runs only). They name a grasp across runs of the same view:
    /// `sweep --unrefined` joins a refined run to a `refine none` run by them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contacts: Option<[usize; 2]>,
}

/// One evaluated view.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ViewRecord {
    /// Row name in the tables (e.g. "Ours", "No Refinement").
    pub method: String,
    /// Object id.
    pub object: String,
    /// Category.
    pub category: String,
    /// View index.
    pub view: usize,
    /// Cloud points given to the method.
    pub n_cloud: usize,
    /// Wall time of the method on this view (s).
    pub latency_s: f64,
    /// The engine's stage timings (s), if any.
    pub timings: Vec<(String, f64)>,
    /// Why the method returned no pairs, if it said.
    pub reason: Option<String>,
    /// Device the method ran on.
    pub device: String,
    /// The pairs, best first.
    pub pairs: Vec<PairRecord>,
    /// Positive points enclosed by the FC-valid pairs.
    pub n_enclosed: usize,
    /// Positive points of the object.
    pub n_positive: usize,
    /// Scoring wall time (s).
    pub score_s: f64,
    /// Horizontal distance (m) from the physics pair score's centre-of-mass
    /// estimate to the true centre of mass (when the physics score ran on an estimate).
    #[serde(default)]
    pub com_error_m: Option<f64>,
    /// Pairs that passed the engine's validation before its `n_pairs_out` cut
    /// (model runs only; `sweep` checks a validation-off run wrote them all).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub valid_pairs: Option<usize>,
    /// The engine returned its unrefined fallback (`fallback = unrefined`: no
    /// pair passed validation at its refined poses; model runs only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fallback: Option<bool>,
    /// The contact-geometry metric on the engine's global field
    /// (`partialbigrasp_data::contact`): one entry per finger of each distinct
    /// returned grasp whose closing line meets the solid (model runs only).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub fingers: Vec<FingerRecord>,
}

/// One finger of the contact-geometry metric.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
pub struct FingerRecord {
    /// The true contact lies within 1 cm of an observed point.
    pub seen: bool,
    /// |field contact − true contact| along the closing line (mm; the whole opening when the field never crosses).
    pub contact_mm: f32,
    /// Angle between the field's and the true normal (degrees), where the field crosses.
    pub normal_deg: Option<f32>,
}

impl From<partialbigrasp_data::contact::Finger> for FingerRecord {
    fn from(f: partialbigrasp_data::contact::Finger) -> Self {
        Self { seen: f.seen, contact_mm: 1000.0 * f.contact_err, normal_deg: f.normal_err }
    }
}

impl From<FingerRecord> for partialbigrasp_data::contact::Finger {
    fn from(f: FingerRecord) -> Self {
        Self { seen: f.seen, contact_err: f.contact_mm / 1000.0, normal_err: f.normal_deg }
    }
}

impl ViewRecord {
    /// Coverage of this scene in [0, 1].
    pub fn coverage(&self) -> f64 {
        if self.n_positive == 0 {
            0.0
        } else {
            self.n_enclosed as f64 / self.n_positive as f64
        }
    }
}

/// The simulator's view of an object.
pub fn sim_object(obj: &Object) -> SimObject {
    match &obj.prims {
        Some(p) => SimObject::from_prims(p, obj.com, obj.mass, obj.friction),
        None => SimObject::from_mesh(&obj.mesh.0, &obj.mesh.1, obj.com, obj.mass, obj.friction),
    }
}

/// Scores a method's pairs (best first) on the true object; the first
/// `gs_pairs` also get a GS outcome: a trial in the simulator, or a failure
/// without one when a gripper body intersects the object at the start (PC).
pub fn score_pairs(
    obj: &Object,
    sim: &SimObject,
    pairs: &[(f32, Mat4, Mat4)],
    gs_pairs: usize,
    cfg: &SimConfig,
) -> (Vec<PairRecord>, usize, usize) {
    let mut out = Vec::with_capacity(pairs.len());
    let mut valid = Vec::new();
    for (k, &(score, a, b)) in pairs.iter().enumerate() {
        let outcome = score_pair(obj, a, b);
        if outcome.fc {
            valid.push((a, b));
        }
        // a gripper that starts inside the object cannot be placed there: a
        // GS failure without a trial (interpenetrating bodies would be pushed
        // apart by the solver and could carry the object)
        let (gs, rise, tilt) = if k < gs_pairs && outcome.pc {
            (Some(false), None, None)
        } else if k < gs_pairs {
            let r = simulate(sim, &obj.gripper, &[a, b], cfg);
            (Some(r.success), Some(r.rise), Some(r.tilt))
        } else {
            (None, None, None)
        };
        out.push(PairRecord {
            score,
            a: to_row_major(a),
            b: to_row_major(b),
            outcome,
            gs,
            rise,
            tilt,
            occ: None,
            cost: None,
            cloud: None,
            contacts: None,
        });
    }
    let (enc, tot) = coverage(obj, &valid);
    (out, enc, tot)
}

/// `(object, view)` keys already in a JSONL file.
pub fn done_keys(path: &Path) -> Result<HashSet<(String, usize)>> {
    let mut s = HashSet::new();
    if let Ok(f) = std::fs::File::open(path) {
        for line in std::io::BufReader::new(f).lines() {
            let line = line?;
            if let Ok(r) = serde_json::from_str::<ViewRecord>(&line) {
                s.insert((r.object, r.view));
            }
        }
    }
    Ok(s)
}

/// Reads every record of a JSONL file (a torn last line is skipped).
pub fn read_records(path: &Path) -> Result<Vec<ViewRecord>> {
    let f = std::fs::File::open(path).with_context(|| format!("reading {}", path.display()))?;
    let mut v = Vec::new();
    for line in std::io::BufReader::new(f).lines() {
        let line = line?;
        if let Ok(r) = serde_json::from_str::<ViewRecord>(&line) {
            v.push(r);
        }
    }
    Ok(v)
}

/// Appends one record and flushes.
pub fn append(path: &Path, r: &ViewRecord) -> Result<()> {
    if let Some(d) = path.parent() {
        std::fs::create_dir_all(d)?;
    }
    let mut f = std::fs::OpenOptions::new().create(true).append(true).open(path)?;
    writeln!(f, "{}", serde_json::to_string(r)?)?;
    f.flush()?;
    Ok(())
}
