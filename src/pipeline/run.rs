//! One scene through the four stages, generic over the backend, with the
//! stage boundaries, timings and device counters in one place.
use std::time::Instant;

use super::encode::encode;
use super::fixed::Fixed;
use super::output::{output, reason};
use super::pairs::top_pairs;
use super::refine::refine;
use super::result::GraspResult;
use crate::backend::Backend;
use crate::error::Result;
use crate::gpu::Counts;
use crate::kernels::layout::stats;
use crate::model::config::{InferenceConfig, Refine};
use crate::model::Net;

/// The stage names, in order (also the labels of device times and counters).
pub const STAGES: [&str; 4] = ["global encode + grasp heads", "candidates + critic + top pairs", "refinement", "validation + output"];

/// Stage boundaries: labels, optional waits, wall times and device counters.
struct Clock<'a, B: Backend> {
    b: &'a B,
    timing: bool,
    start: Instant,
    timings: Vec<(String, f64)>,
    counts: Vec<(String, Counts)>,
}

impl<B: Backend> Clock<'_, B> {
    /// Run stage `i`: label it, run it, submit (and wait, when timing) at its end.
    fn stage<T>(&mut self, i: usize, f: impl FnOnce() -> Result<T>) -> Result<T> {
        let c0 = self.b.counters();
        self.b.stage(STAGES[i]);
        let t = Instant::now();
        let r = f()?;
        if self.timing {
            self.b.sync();
            self.timings.push((STAGES[i].to_string(), t.elapsed().as_secs_f64()));
        } else {
            self.b.flush();
        }
        if let (Some(a), Some(z)) = (c0, self.b.counters()) {
            self.counts.push((STAGES[i].to_string(), z - a));
        }
        Ok(r)
    }
}

/// Run SPEC §4–5 on an already validated and resampled world-frame cloud whose
/// first `distinct` points are distinct ([`super::input::resample`] repeats a
/// short input cyclically).
pub fn run<B: Backend>(net: &Net<B>, fixed: &Fixed<B>, pts: &[[f32; 3]], distinct: usize, o: &InferenceConfig) -> Result<GraspResult> {
    let b = &net.backend;
    let dt0 = b.device_times().unwrap_or_default();
    let mut clock = Clock { b, timing: fixed.timing, start: Instant::now(), timings: Vec::new(), counts: Vec::new() };
    let enc = clock.stage(0, || encode(net, pts, distinct))?;
    let st = b.alloc(stats::LEN)?;
    let top = clock.stage(1, || top_pairs(net, fixed, &enc, o, &st))?;
    let refined = clock.stage(2, || {
        // The one readback before the end: the unique-grasp count (4 bytes), which
        // sizes the refinement so no crop is encoded for an unused slot.
        let u = (b.read(&st)?[stats::UNIQUE] as usize).clamp(1, o.n_candidates);
        refine(net, fixed, &enc, &top, o, &st, u)
    })?;
    let out = clock.stage(3, || output(net, &top, &refined, o, &st))?;
    if !clock.timing {
        clock.timings.push(("total".to_string(), clock.start.elapsed().as_secs_f64()));
    }
    let device_times = b.device_times().map(|v| {
        v.into_iter()
            .filter(|(k, _)| k != "-")
            .map(|(k, t)| {
                let t0 = dt0.iter().find(|(k0, _)| *k0 == k).map_or(0.0, |e| e.1);
                (k, t - t0)
            })
            .collect()
    });
    Ok(GraspResult {
        settings: None,
        reason: match (out.fallback, reason(out.pairs.len(), &out.counts, o, out.both_poses)) {
            (false, r) => r,
            (true, r) if out.pairs.is_empty() => {
                Some(format!("no pair passed validation at its refined poses, nor at its unrefined poses (fallback = unrefined): {}", r.unwrap_or_default()))
            }
            (true, r) => Some(format!(
                "no pair passed validation at its refined poses; these {} pairs passed it at their unrefined poses (fallback = unrefined){}",
                out.pairs.len(),
                r.map_or(String::new(), |r| format!("; {r}"))
            )),
        },
        fallback: out.fallback,
        mppi_samples: if o.refine == Refine::None { 0 } else { out.counts.refined_grasps * o.mppi_samples * o.mppi_iters },
        pairs: out.pairs,
        counts: out.counts,
        device_times,
        dispatch: b.counters().map(|_| clock.counts),
        timings: clock.timings,
        device: String::new(),
        input_points: 0,
        refine: format!("{:?}", o.refine).to_lowercase(),
        pairing: format!("{:?}", o.pairing).to_lowercase(),
        com: out.com,
    })
}
