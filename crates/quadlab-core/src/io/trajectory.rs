//! The trajectory file of FORMATS §3.2: `t, x, y, z, vx, vy, vz, roll, pitch,
//! yaw, p, q, r`, numbers written in the shortest form that reads back exactly.

use crate::integrator::{Trajectory, TRAJ_COLS};
use std::fmt::Write;

/// The trajectory as CSV text; `extra` columns (name, values per row) follow.
pub fn write_trajectory(tr: &Trajectory, extra: &[(&str, Vec<f64>)]) -> String {
    let mut s = String::with_capacity(tr.t.len() * 200);
    s.push_str(&TRAJ_COLS.join(","));
    for (name, _) in extra {
        s.push(',');
        s.push_str(name);
    }
    s.push('\n');
    for (i, (t, row)) in tr.t.iter().zip(&tr.x).enumerate() {
        let _ = write!(s, "{t}");
        for v in row {
            let _ = write!(s, ",{v}");
        }
        for (_, col) in extra {
            let _ = write!(s, ",{}", col[i]);
        }
        s.push('\n');
    }
    s
}

/// The trajectory with its actual rotor speeds appended as `w1..w4`.
pub fn write_with_rotors(tr: &Trajectory, rotor: &[[f64; 4]]) -> String {
    let cols: Vec<(&str, Vec<f64>)> = ["w1", "w2", "w3", "w4"]
        .iter()
        .enumerate()
        .map(|(i, n)| (*n, rotor.iter().map(|w| w[i]).collect()))
        .collect();
    write_trajectory(tr, &cols)
}
