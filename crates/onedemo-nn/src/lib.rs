//! # onedemo-nn
//!
//! The burn networks of One-Demo, on burn 0.22's flex CPU backend (modules
//! are plain structs; the device is chosen at run time). This crate and
//! `onedemo-sac` are the only ones that name burn types; conversions between
//! core's flat buffers and tensors live in [`convert`].
//!
//! **Status (issue 3, in progress):** the [`mlp::Mlp`] and the Gaussian-factor
//! trajectory encoder ([`encoder::GaussianEncoder`], Eqs. 3–5, masked product,
//! σ = sqrt(σ²) sampling) exist and are tested. The context policy, imitation
//! learner, baseline encoders, ICM, GAIL discriminator, checkpoints and the
//! benchmarks are still to come.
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
//! ```

pub mod checkpoint;
pub mod context;
pub mod context_policy;
pub mod convert;
pub mod encoder;
pub mod gail;
pub mod gaussian_head;
pub mod gru_encoder;
pub mod icm;
pub mod imitation;
pub mod last_obs_encoder;
pub mod mlp;
pub mod vae_encoder;
