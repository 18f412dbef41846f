//! `table`: JSONL runs aggregated into the markdown + JSON tables.

use anyhow::Result;
use partialbigrasp_eval::report;
use partialbigrasp_eval::run::read_records;
use std::collections::BTreeMap;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// JSONL files.
    #[arg(long, num_args = 1.., required = true)]
    runs: Vec<PathBuf>,
    /// Output directory (tables.md, tables.json).
    #[arg(long)]
    out: PathBuf,
    /// Notes for rows: "Name=note", e.g. "No Residual=not available (weights not trained)".
    #[arg(long)]
    note: Vec<String>,
    /// Heading line.
    #[arg(long, default_value = "## Results")]
    title: String,
    /// Only views `0..N` of each object (the same subset for every row).
    #[arg(long)]
    views_per_object: Option<usize>,
    /// Only the (object, view) scenes that every row evaluated (for partial runs).
    #[arg(long)]
    common: bool,
}

pub fn run(a: Args) -> Result<()> {
    let Args { runs, out, note, title, views_per_object, common } = a;
    let mut recs = Vec::new();
    for r in &runs {
        recs.extend(read_records(r)?);
    }
    if let Some(n) = views_per_object {
        recs.retain(|r| r.view < n);
    }
    if common {
        use std::collections::{BTreeSet, HashSet};
        let methods: BTreeSet<String> = recs.iter().map(|r| r.method.clone()).collect();
        let keys = |m: &String| recs.iter().filter(|r| &r.method == m).map(|r| (r.object.clone(), r.view)).collect::<HashSet<_>>();
        let mut it = methods.iter();
        if let Some(first) = it.next() {
            let shared = it.fold(keys(first), |acc, m| acc.intersection(&keys(m)).cloned().collect());
            recs.retain(|r| shared.contains(&(r.object.clone(), r.view)));
        }
    }
    let notes: BTreeMap<String, String> =
        note.iter().filter_map(|n| n.split_once('=').map(|(a, b)| (a.to_string(), b.to_string()))).collect();
    let t1: Vec<String> = ["Dataset labels (scorer check)", "Analytic baseline", "Ours"].map(String::from).to_vec();
    let t2: Vec<String> = ["No Refinement", "Global Refinement", "No Residual", "Ours"].map(String::from).to_vec();
    let mut order = t1.clone();
    order.extend(t2.iter().filter(|x| !t1.contains(x)).cloned());
    let rows = report::rows(&recs, &order, &notes);
    std::fs::create_dir_all(&out)?;
    let md = report::markdown(&rows, &t1, &t2, &title);
    std::fs::write(out.join("tables.md"), &md)?;
    let json = serde_json::json!({
        "rows": rows,
        "paper": report::PAPER.iter().map(|(n, v)| serde_json::json!({"method": n, "fc": v[0], "gs": v[1], "pc": v[2], "coverage": v[3]})).collect::<Vec<_>>(),
        "runs": runs.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
    });
    std::fs::write(out.join("tables.json"), serde_json::to_string_pretty(&json)?)?;
    print!("{md}");
    Ok(())
}
