//! Nonlinear least squares by Levenberg–Marquardt, for the fits whose model
//! is not linear in its parameters (the motor's step response).
//!
//! Each step solves min ‖J·δ + r‖² + λ‖D·δ‖² (D = column norms of J, Moré's
//! scaling) as the least-squares problem of the stacked matrix [J; √λ·D]
//! through a QR factorization — the normal equations are never formed. At
//! the minimum the covariance is the Gauss–Newton one, σ̂²·(JᵀJ)⁻¹ with
//! σ̂² = RSS/(n − p), computed as σ̂²·R⁻¹R⁻ᵀ from the QR of the column-scaled
//! Jacobian.

use crate::error::{Error, Result};
use nalgebra::{DMatrix, DVector};

/// The result of a nonlinear fit.
#[derive(Debug, Clone)]
pub struct NlFit {
    pub x: Vec<f64>,
    pub se: Vec<f64>,
    pub cov: DMatrix<f64>,
    pub rss: f64,
    pub n: usize,
    pub p: usize,
    pub residuals: Vec<f64>,
    pub iterations: usize,
}

impl NlFit {
    pub fn dof(&self) -> usize {
        self.n - self.p
    }
}

fn sumsq(v: &[f64]) -> f64 {
    v.iter().map(|e| e * e).sum()
}

/// Minimise Σ r_i(x)² from `x0`. `resid(x, r)` fills the n residuals
/// (data − model) and returns false where x is outside the model's domain;
/// `jac(x, J)` fills ∂r/∂x (n × p). `names` name the parameters in errors.
pub fn levenberg_marquardt(
    n: usize,
    x0: &[f64],
    names: &[&str],
    resid: impl Fn(&[f64], &mut [f64]) -> bool,
    jac: impl Fn(&[f64], &mut DMatrix<f64>),
) -> Result<NlFit> {
    let p = x0.len();
    if n <= p {
        return Err(Error::msg(format!(
            "too few rows: {n} usable, at least {} needed to fit {p} parameters with standard errors",
            p + 1
        )));
    }
    let mut x = x0.to_vec();
    let mut r = vec![0.0; n];
    if !resid(&x, &mut r) || r.iter().any(|v| !v.is_finite()) {
        return Err(Error::msg(
            "nonlinear fit: the starting point is outside the model",
        ));
    }
    let mut rss = sumsq(&r);
    let mut j = DMatrix::zeros(n, p);
    let mut lambda: f64 = 1e-3;
    let mut trial = vec![0.0; n];
    let mut iterations = 0;
    for it in 0..500 {
        iterations = it + 1;
        jac(&x, &mut j);
        let d: Vec<f64> = (0..p).map(|c| j.column(c).norm().max(1e-300)).collect();
        let mut improved = false;
        for _ in 0..60 {
            // Stacked system [J; √λ D] δ = [−r; 0].
            let mut a = DMatrix::zeros(n + p, p);
            a.rows_mut(0, n).copy_from(&j);
            for c in 0..p {
                a[(n + c, c)] = lambda.sqrt() * d[c];
            }
            let mut b = DVector::zeros(n + p);
            for i in 0..n {
                b[i] = -r[i];
            }
            let qr = a.qr();
            let rr = qr.r();
            qr.q_tr_mul(&mut b);
            let Some(delta) = rr.solve_upper_triangular(&b.rows(0, p).into_owned()) else {
                lambda *= 10.0;
                continue;
            };
            let xt: Vec<f64> = x.iter().zip(delta.iter()).map(|(a, b)| a + b).collect();
            if resid(&xt, &mut trial) && trial.iter().all(|v| v.is_finite()) {
                let rss_t = sumsq(&trial);
                if rss_t < rss {
                    let rel = (rss - rss_t) / rss.max(f64::MIN_POSITIVE);
                    let step = delta
                        .iter()
                        .zip(&x)
                        .map(|(dx, x)| (dx / x.abs().max(1e-300)).abs())
                        .fold(0.0, f64::max);
                    x = xt;
                    std::mem::swap(&mut r, &mut trial);
                    rss = rss_t;
                    lambda = (lambda / 3.0).max(1e-12);
                    improved = true;
                    if rel < 1e-14 || step < 1e-12 {
                        return finish(n, x, r, rss, &jac, names, iterations);
                    }
                    break;
                }
            }
            lambda *= 4.0;
            if lambda > 1e16 {
                break;
            }
        }
        if !improved {
            // No step lowers the sum any more: at the minimum (to rounding).
            return finish(n, x, r, rss, &jac, names, iterations);
        }
    }
    finish(n, x, r, rss, &jac, names, iterations)
}

