//! The Gaussian-factor encoder of [`crate::encoder`] (paper Eqs. 3–5) on
//! plain buffers: f_φ as a ReLU [`Stack`], the softplus/clamp variance and
//! the masked precision-weighted product written out, with the backward pass
//! derived by hand (issue 13: burn's per-operation cost made the encoder
//! slower than PyTorch at T = 200).
//!
//! Forward, per step k of trajectory i and latent dimension j:
//! (μ_k, r_k) = f_φ(s_k, a_k), σ²_k = clamp(softplus(r_k), 1e-6, 1e6),
//! p_k = m_k / σ²_k, P = Σ_k p_k (+ 1 with the prior), W = Σ_k p_k μ_k,
//! σ²_τ = 1/P, μ_τ = W σ²_τ.
//!
//! Backward from ∂L/∂μ_τ = g_μ and ∂L/∂σ²_τ = g_v:
//! ∂L/∂W = g_μ σ²_τ, ∂L/∂P = −(g_v + g_μ W) (σ²_τ)²,
//! ∂L/∂μ_k = ∂L/∂W · p_k, ∂L/∂p_k = ∂L/∂P + ∂L/∂W · μ_k,
//! ∂L/∂r_k = −∂L/∂p_k · p_k / σ²_k · softplus′(r_k) · [1e-6 ≤ softplus(r_k) ≤ 1e6].

use super::adam::AdamStep;
use super::stack::{Stack, Tape};
use crate::encoder::{GaussianEncoder, VAR_MAX, VAR_MIN};
use crate::mlp::Activation;

/// Per latent dimension j of one step: p_j = m / σ²_j and
/// dp_j = p_j / σ²_j · softplus′(r_j) · [1e-6 ≤ softplus(r_j) ≤ 1e6], with
/// σ²_j = clamp(softplus(r_j), 1e-6, 1e6) (`crate::encoder::GaussianEncoder::factors`).
/// Branch-free and free of library calls, so it vectorises.
#[inline(always)]
fn factor_precisions(raw: &[f32], m: f32, p: &mut [f32], dp: &mut [f32]) {
    for ((r, p), dp) in raw.iter().zip(p.iter_mut()).zip(dp.iter_mut()) {
        let (sp, dsp) = super::math::softplus(*r);
        let var = sp.clamp(VAR_MIN, VAR_MAX);
        let gate = if (VAR_MIN..=VAR_MAX).contains(&sp) {
            dsp
        } else {
            0.0
        };
        *p = m / var;
        *dp = *p / var * gate;
    }
}

super::simd::multiversion! {
    /// The forward's per-step pass (`out` is f_φ's `[batch·T, 2d]` output):
    /// P += p_k and W += p_k μ_k per trajectory, keeping p_k and ∂p_k/∂r_k
    /// per step in `kept` when given.
    fn accumulate_factors(
        out: &[f32],
        mask: &[f32],
        shape: (usize, usize),
        kept: Option<(&mut [f32], &mut [f32])>,
        total: &mut [f32],
        weighted: &mut [f32],
    ) {
        let (t, d) = shape;
        let mut kept = kept;
        let mut p = vec![0.0f32; d];
        let mut dp = vec![0.0f32; d];
        for (i, (tot, wsum)) in total.chunks_exact_mut(d).zip(weighted.chunks_exact_mut(d)).enumerate() {
            for k in 0..t {
                let row = i * t + k;
                let o = &out[row * 2 * d..(row + 1) * 2 * d];
                let (mu, raw) = o.split_at(d);
                factor_precisions(raw, mask[row], &mut p, &mut dp);
                for j in 0..d {
                    tot[j] += p[j];
                    wsum[j] += mu[j] * p[j];
                }
                if let Some((precision, dprecision)) = kept.as_mut() {
                    precision[row * d..(row + 1) * d].copy_from_slice(&p);
                    dprecision[row * d..(row + 1) * d].copy_from_slice(&dp);
                }
            }
        }
    }
}

