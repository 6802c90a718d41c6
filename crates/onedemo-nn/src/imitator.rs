//! The Gaussian-factor encoder and context policy as core's [`Imitator`]
//! behaviour, so Algorithm 1 (`onedemo_core::algorithm`) can train them.

use crate::convert::EncoderReads;
use crate::convert::tensor2;
use crate::convert::values;
use crate::convert::with_parameters;
use crate::fused::imitation::{FusedImitation, FusedImitationBatch};
use crate::fused::shadow::{ImitationDivergence, ImitationShadow, ShadowEngine};
use crate::imitation::{ImitationBatch, ImitationLearner, LatentRecovery};
use crate::trajectory_encoder::TrajectoryEncoder;
use burn::prelude::*;
use onedemo_core::algorithm::{ComponentError, Imitator};
use onedemo_core::buffer::{TrajectoryBuffer, TrajectoryId};
use onedemo_core::gaussian::GaussianBatch;
use onedemo_core::seed::Rng;
use onedemo_core::trajectory::Trajectory;

/// E and π(s, z), trained on one (s, a) per trajectory; E's posteriors are
/// Gaussian (the last-obs baseline's a unit-variance point,
/// [`TrajectoryEncoder::posterior`]).
pub struct GaussianImitator {
    /// The learner.
    pub learner: ImitationLearner<TrajectoryEncoder>,
    /// The (autodiff) device the learner lives on.
    pub device: Device,
    /// What E reads of each trajectory (only the last k steps, paper Q8,
    /// Fig. 10; the actions or not), in training batches, posteriors and
    /// prefix posteriors alike.
    pub reads: EncoderReads,
    /// The fused engine's copy of E and π ([`GaussianImitator::enable_fused`]):
    /// when present it takes the BC steps and `learner`'s networks and
    /// noise stream are set from it after each, so everything that reads
    /// `learner` (encodings, evaluation, checkpoints) sees the trained networks.
    pub fused: Option<FusedImitation>,
    /// The lockstep diagnostic (issue 24): a fused copy stepped on the burn
    /// learner's batches and noise, never read back
    /// ([`GaussianImitator::attach_fused_shadow`]).
    pub shadow: Option<ImitationShadow>,
}

impl Imitator for GaussianImitator {
    fn imitation_step(
        &mut self,
        buffer: &TrajectoryBuffer,
        ids: &[TrajectoryId],
        rng: &mut Rng,
    ) -> Result<f64, ComponentError> {
        let (loss, _) = self.step_on_sample(buffer, ids, rng)?;
        Ok(loss)
    }

    fn encode(
        &mut self,
        trajectories: &[&Trajectory],
    ) -> Result<GaussianBatch<f64>, ComponentError> {
        Self::posteriors(&self.learner.encoder.valid(), trajectories, self.reads)
    }

    fn encode_prefixes(
        &mut self,
        trajectories: &[&Trajectory],
    ) -> Result<Vec<GaussianBatch<f64>>, ComponentError> {
        Self::prefix_posteriors(&self.learner.encoder.valid(), trajectories, self.reads)
    }
}

