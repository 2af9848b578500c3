//! The log file of FORMATS §3.3: what was measured on a vehicle or a bench.
//!
//! `# rig:` metadata (default `free`, overridden by `--rig`); inputs `w1..w4`
//! and/or `mx, my, mz` held from one row to the next; any non-empty subset of
//! the measured columns `x … r`; other columns kept by name. Logged angles may
//! be wrapped into (−π, π]: they are unwrapped here.
//!
//! Logs as real loggers write them (FORMATS §3.3):
//! - Commands may be `pwm1..pwm4` (µs) instead of `w1..w4`, turned into rotor
//!   speeds through the parameters' `pwm` map, as `simulate` does
//!   ([`crate::io::inputs::pwm_speeds`]); without that map it is an error.
//! - Measured rotor speeds `wm1..wm4` (rad/s) and the battery voltage `vbat`
//!   (V) are kept as [`Log::wm`] and [`Log::vbat`]. A log may give measured
//!   rotor speeds without commands: they are then its inputs (as they are
//!   anyway where a log has both) and stand for the commands.
//! - A measured column may leave cells empty: a channel sampled more coarsely
//!   than the inputs, or a dropped packet. An empty cell there means "not
//!   measured at this row"; an empty cell in `t` or in an input column is
//!   still an error naming its line and column.
//! - Stale repeats (see [`stale_rows`]) are not new measurements.
//! - Each measured series holds a value at every row, so that code which
//!   reads it sample by sample keeps working: at a row without a new
//!   measurement it is the linear interpolation in t between the
//!   neighbouring new ones (held before the first and after the last). The
//!   masks [`Log::fresh`], [`Log::wm_fresh`], [`Log::vbat_fresh`] say which
//!   rows hold a new measurement; the noise estimate, the smoothing and the
//!   comparisons use those rows only.

use crate::error::{Error, Result};
use crate::io::inputs::pwm_speeds;
use crate::io::table::Table;
use crate::model::params::Params;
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
    /// Rotor speed commands (zeros when the log has none; the measured
    /// speeds [`Log::wm`] when it has those alone).
    pub w: Vec<[f64; 4]>,
    /// External body moments (zeros when the log has none).
    pub m: Vec<[f64; 3]>,
    pub has_w: bool,
    pub has_m: bool,
    /// Whether the commands came as `pwm1..pwm4` (then `w` holds the rotor
    /// speeds the parameters' pwm map gives).
    pub from_pwm: bool,
    /// Measured channels (index as [`CHANNELS`]), a value at every row
    /// (interpolated where [`Log::fresh`] is false).
    pub meas: [Option<Vec<f64>>; 12],
    /// Per measured channel, whether each row holds a new measurement (not
    /// an empty cell, not a stale repeat).
    pub fresh: [Option<Vec<bool>>; 12],
    /// Measured rotor speeds `wm1..wm4` (rad/s) where the log has them, a
    /// value at every row (interpolated where [`Log::wm_fresh`] is false).
    pub wm: Option<Vec<[f64; 4]>>,
    /// Whether each row holds a new measurement of each rotor's speed.
    pub wm_fresh: Option<Vec<[bool; 4]>>,
    /// Battery voltage `vbat` (V) where the log has it, a value at every row
    /// (interpolated where [`Log::vbat_fresh`] is false).
    pub vbat: Option<Vec<f64>>,
    /// Whether each row holds a new measurement of `vbat`.
    pub vbat_fresh: Option<Vec<bool>>,
    /// Other numeric columns, by name.
    pub extra: Vec<(String, Vec<f64>)>,
}

/// Fewest new measurements a measured channel needs (the local fits take
/// 5 points; fewer than this is a channel that was hardly measured).
pub const MIN_FRESH: usize = 10;

/// Longest run of repeated values (s) still taken for stale repeats: a
/// dropped packet lasts up to a few tenths of a second; a value that stays
/// longer (a held axis, a vehicle at rest, a slowly changing and quantised
/// voltage) is a measurement that did not change.
pub const MAX_STALE_RUN: f64 = 0.5;

