//! One configuration over several seeds (docs/evaluation.md, "Reporting"): each
//! seed is an independent run in its own directory, run in parallel (rayon),
//! then aggregated: mean and 95% confidence interval over seeds (not over the
//! demos of one run), a Markdown table and a plot of every curve.

use onedemo_train::config::TrainConfig;
use onedemo_train::error::RunError;
use onedemo_train::plot::{Chart, Series};
use onedemo_train::run::{EvalRecord, References, Run};
use onedemo_train::run_dir::RunDir;
use onedemo_train::table::markdown_table;
use onedemo_train::training::{Start, train};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::Path;

/// Mean and 95% confidence half-width of a sample (Student t, n − 1 dof).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Interval {
    /// Sample mean.
    pub mean: f64,
    /// Half-width: the interval is mean ± half_width.
    pub half_width: f64,
    /// Sample size.
    pub n: usize,
}

impl Interval {
    /// The interval of `values` (NaNs are dropped; one value → width NaN).
    pub fn of(values: &[f64]) -> Self {
        let v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
        let n = v.len();
        if n == 0 {
            return Self {
                mean: f64::NAN,
                half_width: f64::NAN,
                n,
            };
        }
        let mean = v.iter().sum::<f64>() / n as f64;
        let half_width = if n < 2 {
            f64::NAN
        } else {
            let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
            t_975(n - 1) * (var / n as f64).sqrt()
        };
        Self {
            mean,
            half_width,
            n,
        }
    }

    /// Whether two intervals do not overlap.
    pub fn separated_from(&self, other: &Interval) -> bool {
        self.mean - self.half_width > other.mean + other.half_width
            || other.mean - other.half_width > self.mean + self.half_width
    }
}

/// The 0.975 quantile of Student's t with `dof` degrees of freedom (NaN
/// for none), from statrs' inverse CDF.
pub fn t_975(dof: usize) -> f64 {
    use statrs::distribution::{ContinuousCDF, StudentsT};
    if dof == 0 {
        return f64::NAN;
    }
    StudentsT::new(0.0, 1.0, dof as f64).map_or(f64::NAN, |t| t.inverse_cdf(0.975))
}

/// One seed's outcome.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SeedResult {
    /// The master seed.
    pub seed: u64,
    /// The baselines.
    pub references: References,
    /// Every evaluation of the run.
    pub records: Vec<EvalRecord>,
    /// Training wall time.
    pub wall_s: f64,
}

impl SeedResult {
    fn last(&self) -> Option<&EvalRecord> {
        self.records.last()
    }
}

/// One agent's row of the results table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AgentRow {
    /// The agent.
    pub agent: String,
    /// Raw score over seeds.
    pub raw: Interval,
    /// Normalised score over seeds.
    pub normalised: Interval,
}

/// The aggregate of an experiment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ExperimentResult {
    /// The configuration (seed = the first seed's).
    pub config: TrainConfig,
    /// The seeds' results.
    pub seeds: Vec<SeedResult>,
    /// expert, random, BC (1 demo), no encoder, hindsight π(s, g), One-Demo.
    pub rows: Vec<AgentRow>,
    /// Wall time of the whole experiment.
    pub wall_s: f64,
}

/// Aggregates seed results into the table rows (final evaluation of each run).
pub fn aggregate(seeds: &[SeedResult]) -> Vec<AgentRow> {
    let row = |agent: &str, f: &dyn Fn(&SeedResult) -> Option<f64>| {
        let raw: Vec<f64> = seeds.iter().filter_map(f).collect();
        let norm: Vec<f64> = seeds
            .iter()
            .filter_map(|s| f(s).map(|v| s.references.normalise(v)))
            .collect();
        AgentRow {
            agent: agent.into(),
            raw: Interval::of(&raw),
            normalised: Interval::of(&norm),
        }
    };
    let mut rows = vec![
        row("expert", &|s| Some(s.references.expert.mean)),
        row("random", &|s| Some(s.references.random.mean)),
        row("BC (1 demo)", &|s| Some(s.references.bc.mean)),
    ];
    // BC (n demos) only where evaluation gave n > 1 demos (§6).
    if let Some(n) = seeds
        .iter()
        .find_map(|s| s.references.bc_pooled.as_ref().map(|p| p.demos))
    {
        rows.push(row(&format!("BC ({n} demos)"), &|s| {
            s.references.bc_pooled.as_ref().map(|p| p.report.mean)
        }));
    }
    rows.extend([
        row("no encoder", &|s| s.last().map(|r| r.no_encoder)),
        row("hindsight π(s, g)", &|s| s.last().map(|r| r.hindsight)),
        row("One-Demo", &|s| s.last().map(|r| r.one_demo)),
    ]);
    rows
}

