//! Nonlinear least squares by Levenberg–Marquardt: quadlab's one solver,
//! for the diagnosis' fits (bounded, finite-difference Jacobian) and for the
//! bench fits whose model is not linear in its parameters (the motor's step
//! response: exact Jacobian, no bounds, standard errors).
//!
//! [`minimize`] minimises ½·|r(θ)|² (Levenberg 1944, Marquardt 1963): at
//! each iterate it forms JᵀJ and Jᵀr from the Jacobian's columns (never J
//! as a matrix), solves the damped normal equations
//! (JᵀJ + λ·diag(JᵀJ))·δ = −Jᵀr by Cholesky (nalgebra), projects θ + δ onto
//! the bounds when there are any, and accepts the step if the cost falls
//! (λ ← max(0.3·λ, 1e-9)), else raises λ tenfold and tries again, at most
//! `tries` times (the diagnosis: eight). It stops when no step lowers the
//! cost, when one lowers it by less than `rel_tol` of it, when the fall the
//! linearised residuals predict for the next try is below that (more
//! damping would only shorten it; after a step that fell as predicted,
//! the residuals are affine along it and that prediction needs no new
//! Jacobian), or after `max_iter` iterations. Residuals that
//! are not finite (a θ outside the model's domain) count as a step that
//! fails.
//!
//! [`levenberg_marquardt`] is the statistical fit on top of it: at the
//! minimum the covariance is the Gauss–Newton one, σ̂²·(JᵀJ)⁻¹ with
//! σ̂² = RSS/(n − p), computed as σ̂²·R⁻¹R⁻ᵀ from the QR of the
//! column-scaled Jacobian, with an error naming a parameter the data do not
//! determine.

use crate::error::{Error, Result};
use crate::num::MinMax;
use nalgebra::{DMatrix, DVector};

/// The box θ is kept in: each parameter projected onto [lower, upper]
/// after every step.
#[derive(Clone, Copy, Debug)]
pub struct Bounds<'a> {
    pub lower: &'a [f64],
    pub upper: &'a [f64],
}

/// How the Jacobian ∂r/∂θ is had.
#[derive(Clone, Copy)]
pub enum Jacobian<'a> {
    /// Forward differences: parameter j stepped by 1e-4·max(|θ_j|,
    /// scale_j), inwards at an upper bound.
    Differences { scale: &'a [f64] },
    /// Exact: fills the n × p matrix ∂r/∂θ at θ.
    Exact(&'a dyn Fn(&[f64], &mut DMatrix<f64>)),
}

/// What [`minimize`] is asked to do.
#[derive(Clone, Copy)]
pub struct Settings<'a> {
    pub jacobian: Jacobian<'a>,
    pub bounds: Option<Bounds<'a>>,
    pub max_iter: usize,
    /// Steps tried per iteration, λ tenfold each time, before giving up.
    pub tries: usize,
    /// Stop once an accepted step lowers the cost by less than this
    /// fraction of it.
    pub rel_tol: f64,
}

impl<'a> Settings<'a> {
    /// The diagnosis' fits: finite differences of steps set by `scale`, θ
    /// kept within [`lower`, `upper`], at most `max_iter` iterations,
    /// stopping at a relative fall below 1e-9.
    pub fn bounded(scale: &'a [f64], lower: &'a [f64], upper: &'a [f64], max_iter: usize) -> Self {
        Settings {
            jacobian: Jacobian::Differences { scale },
            bounds: Some(Bounds { lower, upper }),
            max_iter,
            tries: 8,
            rel_tol: 1e-9,
        }
    }
}

/// What a fit returns.
#[derive(Clone, Debug)]
pub struct LmResult {
    pub theta: Vec<f64>,
    /// ½·|r|² at θ.
    pub cost: f64,
    /// The residuals r(θ).
    pub residuals: Vec<f64>,
    /// Number of residual evaluations.
    pub evals: usize,
    /// Iterations done (Jacobians formed).
    pub iterations: usize,
    /// |∂r/∂θ_j| at the last Jacobian, per parameter (0: not identifiable).
    pub sensitivity: Vec<f64>,
}

