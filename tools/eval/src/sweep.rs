//! Offline re-validation: the engine's last step keeps a pair when both grasps
//! have max outer occupancy < `max_outer` and max inner occupancy >
//! `min_inner` at their final poses (SPEC §4 step 6, `shaders/final_pairs.wgsl`),
//! then outputs the `n_out` best by critic score. A run made with validation
//! off and every top pair written out (`--set max_outer_occ=1.01 --set
//! min_inner_occ=-1 --set n_pairs_out=POOL`, POOL the pairs the engine
//! validates: `k_pairs` with critic pairing, `physics.k_pairs` with physics or
//! learned pairing; `tools/eval/calibrate.sh` reads it from the config) records those occupancies per pair
//! (`PairRecord::occ`), so any threshold pair can be re-applied here exactly,
//! without running the network again.
//!
//! The cloud check (`max_cloud_hits`) can be re-applied the same way from the
//! counts each pair records (`PairRecord::cloud`): a run made with it off
//! (`--set max_cloud_hits=null`) swept with `--max-cloud-hits N` keeps what a
//! run with `max_cloud_hits = N` would have kept before its `n_out` cap.
//!
//! The choice: the thresholds that maximise **scene success** — the mean over
//! views of the share of the view's kept pairs that are force-closed on the
//! true object and collision-free (FC ∧ ¬PC), a view with no kept pair
//! counting 0. It is the success rate of a robot that executes one kept pair
//! per scene, drawn without regard to the critic's order. Top-pair success
//! (the best-ranked kept pair is FC ∧ ¬PC) is reported too, but it was not
//! chosen as the criterion: with a weak critic it is near 0 everywhere and
//! hangs on one or two views. Ties go to the higher FC ∧ ¬PC share over all
//! kept pairs, then to the stricter thresholds. Calibrate on the val split;
//! report on test.

use crate::run::{PairRecord, ViewRecord};
use anyhow::{bail, Result};
use serde::Serialize;

/// One threshold pair and what it keeps.
#[derive(Clone, Debug, Serialize)]
pub struct SweepRow {
    /// Keep a grasp if its max outer occupancy is below this.
    pub max_outer: f32,
    /// ... and its max inner occupancy above this.
    pub min_inner: f32,
    /// Views with at least one kept pair.
    pub views_with_pairs: usize,
    /// Mean over views of the FC ∧ ¬PC share of the view's kept pairs, empty views 0 (%): the criterion.
    pub scene_success: f64,
    /// Views whose best kept pair is FC ∧ ¬PC, over all views (%).
    pub top_pair_success: f64,
    /// Kept pairs (after the `n_out` cap), all views.
    pub pairs: usize,
    /// FC share of the kept pairs (%).
    pub fc: f64,
    /// PC share of the kept pairs (%).
    pub pc: f64,
    /// FC ∧ ¬PC share of the kept pairs (%).
    pub fc_not_pc: f64,
}

/// The grid and the chosen row.
#[derive(Clone, Debug, Serialize)]
pub struct SweepResult {
    /// Views swept.
    pub views: usize,
    /// Method names of the runs.
    pub methods: Vec<String>,
    /// The cloud check re-applied to every grid point (at most this many
    /// observed points inside either gripper), if any.
    pub max_cloud_hits: Option<usize>,
    /// Every grid point.
    pub grid: Vec<SweepRow>,
    /// Index into `grid` of the choice.
    pub best: usize,
}

/// `max_outer` ∈ {0.1, 0.15, …, 0.6, 1.01 (off)} × `min_inner` ∈ {−1 (off), 0.3, 0.35, …, 0.8}.
pub fn default_grid() -> Vec<(f32, f32)> {
    let outer: Vec<f32> = (2..=12).map(|i| i as f32 * 0.05).chain([1.01]).collect();
    let inner: Vec<f32> = [-1.0].into_iter().chain((6..=16).map(|i| i as f32 * 0.05)).collect();
    outer.iter().flat_map(|&o| inner.iter().map(move |&i| (o, i))).collect()
}