super::simd::multiversion! {
    /// The backward's per-step pass: ∂L/∂μ_k and ∂L/∂r_k into `dout`
    /// (`[batch·T, 2d]`) from ∂L/∂μ_τ, ∂L/∂σ²_τ (the module docs' formulas).
    fn factor_grads(
        out: &[f32],
        pass: &EncoderPass,
        grads: (&[f32], &[f32]),
        shape: (usize, usize),
        dout: &mut [f32],
    ) {
        let ((d_mean, d_var), (t, d)) = (grads, shape);
        let (mut gw, mut gp) = (vec![0.0f32; d], vec![0.0f32; d]);
        for i in 0..pass.batch {
            for j in 0..d {
                let n = i * d + j;
                let v = pass.posterior.var[n];
                gw[j] = d_mean[n] * v;
                gp[j] = -(d_var[n] + d_mean[n] * pass.weighted[n]) * v * v;
            }
            for k in 0..t {
                let row = i * t + k;
                let mu = &out[row * 2 * d..row * 2 * d + d];
                let (p, dp) = (
                    &pass.precision[row * d..(row + 1) * d],
                    &pass.dprecision[row * d..(row + 1) * d],
                );
                let (dmu, draw) = dout[row * 2 * d..(row + 1) * 2 * d].split_at_mut(d);
                for j in 0..d {
                    dmu[j] = gw[j] * p[j];
                    draw[j] = -(gp[j] + gw[j] * mu[j]) * dp[j];
                }
            }
        }
    }
}

/// Why a fused encoder could not be built or run.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum FusedEncoderError {
    /// f_φ uses a nonlinearity the fused stack does not implement.
    #[error("the fused encoder implements ReLU hidden layers only, not {0:?}")]
    Activation(Activation),
    /// The parameters do not form an MLP with 2·d outputs.
    #[error("encoder parameters: {0}")]
    Parameters(String),
    /// A buffer has the wrong length.
    #[error("{what}: {got} values, expected {expected}")]
    Size {
        /// Which buffer.
        what: &'static str,
        /// Its required length.
        expected: usize,
        /// Its length.
        got: usize,
    },
}

/// f_φ and the product of its factors, on plain buffers.
#[derive(Debug, Clone)]
pub struct FusedEncoder {
    /// f_φ: (s, a) → (μ, r), 2·d outputs.
    pub net: Stack,
    latent: usize,
    prior: bool,
    /// Backward buffers, kept between calls (no allocation per step).
    dout: Vec<f32>,
    scratch: Vec<f32>,
}

/// A batch of posteriors, row-major `[batch, d]` each.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FusedPosterior {
    /// μ_τ.
    pub mean: Vec<f32>,
    /// σ²_τ.
    pub var: Vec<f32>,
}

/// What one forward pass keeps for its backward; reusable across passes
/// ([`FusedEncoder::forward_into`]).
#[derive(Debug, Clone, Default)]
pub struct EncoderPass {
    /// The posteriors.
    pub posterior: FusedPosterior,
    tape: Tape,
    batch: usize,
    steps: usize,
    /// Whether the per-step buffers below belong to this pass.
    kept: bool,
    /// p_k per (row, j).
    precision: Vec<f32>,
    /// p_k / σ²_k · softplus′ · clamp gate, per (row, j): ∂p_k/∂r_k = −this.
    dprecision: Vec<f32>,
    /// W per (trajectory, j).
    weighted: Vec<f32>,
}

impl FusedEncoder {
    /// The same network as a burn [`GaussianEncoder`] (its current parameters).
    pub fn from_burn(encoder: &GaussianEncoder) -> Result<Self, FusedEncoderError> {
        match encoder.net().activation() {
            Activation::Relu => {}
            other => return Err(FusedEncoderError::Activation(other)),
        }
        let net = Stack::from_parameters(&crate::convert::parameters(encoder.net()), false)
            .map_err(|e| FusedEncoderError::Parameters(e.to_string()))?;
        if net.output() != 2 * encoder.latent() {
            return Err(FusedEncoderError::Parameters(format!(
                "{} outputs for d = {}",
                net.output(),
                encoder.latent()
            )));
        }
        Ok(Self {
            net,
            latent: encoder.latent(),
            prior: encoder.prior(),
            dout: Vec::new(),
            scratch: Vec::new(),
        })
    }

