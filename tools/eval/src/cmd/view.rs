//! One view evaluated (shared by `run` and `meshes`): the method's pairs
//! (the engine, the dataset's labels or the analytic baseline), scored and
//! simulated on the true object, with the contact-geometry metric, as a
//! [`ViewRecord`]; and its progress line.

use anyhow::Result;
use glam::Mat4;
use partialbigrasp::geometry::se3::from_row_major;
use partialbigrasp::model::config::InferenceConfig;
use partialbigrasp::Engine;
use partialbigrasp_data::force::ForceConfig;
use partialbigrasp_eval::baseline::{baseline_pairs, BaselineConfig};
use partialbigrasp_eval::data::Object;
use partialbigrasp_eval::run::{score_pairs, ViewRecord};
use partialbigrasp_eval::sim::{SimConfig, SimObject};
use std::time::Instant;

#[allow(clippy::too_many_arguments)]
pub fn eval_view(
    engine: Option<&Engine>,
    labels: Option<&[(Mat4, Mat4)]>,
    opts: Option<&InferenceConfig>,
    obj: &Object,
    sim: &SimObject,
    force: &ForceConfig,
    cloud: &[[f32; 3]],
    eye: glam::Vec3,
    v: usize,
    name: &str,
    gs_pairs: usize,
    sim_cfg: &SimConfig,
) -> Result<ViewRecord> {
    let t0 = Instant::now();
    let mut occ = Vec::new();
    let mut cost = Vec::new();
    let mut cloud_hits = Vec::new();
    let mut contacts = Vec::new();
    let mut com_error_m = None;
    let mut fingers = Vec::new();
    let mut valid_pairs = None;
    let mut fallback = None;
    let (pairs, timings, reason, dev): (Vec<(f32, Mat4, Mat4)>, _, _, String) = match engine {
        Some(e) => {
            let r = e.grasp(cloud, opts)?;
            let p = r.pairs.iter().map(|p| (p.score, from_row_major(p.a.pose), from_row_major(p.b.pose))).collect();
            occ = r
                .pairs
                .iter()
                .map(|p| [p.a.max_outer_occupancy, p.a.max_inner_occupancy, p.b.max_outer_occupancy, p.b.max_inner_occupancy])
                .collect();
            cost = r.pairs.iter().map(|p| [p.a.cost_before, p.a.cost_after, p.b.cost_before, p.b.cost_after]).collect();
            cloud_hits = r.pairs.iter().map(|p| [p.a.cloud_hits, p.a.cloud_between, p.b.cloud_hits, p.b.cloud_between]).collect();
            contacts = r.pairs.iter().map(|p| [p.a.contact_index, p.b.contact_index]).collect();
            fingers = contact_fingers(e, opts, obj, cloud, &r)?;
            valid_pairs = Some(r.counts.valid_pairs);
            fallback = Some(r.fallback);
            com_error_m = r.com.as_ref().map(|c| ((c.xy[0] - obj.com.x) as f64).hypot((c.xy[1] - obj.com.y) as f64));
            (p, r.timings.clone(), r.reason.clone(), r.device.clone())
        }
        None if labels.is_some() => {
            let l = labels.unwrap_or_default();
            (l.iter().map(|&(a, b)| (1.0, a, b)).collect(), vec![], None, "dataset labels".into())
        }
        None => {
            let cfg = BaselineConfig { mass: obj.mass, ..Default::default() };
            let p = baseline_pairs(cloud, eye, &obj.gripper, force, &cfg);
            (p.iter().map(|p| (p.score, p.poses[0], p.poses[1])).collect(), vec![], None, "CPU (analytic)".into())
        }
    };
    let latency_s = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let (mut recs, n_enclosed, n_positive) = score_pairs(obj, sim, &pairs, gs_pairs, sim_cfg);
    for (r, o) in recs.iter_mut().zip(occ) {
        r.occ = Some(o);
    }
    for (r, c) in recs.iter_mut().zip(cost) {
        r.cost = Some(c);
    }
    for (r, c) in recs.iter_mut().zip(cloud_hits) {
        r.cloud = Some(c);
    }
    for (r, c) in recs.iter_mut().zip(contacts) {
        r.contacts = Some(c);
    }
    Ok(ViewRecord {
        method: name.to_string(),
        object: obj.id.clone(),
        category: obj.category.clone(),
        view: v,
        n_cloud: cloud.len(),
        latency_s,
        timings,
        reason,
        device: dev,
        pairs: recs,
        n_enclosed,
        n_positive,
        score_s: t1.elapsed().as_secs_f64(),
        com_error_m,
        valid_pairs,
        fallback,
        fingers,
    })
}

/// The contact-geometry metric of a result's distinct grasps on the engine's
/// global field (`Engine::occupancy`), against the object's solid; "seen" is
/// within `SEEN_RADIUS` of the view's cloud.
pub fn contact_fingers(
    e: &Engine,
    opts: Option<&InferenceConfig>,
    obj: &Object,
    cloud: &[[f32; 3]],
    r: &partialbigrasp::GraspResult,
) -> Result<Vec<partialbigrasp_eval::run::FingerRecord>> {
    use partialbigrasp_data::contact::{measure_fingers, NearSet, SEEN_RADIUS};
    let mut seen_idx = std::collections::BTreeSet::new();
    let grasps: Vec<(glam::Mat3, glam::Vec3)> = r
        .pairs
        .iter()
        .flat_map(|p| [&p.a, &p.b])
        .filter(|g| seen_idx.insert(g.contact_index))
        .map(|g| {
            let m = from_row_major(g.pose);
            (glam::Mat3::from_mat4(m), m.w_axis.truncate())
        })
        .collect();
    if grasps.is_empty() {
        return Ok(Vec::new());
    }
    let pts: Vec<glam::Vec3> = cloud.iter().map(|p| glam::Vec3::from(*p)).collect();
    let near = NearSet::new(&pts, SEEN_RADIUS);
    let err = std::cell::RefCell::new(None);
    let field = |q: &[(usize, glam::Vec3)]| -> Vec<f32> {
        let q: Vec<[f32; 3]> = q.iter().map(|(_, p)| p.to_array()).collect();
        e.occupancy(cloud, &q, opts).unwrap_or_else(|x| {
            *err.borrow_mut() = Some(x);
            vec![-1.0; q.len()]
        })
    };
    let g = &obj.gripper;
    let f = measure_fingers(&grasps, g.depth, g.max_width, &obj.solid, &near, &field);
    if let Some(x) = err.into_inner() {
        anyhow::bail!("the contact metric's occupancy queries: {x}");
    }
    Ok(f.into_iter().map(Into::into).collect())
}

pub fn log(k: usize, total: usize, rec: &ViewRecord, elapsed: f64) {
    let fc = rec.pairs.iter().filter(|p| p.outcome.fc).count();
    let gs = rec.pairs.iter().filter(|p| p.gs == Some(true)).count();
    let gn = rec.pairs.iter().filter(|p| p.gs.is_some()).count();
    let pc = rec.pairs.iter().filter(|p| p.outcome.pc).count();
    eprintln!(
        "[{k}/{total}] {} ({}) view {}: {} pairs, FC {fc}, GS {gs}/{gn}, PC {pc}, coverage {:.1} %, {:.1} s + {:.1} s scoring (elapsed {elapsed:.0} s)",
        rec.object,
        rec.category,
        rec.view,
        rec.pairs.len(),
        100.0 * rec.coverage(),
        rec.latency_s,
        rec.score_s,
    );
}
