//! The candidate causes: every effect of FORMATS §4 that the log's rig and
//! measurements can reveal and that the baseline does not already hold,
//! each with a parameter vector, its bounds, scales and starting points, as
//! its own file declares them ([`crate::effects::Effect::search`]).

mod balance;

use super::causes::{Param, PARAMS};
use super::estimate::Series;
use super::log::Log;
use crate::effects::motor_imbalance::OPPOSITES;
use crate::effects::{Effect, Effects, MotorImbalance, Sight, Spec, CATALOG};
use crate::json::{num, nums};
use crate::model::Params;
pub use balance::{balance_opposite, balance_pair, balance_rotor, Balance, Pair, ROTOR_SPREAD};
use serde_json::{Map, Value};

/// One candidate: an effect or a baseline parameter, which of its numbers
/// are fitted, and how.
#[derive(Clone, Debug)]
pub struct Candidate {
    pub name: &'static str,
    /// A baseline parameter that is off, rather than an effect.
    pub param: Option<Param>,
    /// How the effect was searched: its free components, bounds, starts.
    pub spec: Spec,
}

impl Candidate {
    /// The full parameter vector for fitted values `theta`.
    pub fn full_vec(&self, theta: &[f64]) -> Vec<f64> {
        let mut v = self.spec.template.clone();
        for (k, &j) in self.spec.free.iter().enumerate() {
            v[j] = theta[k];
        }
        if let Some((i, j, c)) = self.spec.tie {
            v[j] = c * v[i];
        }
        v
    }

    /// `base` with this effect added at `theta`.
    pub fn apply(&self, base: &Params, theta: &[f64]) -> Params {
        let mut p = base.clone();
        match self.param {
            Some(param) => param.set(&mut p, &self.full_vec(theta)),
            None => {
                p.effects.set_vec(self.name, &self.full_vec(theta));
            }
        }
        p
    }

    /// The cause's parameters as the contract's JSON object (for a
    /// parameter cause: its key and fitted value).
    pub fn params_json(&self, theta: &[f64]) -> Map<String, Value> {
        if let Some(param) = self.param {
            let v = self.full_vec(theta);
            let mut m = Map::new();
            let value = if v.len() == 1 { num(v[0]) } else { nums(&v) };
            m.insert(param.name().into(), value);
            return m;
        }
        let mut e = Effects::default();
        e.set_vec(self.name, &self.full_vec(theta));
        e.get_json(self.name).unwrap_or_default()
    }

    /// A label: the name, with its qualifier (the rotor of
    /// `motor_imbalance`).
    pub fn label(&self) -> String {
        match &self.spec.qualifier {
            Some(q) => format!("{} ({q})", self.name),
            None => self.name.to_string(),
        }
    }

    /// Whether a component of `theta` sits at a bound of the search (within
    /// a thousandth of its scale; a lower bound of 0 is a physical floor,
    /// not a bound of plausibility, and does not count).
    pub fn at_bound(&self, theta: &[f64]) -> bool {
        let s = &self.spec;
        theta.iter().enumerate().any(|(k, &x)| {
            let tol = 1e-3 * s.scale[k].abs().max(1e-300);
            (s.upper[k].is_finite() && x >= s.upper[k] - tol)
                || (s.lower[k].is_finite() && s.lower[k] != 0.0 && x <= s.lower[k] + tol)
        })
    }

    /// Whether every fitted component of `theta` stays within the spread
    /// the log cannot tell from the vehicle's own scatter ([`Spec::spread`]).
    pub fn within_spread(&self, theta: &[f64]) -> bool {
        self.spec
            .spread
            .is_some_and(|s| theta.iter().all(|x| x.abs() < s))
    }

