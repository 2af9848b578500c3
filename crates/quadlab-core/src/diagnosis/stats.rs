//! The held-out statistics a candidate is judged by: per-window errors
//! before and after adding it, as a likelihood-ratio score and a paired
//! t-statistic.

/// n·ln(ΣE_before/ΣE_after) over the held-out windows, and the same without
/// the window whose error falls most.
pub fn lr_scores(before: &[f64], after: &[f64]) -> (f64, f64) {
    let n = before.len().min(after.len());
    let sb: f64 = before[..n].iter().sum();
    let sa: f64 = after[..n].iter().sum();
    let lr = |b: f64, a: f64, n: usize| {
        if b > 0.0 && a > 0.0 && a.is_finite() {
            n as f64 * (b / a).ln()
        } else {
            0.0
        }
    };
    let best = (0..n).max_by(|&i, &j| (before[i] - after[i]).total_cmp(&(before[j] - after[j])));
    let robust = match best {
        Some(k) if n > 1 => lr(sb - before[k], sa - after[k], n - 1),
        _ => 0.0,
    };
    (lr(sb, sa, n), robust)
}

/// The paired t-statistic of per-window improvements, on the log of the
/// error ratio (window errors spread over orders of magnitude; their logs
/// are near normal).
pub fn paired_t(base: &[f64], cand: &[f64]) -> f64 {
    let n = base.len().min(cand.len());
    if n < 2 {
        return 0.0;
    }
    let d: Vec<f64> = (0..n)
        .map(|i| (base[i].max(1e-300) / cand[i].max(1e-300)).ln())
        .collect();
    t_of_mean(&d)
}

/// The t-statistic of the mean of `d` (its mean over its standard error):
/// infinite for a constant positive `d`, 0 for a constant non-positive one
/// or fewer than two values.
pub fn t_of_mean(d: &[f64]) -> f64 {
    let n = d.len();
    if n < 2 {
        return 0.0;
    }
    let mean = d.iter().sum::<f64>() / n as f64;
    let var = d.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    if var <= 0.0 {
        return if mean > 0.0 { f64::INFINITY } else { 0.0 };
    }
    mean / (var / n as f64).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn the_likelihood_ratio_is_n_log_of_the_error_ratio_and_robust_drops_the_best_window() {
        let before = [4.0, 4.0, 4.0, 4.0];
        let after = [1.0, 2.0, 2.0, 2.0];
        let (lr, robust) = lr_scores(&before, &after);
        assert!((lr - 4.0 * (16.0f64 / 7.0).ln()).abs() < 1e-12);
        // Without window 0 (the largest fall): 3·ln(12/6).
        assert!((robust - 3.0 * 2.0f64.ln()).abs() < 1e-12);
        assert_eq!(lr_scores(&[1.0], &[0.5]).1, 0.0);
        assert_eq!(lr_scores(&[1.0, 1.0], &[0.0, 0.0]).0, 0.0);
    }

    #[test]
    fn the_paired_t_of_a_uniform_improvement_is_infinite_and_of_none_is_zero() {
        assert_eq!(paired_t(&[2.0, 2.0, 2.0], &[1.0, 1.0, 1.0]), f64::INFINITY);
        assert_eq!(paired_t(&[1.0, 1.0, 1.0], &[1.0, 1.0, 1.0]), 0.0);
        assert_eq!(paired_t(&[1.0], &[0.5]), 0.0);
        // Log ratios ln 2, ln 4: mean 1.5·ln 2, sd ln 2/√2, t = 1.5·√2·√2 = 3.
        let t = paired_t(&[2.0, 4.0], &[1.0, 1.0]);
        assert!((t - 3.0).abs() < 1e-12, "{t}");
    }
}
