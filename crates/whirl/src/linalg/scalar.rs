//! The scalar trait the banded solver is generic over (f64 and complex f64).

use std::fmt::Debug;
use std::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

/// Field operations needed by the banded LU.
pub trait Scalar:
    Copy
    + Debug
    + Send
    + Sync
    + PartialEq
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + 'static
{
    /// Additive identity.
    fn zero() -> Self;
    /// Embedding of a real number.
    fn from_real(v: f64) -> Self;
    /// Cheap magnitude for pivoting (|re| + |im|).
    fn abs1(self) -> f64;
    /// All components finite.
    fn is_finite(self) -> bool;
    /// Product with a real number.
    fn mul_real(self, v: f64) -> Self;
    /// self − a·b, with a fused multiply-add when `FUSED` (only where the
    /// CPU has one, i.e. inside a non-scalar SIMD dispatch: elsewhere it is
    /// a slow library call). The default does not fuse.
    #[inline(always)]
    fn mul_sub_from<const FUSED: bool>(self, a: Self, b: Self) -> Self {
        self - a * b
    }
}

impl Scalar for f64 {
    #[inline]
    fn zero() -> Self {
        0.0
    }
    #[inline]
    fn from_real(v: f64) -> Self {
        v
    }
    #[inline]
    fn abs1(self) -> f64 {
        self.abs()
    }
    #[inline]
    fn is_finite(self) -> bool {
        f64::is_finite(self)
    }
    #[inline]
    fn mul_real(self, v: f64) -> Self {
        self * v
    }
    #[inline(always)]
    fn mul_sub_from<const FUSED: bool>(self, a: Self, b: Self) -> Self {
        if FUSED {
            (-a).mul_add(b, self)
        } else {
            self - a * b
        }
    }
}

impl Scalar for num_complex::Complex64 {
    #[inline]
    fn zero() -> Self {
        num_complex::Complex64::new(0.0, 0.0)
    }
    #[inline]
    fn from_real(v: f64) -> Self {
        num_complex::Complex64::new(v, 0.0)
    }
    #[inline]
    fn abs1(self) -> f64 {
        self.re.abs() + self.im.abs()
    }
    #[inline]
    fn is_finite(self) -> bool {
        self.re.is_finite() && self.im.is_finite()
    }
    #[inline]
    fn mul_real(self, v: f64) -> Self {
        num_complex::Complex64::new(self.re * v, self.im * v)
    }
}
