//! The hover balance: over a log, a vehicle's mean force and moment
//! vanish, so what the baseline's rotor thrusts leave over says which rotor
//! (or which two side by side) can be weak, and rules other causes out.
//! The diagnosis uses it where the log measures no roll or pitch, so that
//! the predictions cannot tell the rotors apart.

use super::{pair_of, Candidate, Param};
use crate::diagnosis::log::Log;
use crate::effects::motor_imbalance::{NEIGHBOURS, OPPOSITES};
use crate::effects::{ComOffset, Effect, MotorImbalance, Spec, Wind};
use crate::model::rotor::{positions, thrust_coefficients, torque_coefficients, SPIN};
use crate::model::Params;

/// The change of one rotor's thrust that the hover balance can tell from a
/// healthy vehicle's: beyond two standard deviations of the scatter of
/// its rotors between normal flights. The four rotors of a vehicle differ
/// (motors, propellers, the command-to-speed map of each), and the
/// balance's means resolve them to a fraction of a percent, so what it
/// cannot resolve is that scatter: 0.04–0.06 (one standard deviation) per
/// rotor over the normal flights of two Crazyflie 2.1 (CrazyPAD, the
/// vehicles' rotor gains calibrated on them), whose rotors are as alike as
/// a small quadcopter's get.
pub const ROTOR_SPREAD: f64 = 0.1;

/// The rotor whose thrust change best restores the hover balance, when the
/// log measures no roll or pitch in free flight (else None: the predictions
/// of the measured angles tell the rotors apart).
///
/// A vehicle's momentum and angular momentum stay bounded, so over a log its
/// mean force and moment vanish: Σ_i k_i·⟨ω_i²⟩ = m·g (for small tilts) and
/// Σ_i k_i·(y_i, −x_i)·⟨ω_i²⟩ = 0 (FORMATS §1's equations averaged; the
/// gyroscopic and ν × I·ν terms are second order in the rates). With the
/// baseline's k_i what is left over, b̄ = (Σ f̄_i − m·g, τ̄x/L, τ̄y/L), is
/// what a weak (or strong) rotor j explains as b̄ + δ_j·f̄_j·(1, y_j/L,
/// −x_j/L) = 0. The rotor of the least residual of that one-parameter fit
/// is the one `motor_imbalance` can be: the moment alone cannot tell a weak
/// rotor from a strong one opposite it, the total thrust can. The others
/// would fit the predictions only through what the log cannot resolve (the
/// tilt it does not measure).
pub fn balance_rotor(log: &Log, base: &Params) -> Option<Balance> {
    let roll_pitch = [6, 7, 9, 10].iter().any(|&c| log.meas[c].is_some());
    if roll_pitch {
        return None;
    }
    let h = HoverBalance::of(log, base)?;
    let (rotor, rotor_residual) = (1..=4)
        .map(|j| (j, residual_along(&h.bal, &h.dir[j - 1])))
        .min_by(|x, y| x.1.total_cmp(&y.1))?;
    Some(Balance {
        rotor,
        rotor_residual,
        // A centre-of-mass offset zeroes any mean moment but leaves the
        // total thrust as it is.
        offset_residual: h.bal[0] * h.bal[0],
        // A wrong mass changes the weight alone; a wrong k scales every
        // rotor's thrust and moment alike.
        mass_residual: residual_along(&h.bal, &[1.0, 0.0, 0.0]),
        k_residual: residual_along(&h.bal, &h.all),
    })
}

/// The pair of rotors whose thrust changes best restore the hover balance
/// (two damaged propellers): of the four pairs side by side
/// ([`NEIGHBOURS`]; two opposite rotors: [`balance_opposite`]), the
/// one whose two δ, both negative, fitted by least squares to the
/// balance's three equations (total thrust, mean roll and pitch moments;
/// [`balance_rotor`]), leave the least residual. The pair is the one
/// `motor_imbalance` of two rotors is searched for, where the log measures
/// no roll or pitch (as [`balance_rotor`]; the predictions then judge it
/// against one rotor and the other causes).
pub fn balance_pair(log: &Log, base: &Params) -> Option<Pair> {
    let h = HoverBalance::of(log, base)?;
    // Two damaged propellers: both weaker. A pair that restores the
    // balance only with one rotor stronger is one weak rotor and another
    // cause (the vehicle's weight, its k), whose balance the pair would
    // mimic with the wrong rotor.
    best_pair(&NEIGHBOURS, &h.bal, &h.dir, |d, e, _| d < 0.0 && e < 0.0)
}

