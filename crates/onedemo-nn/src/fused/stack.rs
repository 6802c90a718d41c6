//! A stack of [`Dense`] layers with ReLU between them: the fused engine's
//! MLP (the same function as `onedemo_nn::mlp::Mlp` with ReLU), with a
//! forward that keeps what its backward needs.

use super::adam::{AdamStep, Moments};
use super::dense::Dense;
use crate::layout::LayoutError;

/// Layers applied in order; ReLU after each but the last, and after the
/// last too when `relu_last` (the actor's trunk feeds its head through one).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Stack {
    /// The layers, input first.
    pub layers: Vec<Dense>,
    /// ReLU after the last layer.
    pub relu_last: bool,
}

/// Each layer's input, and the output (after the last ReLU if any), of one
/// forward pass over `rows` rows.
#[derive(Debug, Clone, Default)]
pub struct Tape {
    /// `acts[l]` is layer l's input; the last entry is the output.
    acts: Vec<Vec<f32>>,
    rows: usize,
}

impl Tape {
    /// The stack's output, rows × output.
    pub fn output(&self) -> &[f32] {
        self.acts.last().map_or(&[], Vec::as_slice)
    }
}

impl Stack {
    /// Output width.
    pub fn output(&self) -> usize {
        self.layers.last().map_or(0, |l| l.output)
    }

    fn relu_after(&self, l: usize) -> bool {
        l + 1 < self.layers.len() || self.relu_last
    }

    /// The forward pass over `rows` rows of `x`.
    pub fn forward(&self, x: &[f32], rows: usize) -> Tape {
        let mut tape = Tape::default();
        self.forward_into(x, rows, &mut tape);
        tape
    }

    /// [`Stack::forward`] into `tape`, reusing its buffers.
    pub fn forward_into(&self, x: &[f32], rows: usize, tape: &mut Tape) {
        tape.acts.resize_with(self.layers.len() + 1, Vec::new);
        tape.acts[0].clear();
        tape.acts[0].extend_from_slice(x);
        for (l, layer) in self.layers.iter().enumerate() {
            let (done, rest) = tape.acts.split_at_mut(l + 1);
            layer.forward_act(&done[l], rows, &mut rest[0], self.relu_after(l));
        }
        tape.rows = rows;
    }

    /// Back-propagates `dy` (∂L/∂output) through the pass in `tape`:
    /// accumulates parameter gradients when `params`, and returns ∂L/∂x
    /// when `input_grad`.
    pub fn backward(
        &mut self,
        tape: &Tape,
        dy: &[f32],
        params: bool,
        input_grad: bool,
    ) -> Option<Vec<f32>> {
        let mut g = dy.to_vec();
        self.backward_into(tape, &mut g, params, input_grad, &mut Vec::new());
        input_grad.then_some(g)
    }

    /// [`Stack::backward`] in place: `g` holds ∂L/∂output on entry and
    /// ∂L/∂x on return when `input_grad`; `scratch` is a reusable buffer.
    pub fn backward_into(
        &mut self,
        tape: &Tape,
        g: &mut Vec<f32>,
        params: bool,
        input_grad: bool,
        scratch: &mut Vec<f32>,
    ) {
        let rows = tape.rows;
        let dx = scratch;
        for l in (0..self.layers.len()).rev() {
            let want_dx = l > 0 || input_grad;
            let dx_out = want_dx.then_some(&mut *dx);
            if self.relu_after(l) {
                // ReLU passes the gradient where its output is positive
                // (burn's rule: none at exactly 0).
                self.layers[l].backward_through_relu(
                    &tape.acts[l],
                    &tape.acts[l + 1],
                    g,
                    rows,
                    params,
                    dx_out,
                );
            } else {
                self.layers[l].backward(&tape.acts[l], g, rows, params, dx_out);
            }
            if want_dx {
                std::mem::swap(g, dx);
            }
        }
    }

    /// Zeroes every layer's gradients.
    pub fn zero_grad(&mut self) {
        self.layers.iter_mut().for_each(Dense::zero_grad);
    }

    /// One Adam step of every layer.
    pub fn adam(&mut self, step: &AdamStep) {
        self.layers.iter_mut().for_each(|l| l.adam(step));
    }

    /// Polyak step toward `source` (same shape).
    pub fn polyak_from(&mut self, source: &Stack, tau: f64) {
        for (t, s) in self.layers.iter_mut().zip(&source.layers) {
            t.polyak_from(s, tau);
        }
    }