/// Channels logged by one sensor or one packet, for the stale-repeat rule.
const GROUPS: [&[&str]; 6] = [
    &["x", "y", "z"],
    &["vx", "vy", "vz"],
    &["roll", "pitch", "yaw"],
    &["p", "q", "r"],
    &["wm1", "wm2", "wm3", "wm4"],
    &["vbat"],
];

/// Which rows of a group of measured columns are stale repeats.
///
/// `cols` are the group's columns (NaN for an empty cell). The rule: a row
/// repeats when every cell of the group it fills holds exactly the value of
/// that column's previous sample — a logger that writes the last value it
/// received while packets are missing repeats all the channels of the
/// packet; a single channel of a group that keeps its value while the others
/// move is what a quantised, slowly changing value does, and stays a
/// measurement. A run of repeats counts as stale only while it lasts at
/// most [`MAX_STALE_RUN`] from the last new sample: a longer one is a value
/// that did not change (a held axis, a vehicle at rest), and all of it
/// counts. A channel alone in its group (yaw without roll and pitch) is
/// judged alone.
pub fn stale_rows(t: &[f64], cols: &[&[f64]]) -> Vec<bool> {
    let n = t.len();
    let mut stale = vec![false; n];
    if cols.is_empty() {
        return stale;
    }
    let mut last: Vec<f64> = vec![f64::NAN; cols.len()];
    let mut run_start: Option<usize> = None;
    let mut last_new_t = f64::NAN;
    let close_run = |stale: &mut [bool], from: usize, to: usize, t0: f64| {
        // Rows from..to (exclusive) repeated since t0: stale only if short.
        if to > from && t[to - 1] - t0 > MAX_STALE_RUN {
            for s in &mut stale[from..to] {
                *s = false;
            }
        }
    };
    for i in 0..n {
        let mut filled = false;
        let mut same = true;
        for (j, c) in cols.iter().enumerate() {
            let v = c[i];
            if v.is_nan() {
                continue;
            }
            filled = true;
            if v != last[j] {
                same = false;
            }
        }
        if !filled {
            continue;
        }
        if same {
            stale[i] = true;
            run_start.get_or_insert(i);
        } else {
            if let Some(a) = run_start.take() {
                close_run(&mut stale, a, i, last_new_t);
            }
            last_new_t = t[i];
        }
        for (j, c) in cols.iter().enumerate() {
            if !c[i].is_nan() {
                last[j] = c[i];
            }
        }
    }
    if let Some(a) = run_start {
        close_run(&mut stale, a, n, last_new_t);
    }
    stale
}

