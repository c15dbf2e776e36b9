//! ELU and tanh as branch-free f32 code that the compiler vectorises
//! (docs/performance.md, change 8).
//!
//! libm's `expm1f` and `tanhf` are scalar calls, and with the encoder, decoder
//! and RNN running on M = B·K rows they were 15 % of a 1-D training step.
//! Both functions here rest on one `expm1` for non-positive arguments:
//! Cody–Waite range reduction `x = n ln 2 + r`, |r| ≤ ln 2 / 2, a degree-7
//! Taylor polynomial for `expm1(r)` (truncation error below 2⁻²⁶ relative), and
//! `expm1(x) = 2ⁿ expm1(r) + (2ⁿ − 1)`, where `2ⁿ − 1` is exact. The results are
//! within a few ulp of the correctly rounded values (tested against f64), not
//! bit-equal to libm's; they are the same on every run, thread count and
//! vector width, because each value is computed on its own with no
//! reassociation. NaN propagates.

/// `expm1(x)` for `x ≤ 0` (or NaN).
#[inline(always)]
fn expm1_nonpos(x: f32) -> f32 {
    // Below −20, e^x < 2⁻²⁸ and expm1 rounds to −1; the clamp keeps 2ⁿ normal.
    // Written as a comparison (not `max`) so a NaN passes through.
    let x = if x < -20.0 { -20.0 } else { x };
    // Round x / ln 2 to the nearest integer n with the 1.5·2²³ trick: the sum's
    // low mantissa bits hold n.
    const SHIFT: f32 = 12_582_912.0;
    let shifted = x * std::f32::consts::LOG2_E + SHIFT;
    let n = shifted - SHIFT;
    let n_int = shifted.to_bits() as i32 - SHIFT.to_bits() as i32;
    // ln 2 split so that n · LN2_HI is exact for |n| < 2¹⁵.
    const LN2_HI: f32 = 0.693_359_4;
    const LN2_LO: f32 = -2.121_944_4e-4;
    let r = (x - n * LN2_HI) - n * LN2_LO;
    let p = r + r
        * r
        * (0.5
            + r * (1.0 / 6.0
                + r * (1.0 / 24.0 + r * (1.0 / 120.0 + r * (1.0 / 720.0 + r / 5040.0)))));
    let scale = f32::from_bits(((n_int + 127) << 23) as u32);
    scale * p + (scale - 1.0)
}

/// ELU: `x` for x > 0, `exp(x) − 1` otherwise.
#[inline(always)]
pub fn elu(x: f32) -> f32 {
    let e = expm1_nonpos(if x > 0.0 { 0.0 } else { x });
    if x > 0.0 {
        x
    } else {
        e
    }
}

/// tanh through `tanh|x| = −u / (u + 2)`, `u = expm1(−2|x|)`: no cancellation near 0.
#[inline(always)]
pub fn tanh(x: f32) -> f32 {
    let u = expm1_nonpos(-2.0 * x.abs());
    (-u / (u + 2.0)).copysign(x)
}

/// [`elu`] over a slice, in place.
pub fn elu_in_place(v: &mut [f32]) {
    wide(v, elu)
}

/// [`tanh`] over a slice, in place.
pub fn tanh_in_place(v: &mut [f32]) {
    wide(v, tanh)
}

/// `f` on every value, in AVX2 registers where the CPU has them
/// (docs/performance.md, change 23): the loop is the same IEEE operations
/// (no fused multiply-add: Rust never contracts), so eight lanes give each
/// value the bits one lane gives it, and the baseline build (SSE2) is kept
/// for CPUs without AVX2.
#[inline(always)]
fn wide(v: &mut [f32], f: impl Fn(f32) -> f32 + Copy) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: AVX2 is present.
        return unsafe { map_avx2(v, f) };
    }
    map(v, f)
}