    /// Whether one of the changes the candidate names at `theta` (a fitted
    /// component, or one tied to them: the second rotor of a pair along the
    /// hover balance) stays within the spread of [`Spec::spread`]: a change
    /// the log does not resolve from the vehicle's own scatter.
    pub fn names_an_unresolved_change(&self, theta: &[f64]) -> bool {
        let Some(s) = self.spec.spread else {
            return false;
        };
        let v = self.full_vec(theta);
        let tied = self.spec.tie.map(|(_, j, _)| j);
        self.spec
            .free
            .iter()
            .copied()
            .chain(tied)
            .any(|j| v[j].abs() < s)
    }

    /// The search's scales, bounds and starts, as the solver takes them.
    pub fn scale(&self) -> &[f64] {
        &self.spec.scale
    }
    pub fn lower(&self) -> &[f64] {
        &self.spec.lower
    }
    pub fn upper(&self) -> &[f64] {
        &self.spec.upper
    }
    pub fn starts(&self) -> &[Vec<f64>] {
        &self.spec.starts
    }
}

fn varies(v: &[[f64; 4]]) -> bool {
    let Some(first) = v.first() else { return false };
    v.iter()
        .any(|w| (0..4).any(|i| (w[i] - first[i]).abs() > 1e-9 * (1.0 + first[i].abs())))
}

/// Where the hover balance decides the rotor: each `motor_imbalance`
/// candidate also as a damaged propeller, whose drag torque falls with its
/// thrust ([`crate::effects::motor_imbalance::TORQUE_KEY`]; the log's yaw
/// balance tells the two apart), and every one of them with the spread of
/// a healthy vehicle's rotors ([`ROTOR_SPREAD`]): the balance resolves a
/// rotor's change only beyond it.
fn with_torque_and_spread(out: &mut Vec<Candidate>) {
    let torque: Vec<Candidate> = out
        .iter()
        .filter(|c| c.name == MotorImbalance::NAME && c.spec.template[4] == 0.0)
        .map(|c| {
            let mut t = c.clone();
            t.spec.template[4] = 1.0;
            let q = t.spec.qualifier.take().unwrap_or_default();
            let whose = if pair_of(c).is_some() { "their" } else { "its" };
            t.spec.qualifier = Some(format!("{q}, with {whose} torque"));
            t
        })
        .collect();
    out.extend(torque);
    for c in out.iter_mut().filter(|c| c.name == MotorImbalance::NAME) {
        c.spec.spread = Some(ROTOR_SPREAD);
    }
}

/// The two rotors of a `motor_imbalance` candidate of a pair of rotors.
pub fn pair_of(c: &Candidate) -> Option<(usize, usize)> {
    let s = &c.spec;
    (c.name == MotorImbalance::NAME && (s.free.contains(&3) || s.tie.is_some()))
        .then(|| (s.template[0] as usize, s.template[2] as usize))
}

/// The rotors a `motor_imbalance` candidate changes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RotorSet {
    One,
    SideBySide,
    Opposite,
}

/// Which rotors `c` changes, for a `motor_imbalance` candidate.
pub fn rotor_set(c: &Candidate) -> Option<RotorSet> {
    (c.name == MotorImbalance::NAME).then(|| match pair_of(c) {
        None => RotorSet::One,
        Some(p) if OPPOSITES.contains(&p) => RotorSet::Opposite,
        Some(_) => RotorSet::SideBySide,
    })
}

/// Why no pair of rotors is searched where the hover balance does not
/// decide the rotors.
const NO_PAIR: &str = "two weak rotors are searched where the hover balance decides the rotors (a free flight with its commands and no roll or pitch); with the angles measured, two weak rotors side by side tilt and lower the thrust as a centre-of-mass offset with a thrust change does: two side by side are weighed against those causes once both are chosen, and named in their place where they predict the held-out windows better";

/// Why a pair of rotors (`opposite` or side by side) is not searched:
/// the hover balance points to the pair `found` of that kind, or to none,
/// or does not decide the rotors (`decides`).
fn why_no_pair(opposite: bool, found: Option<Pair>, decides: Option<Balance>) -> String {
    match (found, decides) {
        (Some(Pair { rotors: (a, b), .. }), _) => {
            format!("the hover balance points to rotors {a} and {b}")
        }
        (None, Some(_)) if opposite => {
            "no two opposite rotors, both weaker with their drag torque, restore the hover balance and its yaw moment".into()
        }
        (None, Some(_)) => {
            "no two neighbouring rotors, both weaker, restore the hover balance".into()
        }
        (None, None) => NO_PAIR.into(),
    }
}

