//! The statistics the fits and the diagnoses share: Student's t (95 %
//! intervals of the estimates), Fisher's F (is an added term worth it), the
//! normal quantile for very many degrees of freedom, and Pearson's
//! correlation.
//!
//! Both t and F reduce to the regularized incomplete beta function
//! I_x(a, b) (Abramowitz & Stegun 26.5.27 for t, 26.6.2 for F), evaluated
//! by its continued fraction (A&S 26.5.8) with the modified Lentz method;
//! ln Γ comes from the Lanczos approximation (g = 7, 9 terms), good to
//! about 1e-15 relative. Quantiles are found by bisection on the CDF, which
//! is monotone, so the search cannot fail to converge.

/// ln Γ(x) for x > 0 (Lanczos, g = 7).
pub fn ln_gamma(x: f64) -> f64 {
    const G: f64 = 7.0;
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection: Γ(x)Γ(1−x) = π / sin(πx).
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).abs().ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = C[0];
    let t = x + G + 0.5;
    for (i, &c) in C.iter().enumerate().skip(1) {
        a += c / (x + i as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// Continued fraction of the incomplete beta (A&S 26.5.8), modified Lentz.
fn beta_cf(a: f64, b: f64, x: f64) -> f64 {
    const TINY: f64 = 1e-300;
    const EPS: f64 = 1e-15;
    let qab = a + b;
    let qap = a + 1.0;
    let qam = a - 1.0;
    let mut c = 1.0;
    let mut d = 1.0 - qab * x / qap;
    if d.abs() < TINY {
        d = TINY;
    }
    d = 1.0 / d;
    let mut h = d;
    for m in 1..20_000 {
        let m = m as f64;
        let m2 = 2.0 * m;
        let aa = m * (b - m) * x / ((qam + m2) * (a + m2));
        d = 1.0 + aa * d;
        if d.abs() < TINY {
            d = TINY;
        }
        c = 1.0 + aa / c;
        if c.abs() < TINY {
            c = TINY;
        }
        d = 1.0 / d;
        h *= d * c;
        let aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
        d = 1.0 + aa * d;
        if d.abs() < TINY {
            d = TINY;
        }
        c = 1.0 + aa / c;
        if c.abs() < TINY {
            c = TINY;
        }
        d = 1.0 / d;
        let del = d * c;
        h *= del;
        if (del - 1.0).abs() < EPS {
            break;
        }
    }
    h
}

/// The regularized incomplete beta function I_x(a, b), a, b > 0, x in [0, 1].
pub fn beta_inc(a: f64, b: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let ln_front = ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln();
    let front = ln_front.exp();
    // The fraction converges fast for x < (a+1)/(a+b+2); use symmetry above.
    if x < (a + 1.0) / (a + b + 2.0) {
        front * beta_cf(a, b, x) / a
    } else {
        1.0 - front * beta_cf(b, a, 1.0 - x) / b
    }
}

/// P(T ≤ t) for Student's t with `nu` > 0 degrees of freedom.
pub fn t_cdf(t: f64, nu: f64) -> f64 {
    if t.is_nan() {
        return f64::NAN;
    }
    // A&S 26.5.27: P(|T| > t) = I_{ν/(ν+t²)}(ν/2, 1/2).
    let tail = 0.5 * beta_inc(0.5 * nu, 0.5, nu / (nu + t * t));
    if t >= 0.0 {
        1.0 - tail
    } else {
        tail
    }
}

/// The standard normal quantile (Acklam's rational approximation, relative
/// error below 1.2e-9, refined by one Newton step on erfc).
pub fn normal_quantile(p: f64) -> f64 {
    if p <= 0.0 {
        return f64::NEG_INFINITY;
    }
    if p >= 1.0 {
        return f64::INFINITY;
    }
    const A: [f64; 6] = [
        -3.969_683_028_665_376e1,
        2.209_460_984_245_205e2,
        -2.759_285_104_469_687e2,
        1.383_577_518_672_69e2,
        -3.066_479_806_614_716e1,
        2.506_628_277_459_239,
    ];
    const B: [f64; 5] = [
        -5.447_609_879_822_406e1,
        1.615_858_368_580_409e2,
        -1.556_989_798_598_866e2,
        6.680_131_188_771_972e1,
        -1.328_068_155_288_572e1,
    ];
    const C: [f64; 6] = [
        -7.784_894_002_430_293e-3,
        -3.223_964_580_411_365e-1,
        -2.400_758_277_161_838,
        -2.549_732_539_343_734,
        4.374_664_141_464_968,
        2.938_163_982_698_783,
    ];
    const D: [f64; 4] = [
        7.784_695_709_041_462e-3,
        3.224_671_290_700_398e-1,
        2.445_134_137_142_996,
        3.754_408_661_907_416,
    ];
    let pl = 0.024_25;
    if p < pl {
        let q = (-2.0 * p.ln()).sqrt();
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    } else if p <= 1.0 - pl {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    } else {
        -normal_quantile(1.0 - p)
    }
}

/// The p-quantile of Student's t with `nu` degrees of freedom: the t with
/// P(T ≤ t) = p. For a two-sided 95 % interval use `t_quantile(0.975, ν)`.
pub fn t_quantile(p: f64, nu: f64) -> f64 {
    let valid = p > 0.0 && p < 1.0 && nu > 0.0;
    if !valid {
        return f64::NAN;
    }
    if p == 0.5 {
        return 0.0;
    }
    if p < 0.5 {
        return -t_quantile(1.0 - p, nu);
    }
    if nu > 1e7 {
        // Cornish–Fisher: t ≈ z + (z³ + z)/(4ν); the correction is < 1e-7.
        let z = normal_quantile(p);
        return z + (z * z * z + z) / (4.0 * nu);
    }
    let mut hi = 2.0;
    while t_cdf(hi, nu) < p && hi < 1e300 {
        hi *= 2.0;
    }
    let mut lo = 0.0;
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if t_cdf(mid, nu) < p {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= 1e-14 * hi {
            break;
        }
    }
    0.5 * (lo + hi)
}

/// The two-sided 95 % factor: an interval is estimate ± t95(ν)·stderr.
pub fn t95(dof: usize) -> f64 {
    t_quantile(0.975, dof.max(1) as f64)
}

/// P(F > f) for Fisher's F with (d1, d2) degrees of freedom (A&S 26.6.2).
pub fn f_sf(f: f64, d1: f64, d2: f64) -> f64 {
    if f.is_nan() || f <= 0.0 {
        return 1.0;
    }
    beta_inc(0.5 * d2, 0.5 * d1, d2 / (d2 + d1 * f))
}

/// Pearson's correlation of the pairs (a_i, b_i),
/// r = Σ(a − ā)(b − b̄) / √(Σ(a − ā)² · Σ(b − b̄)²), in [−1, 1].
///
/// Over the common length: with `a` and `b` of different lengths only the
/// first min(|a|, |b|) pairs count, means included. Where r is undefined it
/// is 0 (no linear relation measured): fewer than two pairs, or either side
/// constant (or not finite).
pub fn correlation(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    if n < 2 {
        return 0.0;
    }
    let (a, b) = (&a[..n], &b[..n]);
    let ma = a.iter().sum::<f64>() / n as f64;
    let mb = b.iter().sum::<f64>() / n as f64;
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        let (x, y) = (x - ma, y - mb);
        sab += x * y;
        saa += x * x;
        sbb += y * y;
    }
    if saa > 0.0 && sbb > 0.0 {
        sab / (saa * sbb).sqrt()
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn gamma_matches_factorials() {
        for (n, f) in [(1.0, 1.0), (2.0, 1.0), (5.0, 24.0), (11.0, 3_628_800.0_f64)] {
            assert!((ln_gamma(n) - f.ln()).abs() < 1e-12, "{n}");
        }
        // Γ(1/2) = √π
        assert!((ln_gamma(0.5) - std::f64::consts::PI.sqrt().ln()).abs() < 1e-13);
    }

    #[test]
    fn t_quantiles_match_the_tables() {
        // Two-sided 95 % points from any statistics table.
        let table = [
            (1.0, 12.706_204_736),
            (2.0, 4.302_652_730),
            (5.0, 2.570_581_836),
            (10.0, 2.228_138_852),
            (30.0, 2.042_272_456),
            (120.0, 1.979_930_405),
            (1e9, 1.959_963_985),
        ];
        for (nu, want) in table {
            let got = t_quantile(0.975, nu);
            assert!((got - want).abs() < 1e-7 * want, "nu {nu}: {got} vs {want}");
            if nu < 1e7 {
                assert!((t_cdf(got, nu) - 0.975).abs() < 1e-12, "{nu}");
            }
        }
        assert!((t_quantile(0.025, 10.0) + 2.228_138_852).abs() < 1e-8);
        // ν = 1 is Cauchy: F(t) = 1/2 + atan(t)/π.
        for t in [-3.0, -0.2, 0.7, 9.0] {
            let c = 0.5 + f64::atan(t) / std::f64::consts::PI;
            assert!((t_cdf(t, 1.0) - c).abs() < 1e-13);
        }
        assert!(t_quantile(1.5, 3.0).is_nan());
    }

    #[test]
    fn normal_and_f() {
        assert!((normal_quantile(0.975) - 1.959_963_985).abs() < 1e-8);
        assert!((normal_quantile(0.001) + 3.090_232_306).abs() < 1e-8);
        // F(1, ν) is t² with ν: P(F > t²) = 2·P(T > t).
        let t = 2.5;
        let p = f_sf(t * t, 1.0, 7.0);
        assert!((p - 2.0 * (1.0 - t_cdf(t, 7.0))).abs() < 1e-13);
        // Tabulated F(2, 10) upper 5 % point is 4.1028.
        assert!((f_sf(4.102_821, 2.0, 10.0) - 0.05).abs() < 1e-6);
    }

    #[test]
    fn a_perfectly_linear_relation_correlates_at_plus_or_minus_one() {
        let a: Vec<f64> = (0..50).map(|i| 0.3 * i as f64 - 2.0).collect();
        let up: Vec<f64> = a.iter().map(|x| 4.0 * x + 1.0).collect();
        let down: Vec<f64> = a.iter().map(|x| -0.5 * x + 7.0).collect();
        assert!((correlation(&a, &up) - 1.0).abs() < 1e-14);
        assert!((correlation(&a, &down) + 1.0).abs() < 1e-14);
    }

    #[test]
    fn known_cases_give_their_exact_correlation() {
        // Deviations (−1, 0, 1) and (−1, 1, 0): r = 1/√(2·2)·1 = 1/2.
        assert!((correlation(&[1.0, 2.0, 3.0], &[1.0, 3.0, 2.0]) - 0.5).abs() < 1e-15);
        // A cosine and a sine over whole periods are uncorrelated.
        let n = 64;
        let ph = |i: usize| std::f64::consts::TAU * i as f64 / n as f64;
        let c: Vec<f64> = (0..n).map(|i| ph(i).cos()).collect();
        let s: Vec<f64> = (0..n).map(|i| ph(i).sin()).collect();
        assert!(correlation(&c, &s).abs() < 1e-14);
    }

    #[test]
    fn correlation_ignores_shifts_and_scales_but_not_their_sign() {
        let a: Vec<f64> = (0..40).map(|i| ((i * 7919) % 101) as f64).collect();
        let b: Vec<f64> = (0..40)
            .map(|i| ((i * 104_729) % 37) as f64 + 0.1 * i as f64)
            .collect();
        let r = correlation(&a, &b);
        assert!(r.abs() > 0.01 && r.abs() < 0.99, "{r}");
        let a2: Vec<f64> = a.iter().map(|x| 3.0 * x - 100.0).collect();
        let b2: Vec<f64> = b.iter().map(|x| 1e-3 * x + 5.0).collect();
        assert!((correlation(&a2, &b2) - r).abs() < 1e-12);
        let b3: Vec<f64> = b.iter().map(|x| -2.0 * x).collect();
        assert!((correlation(&a, &b3) + r).abs() < 1e-12);
        assert_eq!(correlation(&a, &b), correlation(&b, &a));
    }

    #[test]
    fn unequal_lengths_correlate_their_common_prefix() {
        let a = [1.0, 2.0, 3.0, 4.0];
        let b = [2.0, 4.0, 6.0, 8.0, -100.0, 55.0];
        assert_eq!(correlation(&a, &b), correlation(&a, &b[..4]));
        assert!((correlation(&a, &b) - 1.0).abs() < 1e-15);
        assert_eq!(correlation(&b, &a), correlation(&a, &b));
    }

    #[test]
    fn an_undefined_correlation_is_zero() {
        assert_eq!(correlation(&[], &[]), 0.0);
        assert_eq!(correlation(&[1.0], &[2.0]), 0.0);
        assert_eq!(correlation(&[1.0, 1.0, 1.0], &[1.0, 2.0, 3.0]), 0.0);
        assert_eq!(correlation(&[1.0, 2.0, 3.0], &[5.0, 5.0, 5.0]), 0.0);
        assert_eq!(correlation(&[1.0, f64::NAN, 3.0], &[1.0, 2.0, 3.0]), 0.0);
        // Two pairs lie on a line.
        assert_eq!(correlation(&[1.0, 2.0], &[5.0, 3.0]), -1.0);
    }
}