/// The files an experiment writes beside its `seed-<s>/` runs.
pub const EXPERIMENT_FILES: &[&str] = &[
    "results.md",
    "results.json",
    "curves.png",
    "curves.svg",
    onedemo_train::lock::LOCK_FILE,
];

/// Runs `config` once per seed into `out/seed-<s>/` with `threads` runs at
/// a time, and aggregates. A seed whose directory already holds a finished
/// run is resumed (and so only re-read), so an interrupted experiment can be
/// restarted with the same command.
pub fn run_experiment(
    config: &TrainConfig,
    seeds: &[u64],
    out: &Path,
    threads: usize,
    on_progress: &(dyn Fn(u64, &Run, bool) + Sync),
) -> Result<ExperimentResult, RunError> {
    let start = std::time::Instant::now();
    // An empty experiment would overwrite results.md with empty tables.
    if seeds.is_empty() {
        return Err(onedemo_train::config::ConfigError::Invalid(
            "an experiment needs at least one seed".into(),
        )
        .into());
    }
    // Only an experiment's own files: seed-<s>/ runs, the tables, the curves.
    onedemo_train::run_dir::check_out_dir(out, "an experiment", &|n| {
        EXPERIMENT_FILES.contains(&n)
            || n.strip_prefix("seed-")
                .is_some_and(|s| !s.is_empty() && s.chars().all(|c| c.is_ascii_digit()))
    })?;
    // Tables and curves are an experiment's only beside its results.json.
    let results = out.join("results.json");
    let ours = || -> Option<()> {
        let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&results).ok()?).ok()?;
        (v.get("rows").is_some() && v.get("seeds").is_some()).then_some(())
    };
    let tables = EXPERIMENT_FILES[..4].iter().any(|f| out.join(f).exists());
    if tables && ours().is_none() {
        return Err(RunError::WrongKind {
            dir: out.to_path_buf(),
            what: "holds results or curves files but no experiment's results.json: nothing \
                   was written; choose an empty or a new directory"
                .into(),
        });
    }
    // A finished or interrupted seed is resumed only if it is this
    // experiment's run (its iterations may grow); anything else is refused
    // before any training starts, and before the lock is taken (a refused
    // directory is left as it was).
    for &seed in seeds {
        check_reusable(&RunDir::new(out.join(format!("seed-{seed}"))), config, seed)?;
    }
    let _lock = onedemo_train::lock::RunLock::acquire(out)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .build()
        .map_err(|e| RunError::Diagnostics(format!("thread pool: {e}")))?;
    let results: Result<Vec<SeedResult>, RunError> = pool.install(|| {
        seeds
            .par_iter()
            .map(|&seed| {
                let dir = RunDir::new(out.join(format!("seed-{seed}")));
                train_seed(config, seed, &dir, &|run, evaluated| {
                    on_progress(seed, run, evaluated)
                })
            })
            .collect()
    });
    let seeds = results?;
    let result = ExperimentResult {
        rows: aggregate(&seeds),
        config: config.clone(),
        seeds,
        wall_s: start.elapsed().as_secs_f64(),
    };
    write_experiment(out, &result)?;
    Ok(result)
}

