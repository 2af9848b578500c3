//! The candidate causes: every effect of CONTRACT §4 that the log's rig and
//! measurements can reveal and that the baseline does not already hold, each
//! with a parameter vector, its bounds, scales and starting points.

use super::estimate::Series;
use super::log::Log;
use crate::effects::EffectParams;
use crate::effects::*;
use crate::model::Params;
use crate::rigs::Rig;
use serde_json::{Map, Value};

/// One candidate: an effect, which of its parameters are fitted, and how.
#[derive(Clone, Debug)]
pub struct Candidate {
    pub name: &'static str,
    /// For `motor_imbalance`: which rotor (1..4).
    pub motor: Option<usize>,
    /// Length of the effect's full parameter vector (`EffectParams::to_vec`).
    pub full_len: usize,
    /// Indices of the fitted components in the full vector.
    pub free: Vec<usize>,
    pub scale: Vec<f64>,
    pub lower: Vec<f64>,
    pub upper: Vec<f64>,
    /// Starting points (the best by equation error is refined).
    pub starts: Vec<Vec<f64>>,
}

impl Candidate {
    /// The full parameter vector for fitted values `theta`.
    pub fn full_vec(&self, theta: &[f64]) -> Vec<f64> {
        let mut v = vec![0.0; self.full_len];
        if let Some(m) = self.motor {
            v[0] = m as f64;
        }
        for (k, &j) in self.free.iter().enumerate() {
            v[j] = theta[k];
        }
        v
    }

    /// `base` with this effect added at `theta`.
    pub fn apply(&self, base: &Params, theta: &[f64]) -> Params {
        let mut p = base.clone();
        p.effects.set_vec(self.name, &self.full_vec(theta));
        p
    }

    /// The effect's parameters as the contract's JSON object.
    pub fn params_json(&self, theta: &[f64]) -> Map<String, Value> {
        let mut e = Effects::default();
        e.set_vec(self.name, &self.full_vec(theta));
        e.get_json(self.name).unwrap_or_default()
    }

    /// A label: the name, with the rotor for `motor_imbalance`.
    pub fn label(&self) -> String {
        match self.motor {
            Some(m) => format!("{} (rotor {m})", self.name),
            None => self.name.to_string(),
        }
    }
}

struct Spec {
    name: &'static str,
    full_len: usize,
    free: Vec<usize>,
    scale: f64,
    lower: f64,
    upper: f64,
    starts: Vec<f64>,
}

fn vector_spec(name: &'static str, free_axes: &[usize], scale: f64, nonneg: bool) -> Spec {
    Spec {
        name,
        full_len: 3,
        free: free_axes.to_vec(),
        scale,
        lower: if nonneg { 0.0 } else { f64::NEG_INFINITY },
        upper: f64::INFINITY,
        starts: vec![0.0],
    }
}

fn scalar_spec(name: &'static str, scale: f64, lower: f64, upper: f64, starts: Vec<f64>) -> Spec {
    Spec {
        name,
        full_len: 1,
        free: vec![0],
        scale,
        lower,
        upper,
        starts,
    }
}

fn varies(v: &[[f64; 4]]) -> bool {
    let Some(first) = v.first() else { return false };
    v.iter()
        .any(|w| (0..4).any(|i| (w[i] - first[i]).abs() > 1e-9 * (1.0 + first[i].abs())))
}