/// Fill the rows of `y` where `fresh` is false: linear interpolation in `t`
/// between the neighbouring fresh rows, held before the first and after the
/// last. `fresh` must hold at least one true.
fn fill(t: &[f64], y: &mut [f64], fresh: &[bool]) {
    let idx: Vec<usize> = (0..y.len()).filter(|&i| fresh[i]).collect();
    let (Some(&first), Some(&last)) = (idx.first(), idx.last()) else {
        return;
    };
    for i in 0..first {
        y[i] = y[first];
    }
    for i in last + 1..y.len() {
        y[i] = y[last];
    }
    for w in idx.windows(2) {
        let (a, b) = (w[0], w[1]);
        for i in a + 1..b {
            let f = (t[i] - t[a]) / (t[b] - t[a]);
            y[i] = y[a] + f * (y[b] - y[a]);
        }
    }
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
    /// The rotor speeds that acted at each row: the measured ones where the
    /// log has them (what the rotors did), else the commands.
    pub fn rotor_speeds(&self) -> &[[f64; 4]] {
        self.wm.as_deref().unwrap_or(&self.w)
    }

    /// Read a log's text; `rig` overrides the file's `# rig:`. A log with
    /// `pwm1..pwm4` commands needs the parameters: see [`Log::read_for`].
    pub fn read(text: &str, source: &str, rig: Option<Rig>) -> Result<Log> {
        Log::read_for(text, source, rig, None)
    }

    /// Read a log's text for a vehicle: `params` gives the pwm map that
    /// turns `pwm1..pwm4` commands into rotor speeds.
    pub fn read_for(
        text: &str,
        source: &str,
        rig: Option<Rig>,
        params: Option<&Params>,
    ) -> Result<Log> {
        let table = Table::parse(text, source)?;
        Log::from_table_for(&table, rig, params)
    }

    /// The log of a parsed table.
    pub fn from_table(table: &Table, rig: Option<Rig>) -> Result<Log> {
        Log::from_table_for(table, rig, None)
    }

    /// The log of a parsed table, for a vehicle (see [`Log::read_for`]).
    pub fn from_table_for(table: &Table, rig: Option<Rig>, params: Option<&Params>) -> Result<Log> {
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
        let has_cmd = (1..=4).any(|i| table.has(&format!("w{i}")));
        let from_pwm = !has_cmd && (1..=4).any(|i| table.has(&format!("pwm{i}")));
        let mut has_w = has_cmd || from_pwm;
        let has_m = ["mx", "my", "mz"].iter().any(|c| table.has(c));
        let has_wm = (1..=4).any(|i| table.has(&format!("wm{i}")));
        if !has_w && !has_m && !has_wm {
            return Err(Error::in_file(
                &source,
                format!(
                    "no inputs: a log needs rotor commands w1..w4 (or pwm1..pwm4), measured rotor speeds wm1..wm4, and/or external moments mx, my, mz (found: {})",
                    table.header_list()
                ),
            ));
        }
        let mut w = vec![[0.0; 4]; n];
        if has_cmd {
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
        } else if from_pwm {
            w = pwm_speeds(table, params, "the log gives")?;
        }
        let mut m = vec![[0.0; 3]; n];
        for (i, name) in ["mx", "my", "mz"].iter().enumerate() {
            if table.has(name) {
                for (r, &v) in table.column(name)?.iter().enumerate() {
                    m[r][i] = v;
                }
            }
        }
        // Measured columns: empty cells allowed, stale repeats marked, both
        // filled by interpolation (see the module's notes).
        let mut series: Vec<(String, Vec<f64>, Vec<bool>)> = Vec::new();
        for group in GROUPS {
            let mut cols: Vec<(&str, &[f64])> = Vec::new();
            for name in group.iter() {
                if let Some(col) = table.column_sparse(name) {
                    let col = col?;
                    if col.iter().any(|v| !v.is_nan()) {
                        cols.push((name, col));
                    }
                }
            }
            let raw: Vec<&[f64]> = cols.iter().map(|(_, c)| *c).collect();
            let mut stale = stale_rows(&t, &raw);
            // A group the rule would leave with too few samples barely
            // changes at all (a held axis over a short log): its repeats are
            // measurements.
            let enough = |c: &[f64], st: &[bool]| {
                (0..n).filter(|&r| !c[r].is_nan() && !st[r]).count() >= MIN_FRESH
            };
            if raw.iter().any(|c| !enough(c, &stale)) {
                stale = vec![false; n];
            }
            for (name, col) in cols {
                let fresh: Vec<bool> = (0..n).map(|r| !col[r].is_nan() && !stale[r]).collect();
                let count = fresh.iter().filter(|&&f| f).count();
                if count < MIN_FRESH {
                    let j = table.index(name).unwrap_or(0);
                    return Err(Error::in_file(
                        &source,
                        format!(
                            "column '{name}' (column {}): only {count} measured rows (cells not empty), at least {MIN_FRESH} needed",
                            j + 1
                        ),
                    ));
                }
                let mut v = col.to_vec();
                if let Some(c) = CHANNELS.iter().position(|c| c == &name) {
                    if is_angle(c) {
                        let idx: Vec<usize> = (0..n).filter(|&r| fresh[r]).collect();
                        let mut a: Vec<f64> = idx.iter().map(|&r| v[r]).collect();
                        unwrap_angles(&mut a);
                        for (k, &r) in idx.iter().enumerate() {
                            v[r] = a[k];
                        }
                    }
                }
                fill(&t, &mut v, &fresh);
                series.push((name.to_string(), v, fresh));
            }
        }
        let mut meas: [Option<Vec<f64>>; 12] = Default::default();
        let mut fresh: [Option<Vec<bool>>; 12] = Default::default();
        let mut take = |name: &str| {
            series
                .iter()
                .position(|(s, _, _)| s == name)
                .map(|i| series.swap_remove(i))
                .map(|(_, v, f)| (v, f))
        };
        for (c, name) in CHANNELS.iter().enumerate() {
            if let Some((v, f)) = take(name) {
                meas[c] = Some(v);
                fresh[c] = Some(f);
            }
        }
        let wm_cols: Vec<Option<(Vec<f64>, Vec<bool>)>> =
            (1..=4).map(|i| take(&format!("wm{i}"))).collect();
        let (wm, wm_fresh) = if wm_cols.iter().any(Option::is_some) {
            if let Some(i) = wm_cols.iter().position(Option::is_none) {
                return Err(Error::in_file(
                    &source,
                    format!(
                        "measured rotor speeds need all of wm1..wm4: 'wm{}' is missing",
                        i + 1
                    ),
                ));
            }
            let cols: Vec<(Vec<f64>, Vec<bool>)> = wm_cols.into_iter().flatten().collect();
            // Speeds are magnitudes (FORMATS §1 gives each rotor's spin):
            // a logger that signs them by direction would turn the
            // gyroscopic terms and the yaw balance around in silence.
            for (i, (v, fresh)) in cols.iter().enumerate() {
                if let Some(r) = (0..n).find(|&r| fresh[r] && v[r] < 0.0) {
                    let name = format!("wm{}", i + 1);
                    return Err(Error::at(
                        &source,
                        table.row_lines[r],
                        table.index(&name).unwrap_or(0) + 1,
                        format!("column '{name}': negative measured rotor speed {}: speeds are magnitudes, each rotor's direction is its layout's (FORMATS §1)", v[r]),
                    ));
                }
            }
            let v = (0..n)
                .map(|r| [cols[0].0[r], cols[1].0[r], cols[2].0[r], cols[3].0[r]])
                .collect();
            let f = (0..n)
                .map(|r| [cols[0].1[r], cols[1].1[r], cols[2].1[r], cols[3].1[r]])
                .collect();
            (Some(v), Some(f))
        } else {
            (None, None)
        };
        // Measured rotor speeds without commands (a vehicle that logs what
        // its rotors did, not what they were told): they are the inputs, as
        // they would be next to commands (`Engine::command`), and stand for
        // the commands where those are read (the hover balance).
        if !has_w {
            if let Some(wm) = &wm {
                w.clone_from(wm);
                has_w = true;
            }
        }
        let (vbat, vbat_fresh) = match take("vbat") {
            Some((v, f)) => (Some(v), Some(f)),
            None => (None, None),
        };
        if meas.iter().all(Option::is_none) {
            return Err(Error::in_file(
                &source,
                format!(
                    "no measured column: a log needs at least one of {} (found: {})",
                    CHANNELS.join(", "),
                    table.header_list()
                ),
            ));
        }
        let mut extra = Vec::new();
        for (j, h) in table.header.iter().enumerate() {
            let known = h == "t"
                || CHANNELS.contains(&h.as_str())
                || GROUPS.iter().any(|g| g.contains(&h.as_str()))
                || [
                    "w1", "w2", "w3", "w4", "pwm1", "pwm2", "pwm3", "pwm4", "mx", "my", "mz",
                ]
                .contains(&h.as_str());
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
            from_pwm,
            meas,
            fresh,
            wm,
            wm_fresh,
            vbat,
            vbat_fresh,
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
    fn pwm_commands_go_through_the_parameters_pwm_map() {
        let text = rows("t,pwm1,pwm2,pwm3,pwm4,z", 20, |i| {
            format!(
                "{},1500,1500,1500,1000,{}",
                i as f64 * 0.01,
                i as f64 * 1e-3
            )
        });
        let p = Params::preset("testbench-1200").unwrap();
        let log = Log::read_for(&text, "l.csv", None, Some(&p)).unwrap();
        assert!(log.has_w && log.from_pwm);
        let f = 0.0099 * 1500.0 - 10.8766;
        assert!((p.k * log.w[3][0] * log.w[3][0] - f).abs() < 1e-12);
        assert_eq!(log.w[3][3], 0.0);
        let e = Log::read(&text, "l.csv", None).unwrap_err().to_string();
        assert_eq!(
            e,
            "l.csv: the log gives pwm1..pwm4, which need a parameters file"
        );
        let mut no_map = p.clone();
        no_map.pwm = None;
        let e = Log::read_for(&text, "l.csv", None, Some(&no_map))
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "l.csv: the log gives pwm1..pwm4 but the parameters have no 'pwm' line (kHa, kHb)"
        );
    }

    #[test]
    fn an_empty_cell_in_t_or_in_an_input_is_an_error_at_its_line_and_column() {
        let text = rows("t,w1,w2,w3,w4,z", 20, |i| {
            let t = if i == 7 {
                String::new()
            } else {
                format!("{}", i as f64 * 0.01)
            };
            format!("{t},1,1,1,1,0")
        });
        let e = Log::read(&text, "l.csv", None).unwrap_err().to_string();
        assert_eq!(e, "l.csv:9:1: column 't': empty cell");
        let text = rows("t,w1,w2,w3,w4,z", 20, |i| {
            let w3 = if i == 4 { "" } else { "1" };
            format!("{},1,1,{w3},1,0", i as f64 * 0.01)
        });
        let e = Log::read(&text, "l.csv", None).unwrap_err().to_string();
        assert_eq!(e, "l.csv:6:4: column 'w3': empty cell");
    }

    #[test]
    fn empty_measured_cells_are_rows_not_measured_and_are_interpolated() {
        // z measured on every other row, x on every row.
        let text = rows("t,w1,w2,w3,w4,x,z", 40, |i| {
            let t = i as f64 * 0.01;
            let z = if i % 2 == 1 {
                String::new()
            } else {
                format!("{}", 2.0 * t)
            };
            format!("{t},1,1,1,1,{},{z}", (3.0 * t).sin())
        });
        let log = Log::read(&text, "l.csv", None).unwrap();
        let z = log.meas[2].as_ref().unwrap();
        let fz = log.fresh[2].as_ref().unwrap();
        for i in 0..40 {
            assert_eq!(fz[i], i.is_multiple_of(2));
            if i < 39 {
                assert!((z[i] - 0.02 * i as f64).abs() < 1e-12, "{i}: {}", z[i]);
            }
        }
        assert_eq!(z[39], z[38], "held after the last measurement");
        assert!(log.fresh[0].as_ref().unwrap().iter().all(|&f| f));
        // A channel measured too rarely is an error naming it.
        let sparse = rows("t,mx,roll", 40, |i| {
            let r = if i.is_multiple_of(8) {
                format!("{}", i as f64 * 1e-3)
            } else {
                String::new()
            };
            format!("{},0,{r}", i as f64 * 0.01)
        });
        let e = Log::read(&format!("# rig: hinge-x\n{sparse}"), "s.csv", None)
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "s.csv: column 'roll' (column 3): only 5 measured rows (cells not empty), at least 10 needed"
        );
    }

    #[test]
    fn stale_repeats_are_not_new_measurements_but_a_value_that_stays_is() {
        // A dropped packet: x, y, z all repeat on rows 10..13; y alone
        // repeats on row 20 (a quantised, slow axis).
        let text = rows("t,w1,w2,w3,w4,x,y,z,yaw", 200, |i| {
            let t = i as f64 * 0.01;
            let k = if (10..13).contains(&i) { 9 } else { i };
            let tk = k as f64 * 0.01;
            let y = if i == 20 { 0.19 } else { tk };
            // yaw stays at 0 for the first 1.2 s: a value that stays.
            let yaw = if i < 120 { 0.0 } else { tk - 1.2 };
            format!("{t},1,1,1,1,{},{y},{},{yaw}", 2.0 * tk, 3.0 * tk)
        });
        let log = Log::read(&text, "l.csv", None).unwrap();
        let fx = log.fresh[0].as_ref().unwrap();
        for i in 0..200 {
            assert_eq!(fx[i], !(10..13).contains(&i), "row {i}");
        }
        assert!(
            log.fresh[1].as_ref().unwrap()[20],
            "one channel alone repeating"
        );
        let x = log.meas[0].as_ref().unwrap();
        assert!(
            (x[11] - 0.22).abs() < 1e-12,
            "interpolated across the repeat: {}",
            x[11]
        );
        assert!(log.fresh[8].as_ref().unwrap().iter().all(|&f| f));
        assert_eq!(
            stale_rows(&[0.0, 0.1, 0.2], &[&[1.0, 1.0, 2.0]]),
            vec![false, true, false]
        );
    }

    #[test]
    fn measured_rotor_speeds_and_battery_voltage_are_kept_with_their_masks() {
        let text = rows("t,w1,w2,w3,w4,z,wm1,wm2,wm3,wm4,vbat", 30, |i| {
            let t = i as f64 * 0.01;
            let v = if i.is_multiple_of(3) {
                format!("{}", 4.2 - t)
            } else {
                String::new()
            };
            format!(
                "{t},1,1,1,1,{t},{},{},{},{},{v}",
                100 + i,
                200 + i,
                300 + i,
                400 + i
            )
        });
        let log = Log::read(&text, "l.csv", None).unwrap();
        let wm = log.wm.as_ref().unwrap();
        assert_eq!(wm[5], [105.0, 205.0, 305.0, 405.0]);
        assert!(log
            .wm_fresh
            .as_ref()
            .unwrap()
            .iter()
            .all(|f| *f == [true; 4]));
        let vbat = log.vbat.as_ref().unwrap();
        let fresh = log.vbat_fresh.as_ref().unwrap();
        assert!(fresh[3] && !fresh[4]);
        assert!((vbat[4] - (4.2 - 0.04)).abs() < 1e-12);
        assert!(log.extra.is_empty(), "vbat and wm are not extra columns");
        // A speed signed by its direction is an error at its line and column.
        let text = rows("t,w1,w2,w3,w4,z,wm1,wm2,wm3,wm4", 30, |i| {
            let s = if i == 7 { "-200" } else { "200" };
            format!("{},1,1,1,1,0,100,{s},300,400", i as f64 * 0.01)
        });
        let e = Log::read(&text, "l.csv", None).unwrap_err().to_string();
        assert!(e.contains("column 'wm2'") && e.contains("-200"), "{e}");
        assert!(e.starts_with("l.csv:9:8"), "{e}");
        // Measured speeds alone are the inputs.
        let text = rows("t,z,wm1,wm2,wm3,wm4", 30, |i| {
            format!("{},0,{},2,3,4", i as f64 * 0.01, 100 + i)
        });
        let log = Log::read(&text, "l.csv", None).unwrap();
        assert!(log.has_w && !log.from_pwm);
        assert_eq!(log.w[5], [105.0, 2.0, 3.0, 4.0]);
        assert_eq!(log.wm.as_ref().unwrap()[5], log.w[5]);
        let text = rows("t,w1,w2,w3,w4,z,wm1,wm2", 30, |i| {
            format!("{},1,1,1,1,0,{i},{i}", i as f64 * 0.01)
        });
        let e = Log::read(&text, "l.csv", None).unwrap_err().to_string();
        assert!(e.contains("'wm3' is missing"), "{e}");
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
