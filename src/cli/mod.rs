//! The `biped` command line: `model` (cross-check the dynamics), `run` (a walk, its summary,
//! trace and figures), `link` (a share link), `params` and `sweep` (robustness maps), and the
//! analyses `push-recovery`, `stability` and `ground`, and the auto-tune `tune` with its
//! `score`.
//!
//! Errors never panic: every failure is reported as one line on stderr with exit code 2
//! ([`CliError`]); a closed stdout ends a command quietly (exit 141, as a Unix tool killed by
//! SIGPIPE); outputs are written whole or not at all ([`output`]).

mod error;
mod ground_cmd;
mod link_cmd;
mod merge_cmd;
mod model_cmd;
pub mod ordered;
pub mod output;
pub mod params_cmd;
mod preset_arg;
mod push_cmd;
mod run_cmd;
mod score_cmd;
mod stability_cmd;
mod sweep_cmd;
mod sweep_files;
mod tune_cmd;

pub use error::{CliError, ShardProblem};

/// Where `serve` puts the app; links default to it.
pub use crate::DEFAULT_BASE_URL;

use clap::{Parser, Subcommand};

/// Compliant biped walking on uneven terrain (paper reproduction and tuner).
#[derive(Parser, Debug)]
#[command(name = "biped", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Print M(q), C(q,q̇)q̇ + G(q), G(q), the joint and COM positions, the foot Jacobians and the
    /// energy of one state as JSON, for cross-checking the model against another tool.
    Model(model_cmd::ModelArgs),
    /// Walk: print a one-line JSON summary; with --out also write summary.json, trace.csv,
    /// steps.csv and the paper's Figures 5-11.
    Run(run_cmd::RunArgs),
    /// Print the share link of a preset (with --set overrides).
    Link(link_cmd::LinkArgs),
    /// List every parameter key with unit, range, default and meaning.
    Params(params_cmd::ParamsArgs),
    /// Robustness sweep over up to three parameters (all cores, or one shard of a cluster
    /// job): results.jsonl, cells.csv, map.png; `sweep merge` joins shard outputs.
    Sweep(sweep_cmd::SweepArgs),
    /// Push recovery: the largest forward and backward push at the torso survived at N phases
    /// of a settled step, by bisection; with --out, push.json and push.png.
    PushRecovery(push_cmd::PushArgs),
    /// Step-to-step stability at the middle support moment: fixed point, Floquet multipliers,
    /// 2-step cycle, gait sensitivity norm, basin; on rough terrain the step-to-step spread.
    Stability(stability_cmd::StabilityArgs),
    /// The ground behind section 4's "< 2000 N": the whole table over K_n × D_n with each
    /// ground's static penetration, damping ratio and landing restitution.
    Ground(ground_cmd::GroundArgs),
    /// Auto-tune: CMA-ES over free parameters for an objective (all cores, or step by step
    /// from a state file for a cluster engine: init, ask, eval, tell).
    Tune(tune_cmd::TuneArgs),
    /// An auto-tune objective's score of one preset, with its held-out split.
    Score(score_cmd::ScoreArgs),
}

/// Prints an analysis command's one JSON object: `json` with the files it wrote (when it wrote
/// any) and its wall time.
pub(crate) fn print_report(
    mut json: serde_json::Value,
    files: Option<Vec<String>>,
    t0: std::time::Instant,
) -> Result<(), CliError> {
    if let Some(o) = json.as_object_mut() {
        if let Some(f) = files {
            o.insert("files".into(), f.into());
        }
        o.insert("wall_s".into(), t0.elapsed().as_secs_f64().into());
    }
    output::print_json(&json)
}

/// A line on stderr that is not an error (`biped: notice: …`); lost, not a panic, if stderr
/// is gone.
pub(crate) fn notice(message: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stderr(), "biped: notice: {message}");
}

/// The threads `--jobs` asks for: every core by default, at most every core (more would only
/// cost memory and start-up time; a larger value is clamped with a notice).
pub(crate) fn jobs(asked: Option<usize>) -> Result<usize, CliError> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    match asked {
        Some(0) => Err(CliError::flag("--jobs", "N = 0: give at least one thread")),
        Some(n) if n > cores => {
            notice(&format!(
                "--jobs {n} is more than the {cores} cores here: using {cores}"
            ));
            Ok(cores)
        }
        Some(n) => Ok(n),
        None => Ok(cores),
    }
}

/// A rayon pool of [`jobs`] threads.
pub(crate) fn thread_pool(asked: Option<usize>) -> Result<rayon::ThreadPool, CliError> {
    let jobs = jobs(asked)?;
    rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|source| CliError::Threads { jobs, source })
}

/// Exit code of a command whose stdout reader went away: what a shell reports for a Unix tool
/// killed by SIGPIPE (128 + 13).
pub const EXIT_PIPE_CLOSED: i32 = 141;

/// Runs the command line; returns the process exit code.
pub fn main() -> i32 {
    std::panic::set_hook(Box::new(|info| {
        // Last resort: a bug must still give one readable line, not a backtrace.
        let msg = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown".into());
        error_line(&format!("internal error: {msg} (please report this)"));
    }));
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            use clap::error::ErrorKind;
            match e.kind() {
                ErrorKind::DisplayHelp | ErrorKind::DisplayVersion => {
                    return match e.print() {
                        Err(io) if io.kind() == std::io::ErrorKind::BrokenPipe => EXIT_PIPE_CLOSED,
                        Err(io) => {
                            error_line(&CliError::Stdout(io).to_string());
                            2
                        }
                        Ok(()) => 0,
                    };
                }
                ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
                    let _ = e.print();
                    return 2;
                }
                _ => {
                    // clap's message up to its usage block, on one line.
                    let text = e.render().to_string();
                    let head: Vec<&str> = text
                        .lines()
                        .take_while(|l| !l.trim().is_empty() && !l.starts_with("Usage"))
                        .map(str::trim)
                        .collect();
                    let line = head.join(" ");
                    let line = line.trim_start_matches("error: ");
                    error_line(&format!("{line} (see biped --help)"));
                    return 2;
                }
            }
        }
    };
    let result = match cli.command {
        Command::Model(a) => model_cmd::run(a),
        Command::Run(a) => run_cmd::run(a),
        Command::Link(a) => link_cmd::run(a),
        Command::Params(a) => params_cmd::run(a),
        Command::Sweep(a) => sweep_cmd::run(a),
        Command::PushRecovery(a) => push_cmd::run(a),
        Command::Stability(a) => stability_cmd::run(a),
        Command::Ground(a) => ground_cmd::run(a),
        Command::Tune(a) => tune_cmd::run(a),
        Command::Score(a) => score_cmd::run(a),
    };
    match result {
        Ok(()) => 0,
        Err(CliError::StdoutClosed) => EXIT_PIPE_CLOSED,
        Err(e) => {
            for line in e.to_string().lines() {
                error_line(line);
            }
            2
        }
    }
}

/// One line on stderr after `biped: ` (nothing, rather than a panic, if stderr is gone).
fn error_line(line: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stderr(), "biped: {line}");
}
