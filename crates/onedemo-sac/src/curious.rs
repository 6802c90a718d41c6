//! SAC with a curiosity bonus (ICM, Pathak et al. 2017): the explorer of the
//! paper's "One-Shot Imitation + ICM" baseline (Fig. 3) and of Fig. 5's "ICM"
//! and "diversity + ICM" trajectory collection.
//!
//! Off-policy, the intrinsic reward is computed when a transition is replayed,
//! not when it was collected (the forward model it measures keeps learning):
//! each exploration step samples a batch from B, whose rewards are the
//! relabelled diversity rewards r_div (Alg. 1), and trains SAC on
//!
//!   r = w_div · r_div + η · ½‖φ̂(s') − φ(s')‖²,
//!
//! the forward model's error in ICM's feature space before this step, then
//! takes one ICM step (inverse + forward losses) on the same batch. With
//! w_div = 0 the explorer ignores diversity entirely (Fig. 5's "ICM").

use crate::sac::Sac;
use onedemo_core::algorithm::Explorer;
use onedemo_core::buffer::TransitionBatch;
use onedemo_core::policy::Policy;
use onedemo_nn::convert::tensor2;
use onedemo_nn::icm::{Icm, IcmLosses};

/// The curious explorer's settings (`[icm]` of a run's config; used with
/// `explorer = "icm_sac"`).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct IcmSettings {
    /// η, the curiosity bonus's weight.
    pub weight: f64,
    /// w_div, the relabelled diversity reward's weight: 0 gives Fig. 5's
    /// "ICM" (and the One-Shot Imitation baseline's explorer), 1 its
    /// "diversity + ICM".
    pub diversity_weight: f64,
    /// ICM's feature size.
    pub features: usize,
    /// Hidden width of its three 2-layer MLPs.
    pub hidden: usize,
    /// β: total loss (1 − β)·inverse + β·forward (Pathak et al.: 0.2).
    pub forward_weight: f64,
    /// Its Adam learning rate.
    pub lr: f64,
}

impl Default for IcmSettings {
    fn default() -> Self {
        // The networks' defaults are declared once, in onedemo-nn's IcmConfig.
        let icm = onedemo_nn::icm::IcmConfig::new(1, 1);
        Self {
            weight: 1.0,
            diversity_weight: 0.0,
            features: icm.features,
            hidden: icm.hidden,
            forward_weight: icm.forward_weight,
            lr: icm.lr,
        }
    }
}

impl IcmSettings {
    /// One-line errors naming the key.
    pub fn validate(&self) -> Result<(), crate::config::InvalidSetting> {
        for (key, v) in [
            ("icm.weight", self.weight),
            ("icm.diversity_weight", self.diversity_weight),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!("{key} = {v} must be ≥ 0").into());
            }
        }
        if self.weight == 0.0 && self.diversity_weight == 0.0 {
            return Err("icm.weight and icm.diversity_weight are both 0: no reward".into());
        }
        if !(self.forward_weight.is_finite() && (0.0..=1.0).contains(&self.forward_weight)) {
            return Err(format!(
                "icm.forward_weight = {} must be in [0, 1]",
                self.forward_weight
            )
            .into());
        }
        if !(self.lr.is_finite() && self.lr > 0.0) {
            return Err(format!("icm.lr = {} must be > 0", self.lr).into());
        }
        for (key, v) in [("icm.features", self.features), ("icm.hidden", self.hidden)] {
            if !(1..=crate::config::MAX_WIDTH).contains(&v) {
                return Err(
                    format!("{key} = {v} must be in 1..={}", crate::config::MAX_WIDTH).into(),
                );
            }
        }
        Ok(())
    }

    /// The ICM these settings describe.
    pub fn icm(&self, obs_dim: usize, act_dim: usize) -> onedemo_nn::icm::IcmConfig {
        onedemo_nn::icm::IcmConfig::new(obs_dim, act_dim)
            .with_features(self.features)
            .with_hidden(self.hidden)
            .with_forward_weight(self.forward_weight)
            .with_lr(self.lr)
    }

    /// The reward mix.
    pub fn weights(&self) -> CuriosityWeights {
        CuriosityWeights {
            curiosity: self.weight as f32,
            diversity: self.diversity_weight as f32,
        }
    }
}

/// How the two rewards mix.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CuriosityWeights {
    /// η, the curiosity bonus's weight.
    pub curiosity: f32,
    /// w_div, the diversity reward's weight (0: curiosity only).
    pub diversity: f32,
}

/// SAC on w_div · diversity + η · ICM, and the ICM it is rewarded by.
pub struct CuriousSac {
    /// The agent.
    pub sac: Sac,
    /// The curiosity module (trained on the explorer's replay batches).
    pub icm: Icm,
    /// The mix.
    pub weights: CuriosityWeights,
    /// The ICM losses of the last step (NaN before the first).
    pub last_losses: IcmLosses,
    device: burn::prelude::Device,
}