    /// The latent size d.
    pub fn latent(&self) -> usize {
        self.latent
    }

    /// Input width: obs_dim + act_dim.
    pub fn input(&self) -> usize {
        self.net.layers.first().map_or(0, |l| l.input)
    }

    fn check(&self, steps: &[f32], mask: &[f32], batch: usize) -> Result<usize, FusedEncoderError> {
        if batch == 0 || !mask.len().is_multiple_of(batch) {
            return Err(FusedEncoderError::Size {
                what: "mask",
                expected: batch.max(1) * (mask.len() / batch.max(1)).max(1),
                got: mask.len(),
            });
        }
        let t = mask.len() / batch;
        let want = batch * t * self.input();
        if steps.len() != want {
            return Err(FusedEncoderError::Size {
                what: "steps",
                expected: want,
                got: steps.len(),
            });
        }
        Ok(t)
    }

    /// The posteriors only: `steps` `[batch, T, obs_dim + act_dim]` and
    /// `mask` `[batch, T]` (1 real, 0 padding), both row-major.
    pub fn encode(
        &self,
        steps: &[f32],
        mask: &[f32],
        batch: usize,
    ) -> Result<FusedPosterior, FusedEncoderError> {
        let mut pass = EncoderPass::default();
        self.pass_into(steps, mask, batch, false, &mut pass)?;
        Ok(pass.posterior)
    }

    /// [`FusedEncoder::encode`] into `pass`, reusing its buffers (`pass`
    /// then cannot be back-propagated).
    pub fn encode_into(
        &self,
        steps: &[f32],
        mask: &[f32],
        batch: usize,
        pass: &mut EncoderPass,
    ) -> Result<(), FusedEncoderError> {
        self.pass_into(steps, mask, batch, false, pass)
    }

    /// The forward pass, keeping what [`FusedEncoder::backward`] needs.
    pub fn forward(
        &self,
        steps: &[f32],
        mask: &[f32],
        batch: usize,
    ) -> Result<EncoderPass, FusedEncoderError> {
        let mut pass = EncoderPass::default();
        self.pass_into(steps, mask, batch, true, &mut pass)?;
        Ok(pass)
    }

    /// [`FusedEncoder::forward`] into `pass`, reusing its buffers.
    pub fn forward_into(
        &self,
        steps: &[f32],
        mask: &[f32],
        batch: usize,
        pass: &mut EncoderPass,
    ) -> Result<(), FusedEncoderError> {
        self.pass_into(steps, mask, batch, true, pass)
    }

    fn pass_into(
        &self,
        steps: &[f32],
        mask: &[f32],
        batch: usize,
        keep: bool,
        pass: &mut EncoderPass,
    ) -> Result<(), FusedEncoderError> {
        let t = self.check(steps, mask, batch)?;
        let d = self.latent;
        self.net.forward_into(steps, batch * t, &mut pass.tape);
        let out = pass.tape.output();
        let keep_len = if keep { batch * t * d } else { 0 };
        for buf in [&mut pass.precision, &mut pass.dprecision] {
            buf.resize(keep_len, 0.0);
        }
        let prior = if self.prior { 1.0 } else { 0.0 };
        let total = &mut pass.posterior.var;
        total.clear();
        total.resize(batch * d, prior);
        let weighted = &mut pass.weighted;
        weighted.clear();
        weighted.resize(batch * d, 0.0);
        let kept = keep.then_some((&mut pass.precision[..], &mut pass.dprecision[..]));
        accumulate_factors(out, mask, (t, d), kept, total, weighted);
        // σ²_τ = 1/P in place, then μ_τ = W σ²_τ.
        for v in total.iter_mut() {
            *v = v.recip();
        }
        pass.posterior.mean.clear();
        pass.posterior
            .mean
            .extend(weighted.iter().zip(total.iter()).map(|(w, v)| w * v));
        pass.batch = batch;
        pass.steps = t;
        pass.kept = keep;
        Ok(())
    }

