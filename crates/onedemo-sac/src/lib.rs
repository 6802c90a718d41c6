//! # onedemo-sac
//!
//! Soft Actor-Critic (Haarnoja et al. 2018b: twin critics, target critics,
//! automatic temperature toward −dim(A)), built from `onedemo-nn` parts. It is One-Demo's explorer ρ and the paper's RL
//! baseline. Defaults are the paper's Table 1 ([`SacConfig`]).
//!
//! Two engines compute the same SAC ([`Engine`], ADR 0008, 0010): `Fused`
//! (hand-derived backward passes on contiguous buffers, ~3.4× faster: the
//! default) and `Burn` (burn modules and autodiff: the reference).
//! [`shadow`] runs one beside the other on the same batches and noise, to
//! see where they part (issue 24's lockstep diagnostic).
//! Both read and write the same network files.
//!
//! One-Demo's explorers beyond plain SAC: [`conditioned`] (SAC on [s, t/T],
//! [s, goal] or [s, latent]: `goal_sac`, `latent_sac`) and [`curious`] (SAC
//! on the diversity reward and/or an ICM curiosity bonus: `icm_sac`).
//!
//! ```
//! use onedemo_core::buffer::TransitionBatch;
//! use onedemo_core::seed::Seeds;
//! use onedemo_sac::{Engine, Sac, SacConfig};
//!
//! let config = SacConfig { engine: Engine::Fused, ..SacConfig::default() };
//! let mut sac = Sac::new(3, 1, config, &Seeds::new(0));
//! let batch = TransitionBatch {
//!     obs: vec![0.1; 2 * 3],
//!     actions: vec![0.5, -0.5],
//!     rewards: vec![1.0, 0.0],
//!     next_obs: vec![0.2; 2 * 3],
//!     terminated: vec![0.0, 1.0],
//! };
//! let stats = sac.update(&batch);
//! assert!(stats.critic_loss.is_finite());
//! let explore = sac.act(&[0.1, 0.2, 0.3], false); // a sample of π(·|s)
//! let greedy = sac.act(&[0.1, 0.2, 0.3], true); // tanh(μ(s))
//! assert!(explore[0].abs() < 1.0 && greedy[0].abs() < 1.0);
//! let dir = std::env::temp_dir().join("onedemo-sac-doc");
//! sac.save(&dir).unwrap();
//! assert_eq!(Sac::load(&dir).unwrap().parameters(), sac.parameters());
//! ```

pub(crate) mod burn_engine;
pub mod checkpoint;
pub mod conditioned;
pub mod config;
pub mod curious;
pub mod explorer;
pub mod fused;
pub mod networks;
pub mod polyak;
pub mod sac;
pub mod shadow;
pub mod stats;
pub mod trainer;

pub use config::{Engine, InvalidSetting, SacConfig, Temperature};
pub use sac::Sac;
pub use shadow::{Divergence, ShadowConfig, ShadowError};
pub use stats::{SacParameters, UpdateStats};
pub use trainer::{RlTrainer, SacPolicy, TrainError};
