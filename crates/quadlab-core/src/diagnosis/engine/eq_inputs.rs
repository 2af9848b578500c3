//! The inputs the equation error drives the model with: the log's own,
//! passed through the filter its accelerations were estimated with
//! ([`Derivation`]), so that the model's accelerations are smoothed as the
//! measured ones are (consistent filtering; see the module notes of
//! `estimate/derivation.rs`).
//!
//! The fast parts of the model's accelerations are the rotors' forces and
//! moments, linear in each rotor's ω·|ω| (T_i = k·ω_i², FORMATS §4), and the
//! external moments, linear in themselves; the state terms (drag, the
//! gyroscopic and Coriolis terms) move with the smoothed state and are left
//! as they are. So each rotor's ω·|ω| is filtered and taken back to a speed,
//! and the moments are filtered as they are.

use crate::diagnosis::estimate::Derivation;
use crate::model::dynamics::Command;

/// `rotors` as the estimator `by` sees them (unchanged without one).
pub fn filter_rotors(t: &[f64], rotors: &[[f64; 4]], by: Option<Derivation>) -> Vec<[f64; 4]> {
    let Some(by) = by else {
        return rotors.to_vec();
    };
    let mut out = vec![[0.0; 4]; rotors.len()];
    for i in 0..4 {
        let sq: Vec<f64> = rotors.iter().map(|w| w[i] * w[i].abs()).collect();
        for (o, v) in out.iter_mut().zip(by.apply(t, &sq)) {
            o[i] = v.signum() * v.abs().sqrt();
        }
    }
    out
}

/// The commands as the estimator `by` sees them: their rotor speeds as in
/// [`filter_rotors`], their moments filtered linearly.
pub fn filter_commands(t: &[f64], cmds: &[Command], by: Option<Derivation>) -> Vec<Command> {
    let Some(by) = by else {
        return cmds.to_vec();
    };
    let w: Vec<[f64; 4]> = cmds.iter().map(|c| c.w).collect();
    let w = filter_rotors(t, &w, Some(by));
    let mut m: Vec<[f64; 3]> = vec![[0.0; 3]; cmds.len()];
    for j in 0..3 {
        let col: Vec<f64> = cmds.iter().map(|c| c.m[j]).collect();
        if col.iter().all(|&v| v == 0.0) {
            continue;
        }
        for (o, v) in m.iter_mut().zip(by.apply(t, &col)) {
            o[j] = v;
        }
    }
    w.into_iter()
        .zip(m)
        .map(|(w, m)| Command { w, m })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steady_rotor_speeds_and_moments_pass_unchanged() {
        let t: Vec<f64> = (0..300).map(|i| i as f64 * 0.002).collect();
        let cmds = vec![
            Command {
                w: [1500.0, 1600.0, 1700.0, 1800.0],
                m: [0.01, 0.0, -0.02]
            };
            300
        ];
        let by = Some(Derivation::SlopeOfCubicSlope {
            half_r: 0.1,
            half_d: 0.05,
        });
        let f = filter_commands(&t, &cmds, by);
        for c in &f[50..250] {
            for i in 0..4 {
                assert!((c.w[i] - cmds[0].w[i]).abs() < 1e-6, "{:?}", c.w);
            }
            assert!(
                (c.m[0] - 0.01).abs() < 1e-12 && c.m[1] == 0.0 && (c.m[2] + 0.02).abs() < 1e-12
            );
        }
    }

    #[test]
    fn a_rotor_speed_jittering_fast_keeps_its_mean_thrust() {
        // ω alternating between 1900 and 2100 rad/s: the filtered speed is
        // the root of the mean of ω² (the mean thrust), not the mean of ω.
        let t: Vec<f64> = (0..500).map(|i| i as f64 * 0.002).collect();
        let w: Vec<[f64; 4]> = (0..500)
            .map(|i| [if i % 2 == 0 { 1900.0 } else { 2100.0 }; 4])
            .collect();
        let f = filter_rotors(&t, &w, Some(Derivation::SlopeOfRate(0.05)));
        let want = ((1900.0f64.powi(2) + 2100.0f64.powi(2)) / 2.0).sqrt();
        for r in &f[100..400] {
            assert!((r[0] - want).abs() < 2.0, "{} vs {want}", r[0]);
        }
    }
}