impl GaussianImitator {
    /// One joint step on one sampled (s, a) per trajectory of `ids`
    /// (docs/algorithm.md's minibatch); returns the loss and the batch it used,
    /// so a baseline can be stepped on exactly the same rows.
    pub fn step_on_sample(
        &mut self,
        buffer: &TrajectoryBuffer,
        ids: &[TrajectoryId],
        rng: &mut Rng,
    ) -> Result<(f64, ImitationBatch), ComponentError> {
        if self.fused.is_some() {
            return self.fused_step(buffer, ids, rng);
        }
        let steps = buffer.sample_steps(ids, rng)?;
        let batch = ImitationBatch::from_buffer(buffer, &steps, 1, self.reads, &self.device)?;
        let loss = self.learner.step(&batch);
        if let Some(shadow) = &mut self.shadow {
            let theirs = match &mut shadow.engine {
                ShadowEngine::Fused(f) => {
                    let b = FusedImitationBatch::from_buffer(buffer, &steps, 1, self.reads)?;
                    f.step(&b).map_err(|e| e.to_string())?
                }
                ShadowEngine::Burn(l) => l.step(&ImitationBatch::from_buffer(
                    buffer,
                    &steps,
                    1,
                    self.reads,
                    &self.device,
                )?),
            };
            let TrajectoryEncoder::Gaussian(e) = &self.learner.encoder else {
                return Err("the imitation shadow needs the Gaussian-factor encoder".into());
            };
            let values = |p: Vec<(Vec<usize>, Vec<f32>)>| -> Vec<Vec<f32>> {
                p.into_iter().map(|(_, v)| v).collect()
            };
            shadow.record(
                &values(crate::convert::parameters(e.net())),
                &values(crate::convert::parameters(&self.learner.policy)),
                loss,
                theirs,
            );
        }
        Ok((f64::from(loss), batch))
    }

    /// Attaches the lockstep diagnostic (issue 24): a fused copy of the burn
    /// learner's current networks and noise stream, stepped on the same
    /// batches after every burn step. Call it before the first step (the
    /// copy's Adam starts from zero moments, as the learner's does then);
    /// only on the burn engine with the Gaussian-factor encoder.
    pub fn attach_fused_shadow(&mut self) -> Result<(), ComponentError> {
        if self.fused.is_some() {
            return Err("the imitation shadow follows the burn engine; this one is fused".into());
        }
        let TrajectoryEncoder::Gaussian(e) = &self.learner.encoder else {
            return Err("the imitation shadow needs the Gaussian-factor encoder".into());
        };
        let engine = FusedImitation::from_burn(
            e,
            &self.learner.policy,
            self.learner.config().clone(),
            self.learner.rng().clone(),
        )
        .map_err(|e| e.to_string())?;
        self.shadow = Some(ImitationShadow::new(ShadowEngine::Fused(Box::new(engine))));
        Ok(())
    }

    /// [`GaussianImitator::attach_fused_shadow`] with a second burn learner
    /// as the copy (the rounding control): `learner` must hold the same
    /// networks and noise stream as this one's, typically built from the
    /// same seeds with one setting moved by a few ulps.
    pub fn attach_burn_shadow(
        &mut self,
        learner: ImitationLearner<TrajectoryEncoder>,
    ) -> Result<(), ComponentError> {
        if self.fused.is_some() {
            return Err("the imitation shadow follows the burn engine; this one is fused".into());
        }
        if !matches!(self.learner.encoder, TrajectoryEncoder::Gaussian(_)) {
            return Err("the imitation shadow needs the Gaussian-factor encoder".into());
        }
        self.shadow = Some(ImitationShadow::new(ShadowEngine::Burn(Box::new(learner))));
        Ok(())
    }

    /// The imitation shadow's records since the last call (empty without one).
    pub fn take_shadow_log(&mut self) -> Vec<ImitationDivergence> {
        self.shadow
            .as_mut()
            .map(ImitationShadow::take_log)
            .unwrap_or_default()
    }

    /// From now on the BC steps run on the fused engine (`imitation.engine =
    /// "fused"`), starting from `learner`'s current networks and noise
    /// stream (Adam from zero moments: restore a checkpoint's with
    /// [`FusedImitation::restore`]). The Gaussian-factor encoder only.
    pub fn enable_fused(&mut self) -> Result<(), ComponentError> {
        let TrajectoryEncoder::Gaussian(e) = &self.learner.encoder else {
            return Err("the fused imitation engine needs the Gaussian-factor encoder".into());
        };
        self.fused = Some(
            FusedImitation::from_burn(
                e,
                &self.learner.policy,
                self.learner.config().clone(),
                self.learner.rng().clone(),
            )
            .map_err(|e| e.to_string())?,
        );
        Ok(())
    }