/// The largest relative fall of a measured voltage over the whole log
/// that its new readings allow (`fresh`: not interpolated, not stale
/// repeats): the fall from the mean of the first tenth of them to the mean
/// of the last, plus three standard errors of that difference (their
/// scatter, and at least the rounding q/√12 of a quantised reading),
/// extended linearly from the tenths' mean times to the log's first and
/// last sample, relative to the first tenth's mean. A reading that never
/// changes gives no fall (one below its last digit is possible, but that
/// is a thousandth of the thrust or less).
fn relative_fall(t: &[f64], v: &[f64], fresh: Option<&[bool]>) -> Option<f64> {
    let keep = |k: usize| fresh.is_none_or(|f| f.get(k).copied().unwrap_or(false));
    let (tf, vf): (Vec<f64>, Vec<f64>) = (0..v.len().min(t.len()))
        .filter(|&k| keep(k) && v[k].is_finite())
        .map(|k| (t[k], v[k]))
        .unzip();
    let n = vf.len() / 10;
    if n < 2 {
        return None;
    }
    let mean_var = |x: &[f64]| {
        let m = x.iter().sum::<f64>() / x.len() as f64;
        let var = x.iter().map(|y| (y - m).powi(2)).sum::<f64>() / (x.len() - 1) as f64;
        (m, var)
    };
    let floor = super::estimate::quantum(&vf).powi(2) / 12.0;
    let (first, va) = mean_var(&vf[..n]);
    let (last, vb) = mean_var(&vf[vf.len() - n..]);
    let (ta, _) = mean_var(&tf[..n]);
    let (tb, _) = mean_var(&tf[tf.len() - n..]);
    let span = (t[t.len() - 1] - t[0]) / (tb - ta);
    let se = ((va.max(floor) + vb.max(floor)) / n as f64).sqrt();
    (first > 0.0 && tb > ta).then(|| (first - last + 3.0 * se) * span / first)
}

/// Two weak rotors side by side where the hover balance does not decide
/// the rotors (the log measures roll and pitch, or is not a free flight
/// with its commands): left out of the forward search ([`NO_PAIR`]),
/// whose first round would take a centre-of-mass offset with a thrust
/// change for them, they are weighed against those causes once both are
/// chosen (`job/pairs.rs`). Each has both deltas free, the spread of a
/// healthy vehicle's rotors, and a form with their drag torque.
pub fn held_pairs(log: &Log, series: &Series, base: &Params) -> Vec<Candidate> {
    let searched = crate::effects::info(MotorImbalance::NAME)
        .filter(|_| base.effects.motor_imbalance.is_none())
        .filter(|_| balance_rotor(log, base).is_none())
        .and_then(|info| (info.search)(&base.vehicle(), &sight(log, series)).ok());
    let mut out: Vec<Candidate> = searched
        .unwrap_or_default()
        .into_iter()
        .map(|spec| Candidate {
            name: MotorImbalance::NAME,
            param: None,
            spec,
        })
        .filter(|c| rotor_set(c) == Some(RotorSet::SideBySide))
        .collect();
    with_torque_and_spread(&mut out);
    out
}

