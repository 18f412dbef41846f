//! The campaign's val curve (`OUT/logs/curve.csv`): one row per evaluation
//! during training, against views seen, wall time and process CPU-hours, with
//! every field of [`Metrics`] (the contact-geometry metric included) as a
//! column. `tools/train/plot_campaign.py` draws it.

use std::io::Write;
use std::path::Path;

use anyhow::{Context, Result};

use crate::metrics::Metrics;
use crate::train::State;

/// The columns before the metrics.
const HEAD: [&str; 6] = ["stage", "step", "views_seen", "wall_s", "cpu_hours", "eval_s"];

/// The metric columns, in [`Metrics`]' serialisation order.
fn metric_fields(m: &Metrics) -> Result<Vec<(String, f64)>> {
    let v = serde_json::to_value(m)?;
    let obj = v.as_object().context("metrics serialise to an object")?;
    // a NaN metric serialises as null: it stays a column (written "nan"), so every row has the same layout
    Ok(obj.iter().filter_map(|(k, x)| if x.is_null() { Some(f64::NAN) } else { x.as_f64() }.map(|f| (k.clone(), f))).collect())
}

/// Appends one evaluation to `csv` (with a header when the file is new or
/// empty). A header that differs from this row's columns is an error, so a
/// curve never mixes two layouts.
pub fn append(csv: &Path, st: &State, batch: usize, eval_s: f64, m: &Metrics) -> Result<()> {
    let fields = metric_fields(m)?;
    let head: Vec<String> = HEAD.iter().map(|s| s.to_string()).chain(fields.iter().map(|f| f.0.clone())).collect();
    let head = head.join(",");
    let existing = std::fs::read_to_string(csv).unwrap_or_default();
    if let Some(first) = existing.lines().next() {
        anyhow::ensure!(
            first == head,
            "{} has other columns than this build writes; move it aside (it keeps the earlier rows)\n  file:  {first}\n  build: {head}",
            csv.display()
        );
    }
    let mut f = std::fs::OpenOptions::new().create(true).append(true).open(csv).with_context(|| format!("opening {}", csv.display()))?;
    if existing.is_empty() {
        writeln!(f, "{head}")?;
    }
    let s = st.stage.clamp(1, 3) - 1;
    let views = st.step * batch;
    let vals: Vec<String> = fields.iter().map(|(_, v)| if v.is_finite() { format!("{v:.6}") } else { "nan".into() }).collect();
    writeln!(f, "{},{},{views},{:.1},{:.4},{eval_s:.1},{}", st.stage, st.step, st.seconds[s], st.cpu_seconds[s] / 3600.0, vals.join(","))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_append_under_one_header_and_a_changed_layout_is_refused() {
        let p = std::env::temp_dir().join(format!("pbg-curve-{}.csv", std::process::id()));
        let _ = std::fs::remove_file(&p);
        let st = State { stage: 1, step: 10, seconds: [12.0, 0.0, 0.0], cpu_seconds: [7200.0, 0.0, 0.0], ..State::default() };
        let m = Metrics { views: 3, occ_iou_global: 0.5, ..Metrics::default() };
        append(&p, &st, 4, 1.5, &m).unwrap();
        // a metric that is NaN in this row (no fingers measured) keeps its column
        let nan = Metrics { normal_deg_global_seen: f32::NAN, ..m.clone() };
        append(&p, &State { step: 20, ..st.clone() }, 4, 1.5, &nan).unwrap();
        let text = std::fs::read_to_string(&p).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 3, "{text}");
        assert!(lines[0].starts_with("stage,step,views_seen,wall_s,cpu_hours,eval_s,"), "{}", lines[0]);
        let head: Vec<&str> = lines[0].split(',').collect();
        let row: Vec<&str> = lines[2].split(',').collect();
        assert_eq!(head.len(), row.len());
        let col = |name: &str| row[head.iter().position(|h| *h == name).unwrap()];
        assert_eq!(col("views_seen"), "80");
        assert_eq!(col("cpu_hours"), "2.0000");
        assert_eq!(col("occ_iou_global"), "0.500000");
        assert_eq!(col("normal_deg_global_seen"), "nan");
        // another layout: refused, the file untouched
        std::fs::write(&p, "stage,step,other\n").unwrap();
        assert!(append(&p, &st, 4, 1.5, &m).is_err());
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "stage,step,other\n");
        let _ = std::fs::remove_file(&p);
    }
}