    /// One fused step on the same rows [`GaussianImitator::sample`] draws,
    /// then `learner` set from it; the batch (as tensors) for the baselines.
    fn fused_step(
        &mut self,
        buffer: &TrajectoryBuffer,
        ids: &[TrajectoryId],
        rng: &mut Rng,
    ) -> Result<(f64, ImitationBatch), ComponentError> {
        let Some(fused) = &mut self.fused else {
            return Err("fused engine not enabled".into());
        };
        let steps = buffer.sample_steps(ids, rng)?;
        let batch = FusedImitationBatch::from_buffer(buffer, &steps, 1, self.reads)?;
        let loss = fused.step(&batch).map_err(|e| e.to_string())?;
        let l = &mut self.learner;
        l.encoder = with_parameters(l.encoder.clone(), &fused.encoder.net.parameter_values())?;
        l.policy = with_parameters(l.policy.clone(), &fused.policy.parameter_values())?;
        l.set_rng(fused.rng().clone());
        Ok((
            f64::from(loss),
            ImitationBatch::from_fused(&batch, &self.device),
        ))
    }

    /// The minibatch of [`GaussianImitator::step_on_sample`] (one sampled
    /// (s, a) per trajectory of `ids`), without a step.
    pub fn sample(
        &self,
        buffer: &TrajectoryBuffer,
        ids: &[TrajectoryId],
        rng: &mut Rng,
    ) -> Result<ImitationBatch, ComponentError> {
        let steps = buffer.sample_steps(ids, rng)?;
        Ok(ImitationBatch::from_buffer(
            buffer,
            &steps,
            1,
            self.reads,
            &self.device,
        )?)
    }

    /// [`GaussianImitator::step_on_sample`] with E also trained to recover
    /// `targets`, the latent c of each trajectory of `ids` (same order).
    pub fn step_on_sample_with_recovery(
        &mut self,
        buffer: &TrajectoryBuffer,
        ids: &[TrajectoryId],
        targets: &[Vec<f32>],
        recovery: LatentRecovery,
        rng: &mut Rng,
    ) -> Result<(f64, ImitationBatch), ComponentError> {
        if self.fused.is_some() {
            return Err("the latent-recovery term runs on the burn imitation engine only".into());
        }
        let d = self.learner.encoder.latent();
        if targets.len() != ids.len() || targets.iter().any(|c| c.len() != d) {
            return Err(format!(
                "{} latents for {} trajectories, each must have the encoder's {d} entries",
                targets.len(),
                ids.len()
            )
            .into());
        }
        let batch = self.sample(buffer, ids, rng)?;
        let flat: Vec<f32> = targets.concat();
        let c = tensor2(&flat, ids.len(), d, &self.device);
        let loss = self.learner.step_with_recovery(&batch, c, recovery);
        Ok((f64::from(loss), batch))
    }

    /// Every prefix posterior of each trajectory (row j: steps 0..=j; Eqs.
    /// 7–8) under an inference `encoder`, one core batch per trajectory.
    pub fn prefix_posteriors(
        encoder: &TrajectoryEncoder,
        trajectories: &[&Trajectory],
        reads: EncoderReads,
    ) -> Result<Vec<GaussianBatch<f64>>, ComponentError> {
        if trajectories.is_empty() {
            return Ok(vec![]);
        }
        let d = encoder.latent();
        // Prefixes start at the first step: every step, whatever `last_k`
        // (the config refuses the two together).
        let reads = EncoderReads {
            last_k: None,
            ..reads
        };
        let padded = crate::convert::pad_trajectories(trajectories, reads, &Device::flex());
        let t_max = padded.steps.dims()[1];
        let (mean, var) = encoder
            .prefix_encodings(padded.steps, padded.mask)
            .ok_or("prefix posteriors (Eqs. 7–8) need the Gaussian-factor encoder")?;
        let (mean, var) = (values(mean), values(var));
        trajectories
            .iter()
            .enumerate()
            .map(|(i, t)| {
                // Row i holds t_max prefixes; the first len are real.
                let rows = i * t_max * d..(i * t_max + t.len()) * d;
                let m = mean[rows.clone()].iter().map(|x| f64::from(*x)).collect();
                let v = var[rows].iter().map(|x| f64::from(*x)).collect();
                Ok(GaussianBatch::new(d, m, v)?)
            })
            .collect()
    }

