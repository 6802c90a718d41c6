//! Branch-free `f32` elementary functions for the fused networks'
//! elementwise passes: plain arithmetic and selects, no library calls, so
//! the loops that use them vectorise (libm's `expf` and `log1pf` were 13%
//! of the fused encoder's forward pass before, with the loop around them
//! another 19%: docs/benchmarks.md, issue 13). Accurate to a few f32 ulps.

/// log₂ e.
const LOG2_E: f32 = std::f32::consts::LOG2_E;
/// ln 2 split in two (Cody–Waite), so x − n ln 2 is exact in f32 for |n| ≤ 126.
const LN2_HI: f32 = 0.693_359_4;
const LN2_LO: f32 = -2.121_944_4e-4;
/// 1.5 · 2²³: adding and subtracting it rounds to the nearest integer.
const ROUND: f32 = 12_582_912.0;

/// eˣ for x ≤ 0, clamped below at e⁻⁸⁷ (still a normal f32). Range
/// reduction x = n ln 2 + r, |r| ≤ ln 2 / 2, then Cephes' degree-7 `expf`
/// polynomial for eʳ, then the exponent n put into the bits.
#[inline(always)]
pub fn exp_nonpositive(x: f32) -> f32 {
    let x = x.clamp(-87.0, 0.0);
    let n = (x * LOG2_E + ROUND) - ROUND;
    let r = x - n * LN2_HI - n * LN2_LO;
    let p = ((((1.987_569_2e-4 * r + 1.398_199_9e-3) * r + 8.333_452e-3) * r + 4.166_579_6e-2) * r
        + 1.666_666_5e-1)
        * r
        + 0.5;
    let er = p * r * r + r + 1.0;
    // n ∈ [−126, 0]: 2ⁿ is the normal number with biased exponent n + 127.
    let scale = f32::from_bits(((n as i32 + 127) as u32) << 23);
    er * scale
}

/// softplus(x) = ln(1 + eˣ) and its derivative, the logistic σ(x), as
/// max(x, 0) + ln(1 + t) with t = e^−|x| ∈ (0, 1]; ln(1 + t) = 2 atanh(s),
/// s = t / (2 + t) ≤ 1/3, by its series to s¹³. NaN propagates.
#[inline(always)]
pub fn softplus(x: f32) -> (f32, f32) {
    let t = exp_nonpositive(-x.abs());
    let s = t / (2.0 + t);
    let s2 = s * s;
    let series = (((((s2 * (1.0 / 13.0) + 1.0 / 11.0) * s2 + 1.0 / 9.0) * s2 + 1.0 / 7.0) * s2
        + 1.0 / 5.0)
        * s2
        + 1.0 / 3.0)
        * s2
        + 1.0;
    let value = x.max(0.0) + 2.0 * s * series;
    let inv = 1.0 / (1.0 + t);
    let slope = if x >= 0.0 { inv } else { t * inv };
    if x.is_nan() { (x, x) } else { (value, slope) }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rel(a: f32, b: f64) -> f64 {
        (f64::from(a) - b).abs() / b.abs().max(1e-300)
    }

    #[test]
    fn exp_matches_f64_to_a_few_ulps() {
        let mut worst = 0.0f64;
        for i in 0..=200_000 {
            let x = -87.0 * f64::from(i) / 200_000.0;
            worst = worst.max(rel(exp_nonpositive(x as f32), (x as f32 as f64).exp()));
        }
        assert!(worst < 4e-7, "worst relative error {worst}");
        assert_eq!(exp_nonpositive(0.0), 1.0);
        assert!(exp_nonpositive(-1e4) > 0.0 && exp_nonpositive(-1e4).is_normal());
    }

    #[test]
    fn softplus_and_its_slope_match_f64() {
        let (mut worst_v, mut worst_s) = (0.0f64, 0.0f64);
        // Below x = −87 the value is clamped at e⁻⁸⁷ (checked after the loop).
        for i in -87_000..=100_000 {
            let x = (f64::from(i) * 1e-3) as f32;
            let xd = f64::from(x);
            let want = if xd > 0.0 {
                xd + (-xd).exp().ln_1p()
            } else {
                xd.exp().ln_1p()
            };
            let slope = 1.0 / (1.0 + (-xd).exp());
            let (v, s) = softplus(x);
            worst_v = worst_v.max(rel(v, want));
            worst_s = worst_s.max(rel(s, slope));
        }
        assert!(worst_v < 5e-7, "softplus: worst relative error {worst_v}");
        assert!(worst_s < 5e-7, "slope: worst relative error {worst_s}");
        // burn's threshold: softplus(x) = x above 20, slope 1.
        assert_eq!(softplus(25.0), (25.0, 1.0));
        assert!(softplus(f32::NAN).0.is_nan());
        assert!((0.0..2e-38).contains(&softplus(-200.0).0));
    }
}
