//! `max` and `min` of two `f64` that compile to a compare and a select on
//! every target.
//!
//! `f64::max`/`f64::min` are IEEE 754-2008 maxNum/minNum (a NaN operand
//! yields the other one). wasm's `f64.max`/`f64.min` propagate NaN instead,
//! so for wasm32 LLVM lowers them to calls of the library's `fmax`/`fmin`,
//! which it does not inline: in Node they took 30 % of a closed-loop flight
//! (the room's distances, the mixer, the controller's limits). These have
//! the same results as `f64::max`/`f64::min` for every input (a NaN operand
//! yields the other one; between −0 and +0 either may come back, as there).

/// maxNum and minNum as a compare and a select.
pub trait MinMax {
    /// The larger of `self` and `o`; a NaN operand yields the other one.
    fn fmax(self, o: f64) -> f64;
    /// The smaller of `self` and `o`; a NaN operand yields the other one.
    fn fmin(self, o: f64) -> f64;
}

impl MinMax for f64 {
    #[inline(always)]
    fn fmax(self, o: f64) -> f64 {
        if self.is_nan() || self < o {
            o
        } else {
            self
        }
    }

    #[inline(always)]
    fn fmin(self, o: f64) -> f64 {
        if self.is_nan() || self > o {
            o
        } else {
            self
        }
    }
}

/// [`MinMax::fmax`] as a function (for folds).
#[inline(always)]
pub fn fmax(a: f64, b: f64) -> f64 {
    a.fmax(b)
}

/// [`MinMax::fmin`] as a function (for folds).
#[inline(always)]
pub fn fmin(a: f64, b: f64) -> f64 {
    a.fmin(b)
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn same_as_the_standard_library() {
        let v = [
            f64::NAN,
            f64::NEG_INFINITY,
            -1.5,
            -0.0,
            0.0,
            1e-300,
            2.0,
            f64::INFINITY,
        ];
        for &a in &v {
            for &b in &v {
                let (m, n) = (a.fmax(b), a.fmin(b));
                let (m0, n0) = (a.max(b), a.min(b));
                assert!(m == m0 || (m.is_nan() && m0.is_nan()), "max({a}, {b})");
                assert!(n == n0 || (n.is_nan() && n0.is_nan()), "min({a}, {b})");
            }
        }
    }
}
