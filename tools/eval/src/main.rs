//! `partialbigrasp-eval`: `run` (a method on a split → JSONL, resumable),
//! `table` (JSONL runs → markdown + JSON tables), `draw` (a view's pairs
//! coloured by outcome → PNG), `meshes` (real OBJ/STL meshes: render views
//! as the generator does, run and score).
//!
//! Clap parsing and dispatch only: each subcommand is a file of [`cmd`].

mod cmd;

use anyhow::Result;
use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(name = "partialbigrasp-eval", about = "FC%, GS%, PC% and coverage on the true objects (SPEC §9)")]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Run a method on every view of a split and score it (appends to --out, skips views already there).
    Run(cmd::run::Args),
    /// The pairing ceiling: every pair of each view's candidate grasps (refine none,
    /// validation off, all pairs kept) scored on the true object, against the
    /// critic's ranking (appends to --out, skips views already there; prints the table).
    Ceiling(cmd::ceiling::Args),
    /// The global occupancy on a grid over each view's scene cube, for studying
    /// centre-of-mass estimates: `FILE` gets `grid³` little-endian f32 logits per
    /// view (x fastest), `FILE.jsonl` one line per view (object, category, view,
    /// true centre of mass, the grid's centre and size, the cloud's mean and bounds).
    Occupancy(cmd::occupancy::Args),
    /// Aggregate JSONL runs into tables (markdown + JSON).
    Table(cmd::table::Args),
    /// Real meshes (OBJ / STL, watertight): render views as the generator does, run a method, score it.
    Meshes(cmd::meshes::Args),
    /// Re-apply the occupancy validation offline over a grid of thresholds to
    /// runs made without it (`--set max_outer_occ=1.01 --set min_inner_occ=-1
    /// --set max_cloud_hits=null --set n_pairs_out=POOL`, POOL = every pair the
    /// engine validates: `physics.k_pairs` with learned pairing), and pick the pair that maximises scene
    /// success (see `sweep.rs`). Run it on the val split, never on test.
    Sweep(cmd::sweep::Args),
    /// Draw a view's predicted pairs coloured by outcome.
    Draw(cmd::draw::Args),
    /// Print the effective inference settings of `run` (after --refine and --set) as JSON, and exit.
    Settings(cmd::settings::Args),
}

fn main() -> Result<()> {
    match Cli::parse().cmd {
        Cmd::Run(a) => cmd::run::run(a),
        Cmd::Meshes(a) => cmd::meshes::run(a),
        Cmd::Ceiling(a) => cmd::ceiling::run(a),
        Cmd::Occupancy(a) => cmd::occupancy::run(a),
        Cmd::Table(a) => cmd::table::run(a),
        Cmd::Sweep(a) => cmd::sweep::run(a),
        Cmd::Draw(a) => cmd::draw::run(a),
        Cmd::Settings(a) => cmd::settings::run(a),
    }
}
