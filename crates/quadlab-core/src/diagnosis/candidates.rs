//! The candidate causes: every effect of CONTRACT §4 that the log's rig and
//! measurements can reveal and that the baseline does not already hold,
//! each with a parameter vector, its bounds, scales and starting points, as
//! its own file declares them ([`crate::effects::Effect::search`]).

use super::causes::{Param, PARAMS};
use super::estimate::Series;
use super::log::Log;
use crate::effects::{Effects, Sight, Spec, CATALOG};
use crate::io::json::{num, nums};
use crate::model::Params;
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

    /// Which components of `theta` sit at a bound of the search (within a
    /// thousandth of its scale).
    pub fn at_bound(&self, theta: &[f64]) -> bool {
        let s = &self.spec;
        theta.iter().enumerate().any(|(k, &x)| {
            let tol = 1e-3 * s.scale[k].abs().max(1e-300);
            (s.upper[k].is_finite() && x >= s.upper[k] - tol)
                || (s.lower[k].is_finite() && s.lower[k] != 0.0 && x <= s.lower[k] + tol)
        })
    }

    /// The lower bound of the search for the starts, the scale and the
    /// bounds as slices (for the solver).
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
        commands_vary: varies(&log.w),
        z_min,
        free_axes: (0..3).filter(|&a| rig.free_rates()[a]).collect(),
        measured_rotors: false,
        dt: log.median_dt(),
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
    (out, skipped)
}
