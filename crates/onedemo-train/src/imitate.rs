//! Imitation: the product's use. Here is one demonstration (or a few of the
//! same task); encode it with E, and run π(s, z_demo) from seeded resets with
//! the demo's task (paper §3 at test time; docs/algorithm.md "Test time").
//!
//! ```no_run
//! use onedemo_train::imitate::{ImitateSettings, imitate, load_user_demos};
//! use onedemo_train::run::Run;
//! use std::path::Path;
//!
//! let run = Run::load(Path::new("runs/point-multi-goal-seed0/checkpoint"))?;
//! let demos = load_user_demos(Path::new("my_demo.json"), run.env_spec())?;
//! let imitation = imitate(&run, &demos, &ImitateSettings::default())?;
//! println!("mean {} {:.3}", imitation.metric.name(), imitation.mean);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use crate::config::MultiDemo;
use crate::plot::{Chart, Marker, Series};
use crate::run::Run;
use crate::video::{self, Recording, VideoError};
use onedemo_core::algorithm::ComponentError;
use onedemo_core::demo::{DemoError, Demonstration, load_demo_dir};
use onedemo_core::env::{EnvSpec, Metric};
use onedemo_core::evaluation::DemoAgent;
use onedemo_core::rollout::{RolloutError, rollout};
use onedemo_core::task::Task;
use std::path::Path;

/// How to imitate.
#[derive(Debug, Clone, PartialEq)]
pub struct ImitateSettings {
    /// Imitation episodes (≥ 1).
    pub episodes: usize,
    /// Episode i is reset with seed `seed + i`.
    pub seed: u64,
    /// How several demos combine (paper Q5).
    pub combine: MultiDemo,
}

impl Default for ImitateSettings {
    fn default() -> Self {
        Self {
            episodes: 5,
            seed: 0,
            combine: MultiDemo::Context,
        }
    }
}

/// Why an imitation could not run.
#[derive(Debug, thiserror::Error)]
pub enum ImitateError {
    /// A demonstration is malformed, or of another env than the run's (the
    /// loader's one-line error, naming both ids).
    #[error(transparent)]
    Demo(#[from] DemoError),
    /// Demonstrations of different tasks cannot be combined.
    #[error(
        "the demonstrations show different tasks ({first:?} and {other:?}); give demos of one task"
    )]
    MixedTasks {
        /// The first demo's task.
        first: Task,
        /// Another demo's task.
        other: Task,
    },
    /// No demonstrations given.
    #[error("no demonstrations given")]
    NoDemos,
    /// `episodes` was 0.
    #[error("at least one imitation episode is needed (episodes = 0)")]
    ZeroEpisodes,
    /// Seeds `seed + i` would run past u64::MAX.
    #[error("seed {seed} with {episodes} episodes runs past the largest seed")]
    SeedOverflow {
        /// The first seed.
        seed: u64,
        /// Episodes asked for.
        episodes: usize,
    },
    /// The env of the run could not be made.
    #[error(transparent)]
    Env(#[from] onedemo_envs::MakeError),
    /// The encoder or policy failed on the demo.
    #[error("one-demo agent: {0}")]
    Agent(ComponentError),
    /// An imitation episode failed (e.g. the policy produced NaN).
    #[error("imitation episode (seed {seed}): {source}")]
    Rollout {
        /// The episode's reset seed.
        seed: u64,
        /// The error.
        source: RolloutError,
    },
}

/// The result of [`imitate`].
#[derive(Debug, Clone)]
pub struct Imitation {
    /// The env's metric.
    pub metric: Metric,
    /// The demo's task, imposed on every episode.
    pub task: Task,
    /// One rollout per episode, in the demonstration format (its meta names
    /// the run; `score` is the metric on it).
    pub rollouts: Vec<Demonstration>,
    /// The mean metric over the episodes.
    pub mean: f64,
}

