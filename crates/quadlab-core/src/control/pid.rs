//! One loop of the controller: PD with rate damping and a limited rate, plus
//! an integral with anti-windup (the PID paper's law, eq. (24)–(28), written
//! in the units of the acceleration it commands).
//!
//! For an error e = r − y of a variable whose rate ẏ is measured, with
//! K = kp/kd:
//!   ẏ_d = clamp(K·e, ±max_rate) + ẏ_ff                  (outer loop: P)
//!   u   = kd·(ẏ_d − ẏ) + ki·∫(ẏ_d − ẏ)/K dt              (inner loop: PI)
//! Inside the rate limit, u = kp·e − kd·ẏ + ki·∫(e − ẏ/K) dt: the PID paper's
//! PD law with rate damping (the derivative acts on the measured rate, so a
//! step of the reference gives no derivative kick), and an integral that at
//! rest (ẏ = 0) integrates the error itself, so a constant disturbance is
//! removed. Unlike an integral of e it does not wind up while the variable
//! moves as asked (ẏ = ẏ_d, e.g. on the way to a far target at max_rate),
//! which keeps steps free of the overshoot and the slow tail that ∫e gives.
//! With kd = 0 the law is u = kp·e + ki·∫e.
//!
//! Closed loop of the double integrator ÿ = u inside the limits:
//!   s³ + kd·s² + (kp + ki·kd/kp)·s + ki = 0.
//! Anti-windup: the integral holds while the command is saturated (the
//! mixer, the tilt or the acceleration limit cut it), and |ki·∫| ≤ i_limit.
//! At the rate limit it does collect the lag of getting up to speed, and
//! gives it back by running up to about a third faster than max_rate for a
//! moment: max_rate bounds the rate asked of the proportional part, not the
//! rate flown.

/// Gains and limits of one loop (units: those of the commanded acceleration
/// per unit of error, e.g. 1/s² for kp of an angle loop).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gains {
    /// Proportional gain (1/s²).
    pub kp: f64,
    /// Integral gain (1/s³).
    pub ki: f64,
    /// Rate-damping gain (1/s).
    pub kd: f64,
    /// Largest |ki·∫| (acceleration units).
    pub i_limit: f64,
    /// Largest rate asked by the proportional part (error units per second).
    pub max_rate: f64,
}

impl Gains {
    /// Gains that place the closed-loop poles of ÿ = u at
    /// (s + a)·(s² + 2ζω·s + ω²): kd = a + 2ζω, ki = a·ω², and kp the larger
    /// root of kp² − (ω² + 2ζωa)·kp + ki·kd = 0. Real roots need a small
    /// enough integral pole (a ≤ ω/4 at ζ = 1); beyond that kp takes the
    /// double root's value and the poles are only near the wanted ones.
    pub fn placed(omega: f64, zeta: f64, a: f64, max_rate: f64, i_limit: f64) -> Gains {
        let kd = a + 2.0 * zeta * omega;
        let ki = a * omega * omega;
        let c1 = omega * omega + 2.0 * zeta * omega * a;
        let disc = (c1 * c1 - 4.0 * ki * kd).max(0.0);
        Gains {
            kp: 0.5 * (c1 + disc.sqrt()),
            ki,
            kd,
            i_limit,
            max_rate,
        }
    }

    /// The rate the proportional part asks for, before the limit.
    #[inline]
    pub fn raw_rate(&self, e: f64) -> f64 {
        if self.kd > 0.0 {
            self.kp / self.kd * e
        } else {
            0.0
        }
    }

    /// What the integral integrates: (ẏ_d − ẏ)/K, or e when kd or kp is 0.
    #[inline]
    pub fn integrand(&self, e: f64, rate_d: f64, rate: f64) -> f64 {
        if self.kd > 0.0 && self.kp > 0.0 {
            (rate_d - rate) * self.kd / self.kp
        } else {
            e
        }
    }

    /// The loop's output for error `e`, measured rate `rate`, rate
    /// feed-forward `rate_ff` and integral state `i` (updated here over `dt`
    /// unless `hold`).
    #[inline]
    pub fn output(
        &self,
        e: f64,
        rate: f64,
        rate_ff: f64,
        i: &mut Integrator,
        dt: f64,
        hold: bool,
    ) -> f64 {
        let rate_d = self.raw_rate(e).clamp(-self.max_rate, self.max_rate) + rate_ff;
        self.output_with_rate(e, rate_d, rate, i, dt, hold)
    }

