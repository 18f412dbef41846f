//! Aggregation of JSONL runs into the paper's Table 1 / Table 2 layout
//! (markdown + JSON), with per-category breakdowns, counts and latency.
//!
//! FC%, PC% pool every predicted pair of every view; GS% pools the simulated
//! pairs; coverage is the mean over views of each scene's coverage (a view
//! with no FC-valid pair counts 0); scene success is the mean over views of
//! the share of the view's pairs that are FC and collision-free (a view with
//! no pair counts 0: the success rate of executing one returned pair per
//! scene); latency is the mean wall time of the method per view.

use crate::run::ViewRecord;
use serde::Serialize;
use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write;

/// The paper's DG16M numbers (Table 1 / Table 2): FC, GS, PC, coverage.
pub const PAPER: [(&str, [f64; 4]); 4] = [
    ("No Refinement", [45.35, 61.51, 32.61, 15.09]),
    ("Global Refinement", [39.57, 63.67, 35.30, 14.42]),
    ("No Residual", [19.85, 41.70, 67.63, 7.15]),
    ("Ours", [55.16, 67.87, 17.48, 16.96]),
];

/// The paper's Table 1 baselines on DG16M (FC, GS, PC, coverage), for reference.
pub const PAPER_BASELINES: [(&str, [f64; 4]); 3] = [
    ("ContactGraspNet + Attn Pairing", [21.10, 52.14, 47.41, 10.11]),
    ("ContactGraspNet + Classifier Pairing", [15.03, 50.05, 63.44, 9.42]),
    ("DAGDiff (Partial)", [22.35, 46.63, 49.19, 14.48]),
];

/// Metrics of a set of views.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Metrics {
    /// Distinct objects.
    pub objects: usize,
    /// Views.
    pub views: usize,
    /// Views where the method returned no pair.
    pub empty_views: usize,
    /// Views whose pairs are the engine's unrefined fallback (`fallback = unrefined`).
    pub fallback_views: usize,
    /// Predicted pairs.
    pub pairs: usize,
    /// Pairs simulated for GS%.
    pub gs_pairs: usize,
    /// FC% (pooled over pairs).
    pub fc: Option<f64>,
    /// GS% (pooled over simulated pairs).
    pub gs: Option<f64>,
    /// PC% (pooled over pairs).
    pub pc: Option<f64>,
    /// Coverage % (mean over views).
    pub coverage: Option<f64>,
    /// Pairs passing FC and collision-free, %.
    pub fc_free: Option<f64>,
    /// Scene success %: mean over views of the FC ∧ ¬PC share of the view's pairs (empty views 0).
    pub scene_success: Option<f64>,
    /// Mean method wall time per view (s).
    pub latency_s: f64,
    /// Total method + scoring wall time (s).
    pub wall_s: f64,
    /// The contact-geometry metric on the engine's global field, fingers whose
    /// true contact is seen / hidden (`partialbigrasp_data::contact`; model runs).
    pub contact_seen: Option<ContactSummary>,
    /// … hidden fingers.
    pub contact_hidden: Option<ContactSummary>,
}

/// Medians and shares of the contact-geometry metric over a set of fingers.
#[derive(Clone, Debug, Default, Serialize)]
pub struct ContactSummary {
    /// Fingers.
    pub fingers: usize,
    /// Median contact error (mm).
    pub contact_mm_median: f32,
    /// Share within 5 mm.
    pub within_5mm: f32,
    /// Median normal error (degrees), over the fingers where the field crosses.
    pub normal_deg_median: f32,
    /// Share within 15°.
    pub within_15deg: f32,
    /// Share of the fingers whose line crosses the field's surface (the normals are over these).
    pub crossing: f32,
}

fn contact_summary(rs: &[&ViewRecord], seen: bool) -> Option<ContactSummary> {
    let f: Vec<partialbigrasp_data::contact::Finger> = rs.iter().flat_map(|r| r.fingers.iter().map(|&x| x.into())).collect();
    let s = partialbigrasp_data::contact::summarize(&f, seen);
    (s.n > 0).then_some(ContactSummary {
        fingers: s.n,
        contact_mm_median: s.contact_mm_median,
        within_5mm: s.within_5mm,
        normal_deg_median: s.normal_deg_median,
        within_15deg: s.within_15deg,
        crossing: s.crossing,
    })
}