#[inline(always)]
fn map(v: &mut [f32], f: impl Fn(f32) -> f32) {
    v.iter_mut().for_each(|x| *x = f(*x));
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn map_avx2(v: &mut [f32], f: impl Fn(f32) -> f32) {
    map(v, f)
}

/// Runs `body` compiled for AVX2 where the CPU has it (docs/performance.md,
/// change 24): for element-wise loops with no reduction across values, the
/// wider registers do the same IEEE operations on each value (Rust never
/// contracts to fused multiply-adds), so the bits are those of the baseline
/// build. `body` must be inlined here to be compiled for AVX2, hence
/// `inline(always)` on the callers' helpers and closures small enough.
#[inline(always)]
pub fn avx2<R>(body: impl FnOnce() -> R) -> R {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: AVX2 is present.
        return unsafe { run_avx2(body) };
    }
    body()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn run_avx2<R>(body: impl FnOnce() -> R) -> R {
    body()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Error in units of the f32 spacing at the true value.
    fn ulps(got: f32, exact: f64) -> f64 {
        let spacing = f64::from(f32::EPSILON) * exact.abs().max(f64::from(f32::MIN_POSITIVE));
        (f64::from(got) - exact).abs() / spacing
    }

    /// Every 997th f32 bit pattern in [lo, hi] (both ends included): a dense, uneven grid.
    fn grid(lo: f32, hi: f32) -> Vec<f32> {
        let mut v: Vec<f32> = (0..=u32::MAX / 997)
            .map(|i| f32::from_bits(i * 997))
            .flat_map(|x| [x, -x])
            .filter(|x| x.is_finite() && *x >= lo && *x <= hi)
            .collect();
        v.extend([lo, hi, 0.0, -0.0]);
        v
    }

    #[test]
    fn elu_is_within_one_ulp_of_exact() {
        let worst = grid(-30.0, 30.0)
            .into_iter()
            .map(|x| {
                let exact = if x > 0.0 {
                    f64::from(x)
                } else {
                    f64::from(x).exp_m1()
                };
                (ulps(elu(x), exact), x)
            })
            .fold((0.0, 0.0), |a, b| if b.0 > a.0 { b } else { a });
        assert!(worst.0 <= 1.0, "ELU: {} ulp at x = {}", worst.0, worst.1);
    }

    #[test]
    fn tanh_is_within_two_ulp_of_exact() {
        let worst = grid(-30.0, 30.0)
            .into_iter()
            .map(|x| (ulps(tanh(x), f64::from(x).tanh()), x))
            .fold((0.0, 0.0), |a, b| if b.0 > a.0 { b } else { a });
        assert!(worst.0 <= 2.0, "tanh: {} ulp at x = {}", worst.0, worst.1);
    }

    /// The slice versions (AVX2 where present) give each value the scalar bits.
    #[test]
    fn slice_versions_equal_the_scalar_functions_to_the_bit() {
        let xs = grid(-30.0, 30.0);
        let (mut e, mut t) = (xs.clone(), xs.clone());
        elu_in_place(&mut e);
        tanh_in_place(&mut t);
        for ((&x, e), t) in xs.iter().zip(e).zip(t) {
            assert_eq!(e.to_bits(), elu(x).to_bits(), "ELU at {x}");
            assert_eq!(t.to_bits(), tanh(x).to_bits(), "tanh at {x}");
        }
    }

    #[test]
    fn edge_values() {
        assert_eq!(elu(f32::NEG_INFINITY), -1.0);
        assert_eq!(elu(f32::INFINITY), f32::INFINITY);
        assert!(elu(f32::NAN).is_nan() && tanh(f32::NAN).is_nan());
        assert_eq!((tanh(f32::INFINITY), tanh(f32::NEG_INFINITY)), (1.0, -1.0));
        assert_eq!((tanh(20.0), tanh(-20.0)), (1.0, -1.0));
        // Tiny arguments: the first-order terms, exactly.
        assert_eq!((elu(-1e-20), tanh(1e-20)), (-1e-20, 1e-20));
        // Odd symmetry of tanh holds bit for bit.
        for x in [0.1f32, 0.5, 1.0, 3.0, 7.5] {
            assert_eq!(tanh(-x), -tanh(x));
        }
    }
}
