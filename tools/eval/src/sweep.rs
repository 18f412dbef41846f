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
//! `validate_unrefined` (a refined pair must pass at its unrefined poses too)
//! and `fallback = unrefined` are re-applied by [`sweep_both`], from a
//! validation-off refined run joined to a validation-off `refine none` run of
//! the same views: `refine none` returns the unrefined poses, and its
//! occupancies and cloud counts are the ones the engine reads at those poses.
//! The join is by the grasps' contact indices (`PairRecord::contacts`), which
//! name a grasp in both runs.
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
    /// Views whose kept pairs are the unrefined fallback's ([`sweep_both`]).
    pub fallback_views: usize,
}

/// The grid and the chosen row.
#[derive(Clone, Debug, Serialize)]
pub struct SweepResult {
    /// With [`sweep_both`]: the `refine none` run swept alone at each grid
    /// point (index for index with `grid`), the row the refined one is
    /// compared with.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub unrefined: Option<Vec<SweepRow>>,
    /// With [`sweep_both`]: refined pairs with no twin in the `refine none`
    /// run (left out; 0 when both runs validated the same top pairs).
    pub unmatched_pairs: usize,
    /// With [`sweep_both`]: the views empty at the refined poses get the
    /// pairs that pass at the unrefined poses (`fallback = unrefined`).
    pub fallback: bool,
    /// Views swept.
    pub views: usize,
    /// Method names of the runs.
    pub methods: Vec<String>,
    /// The cloud check re-applied to every grid point (at most this many
    /// observed points inside either gripper), if any.
    pub max_cloud_hits: Option<usize>,
    /// Every grid point.
    pub grid: Vec<SweepRow>,
    /// How `best` was chosen.
    pub rule: String,
    /// Index into `grid` of the choice.
    pub best: usize,
}

/// `max_outer` ∈ {0.02, 0.05, 0.1, 0.15, …, 0.6, 1.01 (off)} × `min_inner` ∈ {−1 (off), 0.1, 0.15, …, 0.8}.
/// (0.02 and 0.05 since 2026-12-24: a sharper local field keeps less occupancy
/// around a colliding finger, so its best `max_outer` can lie below 0.1.)
pub fn default_grid() -> Vec<(f32, f32)> {
    let outer: Vec<f32> = [0.02].into_iter().chain((1..=12).map(|i| i as f32 * 0.05)).chain([1.01]).collect();
    let inner: Vec<f32> = [-1.0].into_iter().chain((2..=16).map(|i| i as f32 * 0.05)).collect();
    outer.iter().flat_map(|&o| inner.iter().map(move |&i| (o, i))).collect()
}

/// One pair of a view's pool: the record whose outcome counts, and the
/// records whose occupancies and cloud counts must all pass (itself, and with
/// [`sweep_both`] its unrefined twin).
struct Entry<'a> {
    scored: &'a PairRecord,
    checks: Vec<&'a PairRecord>,
}

/// A view's pairs best first, and the fallback's (empty without one).
struct Pool<'a> {
    main: Vec<Entry<'a>>,
    fallback: Vec<Entry<'a>>,
}

/// The engine's test of one grasp pair's record: both grasps' occupancies
/// within the thresholds and, with the cloud check, at most `n` observed
/// points inside each gripper.
fn passes(p: &PairRecord, max_outer: f32, min_inner: f32, max_cloud_hits: Option<usize>) -> bool {
    let o = p.occ.unwrap_or([f32::NAN; 4]);
    o[0] < max_outer
        && o[1] > min_inner
        && o[2] < max_outer
        && o[3] > min_inner
        && max_cloud_hits.is_none_or(|n| p.cloud.is_some_and(|c| c[0] <= n && c[2] <= n))
}

/// The checks [`sweep`] and [`sweep_both`] make of a run before they use it.
fn check_run(recs: &[ViewRecord], max_cloud_hits: Option<usize>, contacts: bool) -> Result<()> {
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
        if contacts && r.pairs.iter().any(|p| p.contacts.is_none()) {
            bail!(
                "{} view {} ({}): pairs carry no contact indices; --unrefined joins the runs by them and needs runs made by a version of `run` that records them",
                r.object,
                r.view,
                r.method
            );
        }
    }
    Ok(())
}