/// Aggregates records.
pub fn metrics(rs: &[&ViewRecord]) -> Metrics {
    let objects: BTreeSet<&str> = rs.iter().map(|r| r.object.as_str()).collect();
    let pairs: usize = rs.iter().map(|r| r.pairs.len()).sum();
    let count = |f: &dyn Fn(&crate::run::PairRecord) -> bool| rs.iter().flat_map(|r| &r.pairs).filter(|p| f(p)).count();
    let pct = |n: usize, d: usize| (d > 0).then(|| 100.0 * n as f64 / d as f64);
    let gs_n = count(&|p| p.gs.is_some());
    let views = rs.len();
    Metrics {
        objects: objects.len(),
        views,
        empty_views: rs.iter().filter(|r| r.pairs.is_empty()).count(),
        fallback_views: rs.iter().filter(|r| r.fallback == Some(true) && !r.pairs.is_empty()).count(),
        pairs,
        gs_pairs: gs_n,
        fc: pct(count(&|p| p.outcome.fc), pairs),
        gs: pct(count(&|p| p.gs == Some(true)), gs_n),
        pc: pct(count(&|p| p.outcome.pc), pairs),
        coverage: (views > 0).then(|| 100.0 * rs.iter().map(|r| r.coverage()).sum::<f64>() / views as f64),
        fc_free: pct(count(&|p| p.outcome.fc && !p.outcome.pc), pairs),
        scene_success: (views > 0).then(|| {
            let share = |r: &ViewRecord| {
                let good = r.pairs.iter().filter(|p| p.outcome.fc && !p.outcome.pc).count();
                if r.pairs.is_empty() {
                    0.0
                } else {
                    good as f64 / r.pairs.len() as f64
                }
            };
            100.0 * rs.iter().map(|r| share(r)).sum::<f64>() / views as f64
        }),
        latency_s: if views > 0 { rs.iter().map(|r| r.latency_s).sum::<f64>() / views as f64 } else { 0.0 },
        wall_s: rs.iter().map(|r| r.latency_s + r.score_s).sum(),
        contact_seen: contact_summary(rs, true),
        contact_hidden: contact_summary(rs, false),
    }
}

/// One table row.
#[derive(Clone, Debug, Serialize)]
pub struct Row {
    /// Method name.
    pub method: String,
    /// Metrics, `None` when not available.
    pub metrics: Option<Metrics>,
    /// Why not available / notes.
    pub note: Option<String>,
    /// Per category.
    pub per_category: BTreeMap<String, Metrics>,
    /// Device(s) the method ran on.
    pub device: String,
    /// The paper's numbers for this row, if any.
    pub paper: Option<[f64; 4]>,
}

/// Builds rows for `order` (methods absent from the records get `missing`'s note).
pub fn rows(records: &[ViewRecord], order: &[String], missing: &BTreeMap<String, String>) -> Vec<Row> {
    let mut names: Vec<String> = order.to_vec();
    for r in records {
        if !names.contains(&r.method) {
            names.push(r.method.clone());
        }
    }
    names
        .into_iter()
        .map(|m| {
            let rs: Vec<&ViewRecord> = records.iter().filter(|r| r.method == m).collect();
            let paper = PAPER.iter().find(|p| p.0 == m).map(|p| p.1);
            if rs.is_empty() {
                return Row {
                    method: m.clone(),
                    metrics: None,
                    note: Some(missing.get(&m).cloned().unwrap_or_else(|| "not run".into())),
                    per_category: BTreeMap::new(),
                    device: String::new(),
                    paper,
                };
            }
            let cats: BTreeSet<&str> = rs.iter().map(|r| r.category.as_str()).collect();
            let per_category = cats
                .into_iter()
                .map(|c| (c.to_string(), metrics(&rs.iter().copied().filter(|r| r.category == c).collect::<Vec<_>>())))
                .collect();
            let devices: BTreeSet<&str> = rs.iter().map(|r| r.device.as_str()).collect();
            Row {
                method: m.clone(),
                metrics: Some(metrics(&rs)),
                note: missing.get(&m).cloned(),
                per_category,
                device: devices.into_iter().collect::<Vec<_>>().join("; "),
                paper,
            }
        })
        .collect()
}

