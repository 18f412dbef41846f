//! `partialbigrasp` command line: `info`, `grasp`, `bench`, `random-weights`.
//! Built with the `cli` feature (on by default); the library needs neither clap nor anyhow.
use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};
use partialbigrasp::model::weights::{random_weights, write_model_dir};
use partialbigrasp::Config;

/// `println!` that never panics: once stdout is closed (`… | head`), the rest
/// of the output is dropped and the command goes on, so every file it was
/// asked to write is still written ([`out_line`]).
macro_rules! outln {
    ($($t:tt)*) => {
        $crate::out_line(format_args!($($t)*))
    };
}

mod args;
mod bench;
mod grasp;
mod info;

#[derive(Parser)]
#[command(name = "partialbigrasp", version, about = "Bimanual grasp pairs from one partial view (wgpu engine)")]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Adapters found, the one chosen, its backend and limits, and whether the CPU path would run.
    Info,
    /// Grasp pairs for one scene: a cloud file, an RGB-D triple, or the shipped demo.
    Grasp(grasp::GraspArgs),
    /// Throughput: per-stage time and work, latency percentiles, the CPU-path ratio.
    Bench(bench::BenchArgs),
    /// Write a random-but-valid model directory (config.json + model.safetensors).
    RandomWeights {
        /// `small`, `sharp`, `paper`, or a config.json path.
        #[arg(long, default_value = "small")]
        config: String,
        /// Seed.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
    },
    /// Print the effective inference settings (the model's config.json after the
    /// flags and every --set, as `grasp` would use them) as JSON, and exit.
    Settings(SettingsArgs),
    /// Print the JSON Schema of the grasps JSON (`--out`), derived from the
    /// output types; committed as docs/grasps.schema.json.
    Schema,
}

/// Mesa's GL and Vulkan drivers complain on stderr ("XDG_RUNTIME_DIR is
/// invalid or not set") when the variable is missing, as it is in containers
/// and CI. Give the process a private runtime directory (mode 0700) then,
/// before any adapter is opened; a valid one set by the session is kept.
#[derive(clap::Args)]
struct SettingsArgs {
    #[command(flatten)]
    common: args::Common,
}

fn quiet_runtime_dir() {
    let ok = std::env::var_os("XDG_RUNTIME_DIR").is_some_and(|d| std::path::Path::new(&d).is_dir());
    if ok {
        return;
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::{MetadataExt, PermissionsExt};
        let uid = std::fs::metadata("/proc/self").map(|m| m.uid()).unwrap_or(0);
        let dir = std::env::temp_dir().join(format!("partialbigrasp-runtime-{uid}"));
        if std::fs::create_dir_all(&dir).is_ok() && std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o700)).is_ok() {
            // single-threaded here: nothing else reads the environment yet
            std::env::set_var("XDG_RUNTIME_DIR", &dir);
        }
    }
}

fn main() {
    quiet_runtime_dir();
    let cli = match Cli::from_arg_matches(&with_shipped_defaults(Cli::command()).get_matches()) {
        Ok(c) => c,
        Err(e) => e.exit(),
    };
    let r = match cli.cmd {
        Cmd::Info => info::info(),
        Cmd::Grasp(a) => grasp::grasp(a),
        Cmd::Bench(a) => bench::bench(a),
        Cmd::RandomWeights { config, seed, out } => random(&config, seed, &out),
        Cmd::Settings(a) => settings(&a),
        Cmd::Schema => serde_json::to_string_pretty(&partialbigrasp::io::output::json_schema())
            .map_err(anyhow::Error::from)
            .and_then(|s| print_doc(&s)),
    };
    if let Err(e) = r {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}

/// The shipped model's config (`weights/default/config.json`), for `--help`.
const SHIPPED_CONFIG: &str = include_str!("../../../weights/default/config.json");

/// Every flag whose help names its setting (`` [`key`] ``) also shows the
/// shipped model's value of it, read from the shipped config: `--help` and
/// the config cannot disagree.
fn with_shipped_defaults(cmd: clap::Command) -> clap::Command {
    let Ok(cfg) = serde_json::from_str::<Config>(SHIPPED_CONFIG) else { return cmd };
    let Ok(doc) = serde_json::to_value(&cfg.inference) else { return cmd };
    let shipped = |help: &str| -> Option<String> {
        let key = help.rsplit_once("[`")?.1.split_once("`]")?.0;
        let v = partialbigrasp::model::overrides::value_at(&doc, key)?;
        Some(match v {
            serde_json::Value::String(s) => s.clone(),
            serde_json::Value::Null => "off".into(),
            // f32 settings: their shortest f32 form (0.8, not 0.800000011920929)
            serde_json::Value::Number(n) if n.is_f64() => (n.as_f64().unwrap_or(0.0) as f32).to_string(),
            other => other.to_string(),
        })
    };
    let mut cmd = cmd;
    for sub in cmd.get_subcommands_mut() {
        let mut s = std::mem::take(sub);
        let ids: Vec<(String, String)> = s
            .get_arguments()
            .filter_map(|a| {
                let help = a.get_help()?.to_string();
                shipped(&help)
                    .map(|v| (a.get_id().to_string(), format!("{}; shipped: {v}]", help.trim_end_matches('.').trim_end_matches(']'))))
            })
            .collect();
        for (id, help) in ids {
            s = s.mut_arg(id, |a| a.help(help));
        }
        *sub = s;
    }
    cmd
}

fn settings(a: &SettingsArgs) -> anyhow::Result<()> {
    let (cfg, _) = args::model(&a.common)?;
    let o = args::options(&cfg, &a.common)?;
    print_doc(&serde_json::to_string_pretty(&o)?)
}

/// A document on stdout; a reader that closed the pipe early (`| head`) is not an error.
fn print_doc(s: &str) -> anyhow::Result<()> {
    out_line(format_args!("{s}"));
    Ok(())
}

/// Set once a write to stdout has failed: later lines are dropped.
static STDOUT_GONE: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// One line to stdout. A closed pipe ends the printing quietly; any other
/// write error is said once on stderr; the command itself carries on.
fn out_line(a: std::fmt::Arguments) {
    use std::io::Write;
    use std::sync::atomic::Ordering;
    if STDOUT_GONE.load(Ordering::Relaxed) {
        return;
    }
    if let Err(e) = writeln!(std::io::stdout(), "{a}") {
        STDOUT_GONE.store(true, Ordering::Relaxed);
        if e.kind() != std::io::ErrorKind::BrokenPipe {
            eprintln!("partialbigrasp: stdout: {e}; the rest of the output is dropped");
        }
    }
}

fn random(config: &str, seed: u64, out: &Path) -> anyhow::Result<()> {
    let cfg = match Config::named(config) {
        Some(c) => c,
        None => serde_json::from_str(&std::fs::read_to_string(config).with_context(|| format!("reading {config}"))?)
            .with_context(|| format!("parsing {config}"))?,
    };
    cfg.validate().map_err(anyhow::Error::msg)?;
    write_model_dir(out, &cfg, &random_weights(&cfg, seed))?;
    outln!("wrote random (untrained) weights for config '{}' to {}", cfg.name, out.display());
    Ok(())
}
