//! The encoder a run trains, chosen by config (`encoder.kind`): the paper's
//! Gaussian-factor encoder (Eqs. 3–5), or one of Fig. 3's baselines — "MLP +
//! last observation" h = MLP(s_T), or One-Shot Imitation's GRU over the whole
//! (s, a) sequence. Everything downstream — the diversity rewards,
//! the diagnostics, the evaluation — reads a posterior N(μ, σ²); the last-obs
//! baselines' is a point, reported as μ = h with σ² = [`VAR_MIN`] (the Gaussian
//! encoder's own variance floor, 1e-6) in every dimension. Eq. 9's Euclidean
//! reward samples z ~ N(μ, σ²), so on this baseline it is ‖h_i − h_j‖ to
//! within 1e-3 — the baseline's "Euclidean diversity on h". The KL rewards of
//! a point are ‖Δh‖²/σ² and mean nothing; the run's config refuses them.

use crate::checkpoint::{CheckpointError, load_module, save_module};
use crate::context::{Context, ContextEncoder};
use crate::convert::{EncoderReads, PaddedSteps, pad_trajectories};
use crate::encoder::{GaussianEncoder, Posterior, VAR_MIN};
use crate::gru_encoder::GruEncoder;
use crate::last_obs_encoder::LastObsEncoder;
use crate::vae_encoder::VaeEncoder;
use burn::prelude::*;
use onedemo_core::seed::Rng;
use onedemo_core::trajectory::Trajectory;

/// E: the paper's encoder or one of the baselines. (One per run, never in a
/// collection, so the variants' size difference costs nothing; burn's Module
/// derive does not box.)
#[allow(clippy::large_enum_variant)]
#[derive(Module, Debug)]
pub enum TrajectoryEncoder {
    /// Product of per-step Gaussian factors (the paper).
    Gaussian(GaussianEncoder),
    /// h = MLP(s_T), deterministic (Fig. 3's "MLP + last-obs encoding").
    LastObs(LastObsEncoder),
    /// h = Linear(GRU state after the last real step), deterministic (Fig.
    /// 3's "One-Shot Imitation", Duan et al. 2017).
    Gru(GruEncoder),
    /// q(z | τ) = N(μ, σ²) from a masked mean of per-step features, trained
    /// with β·KL(q ‖ N(0, I)) added to the BC loss (Fig. 7, App. Q4): a true
    /// Gaussian posterior, so every diversity reward but the prefix one applies.
    Vae(VaeEncoder),
}

impl TrajectoryEncoder {
    /// The latent size d.
    pub fn latent(&self) -> usize {
        match self {
            TrajectoryEncoder::Gaussian(e) => e.latent(),
            TrajectoryEncoder::LastObs(e) => e.latent_dim(),
            TrajectoryEncoder::Gru(e) => e.latent_dim(),
            TrajectoryEncoder::Vae(e) => e.latent_dim(),
        }
    }

    /// The posterior of each padded trajectory (the last-obs baseline: μ = h,
    /// σ² = [`VAR_MIN`]).
    pub fn posterior(&self, batch: &PaddedSteps) -> Posterior {
        match self {
            TrajectoryEncoder::Gaussian(e) => e.encode(batch.steps.clone(), batch.mask.clone()),
            TrajectoryEncoder::Vae(e) => {
                let (mean, log_var) = e.posterior(batch);
                Posterior {
                    mean,
                    var: log_var.exp(),
                }
            }
            TrajectoryEncoder::LastObs(_) | TrajectoryEncoder::Gru(_) => {
                let mean = self.context(batch, None).z;
                let var = mean.ones_like() * VAR_MIN;
                Posterior { mean, var }
            }
        }
    }

    /// [`TrajectoryEncoder::posterior`] of core trajectories (padded here,
    /// reading what `reads` says: the last k steps only, App. Q8; the
    /// actions or not).
    pub fn encode_trajectories(
        &self,
        t: &[&Trajectory],
        reads: EncoderReads,
        device: &Device,
    ) -> Posterior {
        self.posterior(&pad_trajectories(t, reads, device))
    }

