//! Does the explorer move? (issue 25 § 2): on a locomotion task the
//! buffer B is only worth imitating from if it holds sustained locomotion,
//! and a hopper that falls within a hundred steps fills B with falls. The
//! record's locomotion numbers and the `locomotion.svg` picture of B's
//! forward positions over time say which it holds.
//!
//! The observation omits the body's x position (Gymnasium's convention, so
//! that a policy cannot depend on it); the forward position is recovered
//! from the declared forward-velocity entry ([`EnvSpec::forward_velocity`]):
//! x_k = Σ_{j ≤ k} v_j · dt, v_j the velocity observed after step j. The
//! velocity is observed clipped to ±10 m/s, far above what a hopper reaches.

use crate::plot::{Chart, Series};
use onedemo_core::buffer::TrajectoryBuffer;
use onedemo_core::env::EnvSpec;
use onedemo_core::trajectory::Trajectory;
use serde::{Deserialize, Serialize};

/// The locomotion numbers of a record (NaN where undefined).
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct Locomotion {
    /// Mean length (steps) of the episodes collected since the previous
    /// record: the explorer's survival on a terminating env.
    #[serde(deserialize_with = "crate::nan_json::nan_from_null")]
    pub episode_length: f64,
    /// Mean forward distance (m) those episodes covered.
    #[serde(deserialize_with = "crate::nan_json::nan_from_null")]
    pub forward_distance: f64,
    /// The largest forward distance of any trajectory in B.
    #[serde(deserialize_with = "crate::nan_json::nan_from_null")]
    pub buffer_max_distance: f64,
    /// Standard deviation across B's trajectories of their mean forward
    /// velocity (m/s): one gait or many?
    #[serde(deserialize_with = "crate::nan_json::nan_from_null")]
    pub velocity_spread: f64,
}

impl Default for Locomotion {
    fn default() -> Self {
        Self {
            episode_length: f64::NAN,
            forward_distance: f64::NAN,
            buffer_max_distance: f64::NAN,
            velocity_spread: f64::NAN,
        }
    }
}

/// Equal when every number is equal or both are NaN: records are compared
/// for identity (a resumed run against an uninterrupted one), and an env
/// without a forward velocity has NaN in both.
impl PartialEq for Locomotion {
    fn eq(&self, other: &Self) -> bool {
        let numbers = |l: &Self| {
            [
                l.episode_length,
                l.forward_distance,
                l.buffer_max_distance,
                l.velocity_spread,
            ]
        };
        numbers(self)
            .iter()
            .zip(numbers(other))
            .all(|(a, b)| *a == b || (a.is_nan() && b.is_nan()))
    }
}

/// x_1..x_T of `t` (m), or `None` without a declared forward velocity.
pub fn forward_positions(spec: &EnvSpec, t: &Trajectory) -> Option<Vec<f64>> {
    Some(integrate_velocity(t, spec.forward_velocity?, spec.dt))
}

/// x_1..x_T of `t` from its observation entry `velocity` and control step
/// `dt`: x_k = Σ_{j ≤ k} v_j · dt (the METRA explorer's x too).
pub fn integrate_velocity(t: &Trajectory, velocity: usize, dt: f64) -> Vec<f64> {
    let mut x = 0.0;
    (1..=t.len())
        .map(|k| {
            x += f64::from(t.obs(k)[velocity]) * dt;
            x
        })
        .collect()
}

fn mean(xs: impl Iterator<Item = f64>) -> f64 {
    let (n, s) = xs.fold((0usize, 0.0), |(n, s), x| (n + 1, s + x));
    if n == 0 { f64::NAN } else { s / n as f64 }
}

impl Locomotion {
    /// The numbers of `buffer`: the episodes with ids ≥ `since` (those since
    /// the previous record), and all of B for the maximum and the spread.
    pub fn measure(spec: &EnvSpec, buffer: &TrajectoryBuffer, since: u64) -> Self {
        let recent = || buffer.iter().filter(|(id, _)| id.0 >= since);
        let distance =
            |t: &Trajectory| forward_positions(spec, t).map(|x| x.last().copied().unwrap_or(0.0));
        let episode_length = mean(recent().map(|(_, t)| t.len() as f64));
        if spec.forward_velocity.is_none() {
            return Self {
                episode_length,
                ..Self::default()
            };
        }
        let all: Vec<(f64, usize)> = buffer
            .iter()
            .filter_map(|(_, t)| distance(t).map(|d| (d, t.len())))
            .collect();
        let velocities: Vec<f64> = all
            .iter()
            .filter(|(_, n)| *n > 0)
            .map(|(d, n)| d / (*n as f64 * spec.dt))
            .collect();
        let m = mean(velocities.iter().copied());
        Self {
            episode_length,
            forward_distance: mean(recent().filter_map(|(_, t)| distance(t))),
            buffer_max_distance: all.iter().map(|(d, _)| *d).fold(f64::NAN, f64::max),
            velocity_spread: mean(velocities.iter().map(|v| (v - m).powi(2))).sqrt(),
        }
    }
}

/// At most this many of B's trajectories are drawn (the latest), each at
/// most this many points: the picture stays a few hundred kilobytes.
const DRAWN: usize = 100;
const POINTS: usize = 250;

