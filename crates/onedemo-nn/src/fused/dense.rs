//! One linear layer y = x W + b on contiguous row-major buffers, with its
//! gradient and Adam moments, and the matrix product every layer uses
//! (`gemm`, the kernel crate burn's flex backend multiplies with).

use super::adam::{AdamStep, Moments};

/// dst (m × n, row-major) = [dst +] lhs · rhs, lhs m × k and rhs k × n given
/// by their (row stride, column stride) in `lhs`/`rhs`. A product that
/// overwrites dst with row-major operands and n = 32 or 64 goes to
/// [`super::simd::narrow_product`] where the CPU has AVX-512F (the same
/// bits, ~2× faster: docs/benchmarks.md), anything else to `gemm`.
pub fn matmul(
    dst: &mut [f32],
    (m, n, k): (usize, usize, usize),
    lhs: &[f32],
    (lhs_rs, lhs_cs): (usize, usize),
    rhs: &[f32],
    (rhs_rs, rhs_cs): (usize, usize),
    accumulate: bool,
) {
    let row_major = lhs_rs == k && lhs_cs == 1 && rhs_rs == n && rhs_cs == 1;
    if !accumulate && row_major && super::simd::narrow_product(dst, (m, n, k), lhs, rhs) {
        return;
    }
    gemm_product(
        dst,
        (m, n, k),
        lhs,
        (lhs_rs, lhs_cs),
        rhs,
        (rhs_rs, rhs_cs),
        accumulate,
    )
}

/// [`matmul`] always through `gemm`.
// The one unsafe call of the engine: `gemm` takes raw pointers and strides.
#[allow(unsafe_code)]
pub fn gemm_product(
    dst: &mut [f32],
    (m, n, k): (usize, usize, usize),
    lhs: &[f32],
    (lhs_rs, lhs_cs): (usize, usize),
    rhs: &[f32],
    (rhs_rs, rhs_cs): (usize, usize),
    accumulate: bool,
) {
    if m == 0 || n == 0 {
        return;
    }
    // The kernel reads through raw pointers: check every index it can reach.
    let last = |rows: usize, cols: usize, rs: usize, cs: usize| {
        (rows.max(1) - 1) * rs + (cols.max(1) - 1) * cs
    };
    assert!(dst.len() >= m * n);
    if k > 0 {
        assert!(last(m, k, lhs_rs, lhs_cs) < lhs.len());
        assert!(last(k, n, rhs_rs, rhs_cs) < rhs.len());
    }
    // SAFETY: the asserts above bound every element the kernel touches, and
    // `dst` does not alias `lhs` or `rhs` (distinct borrows).
    unsafe {
        gemm::gemm(
            m,
            n,
            k,
            dst.as_mut_ptr(),
            1,
            n as isize,
            accumulate,
            lhs.as_ptr(),
            lhs_cs as isize,
            lhs_rs as isize,
            rhs.as_ptr(),
            rhs_cs as isize,
            rhs_rs as isize,
            1.0,
            1.0,
            false,
            false,
            false,
            gemm::Parallelism::None,
        );
    }
}

/// A linear layer: weight `[input, output]` row-major (burn's layout), bias
/// `[output]`, their gradients and Adam moments.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Dense {
    /// Input size.
    pub input: usize,
    /// Output size.
    pub output: usize,
    /// W, input × output.
    pub w: Vec<f32>,
    /// b.
    pub b: Vec<f32>,
    /// Adam moments of W.
    pub w_moments: Moments,
    /// Adam moments of b.
    pub b_moments: Moments,
    #[serde(skip)]
    grad_w: Vec<f32>,
    #[serde(skip)]
    grad_b: Vec<f32>,
}

impl Dense {
    /// A layer with the given weights (`w.len() == input * output`) and
    /// zero moments.
    pub fn new(input: usize, output: usize, w: Vec<f32>, b: Vec<f32>) -> Self {
        assert_eq!(w.len(), input * output, "weight size");
        assert_eq!(b.len(), output, "bias size");
        Self {
            input,
            output,
            w_moments: Moments::zeros(w.len()),
            b_moments: Moments::zeros(b.len()),
            grad_w: vec![0.0; w.len()],
            grad_b: vec![0.0; b.len()],
            w,
            b,
        }
    }