fn cost(r: &[f64]) -> f64 {
    0.5 * r.iter().map(|v| v * v).sum::<f64>()
}

/// The Jacobian's columns at `x` (residuals `r`), or None when a
/// difference's residuals do not have r's length.
fn columns(
    f: &mut impl FnMut(&[f64]) -> Vec<f64>,
    x: &[f64],
    r: &[f64],
    s: &Settings,
    evals: &mut usize,
) -> Option<Vec<Vec<f64>>> {
    let p = x.len();
    let m = r.len();
    match s.jacobian {
        Jacobian::Exact(jac) => {
            let mut j = DMatrix::zeros(m, p);
            jac(x, &mut j);
            Some(
                (0..p)
                    .map(|c| j.column(c).iter().copied().collect())
                    .collect(),
            )
        }
        Jacobian::Differences { scale } => {
            let mut cols: Vec<Vec<f64>> = Vec::with_capacity(p);
            for j in 0..p {
                let mut h = 1e-4 * x[j].abs().fmax(scale[j]);
                // Step inwards at an upper bound.
                if s.bounds.is_some_and(|b| x[j] + h > b.upper[j]) {
                    h = -h;
                }
                let mut xp = x.to_vec();
                xp[j] += h;
                let rp = f(&xp);
                *evals += 1;
                if rp.len() != m {
                    return None;
                }
                cols.push(rp.iter().zip(r).map(|(a, b)| (a - b) / h).collect());
            }
            Some(cols)
        }
    }
}

/// Minimise ½·|f(θ)|² from `x0` (the module's method).
pub fn minimize(mut f: impl FnMut(&[f64]) -> Vec<f64>, x0: &[f64], s: &Settings) -> LmResult {
    let p = x0.len();
    let clamp = |x: &mut Vec<f64>| {
        if let Some(b) = &s.bounds {
            for j in 0..x.len() {
                x[j] = x[j].clamp(b.lower[j], b.upper[j]);
            }
        }
    };
    let mut x = x0.to_vec();
    clamp(&mut x);
    let mut r = f(&x);
    let mut evals = 1;
    let mut c = cost(&r);
    let mut lambda = 1e-3;
    let mut sens = vec![0.0; p];
    let mut iterations = 0;
    let done = |theta, cost, residuals, evals, iterations, sensitivity| LmResult {
        theta,
        cost,
        residuals,
        evals,
        iterations,
        sensitivity,
    };
    for _ in 0..s.max_iter {
        iterations += 1;
        let Some(cols) = columns(&mut f, &x, &r, s, &mut evals) else {
            return done(x, c, r, evals, iterations, sens);
        };
        // JᵀJ and Jᵀr, accumulated without forming J as a matrix.
        let mut jtj = DMatrix::<f64>::zeros(p, p);
        let mut g = DVector::<f64>::zeros(p);
        for a in 0..p {
            sens[a] = cols[a].iter().map(|v| v * v).sum::<f64>().sqrt();
            g[a] = cols[a].iter().zip(&r).map(|(u, v)| u * v).sum();
            for b in a..p {
                let v: f64 = cols[a].iter().zip(&cols[b]).map(|(u, w)| u * w).sum();
                jtj[(a, b)] = v;
                jtj[(b, a)] = v;
            }
        }
        // A parameter at a bound that the gradient pushes further out is
        // held there this iteration (an active set): the others' step is
        // solved without it, and no trial is spent on a step the box would
        // clamp back. When all are held, θ is at a corner minimum.
        let held = held_at_bounds(&x, &g, s);
        if held.iter().all(|&h| h) {
            break;
        }
        let mut improved = false;
        for _ in 0..s.tries {
            let Some(delta) = damped_step(&jtj, &g, lambda, &held) else {
                lambda *= 10.0;
                continue;
            };
            // More damping only shortens the step and its predicted fall:
            // once that is below the tolerance, no try can do better.
            let pred = predicted_fall(&jtj, &g, &delta);
            if !(pred > s.rel_tol * c) {
                break;
            }
            let mut xn: Vec<f64> = (0..p).map(|j| x[j] + delta[j]).collect();
            clamp(&mut xn);
            let clamped = (0..p).any(|j| xn[j] != x[j] + delta[j]);
            let rn = f(&xn);
            evals += 1;
            let cn = cost(&rn);
            if cn.is_finite() && cn < c {
                let rel = (c - cn) / c.fmax(1e-300);
                let fall = c - cn;
                x = xn;
                r = rn;
                c = cn;
                lambda = (lambda * 0.3).fmax(1e-9);
                improved = true;
                let step = Step {
                    delta: &delta,
                    fall,
                    pred,
                };
                if rel < s.rel_tol
                    || (!clamped && affine_done(&jtj, &g, &step, lambda, &held, s.rel_tol * c))
                {
                    return done(x, c, r, evals, iterations, sens);
                }
                break;
            }
            lambda *= 10.0;
        }
        if !improved {
            break;
        }
    }
    done(x, c, r, evals, iterations, sens)
}