impl CuriousSac {
    /// Wraps `sac` and an `icm` whose networks live on an autodiff `device`.
    pub fn new(
        sac: Sac,
        icm: Icm,
        weights: CuriosityWeights,
        device: burn::prelude::Device,
    ) -> Self {
        Self {
            sac,
            icm,
            weights,
            last_losses: IcmLosses {
                inverse: f32::NAN,
                forward: f32::NAN,
            },
            device,
        }
    }

    /// The batch SAC trains on: `batch` with its rewards mixed with the
    /// curiosity bonus, and the bonus itself.
    pub fn mixed(&self, batch: &TransitionBatch) -> (TransitionBatch, Vec<f32>) {
        let n = batch.rewards.len();
        let od = batch.obs.len() / n.max(1);
        let ad = batch.actions.len() / n.max(1);
        let inference = burn::prelude::Device::flex();
        let bonus = self.icm.intrinsic_reward(
            tensor2(&batch.obs, n, od, &inference),
            tensor2(&batch.actions, n, ad, &inference),
            tensor2(&batch.next_obs, n, od, &inference),
        );
        let mut mixed = batch.clone();
        for (r, b) in mixed.rewards.iter_mut().zip(&bonus) {
            *r = self.weights.diversity * *r + self.weights.curiosity * b;
        }
        (mixed, bonus)
    }
}

impl Explorer for CuriousSac {
    fn policy(&mut self) -> &mut dyn Policy {
        &mut self.sac
    }

    /// One SAC step on the mixed rewards, then one ICM step on the batch.
    fn update(&mut self, batch: &TransitionBatch) {
        if batch.rewards.is_empty() {
            return;
        }
        let (mixed, _) = self.mixed(batch);
        self.sac.update(&mixed);
        let n = batch.rewards.len();
        let od = batch.obs.len() / n;
        let ad = batch.actions.len() / n;
        let d = &self.device;
        self.last_losses = self.icm.step(
            tensor2(&batch.obs, n, od, d),
            tensor2(&batch.actions, n, ad, d),
            tensor2(&batch.next_obs, n, od, d),
        );
    }

    // explore_step: the trait's default (a batch of B's transitions with
    // the relabelled rewards, then `update`).
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::SacConfig;
    use burn::prelude::*;
    use onedemo_core::seed::Seeds;
    use onedemo_nn::icm::IcmConfig;

    fn batch() -> TransitionBatch {
        TransitionBatch {
            obs: vec![0.1, 0.2, 0.3, 0.4],
            actions: vec![0.5, -0.5],
            rewards: vec![2.0, -1.0],
            next_obs: vec![0.2, 0.1, 0.4, 0.9],
            terminated: vec![0.0, 0.0],
        }
    }

    fn explorer(weights: CuriosityWeights) -> CuriousSac {
        let config = SacConfig {
            hidden: 8,
            layers: 1,
            ..SacConfig::default()
        };
        let dev = Device::flex().autodiff();
        CuriousSac::new(
            Sac::new(2, 1, config, &Seeds::new(0)),
            IcmConfig::new(2, 1).init(&dev),
            weights,
            dev,
        )
    }

    #[test]
    fn rewards_mix_diversity_and_the_forward_models_error() {
        let c = explorer(CuriosityWeights {
            curiosity: 0.5,
            diversity: 2.0,
        });
        let (mixed, bonus) = c.mixed(&batch());
        assert!(bonus.iter().all(|b| b.is_finite() && *b >= 0.0));
        for (i, r) in [2.0f32, -1.0].iter().enumerate() {
            assert!((mixed.rewards[i] - (2.0 * r + 0.5 * bonus[i])).abs() < 1e-6);
        }
        // Only the rewards change.
        assert_eq!(mixed.obs, batch().obs);
        // w_div = 0: curiosity alone.
        let only = explorer(CuriosityWeights {
            curiosity: 1.0,
            diversity: 0.0,
        });
        let (mixed, bonus) = only.mixed(&batch());
        assert_eq!(mixed.rewards, bonus);
    }

    #[test]
    fn bad_settings_are_one_line_errors_naming_the_key() {
        let bad = |f: &dyn Fn(&mut IcmSettings)| {
            let mut s = IcmSettings::default();
            f(&mut s);
            s.validate().expect_err("bad settings")
        };
        assert!(bad(&|s| s.weight = -1.0).contains("icm.weight"));
        assert!(bad(&|s| s.forward_weight = 2.0).contains("icm.forward_weight"));
        assert!(bad(&|s| s.weight = 0.0).contains("both 0"));
        assert!(bad(&|s| s.lr = f64::NAN).contains("icm.lr"));
        assert!(IcmSettings::default().validate().is_ok());
    }

    #[test]
    fn repeated_transitions_stop_being_novel() {
        let mut c = explorer(CuriosityWeights {
            curiosity: 1.0,
            diversity: 1.0,
        });
        let before: f32 = c.mixed(&batch()).1.iter().sum();
        for _ in 0..300 {
            c.update(&batch());
        }
        let after: f32 = c.mixed(&batch()).1.iter().sum();
        assert!(c.last_losses.forward.is_finite());
        assert!(after < 0.2 * before, "bonus {before} → {after}");
    }
}