    /// Whether the moments (possibly read from a file) fit the layer.
    pub fn is_consistent(&self) -> bool {
        self.w.len() == self.input * self.output
            && self.b.len() == self.output
            && self.w_moments.m.len() == self.w.len()
            && self.w_moments.v.len() == self.w.len()
            && self.b_moments.m.len() == self.output
            && self.b_moments.v.len() == self.output
    }

    /// y (rows × output) = x (rows × input) W + b.
    pub fn forward(&self, x: &[f32], rows: usize, y: &mut Vec<f32>) {
        self.forward_act(x, rows, y, false);
    }

    /// y = x W + b, then ReLU when `relu`: the product, then one pass over y
    /// for the bias and the ReLU. `y` is reused when it already has the
    /// size (the product overwrites it), so a caller that keeps its buffers
    /// pays no allocation or page faults (issue 13's profile). The bias is
    /// added after the product, b + Σ x w in one rounding either way, so
    /// the result is the same as gemm accumulating onto b.
    pub fn forward_act(&self, x: &[f32], rows: usize, y: &mut Vec<f32>, relu: bool) {
        let n = rows * self.output;
        if y.len() != n {
            y.clear();
            y.resize(n, 0.0);
        }
        matmul(
            y,
            (rows, self.output, self.input),
            x,
            (self.input, 1),
            &self.w,
            (self.output, 1),
            false,
        );
        super::simd::add_bias(y, &self.b, relu);
    }

    /// Back-propagates `dy` (rows × output) at input `x`: accumulates ∂W,
    /// ∂b when `params`, and writes ∂x (rows × input) when given.
    pub fn backward(
        &mut self,
        x: &[f32],
        dy: &[f32],
        rows: usize,
        params: bool,
        dx: Option<&mut Vec<f32>>,
    ) {
        if params {
            self.ensure_grads();
            super::simd::add_row_sums(&mut self.grad_b, dy);
        }
        self.products_backward(x, dy, rows, params, dx);
    }

    /// [`Dense::backward`] for a layer followed by a ReLU whose output is
    /// `y`: `dy` (∂L/∂y) is masked in place to ∂L/∂(x W + b) — in the same
    /// pass as the bias gradient's sums, one sweep over dy less.
    pub fn backward_through_relu(
        &mut self,
        x: &[f32],
        y: &[f32],
        dy: &mut [f32],
        rows: usize,
        params: bool,
        dx: Option<&mut Vec<f32>>,
    ) {
        if params {
            self.ensure_grads();
            super::simd::relu_mask_and_row_sums(dy, y, &mut self.grad_b);
        } else {
            super::simd::relu_mask(dy, y);
        }
        self.products_backward(x, dy, rows, params, dx);
    }

    /// ∂W += xᵀ dy when `params`; ∂x = dy Wᵀ when `dx` is given.
    fn products_backward(
        &mut self,
        x: &[f32],
        dy: &[f32],
        rows: usize,
        params: bool,
        dx: Option<&mut Vec<f32>>,
    ) {
        let (i, o) = (self.input, self.output);
        if params {
            // ∂W = xᵀ dy: xᵀ is x read with strides (1, input).
            matmul(&mut self.grad_w, (i, o, rows), x, (1, i), dy, (o, 1), true);
        }
        if let Some(dx) = dx {
            // Overwritten by the product: reuse a buffer of the right size.
            if dx.len() != rows * i {
                dx.clear();
                dx.resize(rows * i, 0.0);
            }
            if super::simd::narrow_applies(i, o) {
                // ∂x = dy Wᵀ, Wᵀ copied row-major (i · o values, against the
                // product's rows · i · o) so the narrow kernel can take it.
                let mut wt = vec![0.0f32; i * o];
                for (r, row) in self.w.chunks_exact(o).enumerate() {
                    for (c, &v) in row.iter().enumerate() {
                        wt[c * i + r] = v;
                    }
                }
                matmul(dx, (rows, i, o), dy, (o, 1), &wt, (i, 1), false);
            } else {
                // ∂x = dy Wᵀ: Wᵀ is W read with strides (1, output).
                gemm_product(dx, (rows, i, o), dy, (o, 1), &self.w, (1, o), false);
            }
        }
    }

    fn ensure_grads(&mut self) {
        if self.grad_w.len() != self.w.len() {
            self.grad_w = vec![0.0; self.w.len()];
            self.grad_b = vec![0.0; self.b.len()];
        }
    }

    /// Sets the accumulated gradients to zero.
    pub fn zero_grad(&mut self) {
        self.ensure_grads();
        self.grad_w.fill(0.0);
        self.grad_b.fill(0.0);
    }