/// Trains `config` with `seed` into `dir`, or resumes the run already there
/// (to `config.iterations`), and returns its outcome.
pub(crate) fn train_seed(
    config: &TrainConfig,
    seed: u64,
    dir: &RunDir,
    on_progress: &(dyn Fn(&Run, bool) + Sync),
) -> Result<SeedResult, RunError> {
    let start = if onedemo_core::checkpoint::last_complete(&dir.checkpoint()).is_some() {
        Start::Resume {
            total: Some(config.iterations as u64),
        }
    } else {
        Start::Fresh(Box::new(TrainConfig {
            seed,
            ..config.clone()
        }))
    };
    let run: Run = train(dir, start, &mut |run: &Run, evaluated| {
        on_progress(run, evaluated)
    })?;
    Ok(seed_result(seed, &run))
}

/// A finished run's outcome.
pub(crate) fn seed_result(seed: u64, run: &Run) -> SeedResult {
    SeedResult {
        seed,
        references: run.references().clone(),
        records: run.records().to_vec(),
        wall_s: run.wall_s(),
    }
}

/// Whether the run in `dir` (if any) is `config` with `seed`, except for
/// its number of iterations, which may only grow. A directory holding an RL
/// baseline run ([`RunDir::holds_rl_baseline`]) is never a One-Demo run's.
pub(crate) fn check_reusable(
    dir: &RunDir,
    config: &TrainConfig,
    seed: u64,
) -> Result<(), RunError> {
    if dir.holds_rl_baseline() {
        return Err(RunError::Mismatch {
            path: dir.root.display().to_string(),
            what: "holds an RL baseline run, not a One-Demo run; use another --out".into(),
        });
    }
    if onedemo_core::checkpoint::last_complete(&dir.checkpoint()).is_none() {
        // A fresh start: refused here, before any seed trains, if the
        // directory is the user's.
        return onedemo_train::run_dir::check_fresh_run_dir(dir);
    }
    let existing = TrainConfig::load(&dir.config())?;
    let wanted = TrainConfig {
        seed,
        ..config.clone()
    };
    let differing: Vec<String> = onedemo_train::config::config_differences(&existing, &wanted)
        .into_iter()
        .filter(|k| k != "iterations")
        .collect();
    if !differing.is_empty() {
        return Err(RunError::Mismatch {
            path: dir.root.display().to_string(),
            what: format!(
                "holds a run with other settings ({}); use another --out",
                differing.join(", ")
            ),
        });
    }
    Ok(())
}

fn write_experiment(out: &Path, r: &ExperimentResult) -> Result<(), RunError> {
    let write = |name: &str, bytes: &[u8]| onedemo_train::run_dir::write(&out.join(name), bytes);
    write("results.md", results_markdown(r).as_bytes())?;
    write(
        "results.json",
        &onedemo_train::run_dir::to_json(&out.join("results.json"), r, true)?,
    )?;
    let chart = curves(r);
    write("curves.svg", chart.to_svg()?.as_bytes())?;
    write("curves.png", &chart.to_png()?)?;
    Ok(())
}

/// evaluation.md's criterion on a results table: One-Demo above BC (1 demo)
/// and no encoder with non-overlapping 95% intervals (`None` when a row is
/// missing).
pub fn criterion_met(rows: &[AgentRow]) -> Option<bool> {
    let find = |name: &str| rows.iter().find(|x| x.agent == name).map(|r| &r.normalised);
    let (one, bc, ne) = (find("One-Demo")?, find("BC (1 demo)")?, find("no encoder")?);
    Some(
        one.mean > bc.mean
            && one.mean > ne.mean
            && one.separated_from(bc)
            && one.separated_from(ne),
    )
}

pub(crate) fn fmt(i: &Interval, digits: usize) -> String {
    if i.half_width.is_finite() {
        format!("{:.*} ± {:.*}", digits, i.mean, digits, i.half_width)
    } else {
        format!("{:.*}", digits, i.mean)
    }
}