    /// Every prefix posterior (Eqs. 7–8), `[batch, T, d]` each — the
    /// Gaussian encoder only: the last-obs baseline encodes no prefixes.
    pub fn prefix_encodings(
        &self,
        steps: Tensor<3>,
        mask: Tensor<2>,
    ) -> Option<(Tensor<3>, Tensor<3>)> {
        match self {
            TrajectoryEncoder::Gaussian(e) => Some(e.prefix_encodings(steps, mask)),
            _ => None,
        }
    }
}

impl TrajectoryEncoder {
    /// Writes the variant's own module to `path` (atomically): the file
    /// holds no variant name, so a Gaussian encoder's checkpoint is the
    /// same file it was before this enum existed and older runs load. Which
    /// variant a file holds is the run's config's `encoder.kind`.
    pub fn save(&self, path: &std::path::Path) -> Result<(), CheckpointError> {
        match self {
            TrajectoryEncoder::Gaussian(e) => save_module(e, path),
            TrajectoryEncoder::LastObs(e) => save_module(e, path),
            TrajectoryEncoder::Gru(e) => save_module(e, path),
            TrajectoryEncoder::Vae(e) => save_module(e, path),
        }
    }

    /// Reads what [`TrajectoryEncoder::save`] wrote into this variant (or
    /// the enum's own record, with the variant's name before every tensor,
    /// which builds 1ad178b–7eb1da1 wrote).
    pub fn load(self, path: &std::path::Path) -> Result<Self, CheckpointError> {
        let enum_record = self.clone();
        self.load_bare(path)
            .or_else(|bare| load_module(enum_record, path).map_err(|_| bare))
    }

    fn load_bare(self, path: &std::path::Path) -> Result<Self, CheckpointError> {
        Ok(match self {
            TrajectoryEncoder::Gaussian(e) => TrajectoryEncoder::Gaussian(load_module(e, path)?),
            TrajectoryEncoder::LastObs(e) => TrajectoryEncoder::LastObs(load_module(e, path)?),
            TrajectoryEncoder::Gru(e) => TrajectoryEncoder::Gru(load_module(e, path)?),
            TrajectoryEncoder::Vae(e) => TrajectoryEncoder::Vae(load_module(e, path)?),
        })
    }
}

impl ContextEncoder for TrajectoryEncoder {
    fn context(&self, batch: &PaddedSteps, noise: Option<&mut Rng>) -> Context {
        match self {
            TrajectoryEncoder::Gaussian(e) => e.context(batch, noise),
            TrajectoryEncoder::LastObs(e) => e.context(batch, noise),
            TrajectoryEncoder::Gru(e) => e.context(batch, noise),
            TrajectoryEncoder::Vae(e) => e.context(batch, noise),
        }
    }