/// A run's and a grid's shape before any sweep: both non-empty.
fn check_inputs(recs: &[ViewRecord], grid: &[(f32, f32)]) -> Result<()> {
    if recs.is_empty() {
        bail!("no views to sweep");
    }
    if grid.is_empty() {
        bail!("empty threshold grid");
    }
    Ok(())
}

/// A view's pairs in rank order, each checked on its own record.
fn own_entries(r: &ViewRecord) -> Vec<Entry<'_>> {
    r.pairs.iter().map(|p| Entry { scored: p, checks: vec![p] }).collect()
}

fn methods(recs: &[ViewRecord]) -> Vec<String> {
    let mut m: Vec<String> = recs.iter().map(|r| r.method.clone()).collect();
    m.sort();
    m.dedup();
    m
}

/// Every grid point over the pools.
fn rows<'a>(pools: &[Pool<'a>], grid: &[(f32, f32)], n_out: usize, max_cloud_hits: Option<usize>) -> Vec<SweepRow> {
    let pct = |a: usize, b: usize| if b == 0 { 0.0 } else { 100.0 * a as f64 / b as f64 };
    grid.iter()
        .map(|&(max_outer, min_inner)| {
            let (mut with, mut top_ok, mut pairs, mut fc, mut pc, mut good, mut fb) = (0, 0, 0, 0, 0, 0, 0);
            let mut share = 0.0;
            let keep = |list: &[Entry<'a>]| -> Vec<&'a PairRecord> {
                list.iter()
                    .filter(|e| e.checks.iter().all(|p| passes(p, max_outer, min_inner, max_cloud_hits)))
                    .map(|e| e.scored)
                    .take(n_out)
                    .collect()
            };
            for view in pools {
                let mut kept = keep(&view.main);
                if kept.is_empty() && !view.fallback.is_empty() {
                    kept = keep(&view.fallback);
                    fb += !kept.is_empty() as usize;
                }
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
                scene_success: 100.0 * share / pools.len() as f64,
                top_pair_success: pct(top_ok, pools.len()),
                pairs,
                fc: pct(fc, pairs),
                pc: pct(pc, pairs),
                fc_not_pc: pct(good, pairs),
                fallback_views: fb,
            }
        })
        .collect()
}

/// The best row by scene success; ties to the higher FC ∧ ¬PC share, then to
/// the stricter thresholds (lower `max_outer`, higher `min_inner`). Only the
/// rows `eligible` allows, if any.
fn best_row(rows: &[SweepRow], eligible: impl Fn(usize) -> bool) -> Option<usize> {
    let key = |r: &SweepRow| (r.scene_success, r.fc_not_pc, -r.max_outer as f64, r.min_inner as f64);
    (0..rows.len()).filter(|&i| eligible(i)).max_by(|&a, &b| key(&rows[a]).partial_cmp(&key(&rows[b])).unwrap_or(std::cmp::Ordering::Equal))
}

/// Re-applies each threshold pair of `grid` to `recs` (pairs best first, each
/// with `occ`), and with `max_cloud_hits = Some(n)` the cloud check too (each
/// pair with `cloud`), then keeps at most `n_out` pairs per view.
pub fn sweep(recs: &[ViewRecord], grid: &[(f32, f32)], n_out: usize, max_cloud_hits: Option<usize>) -> Result<SweepResult> {
    check_inputs(recs, grid)?;
    check_run(recs, max_cloud_hits, false)?;
    let pools: Vec<Pool> = recs.iter().map(|r| Pool { main: own_entries(r), fallback: Vec::new() }).collect();
    let grid = rows(&pools, grid, n_out, max_cloud_hits);
    let best = best_row(&grid, |_| true).unwrap_or(0);
    Ok(SweepResult {
        views: recs.len(),
        methods: methods(recs),
        max_cloud_hits,
        unrefined: None,
        unmatched_pairs: 0,
        fallback: false,
        rule: "the highest scene success".into(),
        grid,
        best,
    })
}

/// The issue-11 goals a threshold pair must meet on val before scene success
/// decides ([`sweep_both`]): PC at most this (%), ...
pub const GOAL_MAX_PC: f64 = 30.0;
/// ... and pairs on at least this share of the views.
pub const GOAL_VIEWS: f64 = 0.9;

/// Whether a grid point of [`sweep_both`] meets issue 11's goals over `views`
/// views: it keeps pairs, their PC is at most [`GOAL_MAX_PC`] and below the
/// PC of `none` (refine none at the same thresholds), and they are on at
/// least [`GOAL_VIEWS`] of the views.
pub fn meets_goals(row: &SweepRow, none: &SweepRow, views: usize) -> bool {
    row.pairs > 0 && row.pc <= GOAL_MAX_PC && row.pc < none.pc && row.views_with_pairs as f64 >= GOAL_VIEWS * views as f64
}

/// [`sweep`] for `validate_unrefined = true`: a refined pair of `refined`
/// (a validation-off run with refinement) is kept only if it passes at its
/// refined poses (its own record) and at its unrefined poses (its twin in
/// `unrefined`, a validation-off `refine none` run of the same views, the
/// same grasps found by their contact indices); it counts with its refined
/// outcome. With `fallback`, a view where no refined pair is kept gets the
/// `unrefined` run's pairs that pass, best first, as the engine's
/// `fallback = unrefined` returns them. The result also sweeps `unrefined`
/// alone (what `refine none` keeps at each grid point), and the choice is the
/// highest scene success among the grid points that meet issue 11's goals on
/// these views: PC ≤ [`GOAL_MAX_PC`], PC below `refine none`'s at the same
/// thresholds, pairs on ≥ [`GOAL_VIEWS`] of the views. If no grid point meets
/// them, the highest scene success, and `rule` says so.
pub fn sweep_both(
    refined: &[ViewRecord],
    unrefined: &[ViewRecord],
    grid: &[(f32, f32)],
    n_out: usize,
    max_cloud_hits: Option<usize>,
    fallback: bool,
) -> Result<SweepResult> {
    check_inputs(refined, grid)?;
    check_run(refined, max_cloud_hits, true)?;
    check_run(unrefined, max_cloud_hits, true)?;
    let key = |c: [usize; 2]| (c[0].min(c[1]), c[0].max(c[1]));
    let mut twins = std::collections::HashMap::new();
    for r in unrefined {
        if twins.insert((r.object.as_str(), r.view), r).is_some() {
            bail!("{} view {} appears twice in the unrefined runs", r.object, r.view);
        }
    }
    let mut unmatched = 0;
    let mut pools = Vec::with_capacity(refined.len());
    let mut alone = Vec::with_capacity(refined.len());
    for r in refined {
        let Some(u) = twins.get(&(r.object.as_str(), r.view)) else {
            bail!("{} view {} ({}): no record of it in the unrefined runs", r.object, r.view, r.method);
        };
        let by_contacts: std::collections::HashMap<_, &PairRecord> =
            u.pairs.iter().filter_map(|p| p.contacts.map(|c| (key(c), p))).collect();
        let mut main = Vec::with_capacity(r.pairs.len());
        for p in &r.pairs {
            match p.contacts.and_then(|c| by_contacts.get(&key(c))) {
                Some(t) => main.push(Entry { scored: p, checks: vec![p, *t] }),
                None => unmatched += 1,
            }
        }
        pools.push(Pool { main, fallback: if fallback { own_entries(u) } else { Vec::new() } });
        alone.push(Pool { main: own_entries(u), fallback: Vec::new() });
    }
    let grid_rows = rows(&pools, grid, n_out, max_cloud_hits);
    let none_rows = rows(&alone, grid, n_out, max_cloud_hits);
    let meets = |i: usize| meets_goals(&grid_rows[i], &none_rows[i], refined.len());
    let goals = format!("PC ≤ {GOAL_MAX_PC} %, PC below refine none's and pairs on ≥ {:.0} % of views", 100.0 * GOAL_VIEWS);
    let (best, rule) = match best_row(&grid_rows, meets) {
        Some(b) => (b, format!("the highest scene success among the grid points with {goals}")),
        None => {
            (best_row(&grid_rows, |_| true).unwrap_or(0), format!("the highest scene success (no grid point meets the goals: {goals})"))
        }
    };
    let mut m = methods(refined);
    m.extend(methods(unrefined).into_iter().map(|u| format!("{u} (unrefined poses)")));
    Ok(SweepResult {
        views: refined.len(),
        methods: m,
        max_cloud_hits,
        unrefined: Some(none_rows),
        unmatched_pairs: unmatched,
        fallback,
        rule,
        grid: grid_rows,
        best,
    })
}

/// The chosen row, the paper's thresholds and validation off, then the grid
/// as a scene-success matrix.
pub fn markdown(s: &SweepResult) -> String {
    let cloud = s.max_cloud_hits.map_or(String::new(), |n| format!("; cloud check re-applied: at most {n} observed points per gripper"));
    let both = if s.unrefined.is_some() {
        format!(
            "; validated at the refined and the unrefined poses{}; {} refined pairs without an unrefined twin left out",
            if s.fallback { ", unrefined fallback" } else { "" },
            s.unmatched_pairs
        )
    } else {
        String::new()
    };
    let mut m = format!("## Threshold sweep ({} views; {}{cloud}{both})\n\nChosen by {}.\n\n", s.views, s.methods.join(", "), s.rule);
    let none_cols = s.unrefined.is_some();
    m += "| max outer < | max inner > | views with pairs | scene success % | top-pair success % | pairs | FC % | PC % | FC∧¬PC % |";
    m += if none_cols { " fallback views | refine none: PC % | refine none: scene success % | |\n" } else { " |\n" };
    m += &"|---:".repeat(if none_cols { 12 } else { 9 });
    m += "|---|\n";
    let near = |r: &SweepRow, o: f32, i: f32| (r.max_outer - o).abs() < 1e-4 && (r.min_inner - i).abs() < 1e-4;
    let find = |o: f32, i: f32| s.grid.iter().position(|r| near(r, o, i));
    let picks: Vec<(&str, Option<usize>)> = vec![("chosen", Some(s.best)), ("paper", find(0.2, 0.7)), ("off", find(1.01, -1.0))];
    for (label, k) in picks {
        if let Some(k) = k {
            let r = &s.grid[k];
            m += &format!(
                "| {:.2} | {:.2} | {} | {:.1} | {:.1} | {} | {:.1} | {:.1} | {:.1} |",
                r.max_outer, r.min_inner, r.views_with_pairs, r.scene_success, r.top_pair_success, r.pairs, r.fc, r.pc, r.fc_not_pc
            );
            if let Some(u) = &s.unrefined {
                m += &format!(" {} | {:.1} | {:.1} |", r.fallback_views, u[k].pc, u[k].scene_success);
            }
            m += &format!(" {label} |\n");
        }
    }
    let mut outer: Vec<f32> = s.grid.iter().map(|r| r.max_outer).collect();
    outer.dedup();
    let mut inner: Vec<f32> = s.grid.iter().map(|r| r.min_inner).collect();
    inner.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
    inner.dedup();
    let matrix = |title: &str, val: &dyn Fn(usize) -> f64| {
        let mut t = format!("\n{title} (rows: max outer <, columns: max inner >)\n\n|  |");
        for i in &inner {
            t += &format!(" {i:.2} |");
        }
        t += "\n|---:|";
        t += &"---:|".repeat(inner.len());
        t += "\n";
        for o in &outer {
            t += &format!("| {o:.2} |");
            for i in &inner {
                match s.grid.iter().position(|r| r.max_outer == *o && r.min_inner == *i) {
                    Some(k) => t += &format!(" {:.1} |", val(k)),
                    None => t += " |",
                }
            }
            t += "\n";
        }
        t
    };
    m += &matrix("Scene success %", &|k| s.grid[k].scene_success);
    if let Some(u) = &s.unrefined {
        m += &matrix("PC % minus refine none's PC % at the same thresholds", &|k| s.grid[k].pc - u[k].pc);
    }
    m
}