/// Reads the user's demonstration(s) for an env with `spec` (a run's
/// [`Run::env_spec`]: the files hold the env's own observations): one file,
/// or a directory of `demo_*.json`. Each is validated against the spec
/// (sizes, ranges, env id and version) by the demo loader.
pub fn load_user_demos(path: &Path, spec: &EnvSpec) -> Result<Vec<Demonstration>, ImitateError> {
    let demos = if path.is_dir() {
        load_demo_dir(path, Some(spec))?
    } else {
        vec![Demonstration::load(path, Some(spec))?]
    };
    check_one_task(&demos)?;
    Ok(demos)
}

fn check_one_task(demos: &[Demonstration]) -> Result<Task, ImitateError> {
    let first = demos
        .first()
        .ok_or(ImitateError::NoDemos)?
        .trajectory
        .task();
    match demos
        .iter()
        .map(|d| d.trajectory.task())
        .find(|t| *t != first)
    {
        Some(other) => Err(ImitateError::MixedTasks { first, other }),
        None => Ok(first),
    }
}

/// Encodes `demos` with the run's encoder and rolls out π(s, z) for
/// `settings.episodes` episodes with the demos' task.
pub fn imitate(
    run: &Run,
    demos: &[Demonstration],
    settings: &ImitateSettings,
) -> Result<Imitation, ImitateError> {
    if settings.episodes == 0 {
        return Err(ImitateError::ZeroEpisodes);
    }
    if settings
        .seed
        .checked_add(settings.episodes as u64 - 1)
        .is_none()
    {
        return Err(ImitateError::SeedOverflow {
            seed: settings.seed,
            episodes: settings.episodes,
        });
    }
    let task = check_one_task(demos)?;
    let mut env = onedemo_envs::make(&run.config().env, run.config().backend)?;
    let spec = env.spec().clone();
    let mut agent = run.one_demo_agent();
    agent.combine = settings.combine;
    let seen = seen_demos(run, demos)?;
    let given: Vec<&Demonstration> = seen.iter().collect();
    let mut rollouts = vec![];
    for i in 0..settings.episodes as u64 {
        let seed = settings.seed + i; // in range: checked above
        let mut policy = viewed(run, agent.policy(&given, 0).map_err(ImitateError::Agent)?);
        let episode = rollout(env.as_mut(), &mut policy, seed, Some(task))
            .map_err(|source| ImitateError::Rollout { seed, source })?;
        let score = episode.trajectory.score(spec.metric);
        rollouts.push(Demonstration {
            meta: onedemo_envs::demo_meta(
                &spec,
                "one-demo",
                seed,
                score,
                format!(
                    "onedemo {} imitate (run seed {}, {} iterations)",
                    env!("CARGO_PKG_VERSION"),
                    run.config().seed,
                    run.iterations_done()
                ),
            ),
            trajectory: episode.trajectory,
        });
    }
    let mean = rollouts.iter().map(|r| r.meta.score).sum::<f64>() / rollouts.len() as f64;
    Ok(Imitation {
        metric: spec.metric,
        task,
        rollouts,
        mean,
    })
}

/// The first demonstration replayed and the first imitation episode (seed
/// `settings.seed`), rendered every `stride`-th step (issue 30): what
/// `onedemo imitate --video/--strip` shows. The imitation episode is run
/// again with rendering; π(s, z_demo) and the env are deterministic, so it is
/// the episode [`imitate`] scored (checked: an error if its score differs).
pub fn film(
    run: &Run,
    demos: &[Demonstration],
    settings: &ImitateSettings,
    imitation: &Imitation,
    size: &onedemo_core::render::RenderSpec,
    stride: usize,
) -> Result<(Recording, Recording), FilmError> {
    let task = check_one_task(demos)?;
    let mut env = onedemo_envs::make(&run.config().env, run.config().backend)?;
    let demo = demos.first().ok_or(ImitateError::NoDemos)?;
    let shown = video::record_demo(env.as_mut(), demo, size, stride)?;
    let mut agent = run.one_demo_agent();
    agent.combine = settings.combine;
    let seen = seen_demos(run, demos)?;
    let given: Vec<&Demonstration> = seen.iter().collect();
    let mut policy = viewed(run, agent.policy(&given, 0).map_err(ImitateError::Agent)?);
    let (episode, imitated) = video::record_policy(
        env.as_mut(),
        &mut policy,
        settings.seed,
        Some(task),
        size,
        stride,
        "imitation",
    )?;
    if let Some(first) = imitation.rollouts.first()
        && first.trajectory != episode.trajectory
    {
        return Err(FilmError::NotReproduced {
            seed: settings.seed,
        });
    }
    Ok((shown, imitated))
}

