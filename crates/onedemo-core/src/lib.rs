//! # onedemo-core
//!
//! The parts of One-Demonstration Imitation Learning that need no neural
//! network and no physics engine: the environment contract, trajectories and
//! the FIFO buffer B, diagonal-Gaussian math (the product of Gaussians of
//! Eq. 4, the KL divergence), the diversity reward of Eq. 6 in O(N·d),
//! seeding, the single rollout loop, and demonstration files.
//!
//! ## A tour
//! ```
//! use onedemo_core::prelude::*;
//!
//! // One master seed per run, split into named streams.
//! let seeds = Seeds::new(42);
//! let mut rng = seeds.rng("example");
//!
//! // Three encodings (posteriors over z, d = 2) and their diversity rewards:
//! // R_i = Σ_j KL(N_i ‖ N_j), computed in O(N·d) (Eq. 6).
//! let z = GaussianBatch::new(2, vec![0.0, 0.0, 1.0, 0.0, 0.0, 3.0], vec![1.0; 6])?;
//! let rewards = kl_diversity(&z, &z)?;
//! assert!(rewards[2] > rewards[0]); // the outlier is the most novel
//!
//! // The product of per-step Gaussian factors (Eq. 4).
//! let a = DiagGaussian::new(vec![1.0], vec![1.0])?;
//! let b = DiagGaussian::new(vec![3.0], vec![1.0])?;
//! let post = product_of_gaussians(&[a, b], None)?;
//! assert_eq!((post.mean()[0], post.var()[0]), (2.0, 0.5));
//!
//! // A random policy (any `Policy`) drives any `Env` through `rollout`.
//! let mut policy = RandomPolicy::new(seeds.rng("policy"));
//! let mut action = [0.0f32; 2];
//! policy.act(&[0.0; 4], &mut action);
//! assert!(action.iter().all(|a| a.abs() <= 1.0));
//! # let _ = &mut rng;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Where to read next: [`env::Env`] (the contract), [`rollout::rollout`]
//! (the only loop that steps an env), [`diversity`] (Eq. 6 and its
//! derivation), [`demo`] (the on-disk format).

pub mod algorithm;
pub mod buffer;
pub mod checkpoint;
pub mod demo;
pub mod diversity;
pub mod env;
pub mod evaluation;
pub mod gaussian;
pub mod io;
pub mod knn;
pub mod mlp_policy;
pub mod policy;
pub mod prefix;
pub mod render;
pub mod reward;
pub mod rollout;
pub mod schedule;
pub mod seed;
pub mod task;
pub mod trajectory;

/// The names most users need, in one import.
pub mod prelude {
    pub use crate::buffer::{
        BufferSnapshot, StepBatch, TrajectoryBuffer, TrajectoryId, TransitionBatch,
    };
    pub use crate::demo::{DemoError, DemoMeta, Demonstration, load_demo_dir};
    pub use crate::diversity::{
        RewardNormalisation, euclidean_diversity, kl_diversity, normalise_rewards,
    };
    pub use crate::env::{Backend, Env, EnvError, EnvSpec, Metric, RewardPart, StepOutcome};
    pub use crate::evaluation::{DemoAgent, EvalReport, EvalSettings, evaluate, normalised_score};
    pub use crate::gaussian::{DiagGaussian, GaussianBatch, GaussianError, product_of_gaussians};
    pub use crate::policy::{Policy, RandomPolicy};
    pub use crate::rollout::{Episode, RolloutError, rollout};
    pub use crate::seed::{Rng, Seeds};
    pub use crate::task::Task;
    pub use crate::trajectory::{Trajectory, TrajectoryParts};
}
