//! Adam (Kingma & Ba 2015) on plain buffers, with exactly the arithmetic of
//! burn 0.22's `Adam` (β₁ = 0.9, β₂ = 0.999, ε = 1e-5, f32 throughout), so the
//! fused engine's steps match the burn engine's:
//! m ← β₁ m + (1 − β₁) g, v ← β₂ v + (1 − β₂) g²,
//! θ ← θ − lr · m · c / (√v + ε √(1 − β₂ᵗ)), c = √(1 − β₂ᵗ) / (1 − β₁ᵗ).

/// burn's default β₁.
pub const BETA_1: f32 = 0.9;
/// burn's default β₂.
pub const BETA_2: f32 = 0.999;
/// burn's default ε (PyTorch's is 1e-8).
pub const EPSILON: f32 = 1e-5;

/// The first and second moment of one parameter tensor.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Moments {
    /// m, one per parameter.
    pub m: Vec<f32>,
    /// v, one per parameter.
    pub v: Vec<f32>,
}

impl Moments {
    /// Zero moments for `n` parameters (a first step from zeros equals
    /// burn's first step from no state, bit for bit).
    pub fn zeros(n: usize) -> Self {
        Self {
            m: vec![0.0; n],
            v: vec![0.0; n],
        }
    }
}

/// x, or 0 when x is subnormal. A parameter whose gradient stays 0 (a dead
/// ReLU unit) has moments that decay geometrically through the subnormal
/// range, where every multiply takes a slow microcode path (measured: the
/// SAC update 3× slower after a few thousand steps). A subnormal moment
/// moves a parameter by less than 1e-33, so flushing it changes nothing a
/// parameter can resolve; it is the one place this engine's arithmetic
/// departs from burn's, which keeps subnormals.
#[inline]
fn flush(x: f32) -> f32 {
    if x.abs() < f32::MIN_POSITIVE { 0.0 } else { x }
}

/// The scalars of step t (1-based) at learning rate `lr`, shared by every
/// tensor of one optimizer.
#[derive(Debug, Clone, Copy)]
pub struct AdamStep {
    lr: f32,
    factor: f32,
    eps: f32,
}

impl AdamStep {
    /// Step `t` (t ≥ 1).
    pub fn new(lr: f64, t: u64) -> Self {
        let t = i32::try_from(t).unwrap_or(i32::MAX);
        let bias_correction2_sqrt = (1.0 - BETA_2.powi(t)).sqrt();
        Self {
            lr: lr as f32,
            factor: bias_correction2_sqrt / (1.0 - BETA_1.powi(t)),
            eps: EPSILON * bias_correction2_sqrt,
        }
    }

    /// Updates `moments` with `grad` and steps `params` (all of one length).
    pub fn apply(&self, params: &mut [f32], grad: &[f32], moments: &mut Moments) {
        assert!(params.len() == grad.len() && grad.len() == moments.m.len());
        let (b1, b2) = (BETA_1, BETA_2);
        let (f1, f2) = (1.0 - b1, 1.0 - b2);
        for (((p, &g), m), v) in params
            .iter_mut()
            .zip(grad)
            .zip(moments.m.iter_mut())
            .zip(moments.v.iter_mut())
        {
            *m = flush(*m * b1 + g * f1);
            *v = flush(*v * b2 + g * g * f2);
            *p -= (*m * self.factor / (v.sqrt() + self.eps)) * self.lr;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_step_moves_each_parameter_by_about_lr_against_its_gradient() {
        let mut p = vec![1.0f32, -2.0, 0.5];
        let mut m = Moments::zeros(3);
        AdamStep::new(1e-2, 1).apply(&mut p, &[3.0, -0.1, 0.0], &mut m);
        assert!((p[0] - (1.0 - 1e-2)).abs() < 1e-5, "{}", p[0]);
        assert!((p[1] - (-2.0 + 1e-2)).abs() < 1e-4, "{}", p[1]);
        assert_eq!(p[2], 0.5);
        assert!((m.m[0] - 0.3).abs() < 1e-6 && (m.v[0] - 0.009).abs() < 1e-6);
    }

    #[test]
    fn subnormal_moments_are_flushed_to_zero() {
        let mut p = vec![1.0f32];
        let mut m = Moments {
            m: vec![f32::MIN_POSITIVE],
            v: vec![f32::MIN_POSITIVE],
        };
        AdamStep::new(1e-3, 5).apply(&mut p, &[0.0], &mut m);
        assert_eq!((m.m[0], m.v[0]), (0.0, 0.0));
        assert_eq!(p[0], 1.0);
    }
}
