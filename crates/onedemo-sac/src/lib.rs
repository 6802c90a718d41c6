//! # onedemo-sac
//!
//! Soft Actor-Critic (Haarnoja et al. 2018b: twin critics, target critics,
//! automatic temperature toward −dim(A)) on burn's flex backend, built from
//! `onedemo-nn` parts. It is One-Demo's explorer ρ and the paper's RL
//! baseline. Defaults are the paper's Table 1 ([`SacConfig`]).

pub(crate) mod burn_engine;
pub mod checkpoint;
pub mod conditioned;
pub mod config;
pub mod explorer;
pub mod fused;
pub mod networks;
pub mod polyak;
pub mod sac;
pub mod trainer;

pub use config::{Engine, SacConfig, Temperature};
pub use sac::{Sac, SacParameters, UpdateStats};
pub use trainer::{RlTrainer, SacPolicy, TrainError};
