//! Runtime CPU dispatch for the fused engines' elementwise loops.
//!
//! The workspace builds for baseline x86-64 (SSE2), so the loops the
//! compiler vectorises (softplus and the precision product, bias and ReLU
//! passes) ran 4 lanes wide, while `gemm` picks its kernels at run time.
//! [`multiversion!`] compiles one loop body three times — for AVX-512F,
//! AVX2 and the baseline — and calls the widest the CPU has. The results are
//! the same bits on every path: Rust never fuses a multiply and an add on its
//! own and never reorders float sums, so each lane does the baseline's IEEE
//! operations in the baseline's order (`tests::every_path_gives_the_same_bits`).

/// `multiversion! { fn name(args) { body } }` defines `fn name(args)` that
/// runs `body` compiled for the widest vector unit the CPU reports.
macro_rules! multiversion {
    ($(#[$meta:meta])* $vis:vis fn $name:ident($($arg:ident : $ty:ty),* $(,)?) $body:block) => {
        $(#[$meta])*
        #[allow(unsafe_code)]
        $vis fn $name($($arg: $ty),*) {
            #[inline(always)]
            fn body($($arg: $ty),*) $body
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx512f")]
                fn avx512($($arg: $ty),*) {
                    body($($arg),*)
                }
                #[target_feature(enable = "avx2")]
                fn avx2($($arg: $ty),*) {
                    body($($arg),*)
                }
                if std::arch::is_x86_feature_detected!("avx512f") {
                    // SAFETY: the CPU has just said it has AVX-512F.
                    return unsafe { avx512($($arg),*) };
                }
                if std::arch::is_x86_feature_detected!("avx2") {
                    // SAFETY: the CPU has just said it has AVX2.
                    return unsafe { avx2($($arg),*) };
                }
            }
            body($($arg),*)
        }
    };
}
pub(crate) use multiversion;

multiversion! {
    /// y ← y + b per row (`b` one row), then ReLU when `relu`.
    pub fn add_bias(y: &mut [f32], b: &[f32], relu: bool) {
        for row in y.chunks_exact_mut(b.len()) {
            for (v, b) in row.iter_mut().zip(b) {
                let s = *v + b;
                *v = if relu { s.max(0.0) } else { s };
            }
        }
    }
}

multiversion! {
    /// sums ← sums + Σ_rows dy (`sums` one row): a bias gradient.
    pub fn add_row_sums(sums: &mut [f32], dy: &[f32]) {
        for row in dy.chunks_exact(sums.len()) {
            for (g, d) in sums.iter_mut().zip(row) {
                *g += d;
            }
        }
    }
}

multiversion! {
    /// g ← g where y > 0, else 0: ReLU's backward at its output y (burn's
    /// rule: no gradient at exactly 0). A select, not a branch.
    pub fn relu_mask(g: &mut [f32], y: &[f32]) {
        for (gi, &y) in g.iter_mut().zip(y) {
            *gi = if y > 0.0 { *gi } else { 0.0 };
        }
    }
}

multiversion! {
    /// [`relu_mask`] of g at y, and sums ← sums + Σ_rows of the masked g,
    /// in one pass (each entry masked, then added: the two passes' bits).
    pub fn relu_mask_and_row_sums(g: &mut [f32], y: &[f32], sums: &mut [f32]) {
        for (g, y) in g.chunks_exact_mut(sums.len()).zip(y.chunks_exact(sums.len())) {
            for ((gi, &y), s) in g.iter_mut().zip(y).zip(sums.iter_mut()) {
                *gi = if y > 0.0 { *gi } else { 0.0 };
                *s += *gi;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    multiversion! {
        fn softplus_sum(x: &[f32], out: &mut [f32]) {
            for (o, &x) in out.iter_mut().zip(x) {
                let (v, s) = crate::fused::math::softplus(x);
                *o = v / (1.0 + s) + x.max(0.0) * 0.37;
            }
        }
    }

    #[test]
    fn every_path_gives_the_same_bits() {
        let x: Vec<f32> = (0..4099)
            .map(|i| ((i as f32) * 0.731).sin() * 30.0)
            .collect();
        let mut fast = vec![0.0; x.len()];
        softplus_sum(&x, &mut fast);
        // The baseline: the same arithmetic with no vector unit named.
        let slow: Vec<f32> = x
            .iter()
            .map(|&x| {
                let (v, s) = crate::fused::math::softplus(x);
                v / (1.0 + s) + x.max(0.0) * 0.37
            })
            .collect();
        assert!(
            fast.iter()
                .zip(&slow)
                .all(|(a, b)| a.to_bits() == b.to_bits())
        );
        let (mut y, b) = (x.clone(), vec![0.5f32; 17]);
        add_bias(&mut y[..4080], &b, true);
        let want: Vec<f32> = x[..4080].iter().map(|v| (v + 0.5).max(0.0)).collect();
        assert_eq!(&y[..4080], &want[..]);
        let mut sums = vec![0.0f32; 17];
        add_row_sums(&mut sums, &x[..4080]);
        for (j, s) in sums.iter().enumerate() {
            let mut want = 0.0f32;
            for r in 0..240 {
                want += x[r * 17 + j];
            }
            assert_eq!(s.to_bits(), want.to_bits(), "column {j}");
        }
        let mut g = vec![1.0f32; x.len()];
        relu_mask(&mut g, &x);
        assert!(
            g.iter()
                .zip(&x)
                .all(|(g, x)| *g == if *x > 0.0 { 1.0 } else { 0.0 })
        );
        // Masking and summing in one pass = the two passes.
        let dy: Vec<f32> = x.iter().map(|v| v.cos()).collect();
        let (mut one, mut two) = (dy[..4080].to_vec(), dy[..4080].to_vec());
        let (mut s1, mut s2) = (vec![0.25f32; 17], vec![0.25f32; 17]);
        relu_mask_and_row_sums(&mut one, &x[..4080], &mut s1);
        relu_mask(&mut two, &x[..4080]);
        add_row_sums(&mut s2, &two);
        assert_eq!(one, two);
        assert!(s1.iter().zip(&s2).all(|(a, b)| a.to_bits() == b.to_bits()));
    }
}

/// Whether [`narrow_product`] takes products with `n` outputs and `k`
/// terms on this CPU (so a caller knows before preparing operands for it).
pub fn narrow_applies(n: usize, k: usize) -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        (n == 32 || n == 64)
            && (3..=128).contains(&k)
            && std::arch::is_x86_feature_detected!("avx512f")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        let _ = (n, k);
        false
    }
}

/// dst (rows × N) = lhs (rows × k, row-major) · rhs (k × N, row-major), for
/// the narrow layers (N = 32 or 64) on CPUs with AVX-512F: each output a
/// fused multiply-add chain over k from 0, as `gemm`'s FMA kernels compute
/// it, four rows at a time so each row of rhs is loaded once per four.
/// Returns false (dst untouched) where it does not apply; the caller then
/// uses `gemm`. Only taken where it gives `gemm`'s bits
/// (`narrow_tests::the_narrow_product_is_gemms_to_the_bit`): for k of 3 to
/// 128. `gemm` sums k ≤ 2 without FMA, and splits long sums into blocks
/// whose size follows the CPU's caches (k = 600 differed here, 300 did not).
#[allow(unsafe_code)]
pub fn narrow_product(
    dst: &mut [f32],
    (rows, n, k): (usize, usize, usize),
    lhs: &[f32],
    rhs: &[f32],
) -> bool {
    if !narrow_applies(n, k) || dst.len() < rows * n || lhs.len() < rows * k || rhs.len() < k * n {
        return false;
    }
    // Only x86-64 gets here: narrow_applies is false elsewhere.
    #[cfg(target_arch = "x86_64")]
    match n {
        // SAFETY: narrow_applies has just checked that the CPU has AVX-512F.
        32 => unsafe { narrow_avx512::<32>(dst, rows, k, lhs, rhs) },
        _ => unsafe { narrow_avx512::<64>(dst, rows, k, lhs, rhs) },
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (dst, rows, lhs, rhs);
    true
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn narrow_avx512<const N: usize>(dst: &mut [f32], rows: usize, k: usize, lhs: &[f32], rhs: &[f32]) {
    let rhs: Vec<&[f32; N]> = rhs[..k * N]
        .chunks_exact(N)
        .map(|w| w.try_into().expect("N entries"))
        .collect();
    let mut blocks = dst[..rows * N].chunks_exact_mut(4 * N);
    let mut r = 0;
    for block in &mut blocks {
        let mut acc = [[0.0f32; N]; 4];
        let a = &lhs[r * k..(r + 4) * k];
        for (kk, w) in rhs.iter().enumerate() {
            for (q, acc) in acc.iter_mut().enumerate() {
                let x = a[q * k + kk];
                for (c, w) in acc.iter_mut().zip(w.iter()) {
                    *c = x.mul_add(*w, *c);
                }
            }
        }
        for (out, acc) in block.chunks_exact_mut(N).zip(&acc) {
            out.copy_from_slice(acc);
        }
        r += 4;
    }
    for out in blocks.into_remainder().chunks_exact_mut(N) {
        let mut acc = [0.0f32; N];
        let a = &lhs[r * k..(r + 1) * k];
        for (x, w) in a.iter().zip(&rhs) {
            for (c, w) in acc.iter_mut().zip(w.iter()) {
                *c = x.mul_add(*w, *c);
            }
        }
        out.copy_from_slice(&acc);
        r += 1;
    }
}

#[cfg(test)]
mod narrow_tests {
    use super::*;

    #[test]
    fn the_narrow_product_is_gemms_to_the_bit() {
        let mut shapes = vec![(4099, 32, 14), (1001, 32, 32), (203, 64, 64), (7, 64, 17)];
        for rows in [1, 2, 3, 4, 5, 8, 15, 16, 17, 64, 256] {
            for k in [3, 8, 11, 14, 16, 32, 33, 64, 100, 128] {
                shapes.push((rows, 32, k));
                shapes.push((rows, 64, k));
            }
        }
        let mut bad = vec![];
        for (rows, n, k) in shapes {
            let lhs: Vec<f32> = (0..rows * k)
                .map(|i| ((i as f32) * 0.377).sin() * 3.0)
                .collect();
            let rhs: Vec<f32> = (0..k * n).map(|i| ((i as f32) * 0.911).cos()).collect();
            let mut ours = vec![f32::NAN; rows * n];
            if !narrow_product(&mut ours, (rows, n, k), &lhs, &rhs) {
                continue; // no AVX-512F here: gemm is used
            }
            let mut theirs = vec![0.0f32; rows * n];
            crate::fused::dense::gemm_product(
                &mut theirs,
                (rows, n, k),
                &lhs,
                (k, 1),
                &rhs,
                (n, 1),
                false,
            );
            let same = ours
                .iter()
                .zip(&theirs)
                .filter(|(a, b)| a.to_bits() == b.to_bits())
                .count();
            if same != rows * n {
                bad.push((rows, n, k));
            }
        }
        assert!(bad.is_empty(), "differ: {bad:?}");
        assert!(
            !narrow_product(&mut [0.0; 6], (2, 3, 4), &[1.0; 8], &[1.0; 12]),
            "N = 3 is gemm's"
        );
        let mut d = vec![0.0; 64];
        assert!(
            !narrow_product(&mut d, (2, 32, 2), &[1.0; 4], &[1.0; 64]),
            "k = 2 is gemm's"
        );
        let mut d = vec![0.0; 64];
        assert!(
            !narrow_product(&mut d, (2, 32, 129), &[1.0; 258], &[1.0; 129 * 32]),
            "k > 128 is gemm's"
        );
    }
}
