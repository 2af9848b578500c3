//! A small bounded Levenberg–Marquardt solver for the diagnosis' fits.
//!
//! Minimises ½·|r(θ)|² with a forward-difference Jacobian (steps scaled per
//! parameter), the damped normal step (JᵀJ + λ·diag(JᵀJ))·δ = −Jᵀr solved by
//! Cholesky (nalgebra), and θ projected onto its box after every step.

use crate::num::MinMax;
use nalgebra::{DMatrix, DVector};

/// What a fit returns.
#[derive(Clone, Debug)]
pub struct LmResult {
    pub theta: Vec<f64>,
    /// ½·|r|² at θ.
    pub cost: f64,
    /// Number of residual evaluations.
    pub evals: usize,
    /// |∂r/∂θ_j| at the solution, per parameter (0: not identifiable).
    pub sensitivity: Vec<f64>,
}

/// Bounded LM from `x0`; `scale` sets the finite-difference steps.
pub fn minimize(
    mut f: impl FnMut(&[f64]) -> Vec<f64>,
    x0: &[f64],
    scale: &[f64],
    lower: &[f64],
    upper: &[f64],
    max_iter: usize,
) -> LmResult {
    let p = x0.len();
    let clamp = |x: &mut Vec<f64>| {
        for j in 0..x.len() {
            x[j] = x[j].clamp(lower[j], upper[j]);
        }
    };
    let mut x = x0.to_vec();
    clamp(&mut x);
    let mut r = f(&x);
    let mut evals = 1;
    let cost = |r: &[f64]| 0.5 * r.iter().map(|v| v * v).sum::<f64>();
    let mut c = cost(&r);
    let mut lambda = 1e-3;
    let mut sens = vec![0.0; p];
    for _ in 0..max_iter {
        let m = r.len();
        // Jacobian columns by forward differences.
        let mut cols: Vec<Vec<f64>> = Vec::with_capacity(p);
        for j in 0..p {
            let mut h = 1e-4 * x[j].abs().fmax(scale[j]);
            // Step inwards at an upper bound.
            if x[j] + h > upper[j] {
                h = -h;
            }
            let mut xp = x.clone();
            xp[j] += h;
            let rp = f(&xp);
            evals += 1;
            if rp.len() != m {
                return LmResult {
                    theta: x,
                    cost: c,
                    evals,
                    sensitivity: sens,
                };
            }
            cols.push(rp.iter().zip(&r).map(|(a, b)| (a - b) / h).collect());
        }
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
        // held there this iteration (an active set): the step of the others
        // is solved without it, and no trial is spent on a step the box
        // would clamp back. When all are held, θ is at a corner minimum.
        let held: Vec<bool> = (0..p)
            .map(|j| (x[j] <= lower[j] && g[j] > 0.0) || (x[j] >= upper[j] && g[j] < 0.0))
            .collect();
        if held.iter().all(|&h| h) {
            break;
        }
        let mut improved = false;
        for _ in 0..8 {
            let Some(delta) = damped_step(&jtj, &g, lambda, &held) else {
                lambda *= 10.0;
                continue;
            };
            let mut xn: Vec<f64> = (0..p).map(|j| x[j] + delta[j]).collect();
            clamp(&mut xn);
            let rn = f(&xn);
            evals += 1;
            let cn = cost(&rn);
            if cn.is_finite() && cn < c {
                let rel = (c - cn) / c.fmax(1e-300);
                x = xn;
                r = rn;
                c = cn;
                lambda = (lambda * 0.3).fmax(1e-9);
                improved = true;
                if rel < 1e-9 {
                    return LmResult {
                        theta: x,
                        cost: c,
                        evals,
                        sensitivity: sens,
                    };
                }
                break;
            }
            lambda *= 10.0;
        }
        if !improved {
            break;
        }
    }
    LmResult {
        theta: x,
        cost: c,
        evals,
        sensitivity: sens,
    }
}

/// The damped normal step δ of (JᵀJ + λ·diag(JᵀJ))·δ = −Jᵀr over the
/// parameters not `held` (their δ is 0); None when the matrix is not
/// positive definite.
fn damped_step(
    jtj: &DMatrix<f64>,
    g: &DVector<f64>,
    lambda: f64,
    held: &[bool],
) -> Option<DVector<f64>> {
    let p = g.len();
    let free: Vec<usize> = (0..p).filter(|&j| !held[j]).collect();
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
    let mut delta = DVector::<f64>::zeros(p);
    for (u, &i) in free.iter().enumerate() {
        delta[i] = d[u];
    }
    Some(delta)
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn fits_an_exponential_and_respects_bounds() {
        let t: Vec<f64> = (0..50).map(|i| i as f64 * 0.02).collect();
        let y: Vec<f64> = t.iter().map(|&t| 2.0 * (-t / 0.3f64).exp()).collect();
        let f = |th: &[f64]| -> Vec<f64> {
            t.iter()
                .zip(&y)
                .map(|(&t, &y)| th[0] * (-t / th[1]).exp() - y)
                .collect()
        };
        let r = minimize(
            f,
            &[1.0, 0.1],
            &[1.0, 0.1],
            &[0.0, 1e-3],
            &[10.0, 10.0],
            100,
        );
        assert!(
            (r.theta[0] - 2.0).abs() < 1e-6 && (r.theta[1] - 0.3).abs() < 1e-6,
            "{:?}",
            r.theta
        );
        let r = minimize(f, &[1.0, 0.1], &[1.0, 0.1], &[0.0, 1e-3], &[1.5, 10.0], 100);
        assert!(r.theta[0] <= 1.5);
    }

    #[test]
    fn a_parameter_pushed_against_its_bound_stays_there_and_the_others_reach_their_constrained_optimum(
    ) {
        // ½|r|² with r = (θ₀ + 1, θ₁ − 2, θ₀ + θ₁ − 1) and θ₀ ≥ 0: the free
        // minimum has θ₀ < 0; on the bound θ₀ = 0 the best θ₁ is 1.5, and the
        // gradient in θ₀ there, (θ₀ + 1) + (θ₀ + θ₁ − 1) = 1.5, points out.
        let f = |th: &[f64]| vec![th[0] + 1.0, th[1] - 2.0, th[0] + th[1] - 1.0];
        let r = minimize(
            f,
            &[0.5, 0.0],
            &[1.0, 1.0],
            &[0.0, -10.0],
            &[10.0, 10.0],
            50,
        );
        assert_eq!(r.theta[0], 0.0);
        assert!((r.theta[1] - 1.5).abs() < 1e-6, "{:?}", r.theta);
        // At a corner minimum it stops at once: one Jacobian, no trial steps.
        let f = |th: &[f64]| vec![th[0] + 1.0, th[1] + 1.0];
        let r = minimize(f, &[0.0, 0.0], &[1.0, 1.0], &[0.0, 0.0], &[1.0, 1.0], 50);
        assert_eq!((r.theta.clone(), r.evals), (vec![0.0, 0.0], 3));
    }
}
