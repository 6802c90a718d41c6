//! One file per subcommand.

pub mod demo;
pub mod envs;
pub mod eval;
pub mod experiment;
pub mod rl;
pub mod rollout;
pub mod train;

use onedemo_core::env::Backend;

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
    if let Ok(style) = indicatif::ProgressStyle::with_template(&format!(
        "{{bar:40}} {{pos}}/{{len}} {unit}  {{msg}}  ETA {{eta}}"
    )) {
        bar.set_style(style);
    }
    bar.set_position(at);
    bar
}

/// Prints a line above the bar, or plainly when there is none.
pub fn say(bar: &indicatif::ProgressBar, line: &str) {
    if bar.is_hidden() {
        println!("{line}");
    } else {
        bar.println(line);
    }
}
