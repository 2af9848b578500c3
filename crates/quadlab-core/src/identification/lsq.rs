//! Ordinary least squares through nalgebra's Householder QR, never through
//! the normal equations (which square the condition number).
//!
//! For y = X·β + e with e ~ N(0, σ²) independent: X = Q·R, β̂ = R⁻¹·Qᵀ·y,
//! σ̂² = RSS/(n − p), Cov(β̂) = σ̂²·(XᵀX)⁻¹ = σ̂²·R⁻¹·R⁻ᵀ. Each column is
//! divided by its 2-norm before the factorization (pulse widths ~1e3 and
//! their squares ~1e6 would otherwise make R badly scaled); the estimates
//! and the covariance are scaled back afterwards. A column that is zero or a
//! combination of the others (|R_jj| below 1e-10 of the largest) is an error
//! that names it.

use super::stats::t95;
use crate::error::{Error, Result};
use nalgebra::{DMatrix, DVector};

/// A fitted linear model.
#[derive(Debug, Clone)]
pub struct LinFit {
    /// Estimates, in the order of the columns.
    pub beta: Vec<f64>,
    /// Standard errors, sqrt of the diagonal of `cov`.
    pub se: Vec<f64>,
    /// σ̂²·(XᵀX)⁻¹, p × p.
    pub cov: DMatrix<f64>,
    /// Residual sum of squares.
    pub rss: f64,
    /// Rows and columns.
    pub n: usize,
    pub p: usize,
    /// X·β̂ and y − X·β̂, row by row.
    pub fitted: Vec<f64>,
    pub residuals: Vec<f64>,
    /// Σ(y − ȳ)², for R².
    pub tss: f64,
}

impl LinFit {
    /// Residual degrees of freedom n − p.
    pub fn dof(&self) -> usize {
        self.n - self.p
    }

    /// σ̂² = RSS/(n − p).
    pub fn sigma2(&self) -> f64 {
        self.rss / self.dof() as f64
    }

    /// Root-mean-square residual sqrt(RSS/n).
    pub fn rmse(&self) -> f64 {
        (self.rss / self.n as f64).sqrt()
    }

    /// R² = 1 − RSS/Σ(y − ȳ)² (centred, also for models without intercept,
    /// so that it never flatters a line forced through the origin).
    pub fn r2(&self) -> f64 {
        if self.tss > 0.0 {
            1.0 - self.rss / self.tss
        } else {
            f64::NAN
        }
    }

    /// 95 % interval of estimate `j`: β̂_j ± t_{0.975, n−p}·se_j.
    pub fn ci95(&self, j: usize) -> (f64, f64) {
        let h = t95(self.dof()) * self.se[j];
        (self.beta[j] - h, self.beta[j] + h)
    }

    /// AIC and BIC of the Gaussian likelihood, up to a constant shared by
    /// models fitted to the same rows: n·ln(RSS/n) + 2p and + p·ln n.
    pub fn aic_bic(&self) -> (f64, f64) {
        aic_bic(self.rss, self.n, self.p)
    }

    /// Prediction for one row of regressors.
    pub fn predict(&self, x: &[f64]) -> f64 {
        self.beta.iter().zip(x).map(|(b, x)| b * x).sum()
    }
}

/// AIC and BIC from a residual sum of squares of `p` parameters on `n` rows.
pub fn aic_bic(rss: f64, n: usize, p: usize) -> (f64, f64) {
    let n_f = n as f64;
    let l = n_f * (rss.max(f64::MIN_POSITIVE) / n_f).ln();
    (l + 2.0 * p as f64, l + p as f64 * n_f.ln())
}

