//! The campaign's val curve (`OUT/logs/curve.csv`): one row per evaluation
//! during training, against views seen, wall time and process CPU-hours, with
//! every field of [`Metrics`] (the contact-geometry metric included) as a
//! column. `tools/train/plot_campaign.py` draws it.

use std::io::Write;
use std::path::Path;

use anyhow::{Context, Result};

use crate::metrics::Metrics;
use crate::train::checkpoint::State;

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
/// empty). Columns go by name: when this build writes columns the file lacks
/// (or lacks some it has), the file is rewritten under the union of both, with
/// `nan` where a row has no value, so a campaign's curve survives a build that
/// adds a metric.
pub fn append(csv: &Path, st: &State, batch: usize, eval_s: f64, m: &Metrics) -> Result<()> {
    let fields = metric_fields(m)?;
    let s = st.stage.clamp(1, 3) - 1;
    let mut row: Vec<(String, String)> = vec![
        ("stage".into(), st.stage.to_string()),
        ("step".into(), st.step.to_string()),
        ("views_seen".into(), (st.step * batch).to_string()),
        ("wall_s".into(), format!("{:.1}", st.seconds[s])),
        ("cpu_hours".into(), format!("{:.4}", st.cpu_seconds[s] / 3600.0)),
        ("eval_s".into(), format!("{eval_s:.1}")),
    ];
    debug_assert_eq!(row.iter().map(|r| r.0.as_str()).collect::<Vec<_>>(), HEAD);
    row.extend(fields.iter().map(|(k, v)| (k.clone(), if v.is_finite() { format!("{v:.6}") } else { "nan".into() })));
    let mine: Vec<String> = row.iter().map(|r| r.0.clone()).collect();
    let existing = std::fs::read_to_string(csv).unwrap_or_default();
    let mut lines = existing.lines();
    let old: Vec<String> = lines.next().map(|h| h.split(',').map(String::from).collect()).unwrap_or_default();
    if !old.is_empty() && old != mine {
        let mut union = mine.clone();
        union.extend(old.iter().filter(|c| !mine.contains(c)).cloned());
        let mut out = union.join(",") + "\n";
        for l in lines.filter(|l| !l.is_empty()) {
            let vals: Vec<&str> = l.split(',').collect();
            let cell = |c: &String| old.iter().position(|o| o == c).and_then(|i| vals.get(i).copied()).unwrap_or("nan");
            out += &(union.iter().map(cell).collect::<Vec<_>>().join(",") + "\n");
        }
        let new_cells: Vec<&str> = union.iter().map(|c| row.iter().find(|r| &r.0 == c).map_or("nan", |r| r.1.as_str())).collect();
        out += &(new_cells.join(",") + "\n");
        let tmp = csv.with_extension("csv.tmp");
        std::fs::write(&tmp, out)?;
        return std::fs::rename(&tmp, csv).with_context(|| format!("rewriting {}", csv.display()));
    }
    let mut f = std::fs::OpenOptions::new().create(true).append(true).open(csv).with_context(|| format!("opening {}", csv.display()))?;
    if old.is_empty() {
        writeln!(f, "{}", mine.join(","))?;
    }
    writeln!(f, "{}", row.iter().map(|r| r.1.as_str()).collect::<Vec<_>>().join(","))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_append_under_one_header_and_a_changed_layout_is_merged_by_name() {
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
        // a file from a build with other columns: merged by name, missing cells nan, nothing lost
        std::fs::write(&p, "stage,step,views_seen,old_metric\n1,5,20,0.25\n").unwrap();
        append(&p, &st, 4, 1.5, &m).unwrap();
        let text = std::fs::read_to_string(&p).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 3, "{text}");
        let head: Vec<&str> = lines[0].split(',').collect();
        assert!(head.starts_with(&["stage", "step", "views_seen", "wall_s"]) && head.last() == Some(&"old_metric"), "{head:?}");
        let cell = |line: &str, name: &str| line.split(',').nth(head.iter().position(|h| *h == name).unwrap()).unwrap().to_string();
        assert_eq!(
            (cell(lines[1], "step"), cell(lines[1], "old_metric"), cell(lines[1], "occ_iou_global")),
            ("5".into(), "0.25".into(), "nan".into())
        );
        assert_eq!(
            (cell(lines[2], "step"), cell(lines[2], "old_metric"), cell(lines[2], "occ_iou_global")),
            ("10".into(), "nan".into(), "0.500000".into())
        );
        let _ = std::fs::remove_file(&p);
    }
}
