//! A manifest's report: the finished runs under any number of shard
//! directories, merged into one table per entry and its curves.

use super::Manifest;
use crate::experiment::{
    AgentRow, ExperimentResult, SeedResult, aggregate, criterion_met, fmt, seed_result,
};
use crate::rl_baseline::{self, RlBaselineResult};
use onedemo_train::config::TrainConfig;
use onedemo_train::error::RunError;
use onedemo_train::plot::Chart;
use onedemo_train::run::Run;
use onedemo_train::run_dir::RunDir;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The finished runs of one cell, seeds in order.
#[derive(Debug, Clone)]
pub enum CellRuns {
    /// One-Demo runs (with their baselines).
    OneDemo(Vec<SeedResult>),
    /// RL baseline runs.
    Rl(Vec<RlBaselineResult>),
}

/// The finished runs of one (entry, setting, env).
#[derive(Debug, Clone)]
pub struct Cell {
    /// The entry.
    pub entry: String,
    /// The setting.
    pub setting: String,
    /// The env.
    pub env: String,
    /// The config of its first seed (seed aside, every seed's is the same).
    pub config: TrainConfig,
    /// The seeds' outcomes.
    pub runs: CellRuns,
}

impl Cell {
    /// Its table rows (final evaluation of each seed).
    pub fn rows(&self) -> Vec<AgentRow> {
        match &self.runs {
            CellRuns::OneDemo(seeds) => aggregate(seeds),
            CellRuns::Rl(results) => rl_baseline::aggregate(results),
        }
    }

    /// Its One-Demo runs' outcomes, seeds in order (none for an RL
    /// baseline cell).
    pub fn one_demo_seeds(&self) -> &[SeedResult] {
        match &self.runs {
            CellRuns::OneDemo(seeds) => seeds,
            CellRuns::Rl(_) => &[],
        }
    }

    /// Its seeds, in order.
    pub fn seeds(&self) -> Vec<u64> {
        match &self.runs {
            CellRuns::OneDemo(seeds) => seeds.iter().map(|s| s.seed).collect(),
            CellRuns::Rl(results) => results.iter().map(|r| r.seed).collect(),
        }
    }

    /// The env steps of its first seed's run (an RL baseline's over all its tasks).
    pub fn env_steps(&self) -> u64 {
        match &self.runs {
            CellRuns::OneDemo(seeds) => seeds
                .first()
                .and_then(|s| s.records.last())
                .map_or(0, |r| r.env_steps),
            CellRuns::Rl(results) => results.first().map_or(0, RlBaselineResult::env_steps),
        }
    }

    /// Its One-Demo runs as an experiment (for
    /// [`crate::experiment::curves`]); `None` for an RL baseline cell.
    pub fn as_experiment(&self) -> Option<ExperimentResult> {
        match &self.runs {
            CellRuns::OneDemo(seeds) => Some(self.experiment(seeds)),
            CellRuns::Rl(_) => None,
        }
    }

    fn experiment(&self, seeds: &[SeedResult]) -> ExperimentResult {
        ExperimentResult {
            config: self.config.clone(),
            rows: aggregate(seeds),
            seeds: seeds.to_vec(),
            wall_s: f64::NAN,
        }
    }

    /// Its curve: One-Demo's with its baselines, or the RL line's SACs.
    pub fn chart(&self) -> Chart {
        match &self.runs {
            CellRuns::OneDemo(seeds) => crate::experiment::curves(&self.experiment(seeds)),
            CellRuns::Rl(results) => rl_baseline::curves(&self.env, results),
        }
    }
}

/// One finished run found by [`collect`].
enum Found {
    OneDemo(SeedResult),
    Rl(RlBaselineResult),
}

