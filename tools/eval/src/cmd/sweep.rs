//! `sweep`: the occupancy (and cloud) validation re-applied offline over a
//! grid of thresholds.

use anyhow::{bail, Result};
use partialbigrasp_eval::run::{read_records, ViewRecord};
use partialbigrasp_eval::sweep;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// JSONL runs (their pairs must carry `occ`).
    #[arg(long, num_args = 1.., required = true)]
    runs: Vec<PathBuf>,
    /// Pairs the engine would output after validation.
    #[arg(long, default_value_t = 100)]
    n_out: usize,
    /// Also re-apply the cloud check: keep a pair only if each gripper holds at most
    /// this many observed points (from the counts the runs record; for runs made
    /// with `--set max_cloud_hits=null`)
    #[arg(long)]
    max_cloud_hits: Option<usize>,
    /// Validate at the unrefined poses too (`validate_unrefined = true`): validation-off
    /// `refine none` runs of the same views, joined to `--runs` (refined) by contact
    /// indices; the choice then needs issue 11's goals met (sweep.rs, `sweep_both`)
    #[arg(long, num_args = 1..)]
    unrefined: Vec<PathBuf>,
    /// With --unrefined: a view with no pair kept at both poses gets the pairs kept
    /// at the unrefined poses (`fallback = unrefined`)
    #[arg(long)]
    fallback: bool,
    /// Output JSON (the grid and the choice).
    #[arg(long)]
    out: Option<PathBuf>,
}

pub fn run(a: Args) -> Result<()> {
    let Args { runs, n_out, max_cloud_hits, unrefined, fallback, out } = a;
    let read = |files: &[PathBuf]| -> Result<Vec<ViewRecord>> {
        let mut recs = Vec::new();
        for r in files {
            recs.extend(read_records(r)?);
        }
        Ok(recs)
    };
    let recs = read(&runs)?;
    let res = if unrefined.is_empty() {
        if fallback {
            bail!("--fallback needs --unrefined (the refine-none runs the fallback's pairs come from)");
        }
        sweep::sweep(&recs, &sweep::default_grid(), n_out, max_cloud_hits)?
    } else {
        sweep::sweep_both(&recs, &read(&unrefined)?, &sweep::default_grid(), n_out, max_cloud_hits, fallback)?
    };
    print!("{}", sweep::markdown(&res));
    if let Some(o) = out {
        std::fs::write(&o, serde_json::to_string_pretty(&res)?)?;
    }
    Ok(())
}
