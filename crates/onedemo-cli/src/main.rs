//! `onedemo`: the command line of One-Demonstration Imitation Learning.
//!
//! Errors are printed as one line on stderr with a non-zero exit status.

mod cmd;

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
    let result = match cli.command {
        Command::Envs(a) => cmd::envs::run(a),
        Command::Demo(a) => cmd::demo::run(a),
        Command::Rollout(a) => cmd::rollout::run(a),
        Command::Rl(a) => cmd::rl::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // One line: the error and its causes, no backtrace.
            eprintln!("error: {}", format!("{e:#}").replace('\n', " "));
            ExitCode::FAILURE
        }
    }
}