/// The fall of ½·|r|² that the linearised residuals predict for a step δ:
/// −gᵀδ − ½·δᵀ·JᵀJ·δ.
fn predicted_fall(jtj: &DMatrix<f64>, g: &DVector<f64>, delta: &DVector<f64>) -> f64 {
    -g.dot(delta) - 0.5 * delta.dot(&(jtj * delta))
}

/// An accepted step: δ, the fall of the cost it gave and the fall predicted.
struct Step<'a> {
    delta: &'a DVector<f64>,
    fall: f64,
    pred: f64,
}

/// Whether the next step could lower the cost by no more than `tol`, known
/// without a new Jacobian: when the step fell as the linearised residuals
/// predicted (to 1e-6), the residuals are affine along it, so the Jacobian
/// is the same and the gradient is now g + JᵀJ·δ; the next damped step's
/// predicted fall follows from those. This spares an equation-error fit of
/// a law linear in its parameters the Jacobian that would only confirm it
/// is done.
fn affine_done(
    jtj: &DMatrix<f64>,
    g: &DVector<f64>,
    step: &Step,
    lambda: f64,
    held: &[bool],
    tol: f64,
) -> bool {
    if !((step.fall - step.pred).abs() <= 1e-6 * step.pred) {
        return false;
    }
    let g2 = g + jtj * step.delta;
    damped_step(jtj, &g2, lambda, held).is_some_and(|d2| !(predicted_fall(jtj, &g2, &d2) > tol))
}

/// Which parameters sit at a bound with the gradient g = Jᵀr pushing them
/// out (the descent −g points past the bound); none without bounds.
fn held_at_bounds(x: &[f64], g: &DVector<f64>, s: &Settings) -> Vec<bool> {
    let Some(b) = &s.bounds else {
        return vec![false; x.len()];
    };
    (0..x.len())
        .map(|j| (x[j] <= b.lower[j] && g[j] > 0.0) || (x[j] >= b.upper[j] && g[j] < 0.0))
        .collect()
}

/// The damped normal step δ of (JᵀJ + λ·diag(JᵀJ))·δ = −Jᵀr over the
/// parameters not `held` (their δ is 0); None when that matrix is not
/// positive definite. With none held it is the plain LM step.
fn damped_step(
    jtj: &DMatrix<f64>,
    g: &DVector<f64>,
    lambda: f64,
    held: &[bool],
) -> Option<DVector<f64>> {
    let free: Vec<usize> = (0..g.len()).filter(|&j| !held[j]).collect();
    let mut a = DMatrix::<f64>::zeros(free.len(), free.len());
    let mut rhs = DVector::<f64>::zeros(free.len());
    for (u, &i) in free.iter().enumerate() {
        rhs[u] = -g[i];
        for (v, &j) in free.iter().enumerate() {
            a[(u, v)] = jtj[(i, j)];
        }
        a[(u, u)] += lambda * jtj[(i, i)].fmax(1e-12);
    }
    let d = a.cholesky()?.solve(&rhs);
    let mut delta = DVector::<f64>::zeros(g.len());
    for (u, &i) in free.iter().enumerate() {
        delta[i] = d[u];
    }
    Some(delta)
}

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

