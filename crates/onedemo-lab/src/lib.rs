//! # onedemo-lab
//!
//! The laboratory above single runs (`onedemo-train`): many seeds of one
//! configuration with 95% confidence intervals ([`experiment`]), the
//! paper's experiments as one manifest — planned, split into shards, resumed,
//! reported by merging any set of shard directories ([`manifest`]) — and the
//! RL baseline line, SAC on the true reward per task, scored by One-Demo's
//! protocol ([`rl_baseline`]). Nothing here trains differently from a single
//! `onedemo train`: a seed of an experiment is exactly the run `onedemo
//! train --seed S` would be.
//!
//! ## A tour
//! ```no_run
//! use onedemo_lab::experiment::run_experiment;
//! use onedemo_train::config::TrainConfig;
//!
//! // Two seeds of the default config, shortened, two at a time.
//! let config = TrainConfig::default().with_overrides(&["iterations=2".into()])?;
//! let out = std::path::Path::new("runs/two-seeds");
//! let result = run_experiment(&config, &[0, 1], out, 2, &|_, _, _| {})?;
//! for row in &result.rows {
//!     println!("{}: {:.3} ± {:.3} normalised", row.agent, row.normalised.mean, row.normalised.half_width);
//! }
//! // out/results.md and out/curves.png hold the table and the curves.
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Where to read next: [`experiment::run_experiment`] (seeds in parallel,
//! the results table), [`manifest::Manifest`] (plan, shards, report),
//! [`rl_baseline`] (Fig. 3's RL line).

pub mod experiment;
pub mod manifest;
pub mod rl_baseline;