/// B's forward positions over time (the latest [`DRAWN`] trajectories,
/// faint) against the demos' (issue 25 § 2), or `None` without a declared
/// forward velocity or an empty B.
pub fn positions_chart(
    spec: &EnvSpec,
    buffer: &TrajectoryBuffer,
    demos: &[&Trajectory],
    title: &str,
) -> Option<Chart> {
    spec.forward_velocity?;
    let curve = |t: &Trajectory| -> Vec<(f64, f64)> {
        let x = forward_positions(spec, t).unwrap_or_default();
        let stride = x.len().div_ceil(POINTS).max(1);
        let mut points: Vec<(f64, f64)> = std::iter::once((0.0, 0.0))
            .chain(
                x.iter()
                    .enumerate()
                    .filter(|(k, _)| (k + 1) % stride == 0 || k + 1 == x.len())
                    .map(|(k, x)| ((k + 1) as f64, *x)),
            )
            .collect();
        points.dedup();
        points
    };
    let trajectories: Vec<&Trajectory> = buffer.iter().map(|(_, t)| t).collect();
    if trajectories.is_empty() {
        return None;
    }
    let latest = &trajectories[trajectories.len().saturating_sub(DRAWN)..];
    let mut series: Vec<Series> = latest
        .iter()
        .enumerate()
        .map(|(i, t)| {
            let name = if i == 0 {
                format!(
                    "B: latest {} of {} trajectories",
                    latest.len(),
                    trajectories.len()
                )
            } else {
                String::new()
            };
            Series {
                faint: true,
                colour: 0,
                ..Series::line(&name, curve(t))
            }
        })
        .collect();
    series.extend(demos.iter().enumerate().map(|(i, t)| Series {
        colour: 1,
        ..Series::line(if i == 0 { "demonstrations" } else { "" }, curve(t))
    }));
    Some(Chart {
        title: title.into(),
        x_label: "step".into(),
        y_label: "forward position x (m, from the velocity)".into(),
        series,
        references: vec![],
        plane: false,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use onedemo_core::env::{Backend, Metric};
    use onedemo_core::task::Task;
    use onedemo_core::trajectory::TrajectoryParts;

    fn spec(forward_velocity: Option<usize>) -> EnvSpec {
        EnvSpec {
            id: "toy".into(),
            version: 1,
            backend: Backend::Analytic,
            obs_dim: 2,
            act_dim: 1,
            horizon: 10,
            dt: 0.5,
            metric: Metric::Return,
            num_tasks: 1,
            obs_low: vec![-10.0; 2],
            obs_high: vec![10.0; 2],
            goal_space: vec![],
            goal_reference: vec![],
            task_entries: vec![],
            goal_low: vec![],
            goal_high: vec![],
            forward_velocity,
        }
    }

    /// A trajectory of `n` steps whose velocity entry (1) is `v` throughout.
    fn moving(n: usize, v: f32) -> Trajectory {
        Trajectory::new(TrajectoryParts {
            obs_dim: 2,
            act_dim: 1,
            observations: (0..=n).flat_map(|_| [0.0, v]).collect(),
            actions: vec![0.0; n],
            rewards: vec![0.0; n],
            terminated: true,
            truncated: false,
            task: Task::Empty,
        })
        .expect("a valid trajectory")
    }

    #[test]
    fn distances_integrate_the_velocity_and_spread_separates_gaits() {
        let s = spec(Some(1));
        let mut b = TrajectoryBuffer::new(100 * 11);
        b.push(moving(4, 1.0)).unwrap(); // 4 steps × 1 m/s × 0.5 s = 2 m
        b.push(moving(2, 3.0)).unwrap(); // 2 × 3 × 0.5 = 3 m
        let all = Locomotion::measure(&s, &b, 0);
        assert!((all.episode_length - 3.0).abs() < 1e-12);
        assert!((all.forward_distance - 2.5).abs() < 1e-9);
        assert!((all.buffer_max_distance - 3.0).abs() < 1e-9);
        // mean velocities 1 and 3: standard deviation 1.
        assert!((all.velocity_spread - 1.0).abs() < 1e-9);
        // Only the episodes since the last record count for length and distance.
        let recent = Locomotion::measure(&s, &b, 1);
        assert!((recent.episode_length - 2.0).abs() < 1e-12);
        assert!((recent.forward_distance - 3.0).abs() < 1e-9);
        // One gait: no spread.
        let mut same = TrajectoryBuffer::new(100 * 11);
        same.push(moving(4, 2.0)).unwrap();
        same.push(moving(6, 2.0)).unwrap();
        assert!(Locomotion::measure(&s, &same, 0).velocity_spread.abs() < 1e-9);
    }

    #[test]
    fn without_a_forward_velocity_only_the_length_is_defined() {
        let mut b = TrajectoryBuffer::new(100 * 11);
        b.push(moving(4, 1.0)).unwrap();
        let l = Locomotion::measure(&spec(None), &b, 0);
        assert_eq!(l.episode_length, 4.0);
        assert!(l.forward_distance.is_nan() && l.velocity_spread.is_nan());
        // Records compare equal across resumes, NaN included.
        assert_eq!(l, Locomotion::measure(&spec(None), &b, 0));
        assert_ne!(l, Locomotion::measure(&spec(None), &b, 1));
        assert!(positions_chart(&spec(None), &b, &[], "t").is_none());
    }

    #[test]
    fn the_chart_draws_every_trajectory_from_the_origin() {
        let s = spec(Some(1));
        let mut b = TrajectoryBuffer::new(100 * 11);
        b.push(moving(4, 1.0)).unwrap();
        let demo = moving(3, 2.0);
        let chart = positions_chart(&s, &b, &[&demo], "t").expect("a chart");
        assert_eq!(chart.series.len(), 2);
        assert_eq!(chart.series[0].points[0], (0.0, 0.0));
        assert_eq!(*chart.series[0].points.last().unwrap(), (4.0, 2.0));
        assert_eq!(*chart.series[1].points.last().unwrap(), (3.0, 3.0));
        assert!(chart.to_svg().is_ok());
    }
}