/// The candidates for a log and a baseline, and the effects left out with
/// the reason.
pub fn candidates(
    log: &Log,
    series: &Series,
    base: &Params,
) -> (Vec<Candidate>, Vec<(String, String)>) {
    let rig = log.rig;
    let m = base.mass;
    let inertia = base.inertia;
    let i_mean = (inertia[0] + inertia[1] + inertia[2]) / 3.0;
    let duration = log.t.last().copied().unwrap_or(0.0) - log.t.first().copied().unwrap_or(0.0);
    let known = &series.known;
    let moves = known[0] || known[1] || known[2] || known[3] || known[4] || known[5];
    let turns = (6..12).any(|c| log.meas[c].is_some());
    let rotors_on = log.has_w && log.w.iter().any(|w| w.iter().any(|&x| x > 0.0));
    let free_axes: Vec<usize> = (0..3).filter(|&a| rig.free_rates()[a]).collect();
    let mut specs: Vec<(Spec, Option<String>)> = Vec::new();
    let need = |ok: bool, why: &str| if ok { None } else { Some(why.to_string()) };
    let free_rig = rig == Rig::Free;
    let translational = if !free_rig {
        Some(format!("rig {} does not translate", rig.name()))
    } else {
        need(moves, "the log measures no position or velocity")
    };
    specs.push((
        vector_spec(LinearDrag::NAME, &[0, 1, 2], 0.5 * m, true),
        translational.clone(),
    ));
    specs.push((
        vector_spec(QuadraticDrag::NAME, &[0, 1, 2], 0.1 * m, true),
        translational.clone(),
    ));
    specs.push((
        vector_spec(Wind::NAME, &[0, 1, 2], 0.05 * m * base.g, false),
        translational.clone(),
    ));
    specs.push((
        vector_spec(RotationalDrag::NAME, &free_axes, 0.01 * i_mean, true),
        need(turns, "the log measures no angle or rate"),
    ));
    let gyro_why = if matches!(rig, Rig::HingeX | Rig::HingeY) {
        Some("on a one-axis hinge the gyroscopic moment acts on a held axis".to_string())
    } else if !rotors_on {
        Some("the rotors are off".to_string())
    } else {
        need(turns, "the log measures no angle or rate")
    };
    specs.push((
        scalar_spec(
            Gyroscopic::NAME,
            0.005 * inertia[2],
            0.0,
            f64::INFINITY,
            vec![0.0],
        ),
        gyro_why,
    ));
    let lag_why = if !rotors_on || !varies(&log.w) {
        Some("the rotor commands do not change".to_string())
    } else {
        None
    };
    specs.push((
        scalar_spec(MotorLag::NAME, 0.02, 1e-3, 2.0, vec![0.01, 0.03, 0.1, 0.3]),
        lag_why,
    ));
    let ge_why = if !free_rig {
        Some(format!("rig {} holds the height", rig.name()))
    } else if let Some(z) = &log.meas[2] {
        let zmin = z.iter().cloned().fold(f64::INFINITY, f64::min);
        if zmin > 0.5 {
            Some(format!(
                "the log never comes near the ground (lowest z = {zmin:.2} m)"
            ))
        } else {
            None
        }
    } else {
        Some("the log measures no height z".to_string())
    };
    let a = base.arm;
    specs.push((
        scalar_spec(
            GroundEffect::NAME,
            0.2 * a,
            1e-3,
            2.0,
            vec![0.2 * a, 0.4 * a, 0.8 * a],
        ),
        ge_why,
    ));
    let sag_upper = if duration > 0.0 { 0.95 / duration } else { 1.0 };
    specs.push((
        // Several starts: chosen among by prediction error (see eq_fit), as
        // the sag also scales every rotor moment.
        scalar_spec(
            BatterySag::NAME,
            0.1 * sag_upper,
            0.0,
            sag_upper,
            vec![0.0, 0.05 * sag_upper, 0.2 * sag_upper],
        ),
        need(rotors_on, "the rotors are off"),
    ));
    let rig_only = if free_rig {
        Some("acts on a bench rig only".to_string())
    } else {
        None
    };
    specs.push((
        scalar_spec(PendulumOffset::NAME, 0.01, -1.0, 1.0, vec![0.0]),
        rig_only.clone(),
    ));
    specs.push((
        scalar_spec(
            BearingFriction::NAME,
            0.05 * i_mean,
            0.0,
            f64::INFINITY,
            vec![0.0],
        ),
        rig_only,
    ));

    let present = base.effects.names();
    let mut out = Vec::new();
    let mut skipped = Vec::new();
    for (spec, why) in specs {
        if present.contains(&spec.name) {
            skipped.push((
                spec.name.to_string(),
                "already in the baseline model".to_string(),
            ));
            continue;
        }
        if let Some(w) = why {
            skipped.push((spec.name.to_string(), w));
            continue;
        }
        if spec.free.is_empty() {
            continue;
        }
        let k = spec.free.len();
        out.push(Candidate {
            name: spec.name,
            motor: None,
            full_len: spec.full_len,
            free: spec.free,
            scale: vec![spec.scale; k],
            lower: vec![spec.lower; k],
            upper: vec![spec.upper; k],
            starts: spec.starts.iter().map(|&s| vec![s; k]).collect(),
        });
    }
    if present.contains(&MotorImbalance::NAME) {
        skipped.push((
            MotorImbalance::NAME.to_string(),
            "already in the baseline model".to_string(),
        ));
    } else if !rotors_on {
        skipped.push((
            MotorImbalance::NAME.to_string(),
            "the rotors are off".to_string(),
        ));
    } else {
        for motor in 1..=4 {
            out.push(Candidate {
                name: MotorImbalance::NAME,
                motor: Some(motor),
                full_len: 2,
                free: vec![1],
                scale: vec![0.05],
                lower: vec![-0.9],
                upper: vec![3.0],
                starts: vec![vec![0.0]],
            });
        }
    }
    (out, skipped)
}