fn f(v: Option<f64>) -> String {
    v.map_or("–".into(), |x| format!("{x:.2}"))
}

fn metric_cells(m: &Metrics) -> String {
    format!(
        "| {} | {} | {} | {} | {} | {} | {} | {} / {}{} | {} | {} | {:.2} | {:.0} |",
        f(m.fc),
        f(m.gs),
        f(m.pc),
        f(m.coverage),
        f(m.fc_free),
        f(m.scene_success),
        m.objects,
        m.views,
        m.empty_views,
        if m.fallback_views > 0 { format!(" ({} unrefined fallback)", m.fallback_views) } else { String::new() },
        m.pairs,
        m.gs_pairs,
        m.latency_s,
        m.wall_s
    )
}

const HEAD: &str =
    "| FC%↑ | GS%↑ | PC%↓ | Cov.↑ | FC∧¬PC % | scene succ. % | objects | views / empty | pairs | GS pairs | latency s/view | wall s |";
const RULE: &str = "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|";

/// The markdown tables: main (Table 1 layout), ablations (Table 2 layout),
/// per-category breakdowns.
pub fn markdown(rows: &[Row], table1: &[String], table2: &[String], title: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "{title}\n");
    let table = |s: &mut String, names: &[String], caption: &str| {
        let _ = writeln!(s, "**{caption}**\n");
        let _ = writeln!(s, "| Method {HEAD} paper FC / GS / PC / Cov. |");
        let _ = writeln!(s, "{RULE}---|");
        for n in names {
            let Some(r) = rows.iter().find(|r| &r.method == n) else { continue };
            if r.metrics.is_none() && r.paper.is_none() && r.note.is_none() {
                continue;
            }
            let paper = r.paper.map_or("–".into(), |p| format!("{:.2} / {:.2} / {:.2} / {:.2}", p[0], p[1], p[2], p[3]));
            match &r.metrics {
                Some(m) => {
                    let _ = writeln!(s, "| {} {} {} |", r.method, metric_cells(m), paper);
                }
                None => {
                    let _ = writeln!(s, "| {} | {} | | | | | | | | | | | | {} |", r.method, r.note.clone().unwrap_or_default(), paper);
                }
            }
        }
        let _ = writeln!(s);
    };
    table(&mut s, table1, "Table 1 layout — this project's rows, on the split the title names (the paper's column is DG16M's test split)");
    let _ = writeln!(
        s,
        "Paper, Table 1 baselines on DG16M (not re-run here): {}\n",
        PAPER_BASELINES
            .iter()
            .map(|(n, p)| format!("{n} {:.2} / {:.2} / {:.2} / {:.2}", p[0], p[1], p[2], p[3]))
            .collect::<Vec<_>>()
            .join("; ")
    );
    table(&mut s, table2, "Table 2 layout — ablations");
    let others: Vec<String> =
        rows.iter().filter(|r| !table1.contains(&r.method) && !table2.contains(&r.method)).map(|r| r.method.clone()).collect();
    if !others.is_empty() {
        table(&mut s, &others, "Other rows (diagnostics, not in the paper)");
    }
    let _ = writeln!(s, "**Per category** (FC / GS / PC / coverage %, views)\n");
    let cats: BTreeSet<&str> = rows.iter().flat_map(|r| r.per_category.keys().map(|k| k.as_str())).collect();
    let names: Vec<&Row> = rows.iter().filter(|r| r.metrics.is_some()).collect();
    let _ = writeln!(s, "| category | {} |", names.iter().map(|r| r.method.as_str()).collect::<Vec<_>>().join(" | "));
    let _ = writeln!(s, "|---|{}", "---|".repeat(names.len()));
    for c in cats {
        let cells: Vec<String> = names
            .iter()
            .map(|r| match r.per_category.get(c) {
                Some(m) => format!("{} / {} / {} / {} ({})", f(m.fc), f(m.gs), f(m.pc), f(m.coverage), m.views),
                None => "–".into(),
            })
            .collect();
        let _ = writeln!(s, "| {c} | {} |", cells.join(" | "));
    }
    let _ = writeln!(s, "\nDevices: {}", names.iter().map(|r| format!("{}: {}", r.method, r.device)).collect::<Vec<_>>().join("; "));
    s
}