/// Every finished run under `dirs` (each an `--out` of the manifest runner,
/// e.g. one per shard), grouped into cells; a run that has not reached its
/// configured iterations is left out (the cell's seeds column shows it). The same run found twice (two
/// shard directories that overlap) is an error naming both, as is a cell
/// holding One-Demo and RL baseline runs together.
pub fn collect(dirs: &[PathBuf]) -> Result<Vec<Cell>, RunError> {
    type Key = (String, String, String);
    /// Each seed's result and where it was found.
    type Seeds = BTreeMap<u64, (PathBuf, Found)>;
    let mut cells: BTreeMap<Key, (TrainConfig, Seeds)> = BTreeMap::new();
    for root in dirs {
        for entry in subdirs(root)? {
            for setting in subdirs(&entry)? {
                for env in subdirs(&setting)? {
                    for seed_dir in subdirs(&env)? {
                        let Some(seed) = seed_of(&seed_dir) else {
                            continue;
                        };
                        let dir = RunDir::new(&seed_dir);
                        let (config, found) = if rl_baseline::is_rl_baseline(&dir) {
                            // Written only once every task is done and scored.
                            let Some(result) = rl_baseline::load(&dir)? else {
                                continue;
                            };
                            (rl_baseline::load_config(&dir)?, Found::Rl(result))
                        } else {
                            if onedemo_core::checkpoint::last_complete(&dir.checkpoint()).is_none()
                            {
                                continue;
                            }
                            let run = Run::load(&dir.checkpoint())?;
                            // A run still training (or stopped early) is not a
                            // result yet: its seed is missing from the cell.
                            if run.iterations_done() < run.config().iterations {
                                continue;
                            }
                            (
                                run.config().clone(),
                                Found::OneDemo(seed_result(seed, &run)),
                            )
                        };
                        let key = (name(&entry), name(&setting), name(&env));
                        let cell = cells
                            .entry(key.clone())
                            .or_insert_with(|| (config, BTreeMap::new()));
                        if let Some((other, _)) = cell.1.get(&seed) {
                            return Err(RunError::Mismatch {
                                path: seed_dir.display().to_string(),
                                what: format!(
                                    "is the same run as {} ({} / {} / {} seed {seed}): report each run once",
                                    other.display(),
                                    key.0,
                                    key.1,
                                    key.2
                                ),
                            });
                        }
                        cell.1.insert(seed, (seed_dir.clone(), found));
                    }
                }
            }
        }
    }
    cells
        .into_iter()
        .map(|((entry, setting, env), (config, seeds))| {
            let mut one_demo = vec![];
            let mut rl = vec![];
            for (path, found) in seeds.into_values() {
                match found {
                    Found::OneDemo(s) => one_demo.push((path, s)),
                    Found::Rl(r) => rl.push((path, r)),
                }
            }
            let runs = match (one_demo.is_empty(), rl.is_empty()) {
                (_, true) => CellRuns::OneDemo(one_demo.into_iter().map(|(_, s)| s).collect()),
                (true, false) => CellRuns::Rl(rl.into_iter().map(|(_, r)| r).collect()),
                (false, false) => {
                    return Err(RunError::Mismatch {
                        path: rl[0].0.display().to_string(),
                        what: format!(
                            "is an RL baseline run, but {} of the same cell ({entry} / {setting} / {env}) is a One-Demo run",
                            one_demo[0].0.display()
                        ),
                    });
                }
            };
            Ok(Cell {
                entry,
                setting,
                env,
                config,
                runs,
            })
        })
        .collect()
}

fn name(p: &Path) -> String {
    p.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}

fn seed_of(p: &Path) -> Option<u64> {
    name(p).strip_prefix("seed-")?.parse().ok()
}

/// The subdirectories of `dir`, sorted (none when `dir` does not exist).
fn subdirs(dir: &Path) -> Result<Vec<PathBuf>, RunError> {
    let read = match std::fs::read_dir(dir) {
        Ok(r) => r,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(vec![]),
        Err(source) => {
            return Err(RunError::Input {
                path: dir.into(),
                source,
            });
        }
    };
    let mut out = vec![];
    for item in read {
        let item = item.map_err(|source| RunError::Input {
            path: dir.into(),
            source,
        })?;
        let path = item.path();
        if path.is_dir() && !name(&path).starts_with('.') {
            out.push(path);
        }
    }
    out.sort();
    Ok(out)
}