/// Of `pairs`, the one whose two δ, fitted by least squares to `bal`
/// along the rotors' directions `dir`, leave the least residual, among
/// those `keep(δ_a, δ_b, residual)` accepts.
fn best_pair<const N: usize>(
    pairs: &[(usize, usize)],
    bal: &[f64; N],
    dir: &[[f64; N]; 4],
    keep: impl Fn(f64, f64, f64) -> bool,
) -> Option<Pair> {
    pairs
        .iter()
        .filter_map(|&(a, b)| {
            let (res, d, e) = fit_along_two(bal, &dir[a - 1], &dir[b - 1])?;
            keep(d, e, res).then_some((
                Pair {
                    rotors: (a, b),
                    deltas: (d, e),
                },
                res,
            ))
        })
        .min_by(|x, y| x.1.total_cmp(&y.1))
        .map(|(pair, _)| pair)
}

/// The pair of opposite rotors whose damaged propellers best restore the
/// hover balance with its yaw moment: of [`OPPOSITES`], the one whose two
/// δ, fitted by least squares to the balance's four equations (those of
/// [`balance_pair`] and the mean yaw moment, which vanishes too:
/// Σ_i −s_i·b_i·⟨ω_i²⟩ = 0, FORMATS §1), leave the least residual.
///
/// A damaged propeller loses thrust and drag torque together,
/// δ·f̄_i·(1, y_i/L, −x_i/L) and −δ·s_i·b_i·⟨ω_i²⟩/L. Two opposite ones
/// change the total thrust and the moment about their diagonal as one
/// rotor with a wrong k does: what sets them apart is the yaw moment,
/// which a wrong k leaves as it is. So the pair is kept only where it
/// restores the four equations better than a wrong k, and where both its
/// δ are changes beyond the spread of healthy rotors ([`ROTOR_SPREAD`]),
/// whose own scatter moves the yaw balance as much. Where the log
/// measures no roll or pitch, as [`balance_pair`].
pub fn balance_opposite(log: &Log, base: &Params) -> Option<Pair> {
    let h = HoverBalance::of(log, base)?;
    let (bal, dir) = h.with_yaw();
    let [t, x, y] = h.all;
    let wrong_k = residual_along(&bal, &[t, x, y, 0.0]);
    best_pair(&OPPOSITES, &bal, &dir, |d, e, res| {
        d < -ROTOR_SPREAD && e < -ROTOR_SPREAD && res < wrong_k
    })
}

/// Two rotors the hover balance points to, and the thrust changes δ that
/// restore it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pair {
    pub rotors: (usize, usize),
    pub deltas: (f64, f64),
}

impl Pair {
    /// The search for this pair where the log measures no roll or pitch:
    /// their moments then show in the balance only, not in the fits, so the
    /// ratio of the two δ is the balance's and the fit finds their size
    /// (the δ of the rotor with the larger change, within its bounds, from
    /// the balance's as its start; the other follows, smaller).
    pub(super) fn along_balance(&self, spec: &mut Spec) {
        let (d, e) = self.deltas;
        let (fit, follow, big, small) = if d.abs() >= e.abs() {
            (1, 3, d, e)
        } else {
            (3, 1, e, d)
        };
        *spec = std::mem::take(spec).fixing(follow);
        spec.tie = Some((fit, follow, small / big));
        spec.starts = vec![vec![big.clamp(spec.lower[0], spec.upper[0])]];
    }
}

/// A log's hover balance in free flight with its rotor speeds (measured
/// where the log has them, else its commands): what is left
/// over, b̄ = (Σ f̄_i − m·g, τ̄x/L, τ̄y/L), each rotor's direction
/// f̄_i·(1, y_i/L, −x_i/L), and their sum (a wrong k's direction); and
/// each rotor's mean yaw moment over L, −s_i·b_i·⟨ω_i²⟩/L.
struct HoverBalance {
    bal: [f64; 3],
    dir: [[f64; 3]; 4],
    all: [f64; 3],
    yaw: [f64; 4],
}

impl HoverBalance {
    fn of(log: &Log, base: &Params) -> Option<HoverBalance> {
        if log.rig != crate::rigs::Rig::Free || !log.has_w || log.t.is_empty() {
            return None;
        }
        let r = positions(base.layout, base.arm);
        let k = thrust_coefficients(base);
        let speeds = log.rotor_speeds();
        let n = speeds.len() as f64;
        let (mut f, mut w2) = ([0.0; 4], [0.0; 4]);
        for w in speeds {
            for i in 0..4 {
                f[i] += k[i] * w[i] * w[i] / n;
                w2[i] += w[i] * w[i] / n;
            }
        }
        let b = torque_coefficients(base);
        let l = base.arm;
        let yaw = std::array::from_fn(|i| -SPIN[i] * b[i] * w2[i] / l);
        let dir: [[f64; 3]; 4] =
            std::array::from_fn(|i| [f[i], f[i] * r[i][1] / l, -f[i] * r[i][0] / l]);
        let mut bal = [-base.mass * base.g, 0.0, 0.0];
        let mut all = [0.0; 3];
        for d in &dir {
            for c in 0..3 {
                bal[c] += d[c];
                all[c] += d[c];
            }
        }
        Some(HoverBalance { bal, dir, all, yaw })
    }

