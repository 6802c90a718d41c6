//! The lockstep diagnostic of issue 24 for the BC step: a fused copy of E and
//! π stepped on exactly the burn learner's batches and z noise (the burn
//! learner drives; the copy never feeds anything back), recording after each
//! step how far its parameters are from the burn learner's. The SAC
//! counterpart is `onedemo_sac::shadow`.

use super::imitation::FusedImitation;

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

/// The fused copy and its record.
#[derive(Debug, Clone)]
pub struct ImitationShadow {
    /// The copy.
    pub engine: FusedImitation,
    /// Records since the last [`ImitationShadow::take_log`].
    log: Vec<ImitationDivergence>,
    steps: u64,
}

impl ImitationShadow {
    /// A shadow starting from `engine` (built from the burn learner's
    /// current networks and noise stream, before its first step).
    pub fn new(engine: FusedImitation) -> Self {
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
        self.log.push(ImitationDivergence {
            step: self.steps,
            encoder_rel: relative_distance(encoder, &self.engine.encoder.net.parameter_values()),
            policy_rel: relative_distance(policy, &self.engine.policy.parameter_values()),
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
