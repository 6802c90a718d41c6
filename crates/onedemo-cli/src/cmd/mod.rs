//! One file per subcommand.

pub mod demo;
pub mod envs;
pub mod eval;
pub mod experiment;
pub mod imitate;
pub mod rl;
pub mod rollout;
pub mod train;

use anyhow::Context as _;
use onedemo_core::env::Backend;
use onedemo_train::run_dir::RunDir;
use onedemo_train::training::{Start, Training, train};

/// Parses a `--backend` value.
pub fn parse_backend(s: &str) -> Result<Backend, String> {
    Backend::from_name(s).ok_or_else(|| format!("unknown backend `{s}` (rapier, analytic, mujoco)"))
}

/// A bar with ETA on a terminal; hidden (callers print plain lines instead)
/// otherwise.
pub fn progress_bar(total: u64, at: u64, unit: &str) -> indicatif::ProgressBar {
    use std::io::IsTerminal as _;
    if !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(total);
    restyle(&bar, unit);
    bar.set_position(at);
    bar
}

/// The bar's template with `unit` after the count.
fn restyle(bar: &indicatif::ProgressBar, unit: &str) {
    if let Ok(style) = indicatif::ProgressStyle::with_template(&format!(
        "{{bar:40}} {{pos}}/{{len}} {unit}  {{msg}}  ETA {{eta}}"
    )) {
        bar.set_style(style);
    }
}

/// Prints a line above the bar, or plainly when there is none.
pub fn say(bar: &indicatif::ProgressBar, line: &str) {
    if bar.is_hidden() {
        println!("{line}");
    } else {
        bar.println(line);
    }
}

/// Drives any [`Training`] in `dir` with a progress bar and a line per
/// evaluation (the one driver behind `train` and `rl`).
pub fn drive<T: Training>(dir: &RunDir, start: Start<T::Config>) -> anyhow::Result<T> {
    let bar = progress_bar(0, 0, "");
    let mut unit = "";
    let run = train(dir, start, &mut |run: &T, evaluated| {
        let p = run.progress();
        if unit != p.unit {
            unit = p.unit;
            restyle(&bar, unit);
        }
        bar.set_length(p.total);
        bar.set_position(p.done);
        bar.set_message(format!("{} env steps", p.env_steps));
        if let Some(line) = run.evaluation_line().filter(|_| evaluated) {
            say(&bar, &line);
        }
    })
    .with_context(|| format!("run {}", dir.root.display()))?;
    bar.finish_and_clear();
    Ok(run)
}