    /// The posteriors N(μ_τ, σ²_τ) of `trajectories` under an inference
    /// (non-autodiff) `encoder`, as core's batch (validated: finite, σ² > 0).
    pub fn posteriors(
        encoder: &TrajectoryEncoder,
        trajectories: &[&Trajectory],
        reads: EncoderReads,
    ) -> Result<GaussianBatch<f64>, ComponentError> {
        let d = encoder.latent();
        if trajectories.is_empty() {
            return Ok(GaussianBatch::new(d, vec![], vec![])?);
        }
        let post = encoder.encode_trajectories(trajectories, reads, &Device::flex());
        let mean = values(post.mean).into_iter().map(f64::from).collect();
        let var = values(post.var).into_iter().map(f64::from).collect();
        Ok(GaussianBatch::new(d, mean, var)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::imitation::ImitationConfig;
    use onedemo_core::prelude::*;

    fn imitator() -> GaussianImitator {
        let device = Device::flex().autodiff();
        let (enc, pol) = crate::fused::imitation::tests::networks(3, &device);
        GaussianImitator {
            learner: ImitationLearner::new(
                TrajectoryEncoder::Gaussian(enc),
                pol,
                ImitationConfig::new(),
                Seeds::new(4).rng("z"),
            ),
            device,
            reads: EncoderReads::ALL,
            fused: None,
            shadow: None,
        }
    }

    /// The imitation shadow (issue 24) follows the burn learner to rounding,
    /// changes nothing the learner computes, and refuses a fused learner.
    #[test]
    fn the_fused_shadow_follows_the_burn_learner() {
        let buf = crate::fused::imitation::tests::buffer();
        let (mut with, mut alone) = (imitator(), imitator());
        with.attach_fused_shadow().expect("attach");
        let mut rng = Seeds::new(1).rng("minibatch");
        for _ in 0..6 {
            let ids = buf.sample_ids(4, &mut rng).expect("ids");
            let (mut r1, mut r2) = (rng.clone(), rng.clone());
            let (a, _) = with.step_on_sample(&buf, &ids, &mut r1).expect("step");
            let (b, _) = alone.step_on_sample(&buf, &ids, &mut r2).expect("step");
            assert_eq!(a, b, "the shadow changed the learner's loss");
            rng = r1;
        }
        let log = with.take_shadow_log();
        assert_eq!(
            log.iter().map(|d| d.step).collect::<Vec<_>>(),
            [1, 2, 3, 4, 5, 6]
        );
        for d in &log {
            assert!(d.encoder_rel < 1e-4 && d.policy_rel < 1e-4, "{d:?}");
            assert!(
                (d.loss - d.shadow_loss).abs() <= 1e-4 * d.loss.abs().max(1.0),
                "{d:?}"
            );
        }
        assert!(with.take_shadow_log().is_empty());
        // A burn copy with the same settings is bit-identical.
        let mut control = imitator();
        let copy = imitator().learner;
        control.attach_burn_shadow(copy).expect("attach");
        let mut rng = Seeds::new(1).rng("minibatch");
        for _ in 0..3 {
            let ids = buf.sample_ids(4, &mut rng).expect("ids");
            control.step_on_sample(&buf, &ids, &mut rng).expect("step");
        }
        for d in control.take_shadow_log() {
            assert_eq!((d.encoder_rel, d.policy_rel), (0.0, 0.0), "{d:?}");
            assert_eq!(d.loss, d.shadow_loss);
        }
        let mut fused = imitator();
        fused.enable_fused().expect("fused");
        assert!(fused.attach_fused_shadow().is_err());
    }
}