/// What `log` lets a diagnosis see.
pub fn sight(log: &Log, series: &Series) -> Sight {
    let rig = log.rig;
    let known = &series.known;
    let z_min = log.meas[2].as_ref().map(|z| {
        z.iter()
            .copied()
            .filter(|v| v.is_finite())
            .fold(f64::INFINITY, f64::min)
    });
    Sight {
        rig,
        duration: log.t.last().copied().unwrap_or(0.0) - log.t.first().copied().unwrap_or(0.0),
        moves: rig.translates() && known[..6].iter().any(|&k| k),
        turns: (6..12).any(|c| log.meas[c].is_some()),
        rotors_on: log.has_w && log.w.iter().any(|w| w.iter().any(|&x| x > 0.0)),
        commands_vary: varies(&log.w) || (log.has_m && log.m.iter().any(|m| m != &log.m[0])),
        z_min,
        free_axes: (0..3).filter(|&a| rig.free_rates()[a]).collect(),
        measured_rotors: log.wm.is_some(),
        dt: log.median_dt(),
        vbat_drop: log
            .vbat
            .as_ref()
            .and_then(|v| relative_fall(&log.t, v, log.vbat_fresh.as_deref())),
    }
}

/// The candidates for a log and a baseline, and the effects left out with
/// the reason.
pub fn candidates(
    log: &Log,
    series: &Series,
    base: &Params,
) -> (Vec<Candidate>, Vec<(String, String)>) {
    let s = sight(log, series);
    let v = base.vehicle();
    let present = base.effects.names();
    let mut out = Vec::new();
    let mut skipped = Vec::new();
    for info in CATALOG {
        if present.contains(&info.name) {
            skipped.push((
                info.name.to_string(),
                "already in the baseline model".into(),
            ));
            continue;
        }
        match (info.search)(&v, &s) {
            Err(why) => skipped.push((info.name.to_string(), why)),
            Ok(specs) => out.extend(specs.into_iter().filter(|spec| !spec.free.is_empty()).map(
                |spec| Candidate {
                    name: info.name,
                    param: None,
                    spec,
                },
            )),
        }
    }
    for param in PARAMS {
        match param.search(base, &s) {
            Err(why) => skipped.push((param.name().to_string(), why)),
            Ok(spec) if spec.free.is_empty() => {}
            Ok(spec) => out.push(Candidate {
                name: param.name(),
                param: Some(param),
                spec,
            }),
        }
    }
    let decides = balance_rotor(log, base);
    let pair = decides.and_then(|_| balance_pair(log, base));
    let opposite = decides.and_then(|_| balance_opposite(log, base));
    let balanced = |rotors| {
        [pair, opposite]
            .into_iter()
            .flatten()
            .find(|p| p.rotors == rotors)
    };
    out.retain(|c| match pair_of(c) {
        Some(p) if balanced(p).is_none() => {
            let opp = rotor_set(c) == Some(RotorSet::Opposite);
            let found = if opp { opposite } else { pair };
            skipped.push((c.label(), why_no_pair(opp, found, decides)));
            false
        }
        _ => true,
    });
    if let Some(b) = decides {
        for c in out.iter_mut() {
            if let Some(p) = pair_of(c).and_then(balanced) {
                p.along_balance(&mut c.spec);
            }
        }
        out.retain(|c| match b.rules_out(c) {
            Some(why) => {
                skipped.push((c.label(), why));
                false
            }
            None => true,
        });
        for c in &mut out {
            if let Some(why) = b.restrict(c) {
                skipped.push((format!("{} (F_z)", c.label()), why));
            }
        }
        with_torque_and_spread(&mut out);
    }
    (out, skipped)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::effects::motor_imbalance::NEIGHBOURS;
    use crate::effects::Wind;
    use crate::model::{presets, Layout};
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    /// One second of level hover at 100 Hz, positions and yaw measured (no
    /// roll or pitch), each rotor's command its hover speed times `raise`.
    fn hover_log(base: &Params, raise: [f64; 4]) -> Log {
        let w = (base.mass * base.g / (4.0 * base.k)).sqrt();
        let mut text = String::from("t,x,y,z,yaw,w1,w2,w3,w4\n");
        for i in 0..100 {
            let c: Vec<String> = raise.iter().map(|r| format!("{}", w * r)).collect();
            text.push_str(&format!("{},0,0,1,0,{}\n", i as f64 * 0.01, c.join(",")));
        }
        Log::read(&text, "hover.csv", None).unwrap()
    }

    fn param(p: Param) -> Candidate {
        Candidate {
            name: p.name(),
            param: Some(p),
            spec: Spec::default(),
        }
    }

    /// The hover log of rotors `a` and `b` at 1 + δ of their thrust and
    /// drag torque (`deltas`), their commands [`raised`]; `find` must point
    /// to them with those δ.
    fn points_to(
        find: fn(&Log, &Params) -> Option<Pair>,
        base: &Params,
        (a, b): (usize, usize),
        deltas: (f64, f64),
    ) -> Log {
        let mut d = [0.0; 4];
        (d[a - 1], d[b - 1]) = deltas;
        let log = hover_log(base, raised(d));
        let pair = find(&log, base).unwrap();
        assert_eq!(pair.rotors, (a, b), "{:?}", base.layout);
        let (da, db) = pair.deltas;
        assert!(
            (da - deltas.0).abs() < 1e-9 && (db - deltas.1).abs() < 1e-9,
            "{pair:?}"
        );
        log
    }

    #[test]
    fn the_hover_balance_points_to_two_weak_rotors_side_by_side() {
        let mut base = presets::get("luukkonen-450").unwrap();
        for layout in [Layout::Plus, Layout::X] {
            base.layout = layout;
            for (a, b) in NEIGHBOURS {
                // Rotors a and b give 0.85 and 0.9 of the thrust their
                // commands imply: the commands rise by 1/√0.85 and 1/√0.9.
                points_to(balance_pair, &base, (a, b), (-0.15, -0.1));
            }
        }
    }

    fn wind() -> Candidate {
        Candidate {
            name: Wind::NAME,
            param: None,
            spec: Spec::uniform(3, 0.01, -1.0, 1.0, 0.0),
        }
    }

    /// Commands raised by 1/√(1 + δ) on the rotors of `deltas`: what the
    /// controller of a vehicle whose propellers there give 1 + δ of their
    /// thrust and drag torque commands in hover.
    fn raised(deltas: [f64; 4]) -> [f64; 4] {
        deltas.map(|d| (1.0 + d).powf(-0.5))
    }

    #[test]
    fn the_hover_balance_points_to_two_opposite_damaged_propellers_by_their_yaw() {
        let mut base = presets::get("luukkonen-450").unwrap();
        for layout in [Layout::Plus, Layout::X] {
            base.layout = layout;
            for (a, b) in OPPOSITES {
                let log = points_to(balance_opposite, &base, (a, b), (-0.15, -0.2));
                let (cands, skipped) = candidates(&log, &Series::estimate(&log), &base);
                let label = format!("motor_imbalance (rotors {a} and {b}, with their torque)");
                let c = cands.iter().find(|c| c.label() == label).unwrap();
                assert_eq!(c.spec.tie.map(|(_, _, r)| r > 0.0), Some(true), "{c:?}");
                // The other opposite pair is not searched, and why.
                let (u, v) = OPPOSITES.into_iter().find(|&q| q != (a, b)).unwrap();
                let other = format!("motor_imbalance (rotors {u} and {v}, with their torque)");
                let why = skipped.iter().find(|(n, _)| *n == other).unwrap();
                assert_eq!(
                    why.1,
                    format!("the hover balance points to rotors {a} and {b}")
                );
            }
        }
    }

    #[test]
    fn a_pair_of_rotors_one_of_them_within_the_healthy_spread_names_an_unresolved_change() {
        let base = presets::get("luukkonen-450").unwrap();
        let (a, b) = NEIGHBOURS[0];
        for (small, unresolved) in [(-0.5 * ROTOR_SPREAD, true), (-1.5 * ROTOR_SPREAD, false)] {
            let log = points_to(balance_pair, &base, (a, b), (-0.25, small));
            let (cands, _) = candidates(&log, &Series::estimate(&log), &base);
            let pair = cands.iter().find(|c| pair_of(c) == Some((a, b))).unwrap();
            // Along the balance: rotor a fitted, rotor b tied to it.
            assert_eq!(pair.spec.free.len(), 1, "{pair:?}");
            let theta = [-0.25];
            assert_eq!(
                pair.names_an_unresolved_change(&theta),
                unresolved,
                "δ_b = {small}"
            );
            assert!(!pair.within_spread(&theta));
            // One rotor: its one change.
            let one = cands
                .iter()
                .find(|c| c.name == MotorImbalance::NAME && pair_of(c).is_none())
                .unwrap();
            assert!(!one.names_an_unresolved_change(&theta));
            assert!(one.names_an_unresolved_change(&[small * 0.5]));
        }
    }

    #[test]
    fn a_wrong_k_or_one_rotor_in_the_healthy_spread_is_no_pair_of_opposite_rotors() {
        let base = presets::get("luukkonen-450").unwrap();
        let all = hover_log(&base, raised([-0.2; 4]));
        assert_eq!(balance_opposite(&all, &base), None);
        let within = [-0.2, 0.0, -0.5 * ROTOR_SPREAD, 0.0];
        assert_eq!(
            balance_opposite(&hover_log(&base, raised(within)), &base),
            None
        );
    }

    #[test]
    fn the_hover_balance_reads_the_measured_rotor_speeds_where_the_log_has_them() {
        let base = presets::get("luukkonen-450").unwrap();
        let w = (base.mass * base.g / (4.0 * base.k)).sqrt();
        // Equal commands; rotor 2 measured faster, as a weak rotor 2 spins
        // to hold the hover (its propeller gives 0.85 of its thrust).
        let up = raised([0.0, -0.15, 0.0, 0.0]);
        let mut text = String::from("t,x,y,z,yaw,w1,w2,w3,w4,wm1,wm2,wm3,wm4\n");
        for i in 0..100 {
            let wm: Vec<String> = up.iter().map(|r| format!("{}", w * r)).collect();
            text.push_str(&format!(
                "{},0,0,1,0,{w},{w},{w},{w},{}\n",
                i as f64 * 0.01,
                wm.join(",")
            ));
        }
        let log = Log::read(&text, "hover.csv", None).unwrap();
        let b = balance_rotor(&log, &base).unwrap();
        assert_eq!(b.rotor, 2, "{b:?}");
        assert!(b.rotor_residual < 1e-12 * b.offset_residual, "{b:?}");
    }

    #[test]
    fn commands_that_lift_more_than_the_weight_evenly_are_a_wrong_mass_or_k_not_a_rotor() {
        let base = presets::get("luukkonen-450").unwrap();
        let b = balance_rotor(&hover_log(&base, [1.05; 4]), &base).unwrap();
        assert_eq!(b.rules_out(&param(Param::Mass)), None);
        assert_eq!(b.rules_out(&param(Param::K)), None);
        assert!(b.k_residual < 1e-12 * b.rotor_residual, "{b:?}");
        let mut w = wind();
        assert_eq!(b.restrict(&mut w), None);
        assert_eq!(w.spec.free, vec![0, 1, 2]);
    }

    #[test]
    fn two_weak_rotors_side_by_side_rule_out_a_wrong_mass_or_k_and_a_vertical_wind() {
        let base = presets::get("luukkonen-450").unwrap();
        // Rotors 1 and 4 give 0.8 of the thrust their commands imply: the
        // commands rise by 1/√0.8, the balance sees their excess.
        let up = 0.8f64.powf(-0.5);
        let b = balance_rotor(&hover_log(&base, [up, 1.0, 1.0, up]), &base).unwrap();
        assert!([1, 4].contains(&b.rotor), "{b:?}");
        for p in [Param::Mass, Param::K] {
            let why = b.rules_out(&param(p)).unwrap();
            assert!(why.contains("the mean moment"), "{why}");
        }
        let mut w = wind();
        assert!(b.restrict(&mut w).is_some());
        assert_eq!(w.spec.free, vec![0, 1], "F_z held, F_x and F_y searched");
        assert_eq!(w.spec.starts, vec![vec![0.0, 0.0]]);
    }
}
