//! `onedemo`: the command line of One-Demonstration Imitation Learning.
//!
//! Errors are printed as one line on stderr with a non-zero exit status.

mod cmd;

/// mimalloc keeps freed memory for reuse; glibc's malloc hands each
/// multi-megabyte tensor of an encoder pass back to the kernel and
/// page-faults it in again on the next one (a third of the encoder's time,
/// docs/benchmarks.md).
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// One-Demonstration Imitation Learning: imitate an expert from a single
/// demonstration given only at test time.
#[derive(Parser)]
#[command(name = "onedemo", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Train One-Demo (Algorithm 1) on one env and seed; evaluate it and the baselines by docs/evaluation.md's protocol.
    Train(cmd::train::Args),
    /// Imitate a demonstration: encode it with a trained run and roll out π(s, z_demo).
    Imitate(cmd::imitate::Args),
    /// Re-evaluate a run's checkpoint (optionally with several demos per episode).
    Eval(cmd::eval::Args),
    /// Run a configuration over several seeds in parallel, or a manifest of experiments (--manifest, shardable); write results tables (mean ± 95% CI) and plots.
    Experiment(cmd::experiment::Args),
    /// Merge the runs of a manifest (any number of shard directories) into its tables and curves.
    Report(cmd::report::Args),
    /// List the registered environments: ids, backends, sizes, horizon, metric.
    Envs(cmd::envs::Args),
    /// Record expert demonstrations of an env into a directory.
    Demo(cmd::demo::Args),
    /// Roll out the random or the expert policy and print the metric's statistics.
    Rollout(cmd::rollout::Args),
    /// Train SAC on an env's true reward (the RL baseline), with evaluation, checkpoints and resume.
    Rl(cmd::rl::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    init_logging();
    // SIGINT/SIGTERM: finish the unit, write a checkpoint, exit 130/143.
    if let Err(e) = onedemo_train::training::stop::install() {
        eprintln!("warning: signal handlers not installed ({e}): Ctrl-C ends the process at once");
    }
    let result = match cli.command {
        Command::Train(a) => cmd::train::run(a),
        Command::Imitate(a) => cmd::imitate::run(a),
        Command::Eval(a) => cmd::eval::run(a),
        Command::Experiment(a) => cmd::experiment::run(a),
        Command::Report(a) => cmd::report::run(a),
        Command::Envs(a) => cmd::envs::run(a),
        Command::Demo(a) => cmd::demo::run(a),
        Command::Rollout(a) => cmd::rollout::run(a),
        Command::Rl(a) => cmd::rl::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => match interrupted_by(&e) {
            // Stopped on request, with a checkpoint: the shell's 128 + signal.
            Some(signal) => {
                eprintln!("stopped: {}", one_line(&e));
                ExitCode::from(onedemo_train::training::stop::exit_status(signal))
            }
            None => {
                eprintln!("error: {}", one_line(&e));
                ExitCode::FAILURE
            }
        },
    }
}

/// The signal that stopped a run, when that is what `e` is.
fn interrupted_by(e: &anyhow::Error) -> Option<&'static str> {
    use onedemo_train::error::RunError;
    e.chain().find_map(|c| match c.downcast_ref() {
        Some(RunError::Interrupted { signal, .. } | RunError::NotStarted { signal }) => {
            Some(*signal)
        }
        _ => None,
    })
}

/// The error and its causes on one line, no backtrace; a cause whose text
/// its parent already shows (errors that print their source) is not
/// repeated.
fn one_line(e: &anyhow::Error) -> String {
    let mut line = String::new();
    for cause in e.chain() {
        let text = cause.to_string();
        if !line.contains(&text) {
            if !line.is_empty() {
                line.push_str(": ");
            }
            line.push_str(&text);
        }
    }
    line.replace('\n', " ")
}

/// `tracing` logs on stderr; the level from `ONEDEMO_LOG` (error, warn,
/// info, debug, trace; default warn).
fn init_logging() {
    let level = std::env::var("ONEDEMO_LOG")
        .ok()
        .and_then(|v| v.parse::<tracing_subscriber::filter::LevelFilter>().ok())
        .unwrap_or(tracing_subscriber::filter::LevelFilter::WARN);
    let _ = tracing_subscriber::fmt()
        .with_writer(std::io::stderr)
        .with_max_level(level)
        .try_init();
}
