//! The lockstep diagnostic of issue 24 for the BC step: a copy of E and π
//! stepped on exactly the burn learner's batches and z noise (the burn
//! learner drives; the copy never feeds anything back), recording after each
//! step how far its parameters are from the burn learner's. The copy is the
//! fused engine (the engine comparison) or a second burn learner with one
//! setting moved by a few ulps (the rounding control). The SAC counterpart is
//! `onedemo_sac::shadow`.

use super::imitation::FusedImitation;
use crate::imitation::ImitationLearner;
use crate::trajectory_encoder::TrajectoryEncoder;

/// The copy that follows the burn learner.
pub enum ShadowEngine {
    /// The fused engine (the comparison).
    Fused(Box<FusedImitation>),
    /// A second burn learner (the control: e.g. its learning rate moved by
    /// 2 ulps), built from the same seeds as the learner it follows.
    Burn(Box<ImitationLearner<TrajectoryEncoder>>),
}

impl ShadowEngine {
    /// E's and π's parameters in burn's order.
    pub fn parameters(&self) -> (Vec<Vec<f32>>, Vec<Vec<f32>>) {
        let values = |p: Vec<(Vec<usize>, Vec<f32>)>| -> Vec<Vec<f32>> {
            p.into_iter().map(|(_, v)| v).collect()
        };
        match self {
            ShadowEngine::Fused(f) => (
                f.encoder.net.parameter_values(),
                f.policy.parameter_values(),
            ),
            ShadowEngine::Burn(l) => (
                match &l.encoder {
                    TrajectoryEncoder::Gaussian(e) => values(crate::convert::parameters(e.net())),
                    other => values(crate::convert::parameters(other)),
                },
                values(crate::convert::parameters(&l.policy)),
            ),
        }
    }
}

/// How far the fused copy is from the burn learner after one step.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct ImitationDivergence {
    /// BC steps taken (1-based).
    pub step: u64,
    /// ‖θ_burn − θ_fused‖ / ‖θ_burn‖ over E's parameters.
    pub encoder_rel: f64,
    /// The same over π's.
    pub policy_rel: f64,
    /// The burn learner's loss at this step.
    pub loss: f32,
    /// The fused copy's loss on the same batch and noise.
    pub shadow_loss: f32,
}

/// The copy and its record.
pub struct ImitationShadow {
    /// The copy.
    pub engine: ShadowEngine,
    /// Records since the last [`ImitationShadow::take_log`].
    log: Vec<ImitationDivergence>,
    steps: u64,
}

impl ImitationShadow {
    /// A shadow starting from `engine` (the burn learner's current networks
    /// and noise stream, before its first step).
    pub fn new(engine: ShadowEngine) -> Self {
        Self {
            engine,
            log: Vec::new(),
            steps: 0,
        }
    }

    /// Records one step: the burn learner's parameters after it (`encoder`,
    /// `policy`, in burn's order) and both losses.
    pub fn record(
        &mut self,
        encoder: &[Vec<f32>],
        policy: &[Vec<f32>],
        loss: f32,
        shadow_loss: f32,
    ) {
        self.steps += 1;
        let (e, p) = self.engine.parameters();
        self.log.push(ImitationDivergence {
            step: self.steps,
            encoder_rel: relative_distance(encoder, &e),
            policy_rel: relative_distance(policy, &p),
            loss,
            shadow_loss,
        });
    }

    /// The records since the last call.
    pub fn take_log(&mut self) -> Vec<ImitationDivergence> {
        std::mem::take(&mut self.log)
    }
}

/// ‖a − b‖ / ‖a‖ over tensors given as flat vectors (‖a − b‖ when a = 0);
/// the tensors are paired in order.
pub fn relative_distance(a: &[Vec<f32>], b: &[Vec<f32>]) -> f64 {
    let (mut num, mut den) = (0.0f64, 0.0f64);
    for (x, y) in a.iter().zip(b) {
        for (p, q) in x.iter().zip(y) {
            num += (f64::from(*p) - f64::from(*q)).powi(2);
            den += f64::from(*p).powi(2);
        }
    }
    if den == 0.0 {
        num.sqrt()
    } else {
        (num / den).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn relative_distance_is_zero_for_equal_and_scaled_otherwise() {
        let a = vec![vec![3.0f32, 0.0], vec![4.0]];
        assert_eq!(relative_distance(&a, &a), 0.0);
        let b = vec![vec![3.0f32, 0.0], vec![4.5]];
        assert!((relative_distance(&a, &b) - 0.1).abs() < 1e-12);
        assert_eq!(relative_distance(&[vec![0.0]], &[vec![2.0]]), 2.0);
    }
}
