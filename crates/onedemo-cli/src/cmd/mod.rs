//! One file per subcommand.

pub mod demo;
pub mod envs;
pub mod eval;
pub mod experiment;
pub mod imitate;
pub mod report;
pub mod rl;
pub mod rollout;
pub mod train;
pub mod video;

use onedemo_core::env::Backend;
use onedemo_train::run_dir::RunDir;
use onedemo_train::training::{Start, Training, train};

/// Parses a `--backend` value.
pub fn parse_backend(s: &str) -> Result<Backend, String> {
    Backend::from_name(s).ok_or_else(|| format!("unknown backend `{s}` (rapier, analytic, mujoco)"))
}

/// A flag value that goes into a TOML config: a non-negative integer that
/// TOML can hold (at most 2^63 − 1).
pub fn toml_u64(s: &str) -> Result<u64, String> {
    let v: u64 = s
        .parse()
        .map_err(|_| format!("`{s}` is not a non-negative integer"))?;
    if v > i64::MAX as u64 {
        return Err(format!(
            "{v} is larger than {} (configs are TOML, whose integers are signed 64-bit)",
            i64::MAX
        ));
    }
    Ok(v)
}

/// [`toml_u64`] as a count.
pub fn toml_usize(s: &str) -> Result<usize, String> {
    toml_u64(s).and_then(|v| usize::try_from(v).map_err(|e| e.to_string()))
}

/// Checks a count flag: at least 1 and at most `max` (a documented cap far
/// above any use: a larger number is a typo that would exhaust memory or
/// threads before any work is done).
pub fn check_count(flag: &str, n: usize, max: usize) -> anyhow::Result<()> {
    anyhow::ensure!(
        (1..=max).contains(&n),
        "{flag} {n} must be between 1 and {max}"
    );
    Ok(())
}

/// Checks that seeds `base`, `base + 1`, …, `base + n − 1` fit in a u64
/// (they would wrap silently otherwise); `flag` names the base's flag.
pub fn check_seed_range(flag: &str, base: u64, n: usize) -> anyhow::Result<()> {
    let last = u64::try_from(n.saturating_sub(1))
        .ok()
        .and_then(|k| base.checked_add(k));
    anyhow::ensure!(
        last.is_some(),
        "{flag} {base} with {n} episodes runs past the largest seed ({})",
        u64::MAX
    );
    Ok(())
}

/// The checkpoint a command reads from run directory `run`: `checkpoint/`, or
/// `best/` with `--best` (refused, naming `keep_best`, when the run kept none).
pub fn checkpoint_dir(run: &std::path::Path, best: bool) -> anyhow::Result<std::path::PathBuf> {
    let dir = RunDir::new(run);
    let ckpt = if best { dir.best() } else { dir.checkpoint() };
    if onedemo_core::checkpoint::last_complete(&ckpt).is_none() {
        anyhow::ensure!(
            !best,
            "--best: {} holds no best checkpoint (best/); the run must be trained with \
             keep_best = true (`--set keep_best=true`)",
            run.display()
        );
        anyhow::bail!("--run: no checkpoint in {}", run.display());
    }
    Ok(ckpt)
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
/// evaluation (the one driver behind `train` and `rl`); `resume` is the
/// command that continues the run, for the hint of an interrupted one.
pub fn drive<T: Training>(
    dir: &RunDir,
    start: Start<T::Config>,
    resume: &str,
) -> anyhow::Result<T> {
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
    .map_err(|e| {
        bar.finish_and_clear();
        let root = dir.root.display();
        let context = match &e {
            // The cause, then how to go on (one_line does not repeat it).
            onedemo_train::error::RunError::Interrupted { .. } => {
                format!("run {root}: {e}; resume with `{resume}`")
            }
            _ => format!("run {root}"),
        };
        anyhow::Error::new(e).context(context)
    })?;
    bar.finish_and_clear();
    Ok(run)
}
