//! The log file of CONTRACT §3.3: what was measured on a vehicle or a bench.
//!
//! `# rig:` metadata (default `free`, overridden by `--rig`); inputs `w1..w4`
//! and/or `mx, my, mz` held from one row to the next; any non-empty subset of
//! the measured columns `x … r`; other columns kept by name. Logged angles may
//! be wrapped into (−π, π]: they are unwrapped here.

use crate::error::{Error, Result};
use crate::io::table::Table;
use crate::rigs::Rig;

/// The measurable channels, in the trajectory's order.
pub const CHANNELS: [&str; 12] = [
    "x", "y", "z", "vx", "vy", "vz", "roll", "pitch", "yaw", "p", "q", "r",
];

/// Units of the channels, for messages.
pub const UNITS: [&str; 12] = [
    "m", "m", "m", "m/s", "m/s", "m/s", "rad", "rad", "rad", "rad/s", "rad/s", "rad/s",
];

/// Whether channel `c` is an angle (compared modulo 2π).
pub fn is_angle(c: usize) -> bool {
    (6..9).contains(&c)
}

/// A measured log.
#[derive(Clone, Debug)]
pub struct Log {
    pub source: String,
    pub rig: Rig,
    pub t: Vec<f64>,
    /// Rotor speed commands (zeros when the log has none).
    pub w: Vec<[f64; 4]>,
    /// External body moments (zeros when the log has none).
    pub m: Vec<[f64; 3]>,
    pub has_w: bool,
    pub has_m: bool,
    /// Measured channels (index as [`CHANNELS`]).
    pub meas: [Option<Vec<f64>>; 12],
    /// Other numeric columns, by name.
    pub extra: Vec<(String, Vec<f64>)>,
}

fn unwrap_angles(v: &mut [f64]) {
    let tau = std::f64::consts::TAU;
    let mut offset = 0.0;
    for i in 1..v.len() {
        let raw_prev = v[i - 1] - offset;
        let d = v[i] - raw_prev;
        offset += -(d / tau).round() * tau;
        v[i] += offset;
    }
}

impl Log {
    /// Read a log's text; `rig` overrides the file's `# rig:`.
    pub fn read(text: &str, source: &str, rig: Option<Rig>) -> Result<Log> {
        let table = Table::parse(text, source)?;
        Log::from_table(&table, rig)
    }

    /// The log of a parsed table.
    pub fn from_table(table: &Table, rig: Option<Rig>) -> Result<Log> {
        let source = table.source.clone();
        let rig = match rig {
            Some(r) => r,
            None => match table.meta("rig") {
                None => Rig::Free,
                Some(s) => Rig::parse(s)
                    .map_err(|e| Error::in_file(&source, format!("metadata '# rig: {s}': {e}")))?,
            },
        };
        table.require_rows(10)?;
        let t = table.time("t")?.to_vec();
        let n = t.len();
        let has_w = (1..=4).any(|i| table.has(&format!("w{i}")));
        let has_m = ["mx", "my", "mz"].iter().any(|c| table.has(c));
        if !has_w && !has_m {
            return Err(Error::in_file(
                &source,
                format!(
                    "no inputs: a log needs rotor commands w1..w4 and/or external moments mx, my, mz (found: {})",
                    table.header.join(", ")
                ),
            ));
        }
        let mut w = vec![[0.0; 4]; n];
        if has_w {
            for i in 0..4 {
                let name = format!("w{}", i + 1);
                let col = table.column(&name)?;
                let j = table.index(&name).unwrap_or(0);
                for (r, &v) in col.iter().enumerate() {
                    if v < 0.0 {
                        return Err(Error::at(
                            &source,
                            table.row_lines[r],
                            j + 1,
                            format!("column '{name}': negative rotor speed command {v}"),
                        ));
                    }
                    w[r][i] = v;
                }
            }
        }
        let mut m = vec![[0.0; 3]; n];
        for (i, name) in ["mx", "my", "mz"].iter().enumerate() {
            if table.has(name) {
                for (r, &v) in table.column(name)?.iter().enumerate() {
                    m[r][i] = v;
                }
            }
        }
        let mut meas: [Option<Vec<f64>>; 12] = Default::default();
        for (c, name) in CHANNELS.iter().enumerate() {
            if table.has(name) {
                let mut v = table.column(name)?.to_vec();
                if is_angle(c) {
                    unwrap_angles(&mut v);
                }
                meas[c] = Some(v);
            }
        }
        if meas.iter().all(Option::is_none) {
            return Err(Error::in_file(
                &source,
                format!(
                    "no measured column: a log needs at least one of {} (found: {})",
                    CHANNELS.join(", "),
                    table.header.join(", ")
                ),
            ));
        }
        let mut extra = Vec::new();
        for (j, h) in table.header.iter().enumerate() {
            let known = h == "t"
                || CHANNELS.contains(&h.as_str())
                || ["w1", "w2", "w3", "w4", "mx", "my", "mz"].contains(&h.as_str());
            if !known && table.is_numeric(j) {
                if let Ok(col) = table.column_at(j) {
                    extra.push((h.clone(), col.to_vec()));
                }
            }
        }
        let log = Log {
            source,
            rig,
            t,
            w,
            m,
            has_w,
            has_m,
            meas,
            extra,
        };
        log.check_rig()?;
        Ok(log)
    }