    /// The accumulated (∂W, ∂b).
    pub fn grads(&self) -> (&[f32], &[f32]) {
        (&self.grad_w, &self.grad_b)
    }

    /// One Adam step of W and b on the accumulated gradients.
    pub fn adam(&mut self, step: &AdamStep) {
        self.ensure_grads();
        step.apply(&mut self.w, &self.grad_w, &mut self.w_moments);
        step.apply(&mut self.b, &self.grad_b, &mut self.b_moments);
    }

    /// θ' ← τ θ + (1 − τ) θ' toward `source` (target networks), with burn's
    /// f32 rounding of the two coefficients.
    pub fn polyak_from(&mut self, source: &Dense, tau: f64) {
        let (keep, take) = ((1.0 - tau) as f32, tau as f32);
        for (t, s) in self.w.iter_mut().zip(&source.w) {
            *t = *t * keep + s * take;
        }
        for (t, s) in self.b.iter_mut().zip(&source.b) {
            *t = *t * keep + s * take;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn naive(a: &[f32], b: &[f32], m: usize, k: usize, n: usize) -> Vec<f32> {
        let mut c = vec![0.0; m * n];
        for i in 0..m {
            for j in 0..n {
                c[i * n + j] = (0..k).map(|l| a[i * k + l] * b[l * n + j]).sum();
            }
        }
        c
    }

    #[test]
    fn matmul_matches_the_definition_including_transposed_reads() {
        let (m, k, n) = (5, 7, 3);
        let a: Vec<f32> = (0..m * k).map(|i| (i as f32 * 0.37).sin()).collect();
        let b: Vec<f32> = (0..k * n).map(|i| (i as f32 * 0.11).cos()).collect();
        let mut c = vec![0.0; m * n];
        matmul(&mut c, (m, n, k), &a, (k, 1), &b, (n, 1), false);
        let want = naive(&a, &b, m, k, n);
        assert!(c.iter().zip(&want).all(|(x, y)| (x - y).abs() < 1e-5));
        // aᵀ (k × m) times c (m × n), a read transposed.
        let mut d = vec![1.0; k * n];
        matmul(&mut d, (k, n, m), &a, (1, k), &c, (n, 1), true);
        let at: Vec<f32> = (0..k * m).map(|i| a[(i % m) * k + i / m]).collect();
        let want = naive(&at, &c, k, m, n);
        assert!(d.iter().zip(&want).all(|(x, y)| (x - 1.0 - y).abs() < 1e-4));
    }

    #[test]
    fn backward_matches_finite_differences() {
        let (rows, i, o) = (4, 3, 2);
        let w: Vec<f32> = (0..i * o).map(|k| 0.3 * (k as f32).sin()).collect();
        let mut layer = Dense::new(i, o, w, vec![0.1, -0.2]);
        let x: Vec<f32> = (0..rows * i).map(|k| (k as f32 * 0.7).cos()).collect();
        // L = Σ y ⊙ c for a fixed c, so ∂L/∂y = c.
        let c: Vec<f32> = (0..rows * o).map(|k| 1.0 + k as f32 * 0.1).collect();
        let loss = |l: &Dense, x: &[f32]| {
            let mut y = Vec::new();
            l.forward(x, rows, &mut y);
            y.iter().zip(&c).map(|(a, b)| f64::from(a * b)).sum::<f64>()
        };
        layer.zero_grad();
        let mut dx = Vec::new();
        layer.backward(&x, &c, rows, true, Some(&mut dx));
        let h = 1e-2f32;
        for k in 0..i * o {
            let mut p = layer.clone();
            p.w[k] += h;
            let mut q = layer.clone();
            q.w[k] -= h;
            let fd = (loss(&p, &x) - loss(&q, &x)) / f64::from(2.0 * h);
            assert!((fd - f64::from(layer.grads().0[k])).abs() < 1e-3, "w{k}");
        }
        for k in 0..rows * i {
            let (mut xp, mut xq) = (x.clone(), x.clone());
            xp[k] += h;
            xq[k] -= h;
            let fd = (loss(&layer, &xp) - loss(&layer, &xq)) / f64::from(2.0 * h);
            assert!((fd - f64::from(dx[k])).abs() < 1e-3, "x{k}");
        }
        let db: f32 = (0..rows).map(|r| c[r * o]).sum();
        assert!((layer.grads().1[0] - db).abs() < 1e-5);
    }
}
