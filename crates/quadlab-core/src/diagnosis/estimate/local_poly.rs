//! Local polynomial least squares around each sample (Savitzky & Golay
//! 1964), on uneven time stamps too: the smoothed value, rate and
//! curvature of a channel.
//!
//! Around sample i the fit takes the samples a..=b (within `half` seconds,
//! at least `min_side` a side, at least 5 in all) and minimises
//! Σ_j (y_j − Σ_k c_k·x_j^k)² in scaled time x_j = (t_j − t_i)/s, s the
//! larger of t_b − t_i and t_i − t_a, so that x ∈ [−1, 1] and the 3 × 3 (or
//! 4 × 4, cubic) normal equations M·c = Σ_j y_j·v_j, v_j = (1, x_j, x_j², x_j³),
//! are well conditioned. Then c = Σ_j y_j·(M⁻¹·v_j): the fit is a fixed
//! linear combination of the samples whose weights M⁻¹·v_j depend only on
//! the x_j. Where the samples are evenly spaced, x_j = (j − i)/max(b − i, i − a)
//! depends on the window's shape alone (how many samples before i and
//! after), so those weights are computed once per shape — the filter of
//! Savitzky and Golay — instead of a normal-equation solve per sample.
//! On an uneven stretch each sample has its own solve.

use crate::num::MinMax;
use std::collections::HashMap;

/// Value, first and second derivative of a local quadratic fit at each sample,
/// using the samples within `half` seconds (at least `min_side` each side).
pub fn local_quadratic(t: &[f64], y: &[f64], half: f64, min_side: usize) -> Vec<[f64; 3]> {
    local_poly(t, y, half, min_side, false)
}

/// [`local_quadratic`] with a cubic: value, first and second derivative.
/// On a symmetric window the cubic's slope carries no bias from the third
/// derivative (a quadratic's does, ∝ y‴·half²), so a wider window can beat
/// the noise: for a velocity from positions at 100 Hz with 2 mm of noise,
/// ±0.15 s gives 10 mm/s (±0.03 s of a quadratic: 57 mm/s; tested) and
/// loses 2.5 % of the slope of a 2 Hz motion.
pub fn local_cubic(t: &[f64], y: &[f64], half: f64, min_side: usize) -> Vec<[f64; 3]> {
    local_poly(t, y, half, min_side, true)
}

pub(super) fn local_poly(
    t: &[f64],
    y: &[f64],
    half: f64,
    min_side: usize,
    cubic: bool,
) -> Vec<[f64; 3]> {
    local_poly_at(t, y, None, half, min_side, cubic)
}

/// As [`local_quadratic`] (or [`local_cubic`] with `cubic`), evaluated at the
/// times `tq` (increasing) instead of at the samples: each query takes the
/// fit around the sample nearest to it, evaluated at its offset. With `tq`
/// the sample times this is exactly the fit at each sample.
pub fn local_poly_at(
    t: &[f64],
    y: &[f64],
    tq: Option<&[f64]>,
    half: f64,
    min_side: usize,
    cubic: bool,
) -> Vec<[f64; 3]> {
    let n = t.len();
    let nq = tq.map_or(n, <[f64]>::len);
    let mut out = vec![[0.0; 3]; nq];
    if n == 0 {
        return out;
    }
    let nearest = |q: usize, from: usize| -> usize {
        let Some(tq) = tq else { return q };
        let mut i = from;
        while i + 1 < n && (t[i + 1] - tq[q]).abs() <= (t[i] - tq[q]).abs() {
            i += 1;
        }
        i
    };
    if n < 3 {
        let mut i = 0;
        for (q, o) in out.iter_mut().enumerate() {
            i = nearest(q, i);
            *o = [y[i], 0.0, 0.0];
        }
        return out;
    }
    let even = EvenSteps::new(t);
    let mut weights = Weights::default();
    let (mut lo, mut hi) = (0usize, 0usize);
    let mut i = 0;
    for q in 0..nq {
        i = nearest(q, i);
        while t[i] - t[lo] > half && i - lo > min_side {
            lo += 1;
        }
        while hi + 1 < n && (t[hi + 1] - t[i] <= half || hi + 1 - i <= min_side) {
            hi += 1;
        }
        let (a, b) = at_least_five(lo, hi, n);
        let fit_cubic = cubic && b - a >= 5;
        let scale = (t[b] - t[i]).abs().fmax((t[i] - t[a]).abs()).fmax(1e-12);
        let c = if even.spans(a, b) {
            weights
                .of(i - a, b - i, fit_cubic)
                .map(|w| combine(w, &y[a..=b]))
        } else {
            solve(t, y, (a, b, i), scale, fit_cubic)
        }
        .unwrap_or([y[i], 0.0, 0.0, 0.0]);
        let x = tq.map_or(0.0, |tq| (tq[q] - t[i]) / scale);
        out[q] = if x == 0.0 {
            [c[0], c[1] / scale, 2.0 * c[2] / (scale * scale)]
        } else {
            [
                c[0] + x * (c[1] + x * (c[2] + x * c[3])),
                (c[1] + x * (2.0 * c[2] + 3.0 * x * c[3])) / scale,
                (2.0 * c[2] + 6.0 * x * c[3]) / (scale * scale),
            ]
        };
    }
    out
}