    /// The output with the rate setpoint given (already limited), for loops
    /// that limit a vector of rates together.
    #[inline]
    pub fn output_with_rate(
        &self,
        e: f64,
        rate_d: f64,
        rate: f64,
        i: &mut Integrator,
        dt: f64,
        hold: bool,
    ) -> f64 {
        i.update(self, self.integrand(e, rate_d, rate), dt, hold);
        let p = if self.kd > 0.0 {
            self.kd * (rate_d - rate)
        } else {
            self.kp * e
        };
        p + i.output(self)
    }

    /// The names of the keys and their values, in the controller file's order.
    pub fn entries(&self) -> [(&'static str, f64); 5] {
        [
            ("kp", self.kp),
            ("ki", self.ki),
            ("kd", self.kd),
            ("i_limit", self.i_limit),
            ("max_rate", self.max_rate),
        ]
    }

    /// The closed-loop poles inside the limits: the roots of
    /// s³ + kd·s² + (kp + ki·kd/kp)·s + ki (kd, kp > 0).
    pub fn poles(&self) -> [(f64, f64); 3] {
        let c1 = if self.kp > 0.0 {
            self.kp + self.ki * self.kd / self.kp
        } else {
            0.0
        };
        cubic_roots(self.kd, c1, self.ki)
    }
}

/// Roots (re, im) of s³ + b·s² + c·s + d (Durand–Kerner iteration).
pub fn cubic_roots(b: f64, c: f64, d: f64) -> [(f64, f64); 3] {
    type C = (f64, f64);
    let mul = |x: C, y: C| (x.0 * y.0 - x.1 * y.1, x.0 * y.1 + x.1 * y.0);
    let sub = |x: C, y: C| (x.0 - y.0, x.1 - y.1);
    let div = |x: C, y: C| {
        let n = y.0 * y.0 + y.1 * y.1;
        ((x.0 * y.0 + x.1 * y.1) / n, (x.1 * y.0 - x.0 * y.1) / n)
    };
    let f = |s: C| {
        let s2 = mul(s, s);
        let s3 = mul(s2, s);
        (s3.0 + b * s2.0 + c * s.0 + d, s3.1 + b * s2.1 + c * s.1)
    };
    let r = 1.0 + b.abs().max(c.abs()).max(d.abs());
    let mut z: [C; 3] = [(0.4 * r, 0.9 * r), (-0.7 * r, 0.3 * r), (0.1 * r, -0.8 * r)];
    for _ in 0..500 {
        for i in 0..3 {
            let mut den = (1.0, 0.0);
            for j in 0..3 {
                if i != j {
                    den = mul(den, sub(z[i], z[j]));
                }
            }
            if den.0 != 0.0 || den.1 != 0.0 {
                z[i] = sub(z[i], div(f(z[i]), den));
            }
        }
    }
    z
}

/// The integral state ∫ of one loop.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Integrator {
    pub value: f64,
}

impl Integrator {
    /// Integrate `x` over `dt` unless `hold`; then clamp to |ki·∫| ≤ i_limit.
    #[inline]
    pub fn update(&mut self, g: &Gains, x: f64, dt: f64, hold: bool) {
        if g.ki <= 0.0 {
            self.value = 0.0;
            return;
        }
        if !hold && x.is_finite() {
            self.value += x * dt;
        }
        let lim = g.i_limit / g.ki;
        self.value = self.value.clamp(-lim, lim);
    }

    /// ki·∫.
    #[inline]
    pub fn output(&self, g: &Gains) -> f64 {
        g.ki * self.value
    }

