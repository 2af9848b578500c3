//! Arithmetic written once for one vehicle (`f64`) and for several stepped
//! in lockstep ([`Lanes`]): the equations of motion ([`crate::model::dynamics`])
//! and the RK4 step ([`crate::integrator::rk4`]) are generic over [`Real`],
//! so the batch stepper of [`crate::integrator::batch`] runs the very same
//! operations, lane by lane, as the single-vehicle one.
//!
//! Every operation of [`Lanes`] is the `f64` operation on each lane (IEEE 754
//! rounding, no fused multiply-add), so a lane's result equals, bit for bit,
//! what the same vehicle gives stepped alone; the loops over lanes compile to
//! packed SIMD instructions (SSE2 on baseline x86-64, simd128 on wasm32).

use crate::num::MinMax;
use glam::{DMat3, DVec3};
use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub};

/// A number the dynamics are written in: `f64`, or [`Lanes`] of them.
pub trait Real:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
{
    /// `x` in every lane.
    fn splat(x: f64) -> Self;
    /// |x|.
    fn abs(self) -> Self;
    /// maxNum as a compare and a select ([`MinMax::fmax`]).
    fn fmax(self, o: Self) -> Self;
    /// √x.
    fn sqrt(self) -> Self;
    /// (sin x, cos x).
    fn sin_cos(self) -> (Self, Self);
    /// `self / n` where `n` is positive and finite, `self` elsewhere (the
    /// quaternion's renormalisation, which leaves a degenerate one alone).
    fn div_if_positive(self, n: Self) -> Self;
}

impl Real for f64 {
    #[inline(always)]
    fn splat(x: f64) -> f64 {
        x
    }
    #[inline(always)]
    fn abs(self) -> f64 {
        f64::abs(self)
    }
    #[inline(always)]
    fn fmax(self, o: f64) -> f64 {
        MinMax::fmax(self, o)
    }
    #[inline(always)]
    fn sqrt(self) -> f64 {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn sin_cos(self) -> (f64, f64) {
        f64::sin_cos(self)
    }
    #[inline(always)]
    fn div_if_positive(self, n: f64) -> f64 {
        if n > 0.0 && n.is_finite() {
            self / n
        } else {
            self
        }
    }
}

/// `L` numbers operated on together, one per vehicle of a batch.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(32))]
pub struct Lanes<const L: usize>(pub [f64; L]);

impl<const L: usize> Lanes<L> {
    /// Lane `i` of each of `L` values.
    #[inline(always)]
    pub fn gather(f: impl Fn(usize) -> f64) -> Self {
        Lanes(std::array::from_fn(f))
    }

    /// Lane `l` of each of `N` values kept by lanes.
    #[inline(always)]
    pub fn lane<const N: usize>(x: &[Self; N], l: usize) -> [f64; N] {
        std::array::from_fn(|i| x[i].0[l])
    }

    /// Set lane `l` of each of `N` values kept by lanes to `v`.
    #[inline(always)]
    pub fn set_lane<const N: usize>(x: &mut [Self; N], l: usize, v: &[f64; N]) {
        for (xi, vi) in x.iter_mut().zip(v) {
            xi.0[l] = *vi;
        }
    }

    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        let mut r = self;
        for x in r.0.iter_mut() {
            *x = f(*x);
        }
        r
    }

    #[inline(always)]
    fn zip(self, o: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        let mut r = self;
        for i in 0..L {
            r.0[i] = f(r.0[i], o.0[i]);
        }
        r
    }
}

macro_rules! lane_op {
    ($tr:ident, $f:ident, $op:tt) => {
        impl<const L: usize> $tr for Lanes<L> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                self.zip(o, |a, b| a $op b)
            }
        }
    };
}
lane_op!(Add, add, +);
lane_op!(Sub, sub, -);
lane_op!(Mul, mul, *);
lane_op!(Div, div, /);

impl<const L: usize> Neg for Lanes<L> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        self.map(|a| -a)
    }
}

impl<const L: usize> AddAssign for Lanes<L> {
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}

impl<const L: usize> Real for Lanes<L> {
    #[inline(always)]
    fn splat(x: f64) -> Self {
        Lanes([x; L])
    }
    #[inline(always)]
    fn abs(self) -> Self {
        self.map(f64::abs)
    }
    #[inline(always)]
    fn fmax(self, o: Self) -> Self {
        self.zip(o, MinMax::fmax)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        self.map(f64::sqrt)
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        (self.map(f64::sin), self.map(f64::cos))
    }
    #[inline(always)]
    fn div_if_positive(self, n: Self) -> Self {
        self.zip(n, Real::div_if_positive)
    }
}

/// A 3-vector of [`Real`]s, with glam's order of operations (so that
/// `V3<f64>` gives the bits `DVec3` gives).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct V3<T> {
    pub x: T,
    pub y: T,
    pub z: T,
}