/// Fit y on the given columns (each of length n); `names` name the columns
/// in error messages. Needs n > p so that σ² can be estimated.
pub fn lsq(columns: &[Vec<f64>], names: &[&str], y: &[f64]) -> Result<LinFit> {
    let p = columns.len();
    let n = y.len();
    if p == 0 {
        return Err(Error::msg("least squares: no regressor"));
    }
    if columns.iter().any(|c| c.len() != n) || names.len() != p {
        return Err(Error::msg("least squares: columns of different lengths"));
    }
    if n <= p {
        return Err(Error::msg(format!(
            "too few rows: {n} usable, at least {} needed to fit {p} parameter{} with a standard error",
            p + 1,
            if p == 1 { "" } else { "s" }
        )));
    }
    if let Some(i) = y.iter().position(|v| !v.is_finite()) {
        return Err(Error::msg(format!(
            "least squares: non-finite value in row {}",
            i + 1
        )));
    }
    let mut scale = Vec::with_capacity(p);
    let mut data = Vec::with_capacity(n * p);
    for (c, name) in columns.iter().zip(names) {
        if c.iter().any(|v| !v.is_finite()) {
            return Err(Error::msg(format!(
                "least squares: non-finite value in '{name}'"
            )));
        }
        let s = c.iter().map(|v| v * v).sum::<f64>().sqrt();
        if !super::positive(s) {
            return Err(Error::msg(format!(
                "'{name}' is zero on every usable row: nothing to fit it from"
            )));
        }
        scale.push(s);
        data.extend(c.iter().map(|v| v / s));
    }
    let x = DMatrix::from_vec(n, p, data);
    let qr = x.qr();
    let r = qr.r();
    let rmax = (0..p).map(|j| r[(j, j)].abs()).fold(0.0, f64::max);
    for j in 0..p {
        if !super::positive(r[(j, j)].abs() - 1e-10 * rmax) {
            return Err(Error::msg(format!(
                "'{}' is a combination of the other regressors on the usable rows ({}): \
                 the data cannot separate them",
                names[j],
                names.join(", ")
            )));
        }
    }
    let mut qty = DVector::from_column_slice(y);
    qr.q_tr_mul(&mut qty);
    let rhs = qty.rows(0, p).into_owned();
    let b_scaled = r
        .solve_upper_triangular(&rhs)
        .ok_or_else(|| Error::msg("least squares: singular factor"))?;
    // RSS from the orthogonal complement: ||(Qᵀy)_{p..n}||², exact in
    // exact arithmetic; recomputed from the residuals below for robustness.
    let beta: Vec<f64> = (0..p).map(|j| b_scaled[j] / scale[j]).collect();
    let mut fitted = vec![0.0; n];
    for (j, c) in columns.iter().enumerate() {
        let b = beta[j];
        for (f, v) in fitted.iter_mut().zip(c) {
            *f += b * v;
        }
    }
    let residuals: Vec<f64> = y.iter().zip(&fitted).map(|(y, f)| y - f).collect();
    let rss: f64 = residuals.iter().map(|e| e * e).sum();
    let mean = y.iter().sum::<f64>() / n as f64;
    let tss: f64 = y.iter().map(|v| (v - mean) * (v - mean)).sum();
    let rinv = r
        .try_inverse()
        .ok_or_else(|| Error::msg("least squares: singular factor"))?;
    let sigma2 = rss / (n - p) as f64;
    let cov_scaled = &rinv * rinv.transpose() * sigma2;
    let cov = DMatrix::from_fn(p, p, |i, j| cov_scaled[(i, j)] / (scale[i] * scale[j]));
    let se = (0..p).map(|j| cov[(j, j)].max(0.0).sqrt()).collect();
    Ok(LinFit {
        beta,
        se,
        cov,
        rss,
        n,
        p,
        fitted,
        residuals,
        tss,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn exact_line_and_textbook_standard_errors() {
        // y = 2 + 3x exactly: zero residuals.
        let x: Vec<f64> = (0..10).map(|i| i as f64).collect();
        let y: Vec<f64> = x.iter().map(|x| 2.0 + 3.0 * x).collect();
        let f = lsq(&[vec![1.0; 10], x.clone()], &["1", "x"], &y).unwrap();
        assert!((f.beta[0] - 2.0).abs() < 1e-12 && (f.beta[1] - 3.0).abs() < 1e-12);
        assert!(f.rss < 1e-20);
        // With noise: the slope's stderr is σ̂/sqrt(Σ(x − x̄)²) (textbook).
        let e = [0.3, -0.1, 0.2, -0.4, 0.1, 0.0, 0.25, -0.2, -0.15, 0.05];
        let y: Vec<f64> = y.iter().zip(e).map(|(y, e)| y + e).collect();
        let f = lsq(&[vec![1.0; 10], x.clone()], &["1", "x"], &y).unwrap();
        let xm = 4.5;
        let sxx: f64 = x.iter().map(|x| (x - xm) * (x - xm)).sum();
        let want = (f.sigma2() / sxx).sqrt();
        assert!(
            (f.se[1] - want).abs() < 1e-12 * want.max(1.0),
            "{} {want}",
            f.se[1]
        );
        let (lo, hi) = f.ci95(1);
        assert!(lo < f.beta[1] && f.beta[1] < hi);
    }

    #[test]
    fn badly_scaled_columns_still_fit() {
        // Pulse widths around 1500 µs with their squares: a quadratic.
        let u: Vec<f64> = (0..50).map(|i| 1000.0 + 20.0 * i as f64).collect();
        let y: Vec<f64> = u.iter().map(|u| 1e-6 * u * u - 0.001 * u + 0.5).collect();
        let u2: Vec<f64> = u.iter().map(|u| u * u).collect();
        let f = lsq(&[u2, u.clone(), vec![1.0; 50]], &["u²", "u", "1"], &y).unwrap();
        assert!((f.beta[0] - 1e-6).abs() < 1e-15, "{}", f.beta[0]);
        assert!((f.beta[2] - 0.5).abs() < 1e-8, "{}", f.beta[2]);
    }

    #[test]
    fn errors_name_what_is_wrong() {
        let e = lsq(&[vec![1.0, 2.0]], &["w²"], &[1.0])
            .unwrap_err()
            .to_string();
        assert!(e.contains("columns of different lengths"), "{e}");
        let e = lsq(&[vec![1.0]], &["w²"], &[1.0]).unwrap_err().to_string();
        assert!(e.contains("too few rows: 1 usable, at least 2"), "{e}");
        let e = lsq(&[vec![0.0; 3]], &["w²"], &[1.0, 2.0, 3.0])
            .unwrap_err()
            .to_string();
        assert!(e.contains("'w²' is zero"), "{e}");
        let a = vec![1.0, 2.0, 3.0, 4.0];
        let b: Vec<f64> = a.iter().map(|v| 2.0 * v).collect();
        let e = lsq(&[a, b], &["pwm", "twice"], &[1.0, 2.0, 3.0, 5.0])
            .unwrap_err()
            .to_string();
        assert!(e.contains("'twice' is a combination"), "{e}");
    }
}
