//! The tanh-Gaussian actor on plain buffers: the same function as
//! `networks::Actor` (ReLU trunk, mean and clamped log σ heads), its
//! reparameterised sample a = tanh(μ + σ ε) with log π(a|s), and the
//! hand-derived backward of both (Haarnoja et al. 2018, App. C).

use super::adam::{AdamStep, Moments};
use super::dense::Dense;
use super::stack::{Stack, Tape};
use onedemo_nn::gaussian_head::{LOG_STD_MAX, LOG_STD_MIN};
use onedemo_nn::layout::LayoutError;

/// π(a | s).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Actor {
    /// The trunk, ReLU after every layer.
    pub trunk: Stack,
    /// μ head.
    pub mean: Dense,
    /// log σ head (clamped to [LOG_STD_MIN, LOG_STD_MAX]).
    pub log_std: Dense,
}

/// One sampled pass: what the backward needs, and the sample.
#[derive(Debug, Clone)]
pub struct Sample {
    trunk: Tape,
    /// rows × act: a = tanh(u).
    pub action: Vec<f32>,
    /// rows: log π(a | s).
    pub log_prob: Vec<f32>,
    /// σ ε (∂u/∂log σ), rows × act.
    sigma_eps: Vec<f32>,
    /// Whether log σ was inside the clamp (the gradient passes), rows × act.
    in_range: Vec<bool>,
    rows: usize,
}

/// ½ log 2π in f32, as the burn head computes it.
fn half_log_2pi() -> f32 {
    0.5 * (2.0 * std::f32::consts::PI).ln()
}

/// log(1 + eˣ), identity above 20 (burn's softplus threshold).
fn softplus(x: f32) -> f32 {
    if x > 20.0 { x } else { x.exp().ln_1p() }
}

impl Actor {
    /// Action size.
    pub fn act_dim(&self) -> usize {
        self.mean.output
    }

    fn heads(&self, features: &[f32], rows: usize) -> (Vec<f32>, Vec<f32>) {
        let (mut mean, mut log_std) = (Vec::new(), Vec::new());
        self.mean.forward(features, rows, &mut mean);
        self.log_std.forward(features, rows, &mut log_std);
        (mean, log_std)
    }

    /// tanh(μ(s)) for `rows` observations.
    pub fn deterministic(&self, obs: &[f32], rows: usize) -> Vec<f32> {
        let tape = self.trunk.forward(obs, rows);
        let (mean, _) = self.heads(tape.output(), rows);
        mean.into_iter().map(f32::tanh).collect()
    }

    /// The reparameterised sample with standard-normal `noise` (rows × act).
    pub fn sample(&self, obs: &[f32], rows: usize, noise: &[f32]) -> Sample {
        let act = self.act_dim();
        assert_eq!(noise.len(), rows * act, "noise size");
        let trunk = self.trunk.forward(obs, rows);
        let (mean, raw_log_std) = self.heads(trunk.output(), rows);
        let n = rows * act;
        let (mut action, mut sigma_eps, mut in_range) = (
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
        );
        let mut log_prob = vec![0.0f32; rows];
        for (k, ((&mu, &raw), &eps)) in mean.iter().zip(&raw_log_std).zip(noise).enumerate() {
            let log_std = raw.clamp(LOG_STD_MIN, LOG_STD_MAX);
            let se = log_std.exp() * eps;
            let u = mu + se;
            let log_normal = eps * eps * -0.5 - log_std - half_log_2pi();
            // log(1 − tanh²u) = 2 (log 2 − u − softplus(−2u)), stable at |u| ≫ 1.
            let log_det = (-u + std::f32::consts::LN_2 - softplus(u * -2.0)) * 2.0;
            log_prob[k / act] += log_normal - log_det;
            action.push(u.tanh());
            sigma_eps.push(se);
            in_range.push((LOG_STD_MIN..=LOG_STD_MAX).contains(&raw));
        }
        Sample {
            trunk,
            action,
            log_prob,
            sigma_eps,
            in_range,
            rows,
        }
    }

    /// Accumulates the parameter gradients of a loss with ∂L/∂a =
    /// `d_action` (rows × act) and ∂L/∂log π = `d_log_prob` (rows) at
    /// `sample`. With a = tanh(u), u = μ + σ ε and ε held fixed:
    /// ∂a/∂u = 1 − a², ∂log π/∂u = 2 tanh u, ∂u/∂log σ = σ ε, and
    /// ∂log π/∂log σ = −1 directly.
    pub fn backward(&mut self, sample: &Sample, d_action: &[f32], d_log_prob: &[f32]) {
        let act = self.act_dim();
        let rows = sample.rows;
        let mut d_mean = Vec::with_capacity(rows * act);
        let mut d_log_std = Vec::with_capacity(rows * act);
        for k in 0..rows * act {
            let a = sample.action[k];
            let dlp = d_log_prob[k / act];
            let du = d_action[k] * (1.0 - a * a) + dlp * 2.0 * a;
            d_mean.push(du);
            d_log_std.push(if sample.in_range[k] {
                du * sample.sigma_eps[k] - dlp
            } else {
                0.0
            });
        }
        let features = sample.trunk.output();
        let (mut d_feat, mut d_feat_ls) = (Vec::new(), Vec::new());
        self.mean
            .backward(features, &d_mean, rows, true, Some(&mut d_feat));
        self.log_std
            .backward(features, &d_log_std, rows, true, Some(&mut d_feat_ls));
        for (a, b) in d_feat.iter_mut().zip(&d_feat_ls) {
            *a += b;
        }
        self.trunk.backward(&sample.trunk, &d_feat, true, false);
    }