    /// Back-propagates ∂L/∂μ_τ and ∂L/∂σ²_τ (each `[batch, d]`) through
    /// `pass`, accumulating f_φ's parameter gradients.
    pub fn backward(
        &mut self,
        pass: &EncoderPass,
        d_mean: &[f32],
        d_var: &[f32],
    ) -> Result<(), FusedEncoderError> {
        let d = self.latent;
        let (batch, t) = (pass.batch, pass.steps);
        for (what, g) in [("d_mean", d_mean), ("d_var", d_var)] {
            if g.len() != batch * d {
                return Err(FusedEncoderError::Size {
                    what,
                    expected: batch * d,
                    got: g.len(),
                });
            }
        }
        if !pass.kept {
            return Err(FusedEncoderError::Size {
                what: "pass (from encode, not forward)",
                expected: batch * t * d,
                got: 0,
            });
        }
        let out = pass.tape.output();
        let mut dout = std::mem::take(&mut self.dout);
        // Every entry is written below.
        dout.resize(batch * t * 2 * d, 0.0);
        factor_grads(out, pass, (d_mean, d_var), (t, d), &mut dout);
        self.net
            .backward_into(&pass.tape, &mut dout, true, false, &mut self.scratch);
        self.dout = dout;
        Ok(())
    }

    /// Zeroes f_φ's gradients.
    pub fn zero_grad(&mut self) {
        self.net.zero_grad();
    }

    /// One Adam step of f_φ on its accumulated gradients.
    pub fn adam(&mut self, step: &AdamStep) {
        self.net.adam(step);
    }

