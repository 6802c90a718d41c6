//! # onedemo-nn
//!
//! The burn networks of One-Demo, on burn 0.22's flex CPU backend (modules
//! are plain structs; the device is chosen at run time). This crate and
//! `onedemo-sac` are the only ones that name burn types; conversions between
//! core's flat buffers and tensors live in [`convert`].
//!
//! | file | what |
//! |---|---|
//! | [`mlp`] | MLP of configurable depth, width, activation |
//! | [`gaussian_head`] | tanh-squashed diagonal Gaussian head, stable log-probability (SAC's actor) |
//! | [`encoder`] | Gaussian-factor trajectory encoder (Eqs. 3–5): masked precision-weighted product, optional N(0, I) prior, prefix encodings (Eqs. 7–8), z = μ + √σ² ε |
//! | [`context`] | the [`context::ContextEncoder`] trait every encoder implements |
//! | [`trajectory_encoder`] | the encoder a run trains, by config: Gaussian factors or the last-obs baseline, one posterior API |
//! | [`gru_encoder`], [`last_obs_encoder`], [`vae_encoder`] | baseline encoders (One-Shot Imitation GRU, MLP on the last observation, VAE of Fig. 7) |
//! | [`context_policy`] | π(s, z) with `concat`, `net`, `cbn` conditioning (App. Q7); the context-free BC policy π(s) |
//! | [`imitation`] | joint encoder + policy step with separate Adam rates; the BC learner |
//! | [`hindsight`] | the goal-conditioned hindsight (GCSL-style) baseline π(s, g), g = a trajectory's final observation |
//! | [`icm`], [`gail`] | curiosity module (all three networks trained) and z-conditioned GAIL discriminator |
//! | [`checkpoint`] | burnpack save/load of modules and optimizer state, atomic writes |
//! | [`fused`] | plain-buffer layers, ReLU stacks and Adam with hand-written backward passes (`gemm`): SAC's fused engine and the fused Gaussian encoder |
//! | [`convert`], [`device`] | the one place for buffer ↔ tensor conversion; backend choice |
//!
//! ```
//! use burn::prelude::*;
//! use onedemo_nn::convert::{tensor2, tensor3};
//! use onedemo_nn::encoder::GaussianEncoderConfig;
//!
//! let device = Device::flex();
//! // f_φ over (s, a) pairs of a 12-dim observation and 2-dim action, d = 16.
//! let encoder = GaussianEncoderConfig::new(12, 2).init(&device);
//! // Two trajectories padded to 5 steps; the second has only 3 real steps.
//! let steps = tensor3(&vec![0.1; 2 * 5 * 14], [2, 5, 14], &device);
//! let mask = tensor2(&[1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0], 2, 5, &device);
//! let posterior = encoder.encode(steps, mask);
//! assert_eq!(posterior.mean.dims(), [2, 16]);
//!
//! // One imitation step (Alg. 1 lines 5–10) on trajectories from the buffer B.
//! use onedemo_core::prelude::*;
//! use onedemo_nn::context_policy::ContextPolicyConfig;
//! use onedemo_nn::imitation::{ImitationBatch, ImitationConfig, ImitationLearner};
//! let train = Device::flex().autodiff();
//! let mut buffer = TrajectoryBuffer::new(1_000);
//! for i in 0..4 {
//!     buffer.push(Trajectory::new(TrajectoryParts {
//!         obs_dim: 12, act_dim: 2,
//!         observations: vec![0.1 * i as f32; 11 * 12], actions: vec![0.5; 10 * 2],
//!         rewards: vec![0.0; 10], terminated: false, truncated: true, task: Task::Empty,
//!     })?)?;
//! }
//! let mut rng = Seeds::new(0).rng("minibatch");
//! let ids = buffer.sample_ids(20, &mut rng)?;
//! let steps = buffer.sample_steps(&ids, &mut rng)?;
//! // E reads every (s, a) of each trajectory (Eq. 3): `EncoderReads::ALL`.
//! use onedemo_nn::convert::EncoderReads;
//! let batch = ImitationBatch::from_buffer(&buffer, &steps, 1, EncoderReads::ALL, &train)?;
//! let mut learner = ImitationLearner::new(
//!     GaussianEncoderConfig::new(12, 2).init(&train),
//!     ContextPolicyConfig::new(12, 16, 2).init(&train),
//!     ImitationConfig::new(),
//!     Seeds::new(0).rng("z-noise"),
//! );
//! let loss = learner.step(&batch);
//! assert!(loss.is_finite());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod checkpoint;
pub mod context;
pub mod context_policy;
pub mod convert;
pub mod device;
pub mod encoder;
pub mod fused;
pub mod gail;
pub mod gaussian_head;
pub mod gru_encoder;
pub mod hindsight;
pub mod icm;
pub mod imitation;
pub mod imitator;
pub mod init;
pub mod last_obs_encoder;
pub mod layout;
pub mod mlp;
pub mod trajectory_encoder;
pub mod vae_encoder;