fn finish(
    n: usize,
    x: Vec<f64>,
    r: Vec<f64>,
    rss: f64,
    jac: &impl Fn(&[f64], &mut DMatrix<f64>),
    names: &[&str],
    iterations: usize,
) -> Result<NlFit> {
    let p = x.len();
    let mut j = DMatrix::zeros(n, p);
    jac(&x, &mut j);
    let scale: Vec<f64> = (0..p).map(|c| j.column(c).norm()).collect();
    for (c, s) in scale.iter().enumerate() {
        if !super::positive(*s) {
            return Err(Error::msg(format!(
                "the data do not depend on '{}': it cannot be estimated",
                names.get(c).copied().unwrap_or("?")
            )));
        }
    }
    let js = DMatrix::from_fn(n, p, |i, c| j[(i, c)] / scale[c]);
    let rr = js.qr().r();
    let rmax = (0..p).map(|c| rr[(c, c)].abs()).fold(0.0, f64::max);
    for c in 0..p {
        if !super::positive(rr[(c, c)].abs() - 1e-10 * rmax) {
            return Err(Error::msg(format!(
                "'{}' cannot be separated from the other parameters on these data",
                names.get(c).copied().unwrap_or("?")
            )));
        }
    }
    let rinv = rr
        .try_inverse()
        .ok_or_else(|| Error::msg("nonlinear fit: singular Jacobian"))?;
    let sigma2 = rss / (n - p) as f64;
    let cs = &rinv * rinv.transpose() * sigma2;
    let cov = DMatrix::from_fn(p, p, |a, b| cs[(a, b)] / (scale[a] * scale[b]));
    let se = (0..p).map(|c| cov[(c, c)].max(0.0).sqrt()).collect();
    // The residuals as data − model (r holds data − model already).
    Ok(NlFit {
        x,
        se,
        cov,
        rss,
        n,
        p,
        residuals: r,
        iterations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn exponential_decay_is_recovered() {
        // y = 3·exp(−t/0.7) + 0.5, exact data, from a poor start.
        let t: Vec<f64> = (0..40).map(|i| i as f64 * 0.1).collect();
        let y: Vec<f64> = t.iter().map(|t| 3.0 * (-t / 0.7).exp() + 0.5).collect();
        let f = levenberg_marquardt(
            t.len(),
            &[1.0, 2.0, 0.0],
            &["a", "T", "c"],
            |x, r| {
                if x[1] <= 0.0 {
                    return false;
                }
                for i in 0..t.len() {
                    r[i] = y[i] - (x[0] * (-t[i] / x[1]).exp() + x[2]);
                }
                true
            },
            |x, j| {
                for i in 0..t.len() {
                    let e = (-t[i] / x[1]).exp();
                    j[(i, 0)] = -e;
                    j[(i, 1)] = -x[0] * e * t[i] / (x[1] * x[1]);
                    j[(i, 2)] = -1.0;
                }
            },
        )
        .unwrap();
        assert!((f.x[0] - 3.0).abs() < 1e-8, "{:?}", f.x);
        assert!((f.x[1] - 0.7).abs() < 1e-8, "{:?}", f.x);
        assert!((f.x[2] - 0.5).abs() < 1e-8, "{:?}", f.x);
    }
}