    /// f_φ's accumulated gradients, (∂W, ∂b) per layer in burn's order.
    pub fn grads(&self) -> Vec<Vec<f32>> {
        self.net
            .layers
            .iter()
            .flat_map(|l| {
                let (w, b) = l.grads();
                [w.to_vec(), b.to_vec()]
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::convert::{tensor2, tensor3, values};
    use crate::encoder::GaussianEncoderConfig;
    use burn::prelude::*;

    /// Every float parameter's gradient in burn's visiting order.
    fn burn_grads<M: burn::module::Module>(
        module: &M,
        grads: &burn::tensor::Gradients,
    ) -> Vec<Vec<f32>> {
        struct Gather<'a>(&'a burn::tensor::Gradients, Vec<Vec<f32>>);
        impl burn::module::ModuleVisitor for Gather<'_> {
            fn visit_float<const D: usize>(&mut self, param: &burn::module::Param<Tensor<D>>) {
                let g = param.val().grad(self.0).expect("parameter gradient");
                self.1.push(values(g));
            }
        }
        let mut g = Gather(grads, Vec::new());
        module.visit(&mut g);
        g.1
    }

    fn close(a: &[f32], b: &[f32], tol: f32, what: &str) {
        assert_eq!(a.len(), b.len(), "{what}: lengths");
        let scale = b.iter().fold(0.0f32, |m, x| m.max(x.abs())).max(1e-6);
        for (n, (x, y)) in a.iter().zip(b).enumerate() {
            assert!(
                (x - y).abs() <= tol * scale,
                "{what}[{n}]: fused {x} vs burn {y} (scale {scale})"
            );
        }
    }

    /// (steps, mask) for 3 trajectories of up to 7 steps, the last two padded.
    fn batch(width: usize) -> (Vec<f32>, Vec<f32>) {
        let (b, t) = (3, 7);
        let steps = (0..b * t * width)
            .map(|i| ((i * 37 % 23) as f32 - 11.0) / 7.0)
            .collect();
        let mut mask = vec![1.0; b * t];
        mask[t + 5] = 0.0;
        mask[t + 6] = 0.0;
        mask[2 * t + 6] = 0.0;
        (steps, mask)
    }

    #[test]
    fn forward_and_gradients_match_the_burn_encoder() {
        for prior in [false, true] {
            let device = Device::flex().autodiff();
            let burn_enc = crate::init::seeded(
                GaussianEncoderConfig::new(3, 2)
                    .with_latent(4)
                    .with_hidden(8)
                    .with_prior(prior)
                    .init(&device),
                &mut onedemo_core::seed::Seeds::new(11).rng("init"),
            );
            let mut fused = FusedEncoder::from_burn(&burn_enc).expect("relu encoder");
            let (steps, mask) = batch(5);
            let post = burn_enc.encode(
                tensor3(&steps, [3, 7, 5], &device),
                tensor2(&mask, 3, 7, &device),
            );
            // L = Σ c ⊙ μ_τ + Σ e ⊙ ln σ²_τ: both outputs reach the loss.
            let c: Vec<f32> = (0..12).map(|i| 0.3 * (i as f32 - 5.5)).collect();
            let e: Vec<f32> = (0..12).map(|i| 1.0 - 0.15 * i as f32).collect();
            let loss = (post.mean.clone() * tensor2(&c, 3, 4, &device)).sum()
                + (post.var.clone().log() * tensor2(&e, 3, 4, &device)).sum();
            let grads = loss.backward();
            let want = burn_grads(burn_enc.net(), &grads);

            let pass = fused.forward(&steps, &mask, 3).expect("sizes");
            close(&pass.posterior.mean, &values(post.mean), 1e-5, "mean");
            close(&pass.posterior.var, &values(post.var), 1e-5, "var");
            // ∂/∂σ² of e ln σ² is e / σ².
            let d_var: Vec<f32> = e
                .iter()
                .zip(&pass.posterior.var)
                .map(|(e, v)| e / v)
                .collect();
            fused.zero_grad();
            fused.backward(&pass, &c, &d_var).expect("sizes");
            let got = fused.grads();
            assert_eq!(got.len(), want.len());
            for (n, (g, w)) in got.iter().zip(&want).enumerate() {
                close(g, w, 1e-4, &format!("prior {prior}, parameter {n}"));
            }
            assert!(got.iter().flatten().any(|g| *g != 0.0));
        }
    }

    #[test]
    fn encode_equals_forward_and_bad_sizes_are_errors() {
        let device = Device::flex();
        let enc = GaussianEncoderConfig::new(3, 2)
            .with_latent(4)
            .init(&device);
        let mut fused = FusedEncoder::from_burn(&enc).expect("relu encoder");
        let (steps, mask) = batch(5);
        let a = fused.encode(&steps, &mask, 3).expect("sizes");
        let pass = fused.forward(&steps, &mask, 3).expect("sizes");
        assert_eq!(a, pass.posterior);
        // A reused pass gives the same numbers, also after a larger batch.
        let mut reused = EncoderPass::default();
        let (big, big_mask) = (vec![0.3; 5 * 7 * 5], vec![1.0; 5 * 7]);
        fused
            .forward_into(&big, &big_mask, 5, &mut reused)
            .expect("sizes");
        fused
            .forward_into(&steps, &mask, 3, &mut reused)
            .expect("sizes");
        assert_eq!(reused.posterior, pass.posterior);
        assert!(matches!(
            fused.encode(&steps[1..], &mask, 3),
            Err(FusedEncoderError::Size { what: "steps", .. })
        ));
        assert!(fused.encode(&steps, &mask, 4).is_err());
        assert!(fused.encode(&steps, &mask, 0).is_err());
        assert!(matches!(
            fused.backward(&pass, &[0.0; 11], &[0.0; 12]),
            Err(FusedEncoderError::Size { what: "d_mean", .. })
        ));
        let mut light = EncoderPass::default();
        fused
            .encode_into(&steps, &mask, 3, &mut light)
            .expect("sizes");
        assert!(fused.backward(&light, &[0.0; 12], &[0.0; 12]).is_err());
        let tanh = GaussianEncoderConfig::new(3, 2)
            .with_activation(Activation::Tanh)
            .init(&device);
        assert!(matches!(
            FusedEncoder::from_burn(&tanh),
            Err(FusedEncoderError::Activation(Activation::Tanh))
        ));
    }
}
