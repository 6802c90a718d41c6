//! SAC's settings: the paper's Table 1 by default.

/// Every SAC setting, with the paper's Table 1 values as defaults.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SacConfig {
    /// Adam learning rate of actor, critics and temperature (Table 1: 3e-4).
    pub lr: f64,
    /// Discount γ (Table 1: 0.995; the authors' code used 0.99).
    pub gamma: f64,
    /// Replay capacity in transitions (Table 1: 50 000).
    pub buffer_capacity: usize,
    /// Environment steps taken with uniform random actions before learning (Table 1: 200).
    pub random_steps: usize,
    /// Hidden layers of actor and critics (Table 1: 3).
    pub layers: usize,
    /// Hidden width (Table 1: 64).
    pub hidden: usize,
    /// Minibatch size (Table 1: 64).
    pub batch_size: usize,
    /// Polyak coefficient τ of the target critics (Table 1: 0.005).
    pub tau: f64,
    /// Gradient steps per environment step (Table 1: 1).
    pub updates_per_step: usize,
    /// How the temperature α is set.
    pub temperature: Temperature,
    /// Which implementation runs the networks (the same function; see [`Engine`]).
    pub engine: Engine,
}

/// The implementation of SAC's networks and updates. Both compute the same
/// losses in the same order from the same weights and noise; they differ in
/// f32 summation order only (`tests/engines.rs` bounds the difference).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Engine {
    /// burn modules, autodiff and optimizer: the reference (every result in
    /// docs/results.md before issue 24 was computed on it; checkpoints that
    /// name no engine are its).
    Burn,
    /// Hand-derived backward passes on contiguous buffers (`crate::fused`),
    /// a few `gemm` products per layer: no per-operation framework cost,
    /// ~3.4× the burn engine's updates per second (docs/benchmarks.md).
    /// The default since issue 24: on the default One-Demo run it follows
    /// burn to rounding, and its scores over 20 seeds differ from burn's no
    /// more than burn's own under a 2-ulp change (docs/results.md §12).
    #[default]
    Fused,
}

/// The entropy temperature α.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "mode", rename_all = "snake_case")]
pub enum Temperature {
    /// Learn log α toward a target entropy (Haarnoja et al. 2018b); `None`: −dim(A).
    Auto {
        /// Initial α.
        initial: f64,
        /// Target entropy; −dim(A) when absent.
        target_entropy: Option<f64>,
    },
    /// A fixed α.
    Fixed {
        /// α.
        alpha: f64,
    },
}

/// The most units a hidden layer, and the most layers, a config may ask for
/// (far above any use; a larger number is a typo that would exhaust memory).
pub const MAX_WIDTH: usize = 1 << 16;
/// See [`MAX_WIDTH`].
pub const MAX_LAYERS: usize = 64;

/// A setting out of its range, or settings that do not fit together (the
/// explorers' and SAC's sections): the message names the key, e.g.
/// `sac.gamma = 1 must be in [0, 1)`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct InvalidSetting(pub String);

// Read as its message (`e.contains("sac.gamma")`).
impl std::ops::Deref for InvalidSetting {
    type Target = str;
    fn deref(&self) -> &str {
        &self.0
    }
}

impl From<String> for InvalidSetting {
    fn from(message: String) -> Self {
        Self(message)
    }
}

impl From<&str> for InvalidSetting {
    fn from(message: &str) -> Self {
        Self(message.into())
    }
}

impl SacConfig {
    /// Checks every setting's range; the message names the key (`sac.<key>`).
    pub fn validate(&self) -> Result<(), InvalidSetting> {
        let positive = |name: &str, v: f64| -> Result<(), InvalidSetting> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(format!("sac.{name} = {v} must be a positive finite number").into())
            }
        };
        let count = |name: &str, v: usize, max: usize| -> Result<(), InvalidSetting> {
            if (1..=max).contains(&v) {
                Ok(())
            } else {
                Err(format!("sac.{name} = {v} must be in 1..={max}").into())
            }
        };
        positive("lr", self.lr)?;
        if !(0.0..1.0).contains(&self.gamma) {
            return Err(format!("sac.gamma = {} must be in [0, 1)", self.gamma).into());
        }
        if !(self.tau > 0.0 && self.tau <= 1.0) {
            return Err(format!("sac.tau = {} must be in (0, 1]", self.tau).into());
        }
        count("buffer_capacity", self.buffer_capacity, 1 << 30)?;
        count("layers", self.layers, MAX_LAYERS)?;
        count("hidden", self.hidden, MAX_WIDTH)?;
        count("batch_size", self.batch_size, 1 << 20)?;
        count("updates_per_step", self.updates_per_step, 1 << 10)?;
        if self.random_steps > 1 << 40 {
            return Err(format!("sac.random_steps = {} is too large", self.random_steps).into());
        }
        match self.temperature {
            Temperature::Auto {
                initial,
                target_entropy,
            } => {
                positive("temperature.initial", initial)?;
                if let Some(t) = target_entropy.filter(|t| !t.is_finite()) {
                    return Err(
                        format!("sac.temperature.target_entropy = {t} must be finite").into(),
                    );
                }
            }
            Temperature::Fixed { alpha } => {
                if !(alpha.is_finite() && alpha >= 0.0) {
                    return Err(
                        format!("sac.temperature.alpha = {alpha} must be finite and ≥ 0").into(),
                    );
                }
            }
        }
        Ok(())
    }

    /// The collect/train schedule (Table 1's random steps, minibatch and
    /// updates per step), declared here once and read by every loop that
    /// trains SAC (One-Demo's explorer, the RL baseline).
    pub fn schedule(&self) -> onedemo_core::schedule::OffPolicySchedule {
        onedemo_core::schedule::OffPolicySchedule {
            random_steps: self.random_steps,
            updates_per_step: self.updates_per_step,
            batch_size: self.batch_size,
        }
    }
}

impl Default for SacConfig {
    fn default() -> Self {
        Self {
            lr: 3e-4,
            gamma: 0.995,
            buffer_capacity: 50_000,
            random_steps: 200,
            layers: 3,
            hidden: 64,
            batch_size: 64,
            tau: 0.005,
            updates_per_step: 1,
            temperature: Temperature::Auto {
                initial: 1.0,
                target_entropy: None,
            },
            engine: Engine::default(),
        }
    }
}