/// The window lo..=hi widened to at least 5 samples where the data allow it.
fn at_least_five(lo: usize, hi: usize, n: usize) -> (usize, usize) {
    let (mut a, mut b) = (lo, hi);
    while b < a + 4 {
        a = a.saturating_sub(1);
        if b + 1 < n {
            b += 1;
        }
        if a == 0 && b + 1 == n {
            break;
        }
    }
    (a, b)
}

/// The fit's coefficients (in scaled time) over samples a..=b around i, from
/// its normal equations; None when they are singular.
fn solve(
    t: &[f64],
    y: &[f64],
    (a, b, i): (usize, usize, usize),
    scale: f64,
    cubic: bool,
) -> Option<[f64; 4]> {
    let mut s = [0.0f64; 7];
    let mut r = [0.0f64; 4];
    for j in a..=b {
        let x = (t[j] - t[i]) / scale;
        let mut p = 1.0;
        for sk in s.iter_mut() {
            *sk += p;
            p *= x;
        }
        r[0] += y[j];
        r[1] += y[j] * x;
        r[2] += y[j] * x * x;
        r[3] += y[j] * x * x * x;
    }
    normal_solve(&s, r, cubic)
}

/// M⁻¹·r for the moment matrix M_uv = s[u + v] (3 × 3, or 4 × 4 when cubic).
fn normal_solve(s: &[f64; 7], r: [f64; 4], cubic: bool) -> Option<[f64; 4]> {
    if cubic {
        let m = nalgebra::Matrix4::from_fn(|u, v| s[u + v]);
        m.lu()
            .solve(&nalgebra::Vector4::new(r[0], r[1], r[2], r[3]))
            .map(|c| [c[0], c[1], c[2], c[3]])
    } else {
        let m = nalgebra::Matrix3::from_fn(|u, v| s[u + v]);
        m.lu()
            .solve(&nalgebra::Vector3::new(r[0], r[1], r[2]))
            .map(|c| [c[0], c[1], c[2], 0.0])
    }
}

/// Σ_j y_j·w_j: the coefficients from a window's weights.
fn combine(w: &[[f64; 4]], y: &[f64]) -> [f64; 4] {
    let mut c = [0.0; 4];
    for (wj, &yj) in w.iter().zip(y) {
        for k in 0..4 {
            c[k] += yj * wj[k];
        }
    }
    c
}

/// Which stretches of `t` are evenly spaced: a step is regular when it is
/// the median step to within 1e-9 of it (x_j then differs from (j − i)/m by
/// less than that, far below the noise the fit smooths). `irregular[k]`
/// counts the irregular steps before sample k.
struct EvenSteps {
    irregular: Vec<u32>,
}

impl EvenSteps {
    fn new(t: &[f64]) -> Self {
        let mut steps: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
        let mut irregular = vec![0u32; t.len()];
        if steps.is_empty() {
            return EvenSteps { irregular };
        }
        let mid = steps.len() / 2;
        let median = *steps.select_nth_unstable_by(mid, f64::total_cmp).1;
        let ok = median > 0.0 && median.is_finite();
        for k in 1..t.len() {
            let d = t[k] - t[k - 1];
            let regular = ok && (d - median).abs() <= 1e-9 * median;
            irregular[k] = irregular[k - 1] + u32::from(!regular);
        }
        EvenSteps { irregular }
    }

    /// Whether every step from sample a to sample b is regular.
    fn spans(&self, a: usize, b: usize) -> bool {
        self.irregular[b] == self.irregular[a]
    }
}

/// Savitzky–Golay weights M⁻¹·v_j by window shape: `before` samples ahead of
/// the centre, `after` behind it, quadratic or cubic (None: singular). The
/// interior of a log has one shape, so the last one is kept at hand.
#[derive(Default)]
struct Weights {
    /// The last shape asked for and its place in `shapes`.
    last: Option<((usize, usize, bool), usize)>,
    index: HashMap<(usize, usize, bool), usize>,
    shapes: Vec<Option<Vec<[f64; 4]>>>,
}