/// One section per entry: its title and claim (from `manifest`, when
/// given; entries, settings and envs then in its order), and a table of
/// the normalised final scores, mean ± 95% CI over seeds. Nothing in it
/// depends on wall time or on which directory a run was found in.
pub fn report_markdown(cells: &[Cell], manifest: Option<&Manifest>) -> String {
    let order = |c: &Cell| -> (usize, usize, usize) {
        let Some(m) = manifest else {
            return (0, 0, 0);
        };
        let e = m.entries.iter().position(|e| e.name == c.entry);
        let entry = e.map(|i| &m.entries[i]);
        (
            e.unwrap_or(usize::MAX),
            entry
                .and_then(|e| e.settings.iter().position(|s| s.label == c.setting))
                .unwrap_or(usize::MAX),
            entry
                .and_then(|e| e.envs.iter().position(|v| *v == c.env))
                .unwrap_or(usize::MAX),
        )
    };
    let mut sorted: Vec<&Cell> = cells.iter().collect();
    // Stable: cells arrive sorted by name, so ties keep that order.
    sorted.sort_by_key(|c| order(c));
    let mut s = String::new();
    let mut current: Option<&str> = None;
    let mut pooled_column = false;
    let mut rl_column = false;
    for c in &sorted {
        if current != Some(c.entry.as_str()) {
            current = Some(&c.entry);
            let entry = manifest.and_then(|m| m.entries.iter().find(|e| e.name == c.entry));
            let title = entry.map_or(c.entry.as_str(), |e| e.title.as_str());
            s.push_str(&format!("\n## {title} (`{}`)\n\n", c.entry));
            if let Some(claim) = entry.map(|e| e.claim.as_str()).filter(|c| !c.is_empty()) {
                s.push_str(&format!("Claim: {claim}\n\n"));
            }
            // BC (n demos) gets a column where a setting evaluates n > 1 (§6).
            pooled_column = sorted
                .iter()
                .filter(|o| o.entry == c.entry)
                .any(|o| pooled_bc(&o.rows()).is_some());
            // The RL line gets a column where the entry has it (Fig. 3).
            rl_column = sorted
                .iter()
                .any(|o| o.entry == c.entry && matches!(o.runs, CellRuns::Rl(_)));
            s.push_str(&format!(
                "| setting | env | seeds | steps/run | One-Demo | BC (1 demo) |{} no encoder | hindsight π(s, g) |{} criterion |\n\
                 |---|---|---|---:|---:|---:|{}---:|---:|{}---|\n",
                if pooled_column { " BC (n demos) |" } else { "" },
                if rl_column { " RL (true reward) |" } else { "" },
                if pooled_column { "---:|" } else { "" },
                if rl_column { "---:|" } else { "" },
            ));
        }
        let rows = c.rows();
        // A run recorded before an agent existed has NaN for it: "—".
        let get = |agent: &str| {
            rows.iter()
                .find(|r| r.agent == agent)
                .map(|r| &r.normalised)
                .filter(|i| i.mean.is_finite())
        };
        let (od, bc, ne) = (get("One-Demo"), get("BC (1 demo)"), get("no encoder"));
        let hs = get("hindsight π(s, g)");
        let met = match (&c.runs, criterion_met(&rows)) {
            (CellRuns::Rl(_), _) => "—",
            (_, Some(true)) => "met",
            _ => "not met",
        };
        let seeds: Vec<String> = c.seeds().iter().map(u64::to_string).collect();
        let steps = c.env_steps();
        let rl = if rl_column {
            format!(
                " {} |",
                get(rl_baseline::ROW).map_or("—".into(), |i| fmt(i, 3))
            )
        } else {
            String::new()
        };
        let pooled = if pooled_column {
            match pooled_bc(&rows) {
                Some((n, i)) => format!(" {} (n = {n}) |", fmt(i, 3)),
                None => " — |".into(),
            }
        } else {
            String::new()
        };
        s.push_str(&format!(
            "| {} | {} | {} | {steps} | {} | {} |{pooled} {} | {} |{rl} {met} |\n",
            c.setting,
            c.env,
            seeds.join(", "),
            od.map_or("—".into(), |i| fmt(i, 3)),
            bc.map_or("—".into(), |i| fmt(i, 3)),
            ne.map_or("—".into(), |i| fmt(i, 3)),
            hs.map_or("—".into(), |i| fmt(i, 3)),
        ));
    }
    s
}

/// The BC (n demos) row of a table, with its n.
fn pooled_bc(rows: &[AgentRow]) -> Option<(usize, &crate::experiment::Interval)> {
    rows.iter().find_map(|r| {
        let n = r.agent.strip_prefix("BC (")?.strip_suffix(" demos)")?;
        Some((n.parse().ok()?, &r.normalised)).filter(|(_, i)| i.mean.is_finite())
    })
}

/// Writes `report.md` and one curve per cell (`<entry>/<setting>--<env>.svg`
/// and `.png`) under `out`.
pub fn write_report(
    cells: &[Cell],
    manifest: Option<&Manifest>,
    out: &Path,
) -> Result<(), RunError> {
    let text = format!(
        "# Report: {} runs in {} cells\n{}",
        cells.iter().map(|c| c.seeds().len()).sum::<usize>(),
        cells.len(),
        report_markdown(cells, manifest)
    );
    onedemo_train::run_dir::write(&out.join("report.md"), text.as_bytes())?;
    for c in cells {
        let mut chart = c.chart();
        // The RL line of the same entry and env, dashed, as in the paper's Fig. 3.
        if matches!(c.runs, CellRuns::OneDemo(_)) {
            let rl = cells.iter().find(|o| {
                o.entry == c.entry && o.env == c.env && matches!(o.runs, CellRuns::Rl(_))
            });
            if let Some(raw) = rl
                .and_then(|o| o.rows().into_iter().find(|r| r.agent == rl_baseline::ROW))
                .map(|r| r.raw.mean)
            {
                chart.references.push((rl_baseline::ROW.into(), raw));
            }
        }
        let base = out.join(&c.entry).join(format!("{}--{}", c.setting, c.env));
        std::fs::create_dir_all(out.join(&c.entry)).map_err(|source| RunError::Output {
            path: out.join(&c.entry),
            source,
        })?;
        onedemo_train::run_dir::write(&base.with_extension("svg"), chart.to_svg()?.as_bytes())?;
        onedemo_train::run_dir::write(&base.with_extension("png"), &chart.to_png()?)?;
    }
    Ok(())
}
