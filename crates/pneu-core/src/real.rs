//! The scalar trait that makes every model and controller generic over `f32` and `f64`.
//!
//! Cortex-M4F has a single-precision FPU only, so firmware uses `f32`; simulation and analysis
//! use `f64`. All transcendental functions go through [`libm`] in both cases (with or without
//! `std`), so the host computes exactly the bits a microcontroller computes.

use core::fmt::Debug;
use core::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

/// A real floating-point scalar: implemented for `f32` and `f64` only.
///
/// ```
/// use pneu_core::Real;
/// fn hypot<T: Real>(a: T, b: T) -> T { (a * a + b * b).sqrt() }
/// assert_eq!(hypot(3.0_f32, 4.0), 5.0);
/// assert_eq!(hypot(3.0_f64, 4.0), 5.0);
/// ```
pub trait Real:
    Copy
    + Debug
    + Default
    + PartialOrd
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + DivAssign
    + Send
    + Sync
    + 'static
{
    /// 0.
    const ZERO: Self;
    /// 1.
    const ONE: Self;
    /// 2.
    const TWO: Self;
    /// 0.5.
    const HALF: Self;
    /// Machine epsilon of the type.
    const EPSILON: Self;
    /// Largest finite value.
    const MAX: Self;

    /// Converts an `f64` constant, rounding to nearest for `f32`.
    fn from_f64(x: f64) -> Self;
    /// Widens to `f64` (exact for both types).
    fn to_f64(self) -> f64;
    /// Square root (IEEE-exact).
    fn sqrt(self) -> Self;
    /// Natural exponential.
    fn exp(self) -> Self;
    /// Natural logarithm.
    fn ln(self) -> Self;
    /// `ln(1 + self)`, accurate near 0.
    fn ln_1p(self) -> Self;
    /// `exp(self) - 1`, accurate near 0.
    fn exp_m1(self) -> Self;
    /// `self` raised to the power `e`.
    fn powf(self, e: Self) -> Self;
    /// Cube root.
    fn cbrt(self) -> Self;
    /// Sine.
    fn sin(self) -> Self;
    /// Cosine.
    fn cos(self) -> Self;
    /// Absolute value.
    fn abs(self) -> Self;
    /// `true` unless NaN or infinite.
    fn is_finite(self) -> bool;
    /// `true` for NaN.
    fn is_nan(self) -> bool;
    /// `floor(self)` as an index, saturating: negative and NaN give 0.
    fn floor_index(self) -> usize;

    /// The larger of two values; if one is NaN, returns the other.
    #[inline]
    fn max(self, o: Self) -> Self {
        if self >= o || o.is_nan() { self } else { o }
    }
    /// The smaller of two values; if one is NaN, returns the other.
    #[inline]
    fn min(self, o: Self) -> Self {
        if self <= o || o.is_nan() { self } else { o }
    }
    /// Clamps to `[lo, hi]` (`lo <= hi`); NaN maps to `lo`.
    #[inline]
    fn clamp_to(self, lo: Self, hi: Self) -> Self {
        if self > hi {
            hi
        } else if self >= lo {
            self
        } else {
            lo
        }
    }
    /// `-1`, `0` or `+1` (0 for 0 and NaN).
    #[inline]
    fn sign(self) -> Self {
        if self > Self::ZERO {
            Self::ONE
        } else if self < Self::ZERO {
            -Self::ONE
        } else {
            Self::ZERO
        }
    }
}

macro_rules! impl_real {
    ($t:ty, $sqrt:ident, $exp:ident, $ln:ident, $pow:ident, $cbrt:ident, $sin:ident, $cos:ident, $fabs:ident, $log1p:ident, $expm1:ident) => {
        impl Real for $t {
            const ZERO: Self = 0.0;
            const ONE: Self = 1.0;
            const TWO: Self = 2.0;
            const HALF: Self = 0.5;
            const EPSILON: Self = <$t>::EPSILON;
            const MAX: Self = <$t>::MAX;
            #[inline]
            fn from_f64(x: f64) -> Self {
                x as $t
            }
            #[inline]
            fn to_f64(self) -> f64 {
                self as f64
            }
            #[inline]
            fn sqrt(self) -> Self {
                libm::$sqrt(self)
            }
            #[inline]
            fn exp(self) -> Self {
                libm::$exp(self)
            }
            #[inline]
            fn ln(self) -> Self {
                libm::$ln(self)
            }
            #[inline]
            fn ln_1p(self) -> Self {
                libm::$log1p(self)
            }
            #[inline]
            fn exp_m1(self) -> Self {
                libm::$expm1(self)
            }
            #[inline]
            fn powf(self, e: Self) -> Self {
                libm::$pow(self, e)
            }
            #[inline]
            fn cbrt(self) -> Self {
                libm::$cbrt(self)
            }
            #[inline]
            fn sin(self) -> Self {
                libm::$sin(self)
            }
            #[inline]
            fn cos(self) -> Self {
                libm::$cos(self)
            }
            #[inline]
            fn abs(self) -> Self {
                libm::$fabs(self)
            }
            #[inline]
            fn is_finite(self) -> bool {
                <$t>::is_finite(self)
            }
            #[inline]
            fn is_nan(self) -> bool {
                <$t>::is_nan(self)
            }
            #[inline]
            fn floor_index(self) -> usize {
                self as usize
            }
        }
    };
}

impl_real!(f32, sqrtf, expf, logf, powf, cbrtf, sinf, cosf, fabsf, log1pf, expm1f);
impl_real!(f64, sqrt, exp, log, pow, cbrt, sin, cos, fabs, log1p, expm1);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nan_handling_of_min_max_clamp() {
        assert_eq!(Real::max(f64::NAN, 1.0), 1.0);
        assert_eq!(Real::min(1.0_f64, f64::NAN), 1.0);
        assert_eq!(f64::NAN.clamp_to(-1.0, 1.0), -1.0);
        assert_eq!(5.0_f32.clamp_to(-1.0, 1.0), 1.0);
        assert_eq!(Real::sign(-3.0_f64), -1.0);
        assert_eq!(Real::sign(f64::NAN), 0.0);
    }

    #[test]
    fn libm_matches_std_closely() {
        for &x in &[0.1_f64, 1.0, 2.5, 10.0] {
            assert!((Real::exp(x) - x.exp()).abs() <= 4.0 * f64::EPSILON * x.exp());
            assert!((Real::powf(x, 0.7) - x.powf(0.7)).abs() <= 4.0 * f64::EPSILON * x.powf(0.7));
        }
    }
}
