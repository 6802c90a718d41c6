//! A trained deterministic policy as plain numbers: ReLU layers and a tanh
//! output, evaluated in f32 without any NN library. This is how a learned
//! expert (Hopper's SAC policy) is committed as an asset and run by crates
//! that do not depend on burn.

use crate::policy::Policy;

/// One affine layer y = x W + b, W stored row-major as `[input][output]`.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DenseLayer {
    /// Input width.
    pub input: usize,
    /// Output width.
    pub output: usize,
    /// `input × output` weights, row-major.
    pub weights: Vec<f32>,
    /// `output` biases.
    pub bias: Vec<f32>,
}

/// a = tanh(L_n(relu(… relu(L_1(s))))): SAC's deterministic action tanh(μ(s)).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MlpPolicy {
    /// Where the weights came from (command, seed, score), for the record.
    pub source: String,
    /// The layers, input first; ReLU between them, tanh after the last.
    pub layers: Vec<DenseLayer>,
}

/// Why a policy file was rejected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MlpPolicyError {
    /// Not valid JSON for an [`MlpPolicy`].
    #[error("policy file: {0}")]
    Parse(String),
    /// The layers do not fit together or have the wrong sizes.
    #[error("policy layer {layer}: {what}")]
    Shape {
        /// Which layer (0 = input).
        layer: usize,
        /// What is wrong.
        what: String,
    },
    /// A weight or bias is NaN or infinite.
    #[error("policy layer {layer}: non-finite parameter")]
    NonFinite {
        /// Which layer.
        layer: usize,
    },
}

impl MlpPolicy {
    /// Parses and validates a policy from JSON.
    pub fn from_json(text: &str) -> Result<Self, MlpPolicyError> {
        let p: Self =
            serde_json::from_str(text).map_err(|e| MlpPolicyError::Parse(e.to_string()))?;
        p.validate()?;
        Ok(p)
    }

    /// Checks the layers chain, have consistent sizes and finite values.
    pub fn validate(&self) -> Result<(), MlpPolicyError> {
        if self.layers.is_empty() {
            return Err(MlpPolicyError::Shape {
                layer: 0,
                what: "no layers".into(),
            });
        }
        for (k, l) in self.layers.iter().enumerate() {
            let shape = |what: String| MlpPolicyError::Shape { layer: k, what };
            if l.weights.len() != l.input * l.output || l.bias.len() != l.output {
                return Err(shape(format!(
                    "{} weights and {} biases for a {}×{} layer",
                    l.weights.len(),
                    l.bias.len(),
                    l.input,
                    l.output
                )));
            }
            if k > 0 && self.layers[k - 1].output != l.input {
                return Err(shape(format!(
                    "input {} after a layer of output {}",
                    l.input,
                    self.layers[k - 1].output
                )));
            }
            if !l.weights.iter().chain(&l.bias).all(|x| x.is_finite()) {
                return Err(MlpPolicyError::NonFinite { layer: k });
            }
        }
        Ok(())
    }

    /// Observation size.
    pub fn input(&self) -> usize {
        self.layers[0].input
    }

    /// Action size.
    pub fn output(&self) -> usize {
        self.layers[self.layers.len() - 1].output
    }

    /// The action for `obs` (lengths as declared; checked by `validate`'s
    /// shapes and asserted here in debug builds).
    pub fn action(&self, obs: &[f32]) -> Vec<f32> {
        debug_assert_eq!(obs.len(), self.input());
        let mut x = obs.to_vec();
        let last = self.layers.len() - 1;
        for (k, l) in self.layers.iter().enumerate() {
            let mut y = l.bias.clone();
            for (i, xi) in x.iter().enumerate() {
                let row = &l.weights[i * l.output..(i + 1) * l.output];
                for (yj, w) in y.iter_mut().zip(row) {
                    *yj += xi * w;
                }
            }
            for v in &mut y {
                *v = if k == last { v.tanh() } else { v.max(0.0) };
            }
            x = y;
        }
        x
    }
}

impl Policy for MlpPolicy {
    fn act(&mut self, obs: &[f32], action: &mut [f32]) {
        action.copy_from_slice(&self.action(obs));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tiny() -> MlpPolicy {
        MlpPolicy {
            source: "test".into(),
            layers: vec![
                DenseLayer {
                    input: 2,
                    output: 2,
                    weights: vec![1.0, -1.0, 0.5, 2.0],
                    bias: vec![0.0, 0.1],
                },
                DenseLayer {
                    input: 2,
                    output: 1,
                    weights: vec![1.0, 1.0],
                    bias: vec![-0.2],
                },
            ],
        }
    }

    #[test]
    fn computes_tanh_of_a_relu_network() {
        let p = tiny();
        // h = relu([1·1 + 2·0.5, 1·(−1) + 2·2 + 0.1]) = [2, 3.1]; a = tanh(5.1 − 0.2).
        let a = p.action(&[1.0, 2.0]);
        assert!((a[0] - 4.9f32.tanh()).abs() < 1e-6);
        // A negative pre-activation is cut by the ReLU: h = [0, 0.1 + 1 + 0] …
        let a = p.action(&[-1.0, 0.5]);
        let h = [(-1.0f32 + 0.25).max(0.0), (1.0f32 + 1.0 + 0.1).max(0.0)];
        assert!((a[0] - (h[0] + h[1] - 0.2).tanh()).abs() < 1e-6);
    }

    #[test]
    fn json_round_trip_and_bad_files_are_typed_errors() {
        let p = tiny();
        let text = serde_json::to_string(&p).unwrap();
        assert_eq!(MlpPolicy::from_json(&text).unwrap(), p);
        assert!(matches!(
            MlpPolicy::from_json("{"),
            Err(MlpPolicyError::Parse(_))
        ));
        let mut bad = p.clone();
        bad.layers[1].input = 3;
        bad.layers[1].weights.push(0.0);
        assert!(matches!(
            bad.validate(),
            Err(MlpPolicyError::Shape { layer: 1, .. })
        ));
        let mut bad = p.clone();
        bad.layers[0].bias.pop();
        assert!(matches!(
            bad.validate(),
            Err(MlpPolicyError::Shape { layer: 0, .. })
        ));
        let mut bad = p;
        bad.layers[0].weights[2] = f32::NAN;
        assert_eq!(bad.validate(), Err(MlpPolicyError::NonFinite { layer: 0 }));
    }
}
