//! The trajectory file of FORMATS §3.2: `t, x, y, z, vx, vy, vz, roll, pitch,
//! yaw, p, q, r`, numbers written in the shortest form that reads back exactly.

use std::fmt::Write;

/// Columns of the trajectory file (FORMATS §3.2), in order.
pub const TRAJ_COLS: [&str; 13] = [
    "t", "x", "y", "z", "vx", "vy", "vz", "roll", "pitch", "yaw", "p", "q", "r",
];

/// A trajectory: the columns of FORMATS §3.2 and the actual rotor speeds.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trajectory {
    pub t: Vec<f64>,
    /// x, y, z, vx, vy, vz, roll, pitch, yaw, p, q, r
    pub x: Vec<[f64; 12]>,
    /// Actual rotor speeds (the commands without `motor_lag`).
    pub rotor: Vec<[f64; 4]>,
}

impl Trajectory {
    /// A column by trajectory name (`x` … `r`).
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let j = TRAJ_COLS.iter().position(|c| *c == name)?;
        if j == 0 {
            return Some(self.t.clone());
        }
        Some(self.x.iter().map(|r| r[j - 1]).collect())
    }
}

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