/// The results table (Markdown) with the seeds, schedule and wall time.
pub fn results_markdown(r: &ExperimentResult) -> String {
    let mut s = String::new();
    let seeds: Vec<String> = r.seeds.iter().map(|s| s.seed.to_string()).collect();
    let steps = r
        .seeds
        .first()
        .and_then(|s| s.last())
        .map_or(0, |l| l.env_steps);
    let _ = writeln!(
        s,
        "**{}** — {} seeds ({}), {} iterations ({} env steps per run), final evaluation; \
mean ± 95% CI over seeds (Student t). Wall time of this invocation {:.0} s \
(seeds already finished are only re-read).\n",
        r.config.env,
        r.seeds.len(),
        seeds.join(", "),
        r.config.iterations,
        steps,
        r.wall_s
    );
    let score = onedemo_train::run_dir::score_label(&r.config.env);
    let rows: Vec<Vec<String>> = r
        .rows
        .iter()
        .map(|row| vec![row.agent.clone(), fmt(&row.raw, 4), fmt(&row.normalised, 3)])
        .collect();
    s.push_str(&markdown_table(&["agent", &score, "normalised"], &rows));
    let one = r.rows.iter().find(|x| x.agent == "One-Demo");
    if let (Some(one), Some(works)) = (one, criterion_met(&r.rows)) {
        let _ = writeln!(
            s,
            "\nevaluation.md's criterion (above BC (1 demo) and no encoder, non-overlapping 95% intervals): **{}**; \
project goal normalised ≥ 0.8: **{}**.",
            if works { "met" } else { "not met" },
            if one.normalised.mean >= 0.8 {
                "met"
            } else {
                "not met"
            }
        );
    }
    let last: Vec<&EvalRecord> = r.seeds.iter().filter_map(|s| s.last()).collect();
    if !last.is_empty() {
        let mean = |f: &dyn Fn(&EvalRecord) -> f64| {
            Interval::of(&last.iter().map(|x| f(x)).collect::<Vec<_>>())
        };
        let _ = writeln!(
            s,
            "\nDiagnostics at the final evaluation (mean ± 95% CI over seeds):\n"
        );
        let rows: [(&str, Interval); 13] = [
            (
                "imitation loss, own z (π(s, μ_τ))",
                mean(&|x| x.diagnostics.loss_own_z),
            ),
            (
                "imitation loss, shuffled z",
                mean(&|x| x.diagnostics.loss_shuffled_z),
            ),
            (
                "imitation loss, no encoder π(s)",
                mean(&|x| x.diagnostics.loss_no_encoder),
            ),
            (
                "spread of μ_τ across the buffer (mean per-dim std)",
                mean(&|x| x.diagnostics.mean_spread),
            ),
            (
                "posterior variance σ²_τ (mean)",
                mean(&|x| x.diagnostics.posterior_var),
            ),
            (
                "mean pairwise KL in the buffer",
                mean(&|x| x.diagnostics.kl_mean),
            ),
            (
                "min over τ of mean KL to the others",
                mean(&|x| x.diagnostics.kl_min),
            ),
            (
                "demo → nearest buffer trajectory, KL (median over demos)",
                mean(&|x| x.diagnostics.demo_nearest_kl),
            ),
            (
                "buffer → nearest other trajectory, KL (median)",
                mean(&|x| x.diagnostics.buffer_nearest_kl),
            ),
            (
                "demo ending → nearest ending in B, ÷ goal-box diagonal (median)",
                mean(&|x| x.diagnostics.demo_nearest_end),
            ),
            (
                "B ending → nearest other ending in B (median)",
                mean(&|x| x.diagnostics.buffer_nearest_end),
            ),
            (
                "demos with an ending in B within 5 % of the diagonal",
                mean(&|x| x.diagnostics.demos_covered),
            ),
            ("SAC temperature α", mean(&|x| x.alpha)),
        ];
        let rows: Vec<Vec<String>> = rows
            .into_iter()
            .filter(|(_, i)| i.n > 0)
            .map(|(name, i)| vec![name.to_string(), fmt(&i, 4)])
            .collect();
        s.push_str(&markdown_table(&["diagnostic", "value"], &rows));
        let t = mean(&|x| x.phase_times.total());
        let _ = writeln!(s, "\nTraining wall time per run: {} s.", fmt(&t, 0));
    }
    s
}