/// Re-applies each threshold pair of `grid` to `recs` (pairs best first, each
/// with `occ`), and with `max_cloud_hits = Some(n)` the cloud check too (each
/// pair with `cloud`), then keeps at most `n_out` pairs per view.
pub fn sweep(recs: &[ViewRecord], grid: &[(f32, f32)], n_out: usize, max_cloud_hits: Option<usize>) -> Result<SweepResult> {
    if recs.is_empty() {
        bail!("no views to sweep");
    }
    if grid.is_empty() {
        bail!("empty threshold grid");
    }
    for r in recs {
        // a run that wrote fewer pairs than the engine validated sweeps a truncated pool
        if let Some(v) = r.valid_pairs.filter(|&v| r.pairs.len() < v) {
            bail!(
                "{} view {} ({}): the run wrote {} of the {} pairs the engine validated, so the sweep would see a truncated pool; \
                 rerun with validation off and --set n_pairs_out={v} (or more)",
                r.object,
                r.view,
                r.method,
                r.pairs.len(),
                v
            );
        }
        if r.pairs.iter().any(|p| p.occ.is_none()) {
            bail!(
                "{} view {} ({}): pairs carry no occupancy values; sweep needs a model run made by this version of `run`",
                r.object,
                r.view,
                r.method
            );
        }
        if max_cloud_hits.is_some() && r.pairs.iter().any(|p| p.cloud.is_none()) {
            bail!(
                "{} view {} ({}): pairs carry no cloud counts; --max-cloud-hits needs a model run made by a version of `run` that records them",
                r.object,
                r.view,
                r.method
            );
        }
    }
    let mut methods: Vec<String> = recs.iter().map(|r| r.method.clone()).collect();
    methods.sort();
    methods.dedup();
    let pct = |a: usize, b: usize| if b == 0 { 0.0 } else { 100.0 * a as f64 / b as f64 };
    // the cloud check does not depend on the grid point: applied once per view
    let seen_ok: Vec<Vec<&PairRecord>> = recs
        .iter()
        .map(|r| r.pairs.iter().filter(|p| max_cloud_hits.is_none_or(|n| p.cloud.is_some_and(|c| c[0] <= n && c[2] <= n))).collect())
        .collect();
    let rows: Vec<SweepRow> = grid
        .iter()
        .map(|&(max_outer, min_inner)| {
            let (mut with, mut top_ok, mut pairs, mut fc, mut pc, mut good) = (0, 0, 0, 0, 0, 0);
            let mut share = 0.0;
            for view in &seen_ok {
                let kept: Vec<_> = view
                    .iter()
                    .filter(|p| {
                        let o = p.occ.unwrap_or([f32::NAN; 4]);
                        o[0] < max_outer && o[1] > min_inner && o[2] < max_outer && o[3] > min_inner
                    })
                    .take(n_out)
                    .collect();
                if let Some(first) = kept.first() {
                    with += 1;
                    top_ok += (first.outcome.fc && !first.outcome.pc) as usize;
                }
                let g = kept.iter().filter(|p| p.outcome.fc && !p.outcome.pc).count();
                if !kept.is_empty() {
                    share += g as f64 / kept.len() as f64;
                }
                pairs += kept.len();
                fc += kept.iter().filter(|p| p.outcome.fc).count();
                pc += kept.iter().filter(|p| p.outcome.pc).count();
                good += g;
            }
            SweepRow {
                max_outer,
                min_inner,
                views_with_pairs: with,
                scene_success: 100.0 * share / recs.len() as f64,
                top_pair_success: pct(top_ok, recs.len()),
                pairs,
                fc: pct(fc, pairs),
                pc: pct(pc, pairs),
                fc_not_pc: pct(good, pairs),
            }
        })
        .collect();
    // strictness: lower max_outer and higher min_inner are stricter
    let key = |r: &SweepRow| (r.scene_success, r.fc_not_pc, -r.max_outer as f64, r.min_inner as f64);
    let best = (0..rows.len()).max_by(|&a, &b| key(&rows[a]).partial_cmp(&key(&rows[b])).unwrap_or(std::cmp::Ordering::Equal)).unwrap_or(0);
    Ok(SweepResult { views: recs.len(), methods, max_cloud_hits, grid: rows, best })
}

/// The chosen row, the paper's thresholds and validation off, then the grid
/// as a scene-success matrix.
pub fn markdown(s: &SweepResult) -> String {
    let cloud = s.max_cloud_hits.map_or(String::new(), |n| format!("; cloud check re-applied: at most {n} observed points per gripper"));
    let mut m = format!("## Threshold sweep ({} views; {}{cloud})\n\n", s.views, s.methods.join(", "));
    m += "| max outer < | max inner > | views with pairs | scene success % | top-pair success % | pairs | FC % | PC % | FC∧¬PC % | |\n|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|\n";
    let b = &s.grid[s.best];
    let near = |r: &SweepRow, o: f32, i: f32| (r.max_outer - o).abs() < 1e-4 && (r.min_inner - i).abs() < 1e-4;
    let picks: Vec<(&str, Option<&SweepRow>)> = vec![
        ("chosen", Some(b)),
        ("paper", s.grid.iter().find(|r| near(r, 0.2, 0.7))),
        ("off", s.grid.iter().find(|r| near(r, 1.01, -1.0))),
    ];
    for (label, r) in picks {
        if let Some(r) = r {
            m += &format!(
                "| {:.2} | {:.2} | {} | {:.1} | {:.1} | {} | {:.1} | {:.1} | {:.1} | {label} |\n",
                r.max_outer, r.min_inner, r.views_with_pairs, r.scene_success, r.top_pair_success, r.pairs, r.fc, r.pc, r.fc_not_pc
            );
        }
    }
    let mut outer: Vec<f32> = s.grid.iter().map(|r| r.max_outer).collect();
    outer.dedup();
    let mut inner: Vec<f32> = s.grid.iter().map(|r| r.min_inner).collect();
    inner.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
    inner.dedup();
    m += "\nScene success % (rows: max outer <, columns: max inner >)\n\n|  |";
    for i in &inner {
        m += &format!(" {i:.2} |");
    }
    m += "\n|---:|";
    m += &"---:|".repeat(inner.len());
    m += "\n";
    for o in &outer {
        m += &format!("| {o:.2} |");
        for i in &inner {
            match s.grid.iter().find(|r| r.max_outer == *o && r.min_inner == *i) {
                Some(r) => m += &format!(" {:.1} |", r.scene_success),
                None => m += " |",
            }
        }
        m += "\n";
    }
    m
}