    /// The balance with its mean yaw moment, and each rotor's direction
    /// as a damaged propeller's, whose drag torque changes with its thrust.
    fn with_yaw(&self) -> ([f64; 4], [[f64; 4]; 4]) {
        let [t, x, y] = self.bal;
        let bal = [t, x, y, self.yaw.iter().sum()];
        let dir = std::array::from_fn(|i| {
            let [t, x, y] = self.dir[i];
            [t, x, y, self.yaw[i]]
        });
        (bal, dir)
    }
}

/// The squared residual of `bal + d·a + e·b` with the scalars d, e fitted
/// (the 2×2 normal equations), and d and e; None for a singular pair.
fn fit_along_two<const N: usize>(
    bal: &[f64; N],
    a: &[f64; N],
    b: &[f64; N],
) -> Option<(f64, f64, f64)> {
    let dot = |x: &[f64; N], y: &[f64; N]| (0..N).map(|c| x[c] * y[c]).sum::<f64>();
    let (aa, ab, bb) = (dot(a, a), dot(a, b), dot(b, b));
    let det = aa * bb - ab * ab;
    if !(det > 1e-12 * aa * bb) {
        return None;
    }
    let (ra, rb) = (-dot(a, bal), -dot(b, bal));
    let d = (bb * ra - ab * rb) / det;
    let e = (aa * rb - ab * ra) / det;
    let res = (0..N).map(|c| (bal[c] + d * a[c] + e * b[c]).powi(2)).sum();
    Some((res, d, e))
}

/// The squared residual of `bal + d·a` with the scalar d fitted.
fn residual_along<const N: usize>(bal: &[f64; N], a: &[f64; N]) -> f64 {
    let aa: f64 = a.iter().map(|x| x * x).sum();
    let ab: f64 = (0..N).map(|c| a[c] * bal[c]).sum();
    let d = if aa > 0.0 { -ab / aa } else { 0.0 };
    (0..N).map(|c| (bal[c] + d * a[c]).powi(2)).sum()
}

/// What the hover balance says ([`balance_rotor`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Balance {
    /// The rotor a `motor_imbalance` can be.
    pub rotor: usize,
    /// The squared residual (N²) of the balance with that rotor's δ fitted.
    pub rotor_residual: f64,
    /// The same with a `com_offset` fitted (the total thrust's excess).
    pub offset_residual: f64,
    /// The same with the mass fitted (the mean moment).
    pub mass_residual: f64,
    /// The same with k fitted.
    pub k_residual: f64,
}

impl Balance {
    /// Why the balance rules out a candidate, if it does: a cause that
    /// restores less of it than the one rotor does (a centre-of-mass offset
    /// leaves the total thrust, a wrong mass or k the mean moment), and
    /// `motor_imbalance` of another rotor.
    pub(super) fn rules_out(&self, c: &Candidate) -> Option<String> {
        let best = self.rotor;
        let worse = |residual: f64| self.rotor_beats(residual);
        if c.name == MotorImbalance::NAME
            && pair_of(c).is_none()
            && c.spec.template[0] != best as f64
        {
            return Some(format!("the hover balance points to rotor {best} (the log measures no roll or pitch, so the balance decides the rotor)"));
        }
        let what = match (c.name, c.param) {
            (ComOffset::NAME, _) if worse(self.offset_residual) => {
                "a centre of mass's: the total thrust is off by what the mean moment says"
            }
            (_, Some(Param::Mass)) if worse(self.mass_residual) => {
                "a wrong mass's: the mean moment is what the total thrust's excess says"
            }
            (_, Some(Param::K)) if worse(self.k_residual) => {
                "a wrong k's: the mean moment is what the total thrust's excess says"
            }
            _ => return None,
        };
        Some(format!(
            "the hover balance is a rotor's, not {what} (rotor {best})"
        ))
    }

    /// Whether the one rotor restores the balance better than a cause that
    /// leaves `residual`.
    fn rotor_beats(&self, residual: f64) -> bool {
        self.rotor_residual < residual
    }

    /// A constant force's vertical component changes the weight alone, as a
    /// wrong mass does: where the balance rules that out, `wind` is
    /// searched in the horizontal only (its F_z held at 0), and why.
    pub(super) fn restrict(&self, c: &mut Candidate) -> Option<String> {
        if c.name != Wind::NAME
            || !c.spec.free.contains(&2)
            || !self.rotor_beats(self.mass_residual)
        {
            return None;
        }
        c.spec = std::mem::take(&mut c.spec).fixing(2);
        Some(format!(
            "the hover balance is a rotor's, not a vertical force's: the mean moment is what the total thrust's excess says (rotor {})",
            self.rotor
        ))
    }
}
