//! `draw`: a view's predicted pairs coloured by outcome.

use anyhow::{bail, Result};
use partialbigrasp_eval::data::{Dataset, Object};
use partialbigrasp_eval::run::read_records;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    #[arg(long, default_value = "/work/data/partialbigrasp-v1")]
    data: PathBuf,
    /// JSONL run.
    #[arg(long)]
    run: PathBuf,
    #[arg(long)]
    object: String,
    #[arg(long, default_value_t = 0)]
    view: usize,
    /// Pairs drawn (best first).
    #[arg(long, default_value_t = 20)]
    pairs: usize,
    #[arg(long)]
    out: PathBuf,
}

pub fn run(a: Args) -> Result<()> {
    let Args { data, run, object, view, pairs, out } = a;
    let ds = Dataset::open(&data)?;
    let recs = read_records(&run)?;
    let Some(rec) = recs.iter().find(|r| r.object == object && r.view == view) else {
        bail!("{} has no record for {object} view {view}", run.display());
    };
    let obj: Object = ds.object(&object)?;
    partialbigrasp_eval::draw::draw(&ds.root.join("objects").join(&object), &obj, rec, pairs, &out)?;
    println!("{}", out.display());
    Ok(())
}