    /// Forget the integral.
    pub fn reset(&mut self) {
        self.value = 0.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    /// ÿ = u + d under the loop from rest at 0 towards 1, by semi-implicit
    /// Euler; returns the final value and the peak.
    fn run(g: &Gains, d: f64, t_end: f64) -> (f64, f64) {
        let (mut y, mut v, mut i) = (0.0, 0.0, Integrator::default());
        let dt = 1e-3;
        let mut peak: f64 = 0.0;
        for _ in 0..(t_end / dt) as usize {
            let e = 1.0 - y;
            let u = g.output(e, v, 0.0, &mut i, dt, false);
            v += (u + d) * dt;
            y += v * dt;
            peak = peak.max(y);
        }
        (y, peak)
    }

    #[test]
    fn placed_gains_give_the_placed_poles() {
        for &(w, z, a) in &[(3.0, 1.0, 0.6), (9.0, 0.85, 1.8), (2.0, 0.9, 0.0)] {
            let g = Gains::placed(w, z, a, 1e9, 1e9);
            let mut got: Vec<(f64, f64)> = g.poles().to_vec();
            let wd = w * (1.0 - z * z).max(0.0).sqrt();
            let mut want = vec![(-a, 0.0), (-z * w, wd), (-z * w, -wd)];
            let key = |p: &(f64, f64)| {
                (p.0 * 1e6).round() as i64 * 1_000_000 + (p.1 * 1e3).round() as i64
            };
            got.sort_by_key(key);
            want.sort_by_key(key);
            for (g, w) in got.iter().zip(&want) {
                assert!(
                    (g.0 - w.0).abs() < 2e-3 && (g.1 - w.1).abs() < 2e-3,
                    "{got:?} vs {want:?}"
                );
            }
        }
    }

    #[test]
    fn integral_removes_a_constant_disturbance_and_pd_does_not() {
        let pid = Gains::placed(3.0, 1.0, 0.6, 1e9, 100.0);
        let (y, _) = run(&pid, -2.0, 30.0);
        assert!((y - 1.0).abs() < 1e-3, "{y}");
        let pd = Gains { ki: 0.0, ..pid };
        let (y, _) = run(&pd, -2.0, 30.0);
        // PD: steady error d/kp.
        assert!((y - (1.0 - 2.0 / pd.kp)).abs() < 1e-3, "{y}");
    }

    #[test]
    fn a_far_target_at_the_rate_limit_winds_nothing_up() {
        // 10 units away at max_rate 1: the move takes ~10 s at the limit; the
        // integral of the rate error stays small and the arrival does not
        // overshoot by more than the linear loop would.
        let g = Gains::placed(3.0, 1.0, 0.6, 1.0, 100.0);
        let (mut y, mut v, mut i) = (0.0, 0.0, Integrator::default());
        let dt = 1e-3;
        let mut peak: f64 = 0.0;
        let mut max_int: f64 = 0.0;
        let mut int_e = 0.0;
        for _ in 0..30_000 {
            let e = 10.0 - y;
            int_e += e * dt;
            let u = g.output(e, v, 0.0, &mut i, dt, false);
            v += u * dt;
            y += v * dt;
            peak = peak.max(y);
            max_int = max_int.max(i.output(&g).abs());
            assert!(v <= 1.35, "speed near its limit: {v}");
        }
        assert!((y - 10.0).abs() < 1e-3 && peak < 10.02, "{y} {peak}");
        // The rate-error integral only holds the lag of getting up to speed;
        // an integral of e would hold fifty times more.
        assert!(
            max_int < 1.0 && g.ki * int_e > 50.0 * max_int,
            "{max_int} vs {}",
            g.ki * int_e
        );
    }

    #[test]
    fn hold_and_clamp() {
        let g = Gains {
            kp: 4.0,
            ki: 5.0,
            kd: 2.0,
            i_limit: 100.0,
            max_rate: 0.5,
        };
        let mut i = Integrator::default();
        i.update(&g, 0.05, 0.1, false);
        assert!((i.value - 0.005).abs() < 1e-15);
        i.update(&g, 0.05, 0.1, true);
        assert!((i.value - 0.005).abs() < 1e-15);
        let tight = Gains { i_limit: 0.01, ..g };
        i.update(&tight, 0.05, 10.0, false);
        assert!((tight.ki * i.value - 0.01).abs() < 1e-12);
        // At rest far from the target the proportional part asks max_rate.
        let mut i = Integrator::default();
        let u = g.output(10.0, 0.0, 0.0, &mut i, 0.0, true);
        assert!((u - g.kd * 0.5).abs() < 1e-12);
        assert_eq!(
            g.integrand(10.0, 0.5, 0.5),
            0.0,
            "moving as asked: nothing to integrate"
        );
        assert_eq!(
            g.integrand(0.3, 2.0 * 0.3, 0.0),
            0.3,
            "at rest: the error itself"
        );
    }
}