/// Fit by minimising Σ r_i(x)² from `x0` ([`minimize`], unbounded, exact
/// Jacobian, λ up to 1e30 times its floor, to a relative fall of 1e-14 or 500
/// iterations), with standard
/// errors. `resid(x, r)` fills the n residuals (data − model) and returns
/// false where x is outside the model's domain; `jac(x, J)` fills ∂r/∂x
/// (n × p). `names` name the parameters in errors.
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
    // Outside the domain, residuals that are not numbers: a step there fails.
    let f = |x: &[f64]| {
        let mut r = vec![0.0; n];
        if !resid(x, &mut r) {
            r.fill(f64::NAN);
        }
        r
    };
    if f(x0).iter().any(|v| !v.is_finite()) {
        return Err(Error::msg(
            "nonlinear fit: the starting point is outside the model",
        ));
    }
    let settings = Settings {
        jacobian: Jacobian::Exact(&jac),
        bounds: None,
        max_iter: 500,
        tries: 30,
        rel_tol: 1e-14,
    };
    let m = minimize(f, x0, &settings);
    let rss = sumsq(&m.residuals);
    finish(n, m.theta, m.residuals, rss, &jac, names, m.iterations)
}

/// The covariance at the minimum (the module's docs), or which parameter the
/// data do not determine.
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
    fn a_bounded_fit_recovers_an_exponential_and_respects_its_bounds() {
        let t: Vec<f64> = (0..50).map(|i| i as f64 * 0.02).collect();
        let y: Vec<f64> = t.iter().map(|&t| 2.0 * (-t / 0.3f64).exp()).collect();
        let f = |th: &[f64]| -> Vec<f64> {
            t.iter()
                .zip(&y)
                .map(|(&t, &y)| th[0] * (-t / th[1]).exp() - y)
                .collect()
        };
        let scale = [1.0, 0.1];
        let s = Settings::bounded(&scale, &[0.0, 1e-3], &[10.0, 10.0], 100);
        let r = minimize(f, &[1.0, 0.1], &s);
        assert!(
            (r.theta[0] - 2.0).abs() < 1e-6 && (r.theta[1] - 0.3).abs() < 1e-6,
            "{:?}",
            r.theta
        );
        let s = Settings::bounded(&scale, &[0.0, 1e-3], &[1.5, 10.0], 100);
        let r = minimize(f, &[1.0, 0.1], &s);
        assert!(r.theta[0] <= 1.5);
    }

    /// r_i = a·x_i + b − y_i over noisy y: affine in (a, b), its minimum
    /// the normal equations' solution.
    fn line_fit(start: &[f64]) -> (LmResult, [f64; 2]) {
        let x: Vec<f64> = (0..200).map(|i| i as f64 * 0.05).collect();
        let y: Vec<f64> = x
            .iter()
            .enumerate()
            .map(|(i, &x)| 0.7 * x - 1.3 + 0.05 * ((i * 37 % 11) as f64 - 5.0))
            .collect();
        let n = x.len() as f64;
        let (sx, sy) = (x.iter().sum::<f64>(), y.iter().sum::<f64>());
        let sxx: f64 = x.iter().map(|v| v * v).sum();
        let sxy: f64 = x.iter().zip(&y).map(|(a, b)| a * b).sum();
        let a = (n * sxy - sx * sy) / (n * sxx - sx * sx);
        let exact = [a, (sy - a * sx) / n];
        let f = |th: &[f64]| -> Vec<f64> {
            x.iter()
                .zip(&y)
                .map(|(&x, &y)| th[0] * x + th[1] - y)
                .collect()
        };
        let scale = [1.0, 1.0];
        let inf = [f64::INFINITY; 2];
        let s = Settings::bounded(&scale, &[-f64::INFINITY; 2], &inf, 50);
        (minimize(f, start, &s), exact)
    }

    #[test]
    fn residuals_affine_in_the_parameters_end_without_a_jacobian_only_to_confirm_it() {
        let (r, exact) = line_fit(&[0.0, 0.0]);
        for k in 0..2 {
            assert!(
                (r.theta[k] - exact[k]).abs() < 1e-6 * exact[k].abs(),
                "{:?} vs {exact:?}",
                r.theta
            );
        }
        // The start, then per iteration a Jacobian (2 evaluations) and a
        // step (1): the steps fall as predicted, so the last one needs no
        // further Jacobian to show it is done (which would leave 3k + 3).
        assert_eq!(r.evals % 3, 1, "{} evaluations", r.evals);
        assert!(r.evals <= 1 + 3 * 3, "{} evaluations", r.evals);
    }

    #[test]
    fn at_its_minimum_a_fit_tries_no_step_that_cannot_lower_the_cost() {
        let (_, exact) = line_fit(&[0.0, 0.0]);
        let (r, _) = line_fit(&exact);
        // The start and one Jacobian: no damped step is worth evaluating.
        assert_eq!(r.evals, 3, "{} evaluations", r.evals);
        assert!((r.theta[0] - exact[0]).abs() < 1e-12 && (r.theta[1] - exact[1]).abs() < 1e-12);
    }

    #[test]
    fn a_parameter_pushed_against_its_bound_stays_there_and_the_others_reach_their_constrained_optimum(
    ) {
        // ½|r|² with r = (θ₀ + 1, θ₁ − 2, θ₀ + θ₁ − 1) and θ₀ ≥ 0: the free
        // minimum has θ₀ < 0; on the bound θ₀ = 0 the best θ₁ is 1.5, and the
        // gradient in θ₀ there, (θ₀ + 1) + (θ₀ + θ₁ − 1) = 1.5, points out.
        let f = |th: &[f64]| vec![th[0] + 1.0, th[1] - 2.0, th[0] + th[1] - 1.0];
        let s = Settings::bounded(&[1.0, 1.0], &[0.0, -10.0], &[10.0, 10.0], 50);
        let r = minimize(f, &[0.5, 0.0], &s);
        assert_eq!(r.theta[0], 0.0);
        assert!((r.theta[1] - 1.5).abs() < 1e-6, "{:?}", r.theta);
        // At a corner minimum it stops at once: one Jacobian, no trial steps.
        let f = |th: &[f64]| vec![th[0] + 1.0, th[1] + 1.0];
        let s = Settings::bounded(&[1.0, 1.0], &[0.0, 0.0], &[1.0, 1.0], 50);
        let r = minimize(f, &[0.0, 0.0], &s);
        assert_eq!((r.theta.clone(), r.evals), (vec![0.0, 0.0], 3));
    }

    #[test]
    fn an_exponential_decay_is_recovered_with_its_standard_errors() {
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
        assert!(
            f.se.iter().all(|s| s.is_finite() && *s < 1e-6),
            "{:?}",
            f.se
        );
    }

    #[test]
    fn a_step_outside_the_domain_is_refused_and_a_start_outside_it_is_an_error() {
        // y = exp(−t/T): steps to T ≤ 0 are outside; the fit stays inside.
        let t: Vec<f64> = (0..30).map(|i| i as f64 * 0.1).collect();
        let y: Vec<f64> = t.iter().map(|t| (-t / 0.05f64).exp()).collect();
        let resid = |x: &[f64], r: &mut [f64]| {
            if x[0] <= 0.0 {
                return false;
            }
            for i in 0..t.len() {
                r[i] = y[i] - (-t[i] / x[0]).exp();
            }
            true
        };
        let jac = |x: &[f64], j: &mut DMatrix<f64>| {
            for i in 0..t.len() {
                j[(i, 0)] = -(-t[i] / x[0]).exp() * t[i] / (x[0] * x[0]);
            }
        };
        let f = levenberg_marquardt(t.len(), &[0.3], &["T"], resid, jac).unwrap();
        assert!((f.x[0] - 0.05).abs() < 1e-6, "{:?}", f.x);
        let e = levenberg_marquardt(t.len(), &[-1.0], &["T"], resid, jac).unwrap_err();
        assert!(e.to_string().contains("outside the model"), "{e}");
    }
}