    /// The Adam moments of every (W, b), in burn's parameter order.
    pub fn moments(&self) -> Vec<Moments> {
        self.layers
            .iter()
            .flat_map(|l| [l.w_moments.clone(), l.b_moments.clone()])
            .collect()
    }

    /// Sets the moments from [`Stack::moments`]' layout; errors (nothing
    /// changed) when any length differs.
    pub fn set_moments(&mut self, moments: Vec<Moments>) -> Result<(), LayoutError> {
        let mut layers = self.layers.clone();
        if moments.len() != 2 * layers.len() {
            return Err(LayoutError::MomentCount {
                given: moments.len(),
                layers: layers.len(),
            });
        }
        let mut it = moments.into_iter();
        for l in &mut layers {
            l.w_moments = it.next().unwrap_or_else(|| Moments::zeros(0));
            l.b_moments = it.next().unwrap_or_else(|| Moments::zeros(0));
            if !l.is_consistent() {
                return Err(LayoutError::MomentShape {
                    input: l.input,
                    output: l.output,
                });
            }
        }
        self.layers = layers;
        Ok(())
    }

    /// Every (W, b) as a list in burn's parameter order.
    pub fn parameter_values(&self) -> Vec<Vec<f32>> {
        self.layers
            .iter()
            .flat_map(|l| [l.w.clone(), l.b.clone()])
            .collect()
    }

    /// The stack from burn-ordered (shape, values) pairs: a weight
    /// `[input, output]` then its bias, per layer.
    pub fn from_parameters(
        params: &[(Vec<usize>, Vec<f32>)],
        relu_last: bool,
    ) -> Result<Self, LayoutError> {
        if params.is_empty() || !params.len().is_multiple_of(2) {
            return Err(LayoutError::NotPairs(params.len()));
        }
        let mut layers = Vec::new();
        for pair in params.chunks_exact(2) {
            let ((ws, w), (bs, b)) = (&pair[0], &pair[1]);
            match (ws.as_slice(), bs.as_slice()) {
                ([i, o], [ob]) if o == ob && w.len() == i * o && b.len() == *o => {
                    layers.push(Dense::new(*i, *o, w.clone(), b.clone()));
                }
                _ => {
                    return Err(LayoutError::NotLinear {
                        weight: ws.clone(),
                        bias: bs.clone(),
                    });
                }
            }
        }
        if layers.windows(2).any(|p| p[0].output != p[1].input) {
            return Err(LayoutError::Disconnected);
        }
        Ok(Self { layers, relu_last })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn backward_matches_finite_differences_through_relus() {
        let sizes = [(3usize, 5usize), (5, 4), (4, 2)];
        let layers = sizes
            .iter()
            .enumerate()
            .map(|(n, &(i, o))| {
                let w = (0..i * o)
                    .map(|k| 0.5 * ((k + 7 * n) as f32).sin())
                    .collect();
                let b = (0..o).map(|k| 0.1 * (k as f32 - 1.0)).collect();
                Dense::new(i, o, w, b)
            })
            .collect();
        let mut s = Stack {
            layers,
            relu_last: false,
        };
        let rows = 3;
        let x: Vec<f32> = (0..rows * 3).map(|k| (k as f32 * 0.9).cos()).collect();
        let c: Vec<f32> = (0..rows * 2).map(|k| 1.0 - k as f32 * 0.3).collect();
        let loss = |s: &Stack, x: &[f32]| {
            let t = s.forward(x, rows);
            t.output()
                .iter()
                .zip(&c)
                .map(|(a, b)| f64::from(a * b))
                .sum::<f64>()
        };
        s.zero_grad();
        let tape = s.forward(&x, rows);
        let dx = s.backward(&tape, &c, true, true).expect("input gradient");
        let h = 1e-3f32;
        for k in 0..x.len() {
            let (mut xp, mut xq) = (x.clone(), x.clone());
            xp[k] += h;
            xq[k] -= h;
            let fd = (loss(&s, &xp) - loss(&s, &xq)) / f64::from(2.0 * h);
            assert!(
                (fd - f64::from(dx[k])).abs() < 2e-3,
                "x{k}: {fd} vs {}",
                dx[k]
            );
        }
        for k in 0..s.layers[0].w.len() {
            let (mut p, mut q) = (s.clone(), s.clone());
            p.layers[0].w[k] += h;
            q.layers[0].w[k] -= h;
            let fd = (loss(&p, &x) - loss(&q, &x)) / f64::from(2.0 * h);
            let g = f64::from(s.layers[0].grads().0[k]);
            assert!((fd - g).abs() < 2e-3, "w{k}: {fd} vs {g}");
        }
    }
}