    fn latent_dim(&self) -> usize {
        self.latent()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::convert::values;
    use crate::encoder::GaussianEncoderConfig;
    use crate::last_obs_encoder::LastObsEncoderConfig;
    use onedemo_core::prelude::*;

    fn trajectory(end: f32, len: usize) -> Trajectory {
        let mut observations = vec![0.0; len * 2];
        observations.extend([end, -end]);
        Trajectory::new(TrajectoryParts {
            obs_dim: 2,
            act_dim: 1,
            observations,
            actions: vec![0.3; len],
            rewards: vec![0.0; len],
            terminated: false,
            truncated: true,
            task: Task::Empty,
        })
        .unwrap()
    }

    #[test]
    fn the_last_obs_posterior_is_h_of_the_final_observation_at_the_variance_floor() {
        let dev = Device::flex();
        let e = TrajectoryEncoder::LastObs(LastObsEncoderConfig::new(2).with_latent(3).init(&dev));
        let (a, b, c) = (trajectory(0.5, 4), trajectory(0.5, 9), trajectory(-0.5, 4));
        let p = e.encode_trajectories(&[&a, &b, &c], EncoderReads::ALL, &dev);
        let (m, v) = (values(p.mean), values(p.var));
        assert_eq!(m.len(), 9);
        assert!(v.iter().all(|x| *x == VAR_MIN));
        // Only the final observation matters: same end, same h; another end, another h.
        assert_eq!(m[0..3], m[3..6]);
        assert_ne!(m[0..3], m[6..9]);
        let padded = pad_trajectories(&[&a], EncoderReads::ALL, &dev);
        assert!(e.prefix_encodings(padded.steps, padded.mask).is_none());
    }

    #[test]
    fn the_gru_posterior_is_a_point_that_reads_the_whole_sequence() {
        let dev = Device::flex();
        let e = TrajectoryEncoder::Gru(
            crate::gru_encoder::GruEncoderConfig::new(3)
                .with_latent(4)
                .init(&dev),
        );
        // Same final observation, different lengths: a GRU tells them apart.
        let (a, b) = (trajectory(0.5, 4), trajectory(0.5, 9));
        let p = e.encode_trajectories(&[&a, &b], EncoderReads::ALL, &dev);
        let (m, v) = (values(p.mean), values(p.var));
        assert!(v.iter().all(|x| *x == VAR_MIN));
        assert_ne!(m[0..4], m[4..8]);
        assert_eq!(e.latent(), 4);
    }

    #[test]
    fn the_vae_posterior_is_its_q_and_its_context_carries_the_kl_term() {
        let dev = Device::flex();
        let vae = crate::vae_encoder::VaeEncoderConfig::new(3)
            .with_latent(2)
            .init(&dev);
        let e = TrajectoryEncoder::Vae(vae.clone());
        let t = trajectory(0.5, 5);
        let padded = pad_trajectories(&[&t], EncoderReads::ALL, &dev);
        let (mu, log_var) = vae.posterior(&padded);
        let p = e.posterior(&padded);
        assert_eq!(values(p.mean), values(mu));
        assert_eq!(values(p.var), values(log_var.exp()));
        assert!(e.context(&padded, None).aux_loss.is_some());
        assert!(e.prefix_encodings(padded.steps, padded.mask).is_none());
    }

    #[test]
    fn a_gaussian_encoders_file_is_the_bare_modules_so_older_checkpoints_load() {
        let dev = Device::flex();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("encoder.bpk");
        let config = GaussianEncoderConfig::new(2, 1).with_latent(3);
        let saved = crate::init::seeded(config.init(&dev), &mut Seeds::new(4).rng("a"));
        // What a checkpoint held before the enum: the bare module.
        save_module(&saved, &path).unwrap();
        let fresh = TrajectoryEncoder::Gaussian(config.init(&dev));
        let loaded = fresh.load(&path).unwrap();
        let t = trajectory(0.5, 6);
        let want = saved.encode_trajectories(&[&t], EncoderReads::ALL, &dev);
        let got = loaded.encode_trajectories(&[&t], EncoderReads::ALL, &dev);
        assert_eq!(values(want.mean.clone()), values(got.mean));
        // And the enum writes the same bare file back.
        let again = dir.path().join("again.bpk");
        loaded.save(&again).unwrap();
        assert_eq!(
            std::fs::read(&path).unwrap(),
            std::fs::read(&again).unwrap()
        );
        // The enum's own record (variant-prefixed tensors) loads as well.
        let prefixed = dir.path().join("prefixed.bpk");
        save_module(&loaded, &prefixed).unwrap();
        let from_prefixed = TrajectoryEncoder::Gaussian(config.init(&dev))
            .load(&prefixed)
            .unwrap();
        let got = from_prefixed.encode_trajectories(&[&t], EncoderReads::ALL, &dev);
        assert_eq!(values(want.mean.clone()), values(got.mean));
        // A file of another kind is a typed error, not a panic.
        let other = TrajectoryEncoder::LastObs(LastObsEncoderConfig::new(2).init(&dev));
        assert!(other.load(&path).is_err());
    }

    #[test]
    fn the_gaussian_variant_is_the_paper_encoder_unchanged() {
        let dev = Device::flex();
        let g = GaussianEncoderConfig::new(2, 1).with_latent(3).init(&dev);
        let e = TrajectoryEncoder::Gaussian(g.clone());
        let t = trajectory(0.5, 6);
        let want = g.encode_trajectories(&[&t], EncoderReads::ALL, &dev);
        let got = e.encode_trajectories(&[&t], EncoderReads::ALL, &dev);
        assert_eq!(values(want.mean), values(got.mean));
        assert_eq!(values(want.var), values(got.var));
        assert_eq!(e.latent(), 3);
    }
}