impl<T: Real> V3<T> {
    #[inline(always)]
    pub fn new(x: T, y: T, z: T) -> Self {
        V3 { x, y, z }
    }
    /// From three `f64`, the same in every lane.
    #[inline(always)]
    pub fn splat3(a: [f64; 3]) -> Self {
        V3::new(T::splat(a[0]), T::splat(a[1]), T::splat(a[2]))
    }
    #[inline(always)]
    pub fn zero() -> Self {
        V3::splat3([0.0; 3])
    }
    #[inline(always)]
    pub fn dot(self, o: Self) -> T {
        (self.x * o.x) + (self.y * o.y) + (self.z * o.z)
    }
    #[inline(always)]
    pub fn cross(self, o: Self) -> Self {
        V3::new(
            self.y * o.z - o.y * self.z,
            self.z * o.x - o.z * self.x,
            self.x * o.y - o.x * self.y,
        )
    }
    #[inline(always)]
    pub fn abs(self) -> Self {
        V3::new(self.x.abs(), self.y.abs(), self.z.abs())
    }
    /// `s·self`.
    #[inline(always)]
    pub fn scale(self, s: T) -> Self {
        V3::new(self.x * s, self.y * s, self.z * s)
    }
}

impl<T: Real> Add for V3<T> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        V3::new(self.x + o.x, self.y + o.y, self.z + o.z)
    }
}

impl<T: Real> AddAssign for V3<T> {
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}

impl<T: Real> Sub for V3<T> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        V3::new(self.x - o.x, self.y - o.y, self.z - o.z)
    }
}

impl<T: Real> Neg for V3<T> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        V3::new(-self.x, -self.y, -self.z)
    }
}

/// Component-wise product.
impl<T: Real> Mul for V3<T> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        V3::new(self.x * o.x, self.y * o.y, self.z * o.z)
    }
}

impl From<DVec3> for V3<f64> {
    #[inline(always)]
    fn from(v: DVec3) -> Self {
        V3::new(v.x, v.y, v.z)
    }
}

impl From<V3<f64>> for DVec3 {
    #[inline(always)]
    fn from(v: V3<f64>) -> Self {
        DVec3::new(v.x, v.y, v.z)
    }
}

/// A 3×3 matrix of [`Real`]s by columns.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct M3<T> {
    pub x_axis: V3<T>,
    pub y_axis: V3<T>,
    pub z_axis: V3<T>,
}

impl<T: Real> M3<T> {
    /// M·v, summed as glam sums it.
    #[inline(always)]
    pub fn mul_vec(&self, v: V3<T>) -> V3<T> {
        let r = self.x_axis.scale(v.x);
        let r = self.y_axis.scale(v.y) + r;
        self.z_axis.scale(v.z) + r
    }
    /// Mᵀ·v, as three dot products (no transposed copy).
    #[inline(always)]
    pub fn tr_mul_vec(&self, v: V3<T>) -> V3<T> {
        V3::new(self.x_axis.dot(v), self.y_axis.dot(v), self.z_axis.dot(v))
    }
    /// The third row.
    #[inline(always)]
    pub fn row2(&self) -> V3<T> {
        V3::new(self.x_axis.z, self.y_axis.z, self.z_axis.z)
    }
}

impl From<&DMat3> for M3<f64> {
    #[inline(always)]
    fn from(m: &DMat3) -> Self {
        M3 {
            x_axis: m.x_axis.into(),
            y_axis: m.y_axis.into(),
            z_axis: m.z_axis.into(),
        }
    }
}

impl From<M3<f64>> for DMat3 {
    #[inline(always)]
    fn from(m: M3<f64>) -> Self {
        DMat3::from_cols(m.x_axis.into(), m.y_axis.into(), m.z_axis.into())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn each_lane_is_the_f64_operation() {
        let a = [1.5, -0.0, f64::NAN, 3e-310];
        let b = [0.25, 2.0, 1.0, -7.0];
        let (la, lb) = (Lanes(a), Lanes(b));
        let same = |l: Lanes<4>, f: &dyn Fn(f64, f64) -> f64| {
            (0..4).all(|i| l.0[i].to_bits() == f(a[i], b[i]).to_bits())
        };
        assert!(same(la + lb, &|x, y| x + y));
        assert!(same(la - lb, &|x, y| x - y));
        assert!(same(la * lb, &|x, y| x * y));
        assert!(same(la / lb, &|x, y| x / y));
        assert!(same(la.fmax(lb), &|x, y| MinMax::fmax(x, y)));
        assert!(same(la.div_if_positive(lb), &|x, y| x.div_if_positive(y)));
        assert!(same(la.abs().sqrt(), &|x, _| x.abs().sqrt()));
        assert!(same(-la, &|x, _| -x));
    }

    #[test]
    fn v3_and_m3_give_glam_bits() {
        let (a, b) = (DVec3::new(0.3, -1.7, 2.9), DVec3::new(-4.1, 0.7, 1e-3));
        let m = DMat3::from_cols(a, b, a.cross(b));
        let (va, vb) = (V3::from(a), V3::from(b));
        assert_eq!(DVec3::from(va.cross(vb)), a.cross(b));
        assert_eq!(va.dot(vb), a.dot(b));
        assert_eq!(DVec3::from(M3::from(&m).mul_vec(vb)), m * b);
        assert_eq!(DVec3::from(M3::from(&m).row2()), m.row(2));
    }
}