    /// Whether the rig can have produced this log: it must measure something
    /// the rig moves, and nothing the rig holds may move.
    fn check_rig(&self) -> Result<()> {
        let rig = self.rig;
        let moved: Vec<usize> = (0..12)
            .filter(|&c| {
                self.meas[c].is_some() && rig.allows(CHANNELS[c]) && (rig.translates() || c >= 6)
            })
            .collect();
        if moved.is_empty() {
            return Err(Error::in_file(
                &self.source,
                format!(
                    "rig {} cannot be diagnosed from this log: it measures none of the states the rig moves",
                    rig.name()
                ),
            ));
        }
        for c in 0..12 {
            let Some(v) = &self.meas[c] else { continue };
            let held = if c < 3 {
                !rig.translates()
            } else {
                !rig.allows(CHANNELS[c])
            };
            if !held {
                continue;
            }
            let lo = v.iter().cloned().fold(f64::INFINITY, f64::min);
            let hi = v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            let limit = if c < 3 {
                0.05
            } else if c < 6 {
                0.2
            } else if c < 9 {
                0.1
            } else {
                0.5
            };
            if hi - lo > limit {
                return Err(Error::in_file(
                    &self.source,
                    format!(
                        "rig {} holds '{}' fixed, but the log has it vary by {:.3} {}: is the rig right? (--rig, or '# rig:')",
                        rig.name(),
                        CHANNELS[c],
                        hi - lo,
                        UNITS[c]
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether the log is empty.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Indices of the measured channels.
    pub fn measured(&self) -> Vec<usize> {
        (0..12).filter(|&c| self.meas[c].is_some()).collect()
    }

    /// The median sample interval.
    pub fn median_dt(&self) -> f64 {
        let mut d: Vec<f64> = self.t.windows(2).map(|w| w[1] - w[0]).collect();
        if d.is_empty() {
            return 0.0;
        }
        d.sort_by(f64::total_cmp);
        d[d.len() / 2]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    fn rows(header: &str, n: usize, f: impl Fn(usize) -> String) -> String {
        let mut s = format!("{header}\n");
        for i in 0..n {
            s.push_str(&f(i));
            s.push('\n');
        }
        s
    }

    #[test]
    fn wrapped_angles_are_unwrapped() {
        let text = rows("t,mx,roll", 20, |i| {
            let a = 0.5 * i as f64;
            let wrapped =
                (a + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
            format!("{},0,{wrapped}", i as f64 * 0.01)
        });
        let log = Log::read(&format!("# rig: hinge-x\n{text}"), "l.csv", None).unwrap();
        assert_eq!(log.rig, Rig::HingeX);
        let roll = log.meas[6].as_ref().unwrap();
        for (i, v) in roll.iter().enumerate() {
            assert!((v - 0.5 * i as f64).abs() < 1e-12);
        }
    }

    #[test]
    fn bad_logs_are_explained() {
        let no_inputs = rows("t,roll", 20, |i| format!("{},0", i as f64 * 0.01));
        let e = Log::read(&no_inputs, "l.csv", None)
            .unwrap_err()
            .to_string();
        assert!(e.contains("no inputs"), "{e}");
        let no_meas = rows("t,w1,w2,w3,w4,vbat", 20, |i| {
            format!("{},1,1,1,1,4", i as f64 * 0.01)
        });
        let e = Log::read(&no_meas, "l.csv", None).unwrap_err().to_string();
        assert!(
            e.contains("no measured column") && e.contains("vbat"),
            "{e}"
        );
        let wrong_rig = rows("t,mx,pitch", 20, |i| format!("{},0,0", i as f64 * 0.01));
        let e = Log::read(&wrong_rig, "l.csv", Some(Rig::HingeX))
            .unwrap_err()
            .to_string();
        assert!(e.contains("rig hinge-x"), "{e}");
        let moving = rows("t,mx,roll,pitch", 20, |i| {
            format!("{},0,0,{}", i as f64 * 0.01, i as f64 * 0.1)
        });
        let e = Log::read(&moving, "l.csv", Some(Rig::HingeX))
            .unwrap_err()
            .to_string();
        assert!(e.contains("holds 'pitch' fixed"), "{e}");
    }
}