/// The demos as the run's agents see them (its observation view, if any):
/// what the encoder reads. Demo files hold the env's own observations.
fn seen_demos(run: &Run, demos: &[Demonstration]) -> Result<Vec<Demonstration>, ImitateError> {
    match run.observation_view() {
        None => Ok(demos.to_vec()),
        Some(view) => crate::observation::view_demos(view, demos, "the demonstration")
            .map_err(|e| ImitateError::Agent(e.to_string().into())),
    }
}

/// π acting in the env itself, seeing it through the run's view.
fn viewed<'a>(
    run: &'a Run,
    policy: Box<dyn onedemo_core::policy::Policy + 'a>,
) -> Box<dyn onedemo_core::policy::Policy + 'a> {
    match run.observation_view() {
        None => policy,
        Some(view) => Box::new(crate::observation::ViewedPolicy {
            inner: policy,
            view,
        }),
    }
}

/// Why [`film`] failed.
#[derive(Debug, thiserror::Error)]
pub enum FilmError {
    /// The imitation itself could not run.
    #[error(transparent)]
    Imitate(#[from] ImitateError),
    /// Rendering, replay or encoding failed.
    #[error(transparent)]
    Video(#[from] VideoError),
    /// The rendered episode is not the one scored (a nondeterminism bug).
    #[error("the filmed imitation episode (seed {seed}) differs from the one scored")]
    NotReproduced {
        /// The episode's seed.
        seed: u64,
    },
}

impl From<onedemo_envs::MakeError> for FilmError {
    fn from(e: onedemo_envs::MakeError) -> Self {
        FilmError::Imitate(e.into())
    }
}

/// The demos' and the imitations' paths in the plane, for envs whose
/// observation holds a position ([`onedemo_envs::plane_position`]); `None`
/// for the others.
pub fn paths_chart(
    spec: &EnvSpec,
    demos: &[Demonstration],
    imitation: &Imitation,
) -> Option<Chart> {
    let path = |d: &Demonstration| -> Option<Vec<(f64, f64)>> {
        let t = &d.trajectory;
        (0..=t.len())
            .map(|k| {
                onedemo_envs::plane_position(&spec.id, t.obs(k))
                    .map(|[x, y]| (f64::from(x), f64::from(y)))
            })
            .collect()
    };
    let demo_paths: Vec<Vec<(f64, f64)>> = demos.iter().map(path).collect::<Option<_>>()?;
    let paths: Vec<Vec<(f64, f64)>> = imitation.rollouts.iter().map(path).collect::<Option<_>>()?;
    // How far each imitation ended from the demonstration's end (the thing
    // to imitate), in the plane: the legend says the mean ("ends d off").
    let demo_end = demo_paths.first().and_then(|p| p.last().copied());
    let misses: Vec<f64> = paths
        .iter()
        .filter_map(|p| {
            let (e, d) = (p.last()?, demo_end?);
            Some(((e.0 - d.0).powi(2) + (e.1 - d.1).powi(2)).sqrt())
        })
        .collect();
    let miss = misses.iter().sum::<f64>() / misses.len().max(1) as f64;
    let mut series = vec![];
    for (colour, name, group) in [
        (0, "demonstration".to_string(), &demo_paths),
        (1, format!("imitation (ends {miss:.3} off)"), &paths),
    ] {
        for (i, p) in group.iter().enumerate() {
            let mut s = Series::line(if i == 0 { &name } else { "" }, p.clone());
            s.colour = colour;
            series.push(s);
        }
        let starts = group.iter().filter_map(|p| p.first().copied()).collect();
        let ends = group.iter().filter_map(|p| p.last().copied()).collect();
        series.push(Series::markers("", starts, Marker::Circle, colour));
        series.push(Series::markers("", ends, Marker::Square, colour));
    }
    // The goals or targets the demonstration's last observation shows.
    if let Some(d) = demos.first() {
        let t = &d.trajectory;
        let targets = onedemo_envs::plane_targets(&spec.id, t.obs(t.len()), t.task());
        let at = |posed: bool| -> Vec<(f64, f64)> {
            targets
                .iter()
                .filter(|(_, p)| *p == posed)
                .map(|([x, y], _)| (f64::from(*x), f64::from(*y)))
                .collect()
        };
        let (posed, others) = (at(true), at(false));
        if !posed.is_empty() {
            series.push(Series::markers("the demo's goal", posed, Marker::Ring, 2));
        }
        if !others.is_empty() {
            series.push(Series::markers("other goals", others, Marker::Cross, 7));
        }
    }
    series.push(Series::markers("start", vec![], Marker::Circle, 7));
    series.push(Series::markers("end", vec![], Marker::Square, 7));
    let (x_label, y_label) = onedemo_envs::plane_axes(&spec.id)?;
    Some(Chart {
        title: format!(
            "{}: a demonstration and its imitation ({} episodes, mean {} {:.3})",
            spec.id,
            imitation.rollouts.len(),
            imitation.metric.name(),
            imitation.mean
        ),
        x_label: x_label.into(),
        y_label: y_label.into(),
        series,
        references: vec![],
        plane: true,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Issue 30, item 0: the picture holds every path point, the goals, and
    /// start and end markers; the demo's goal is marked as posed.
    #[test]
    fn the_paths_picture_holds_every_point_and_marks_goals_starts_and_ends() {
        let spec = onedemo_envs::entry("point-multi-goal").expect("env").spec;
        let set = crate::builtin::demos("point-multi-goal", Some(&spec)).expect("demos");
        // Demo 3 (goal 3, at (0.5, −0.5)), imitated by demos of other goals.
        let demo = vec![set[3].clone()];
        let imitation = Imitation {
            metric: spec.metric,
            task: set[3].trajectory.task(),
            rollouts: vec![set[0].clone(), set[1].clone()],
            mean: 0.0,
        };
        let chart = paths_chart(&spec, &demo, &imitation).expect("a plane");
        let [x0, x1, y0, y1] = chart.ranges();
        for s in &chart.series {
            for (x, y) in &s.points {
                assert!(
                    (x0..=x1).contains(x) && (y0..=y1).contains(y),
                    "{x}, {y} outside {x0}..{x1} × {y0}..{y1} ({})",
                    s.name
                );
            }
        }
        let named = |n: &str| chart.series.iter().find(|s| s.name.starts_with(n));
        let posed = named("the demo's goal").expect("the posed goal");
        assert_eq!(posed.points.len(), 1);
        assert_eq!(named("other goals").expect("the others").points.len(), 3);
        // The demo ends at its goal, and the legend says how far the imitation ended.
        let end = chart.series[0].points.last().copied().expect("a path");
        let g = posed.points[0];
        assert!(((end.0 - g.0).powi(2) + (end.1 - g.1).powi(2)).sqrt() < 0.05);
        assert!(named("imitation (ends ").is_some());
        let markers = chart
            .series
            .iter()
            .filter(|s| s.marker == Some(Marker::Square))
            .count();
        assert!(markers >= 2, "end markers");
        let svg = chart.to_svg().expect("svg");
        assert!(svg.contains("the demo&apos;s goal") || svg.contains("the demo's goal"));
        chart.to_png().expect("png");
    }
}