    /// Zeroes every gradient.
    pub fn zero_grad(&mut self) {
        self.trunk.zero_grad();
        self.mean.zero_grad();
        self.log_std.zero_grad();
    }

    /// One Adam step of every parameter.
    pub fn adam(&mut self, step: &AdamStep) {
        self.trunk.adam(step);
        self.mean.adam(step);
        self.log_std.adam(step);
    }

    /// Adam moments in burn's parameter order.
    pub fn moments(&self) -> Vec<Moments> {
        let mut v = self.trunk.moments();
        for l in [&self.mean, &self.log_std] {
            v.push(l.w_moments.clone());
            v.push(l.b_moments.clone());
        }
        v
    }

    /// Sets the moments from [`Actor::moments`]' layout (nothing changed on
    /// an error).
    pub fn set_moments(&mut self, mut moments: Vec<Moments>) -> Result<(), LayoutError> {
        if moments.len() < 4 {
            return Err(LayoutError::Structure(
                "an actor's moments end with two heads",
            ));
        }
        let heads = moments.split_off(moments.len() - 4);
        let mut next = self.clone();
        next.trunk.set_moments(moments)?;
        let mut it = heads.into_iter();
        for l in [&mut next.mean, &mut next.log_std] {
            l.w_moments = it.next().unwrap_or_else(|| Moments::zeros(0));
            l.b_moments = it.next().unwrap_or_else(|| Moments::zeros(0));
            if !l.is_consistent() {
                return Err(LayoutError::Structure("head moments do not fit"));
            }
        }
        *self = next;
        Ok(())
    }

    /// Parameters in burn's order (trunk, μ head, log σ head).
    pub fn parameter_values(&self) -> Vec<Vec<f32>> {
        let mut v = self.trunk.parameter_values();
        for l in [&self.mean, &self.log_std] {
            v.push(l.w.clone());
            v.push(l.b.clone());
        }
        v
    }

    /// The actor from burn-ordered parameters (`networks::Actor`'s).
    pub fn from_parameters(params: &[(Vec<usize>, Vec<f32>)]) -> Result<Self, LayoutError> {
        if params.len() < 6 {
            return Err(LayoutError::Structure("an actor has a trunk and two heads"));
        }
        let (trunk, heads) = params.split_at(params.len() - 4);
        let trunk = Stack::from_parameters(trunk, true)?;
        let head = |p: &[(Vec<usize>, Vec<f32>)]| Stack::from_parameters(p, false);
        let mut mean = head(&heads[..2])?.layers;
        let mut log_std = head(&heads[2..])?.layers;
        let (mean, log_std) = (mean.remove(0), log_std.remove(0));
        if mean.input != trunk.output()
            || log_std.input != trunk.output()
            || mean.output != log_std.output
        {
            return Err(LayoutError::Structure("actor heads do not fit the trunk"));
        }
        Ok(Self {
            trunk,
            mean,
            log_std,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn actor() -> Actor {
        let d = |i: usize, o: usize, s: f32| {
            let w = (0..i * o).map(|k| 0.4 * (k as f32 * s).sin()).collect();
            Dense::new(i, o, w, vec![0.05; o])
        };
        Actor {
            trunk: Stack {
                layers: vec![d(3, 6, 0.7), d(6, 6, 1.3)],
                relu_last: true,
            },
            mean: d(6, 2, 0.5),
            log_std: d(6, 2, 0.9),
        }
    }

    #[test]
    fn backward_matches_finite_differences_of_a_sac_like_loss() {
        // L = Σ (c ⊙ a) + Σ α log π, the shape of SAC's actor loss.
        let rows = 3;
        let obs: Vec<f32> = (0..rows * 3).map(|k| (k as f32 * 0.8).cos()).collect();
        let noise: Vec<f32> = (0..rows * 2).map(|k| (k as f32 * 1.7).sin()).collect();
        let c: Vec<f32> = (0..rows * 2).map(|k| 0.5 - k as f32 * 0.2).collect();
        let alpha = 0.3f32;
        let loss = |a: &Actor| {
            let s = a.sample(&obs, rows, &noise);
            let q: f64 = s.action.iter().zip(&c).map(|(x, y)| f64::from(x * y)).sum();
            q + s.log_prob.iter().map(|l| f64::from(alpha * l)).sum::<f64>()
        };
        let mut a = actor();
        a.zero_grad();
        let s = a.sample(&obs, rows, &noise);
        a.backward(&s, &c, &vec![alpha; rows]);
        let h = 1e-3f32;
        let check = |name: &str, get: &dyn Fn(&mut Actor) -> &mut f32, g: f32| {
            let (mut p, mut q) = (a.clone(), a.clone());
            *get(&mut p) += h;
            *get(&mut q) -= h;
            let fd = (loss(&p) - loss(&q)) / f64::from(2.0 * h);
            assert!((fd - f64::from(g)).abs() < 3e-3, "{name}: {fd} vs {g}");
        };
        for k in 0..a.log_std.w.len() {
            check(
                "log_std.w",
                &|x: &mut Actor| &mut x.log_std.w[k],
                a.log_std.grads().0[k],
            );
        }
        for k in 0..a.mean.w.len() {
            check(
                "mean.w",
                &|x: &mut Actor| &mut x.mean.w[k],
                a.mean.grads().0[k],
            );
        }
        for k in 0..a.trunk.layers[0].w.len() {
            let g = a.trunk.layers[0].grads().0[k];
            check("trunk.w", &|x: &mut Actor| &mut x.trunk.layers[0].w[k], g);
        }
    }
}