/// Every seed's One-Demo curve (faint), the mean with its 95% band, and the
/// references' means.
pub fn curves(r: &ExperimentResult) -> Chart {
    let mut series = vec![];
    for s in &r.seeds {
        series.push(Series {
            name: String::new(),
            points: s
                .records
                .iter()
                .map(|x| (x.env_steps as f64, x.one_demo))
                .collect(),
            band: vec![],
            faint: true,
            colour: 0,
            marker: None,
        });
    }
    let n_points = r.seeds.iter().map(|s| s.records.len()).min().unwrap_or(0);
    let mean_curve = |f: &dyn Fn(&EvalRecord) -> f64| -> Vec<(f64, Interval)> {
        (0..n_points)
            .map(|k| {
                let xs: Vec<f64> = r.seeds.iter().map(|s| f(&s.records[k])).collect();
                (r.seeds[0].records[k].env_steps as f64, Interval::of(&xs))
            })
            .collect()
    };
    for (name, colour, f) in [
        (
            "one-demo ± 95% CI",
            0,
            &(|x: &EvalRecord| x.one_demo) as &dyn Fn(&EvalRecord) -> f64,
        ),
        ("no encoder", 1, &|x: &EvalRecord| x.no_encoder),
        ("hindsight π(s, g)", 2, &|x: &EvalRecord| x.hindsight),
    ] {
        let c = mean_curve(f);
        series.push(Series {
            name: name.into(),
            points: c.iter().map(|(x, i)| (*x, i.mean)).collect(),
            band: if colour == 0 {
                c.iter()
                    .filter(|(_, i)| i.half_width.is_finite())
                    .map(|(x, i)| (*x, i.mean - i.half_width, i.mean + i.half_width))
                    .collect()
            } else {
                vec![]
            },
            faint: false,
            colour,
            marker: None,
        });
    }
    let row = |name: &str| {
        r.rows
            .iter()
            .find(|x| x.agent == name)
            .map_or(f64::NAN, |x| x.raw.mean)
    };
    Chart {
        title: format!("{}: One-Demo over {} seeds", r.config.env, r.seeds.len()),
        x_label: "environment steps".into(),
        y_label: onedemo_train::run_dir::score_label(&r.config.env),
        series,
        references: vec![
            ("expert".into(), row("expert")),
            ("BC (1 demo)".into(), row("BC (1 demo)")),
            ("random".into(), row("random")),
        ],
        plane: false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interval_matches_a_hand_computed_t_interval() {
        // mean 3, sample sd √2.5, n 5: half-width t(4) · √(2.5/5), t(4) = 2.7764.
        let i = Interval::of(&[1.0, 2.0, 3.0, 4.0, 5.0]);
        assert!((i.mean - 3.0).abs() < 1e-12);
        assert!((i.half_width - 2.776_445 * 0.5f64.sqrt()).abs() < 1e-5);
        assert!(Interval::of(&[2.0]).half_width.is_nan());
        assert!(Interval::of(&[]).mean.is_nan());
        assert!(
            Interval::of(&[0.0, 0.1, 0.0, 0.1]).separated_from(&Interval::of(&[1.0, 1.1, 1.0]))
        );
    }

    #[test]
    fn t_quantiles_match_the_published_table() {
        // Student t 0.975 quantiles (any statistics table), and the normal limit.
        for (dof, t) in [
            (1, 12.706),
            (2, 4.303),
            (4, 2.776),
            (9, 2.262),
            (30, 2.042),
            (120, 1.980),
        ] {
            assert!((t_975(dof) - t).abs() < 5e-4, "dof {dof}: {}", t_975(dof));
        }
        assert!((t_975(100_000) - 1.960).abs() < 1e-3);
        assert!(t_975(0).is_nan());
    }
}