impl Weights {
    fn of(&mut self, before: usize, after: usize, cubic: bool) -> Option<&[[f64; 4]]> {
        let key = (before, after, cubic);
        let at = match self.last {
            Some((k, at)) if k == key => at,
            _ => {
                let shapes = &mut self.shapes;
                let at = *self.index.entry(key).or_insert_with(|| {
                    shapes.push(shape_weights(before, after, cubic));
                    shapes.len() - 1
                });
                self.last = Some((key, at));
                at
            }
        };
        self.shapes[at].as_deref()
    }
}

/// The weights of an evenly spaced window with `before` samples ahead of the
/// centre and `after` behind it, in scaled time x_j = j/max(before, after).
fn shape_weights(before: usize, after: usize, cubic: bool) -> Option<Vec<[f64; 4]>> {
    let m = before.max(after).max(1) as f64;
    let xs: Vec<f64> = (0..=before + after)
        .map(|j| (j as f64 - before as f64) / m)
        .collect();
    let mut s = [0.0f64; 7];
    for &x in &xs {
        let mut p = 1.0;
        for sk in s.iter_mut() {
            *sk += p;
            p *= x;
        }
    }
    xs.iter()
        .map(|&x| normal_solve(&s, [1.0, x, x * x, x * x * x], cubic))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    /// The per-sample solve, for comparison with the weights.
    fn solved_everywhere(
        t: &[f64],
        y: &[f64],
        half: f64,
        min_side: usize,
        cubic: bool,
    ) -> Vec<[f64; 3]> {
        // A jitter of 1e-8 of a step makes every step irregular: the solve
        // path (the half-widths below lie between multiples of the step, so
        // it moves no window edge).
        let tj: Vec<f64> = t
            .iter()
            .enumerate()
            .map(|(k, &v)| v + 1e-10 * (k % 2) as f64)
            .collect();
        local_poly_at(&tj, y, None, half, min_side, cubic)
    }

    #[test]
    fn savitzky_golay_weights_give_the_normal_equations_fit_on_an_even_grid() {
        let t: Vec<f64> = (0..400).map(|k| 3.0 + k as f64 * 0.01).collect();
        let y: Vec<f64> = t
            .iter()
            .map(|&t| (2.1 * t).sin() + 0.01 * ((t * 1e3).sin()))
            .collect();
        for cubic in [false, true] {
            let fast = local_poly_at(&t, &y, None, 0.155, 6, cubic);
            let slow = solved_everywhere(&t, &y, 0.155, 6, cubic);
            for (f, s) in fast.iter().zip(&slow) {
                for d in 0..3 {
                    assert!(
                        (f[d] - s[d]).abs() <= 1e-6 * (1.0 + s[d].abs()),
                        "{cubic} {d}: {} vs {}",
                        f[d],
                        s[d]
                    );
                }
            }
        }
    }

    #[test]
    fn a_cubic_is_recovered_exactly_by_the_weights_at_the_edges_too() {
        let t: Vec<f64> = (0..50).map(|k| k as f64 * 0.002).collect();
        let y: Vec<f64> = t
            .iter()
            .map(|&t| 1.0 - 4.0 * t + 30.0 * t * t - 200.0 * t.powi(3))
            .collect();
        let f = local_cubic(&t, &y, 0.01, 6);
        for (k, &tk) in t.iter().enumerate() {
            let dy = -4.0 + 60.0 * tk - 600.0 * tk * tk;
            let d2 = 60.0 - 1200.0 * tk;
            assert!((f[k][0] - y[k]).abs() < 1e-10, "{k}");
            assert!((f[k][1] - dy).abs() < 1e-7, "{k}: {} vs {dy}", f[k][1]);
            assert!((f[k][2] - d2).abs() < 1e-4, "{k}: {} vs {d2}", f[k][2]);
        }
    }

    #[test]
    fn a_gap_in_the_time_stamps_sends_only_the_windows_across_it_to_the_solve() {
        let mut t: Vec<f64> = (0..100).map(|k| k as f64 * 0.01).collect();
        for v in t.iter_mut().skip(60) {
            *v += 0.035;
        }
        let even = EvenSteps::new(&t);
        assert!(even.spans(0, 59));
        assert!(!even.spans(55, 65));
        assert!(even.spans(60, 99));
    }
}
