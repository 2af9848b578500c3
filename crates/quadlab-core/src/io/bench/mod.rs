//! Bench files (FORMATS §3.4): canonical bench columns, Tyto RCbenchmark /
//! Flight Stand exports and Bitcraze Crazyflie system-id logs, read as they
//! come into one [`BenchData`] in SI units.
//!
//! The file goes through the general reader ([`Table`]: byte-order mark,
//! `#` comments and `# key: value` metadata, separators `,` `;` tab or white
//! space, trailing separators, physical line numbers). Each header cell is
//! then split into a name and a unit — `Thrust (gf)`, `weight[g]`, `thrust`
//! — and matched, case-insensitively, to a bench quantity:
//!
//! | quantity | names | units (→ SI) |
//! | --- | --- | --- |
//! | `t` s | `t`, `time` | s, ms, µs |
//! | `pwm` µs | `pwm`, `esc signal` | µs; the Crazyflie's `pwm` is a 16-bit count 0..65535 |
//! | `w` rad/s | `w`, `omega`, `rpm`, `speed`, `motor optical speed`, `motor electrical speed`, `rotation speed` | rad/s, RPM (×π/30), Hz (×2π) |
//! | `w1`.. rad/s | `w1`.., `rpm1`.., `omega1`.. | as `w` |
//! | `thrust` N | `thrust`, `weight` | N, gf and g (×g0/1000), kgf and kg (×g0), lbf, ozf; g0 = 9.80665 m/s²; `thrust` without a unit is N, `weight` without a unit is grams (as Bitcraze's tools write it) |
//! | `torque` N·m | `torque` | N·m, N·mm, kgf·m, kgf·cm, gf·cm, ozf·in, lbf·in |
//! | `voltage` V, `current` A, `power` W | `voltage`/`v`, `current`/`i`, `power`/`electrical power`/`p[W]` | V, mV; A, mA; W |
//! | `vbat` V | `vbat`, `battery voltage` | V |
//! | `duty` | `duty` | fraction, % |
//! | `angle`, `roll`, `pitch`, `yaw` rad | | rad, deg |
//! | `rate`, `p`, `q`, `r` rad/s | (`p` without a unit is the roll rate; `p[W]` is power) | rad/s, deg/s |
//! | `moment`, `mx`, `my`, `mz` N·m | | N·m |
//!
//! A recognised quantity with a unit it does not know is an error naming the
//! column, never a silent misconversion. Columns named like an efficiency
//! (computed from the others) are ignored; every other column that holds
//! numbers is kept by its name in [`BenchData::others`] for the "what the
//! fit misses" analysis; text columns (RCbenchmark's `App message`) and
//! empty ones (its unused servo columns) are dropped.
//!
//! Rotor speed. RCbenchmark exports carry `Motor Optical Speed (RPM)` (an
//! optical probe on the propeller) and `Motor Electrical Speed (RPM)` (from
//! the ESC's commutation, which the RCbenchmark software divides by the
//! number of pole pairs the user entered, so it is the mechanical speed).
//! The optical column is used when it holds a non-zero value, else the
//! electrical one. In the 208 exports of shared/data/real the optical column
//! is zero everywhere and the electrical one is already mechanical: a 2600 kv
//! motor at 7.14 V reads 15065 RPM at full signal (2110 RPM/V under load,
//! against 2600 at no load); read as electrical RPM of a 14-pole motor it
//! would be 2152 RPM, 300 RPM/V, impossible for that motor.
//!
//! Rotors. `rotors` says how many rotors the load cell and the current
//! sensor measure together; the fits divide thrust, torque, current and
//! power by it and use the mean of the per-rotor speeds. It is 4 for a
//! Crazyflie log (`weight[g]` is the thrust of four rotors), else the number
//! of per-rotor speed columns, else 1; `# rotors: N` overrides it.
//!
//! A file without time (the Crazyflie logs, whose rows are evenly spaced)
//! uses the row index as the sample number; see [`BenchData::time_or_index`].

use crate::error::{Error, Result};
use crate::io::table::{shown, Table};

/// Standard gravity, for grams- and kilograms-force (CGPM 1901).
pub const G0: f64 = 9.80665;

/// Which exporter wrote the file (found from its header).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// The canonical bench columns of FORMATS §3.4.
    Canonical,
    /// Tyto Robotics RCbenchmark / Flight Stand export.
    RcBenchmark,
    /// Bitcraze Crazyflie system-id log.
    Crazyflie,
}

impl Format {
    pub fn name(self) -> &'static str {
        match self {
            Format::Canonical => "canonical",
            Format::RcBenchmark => "RCbenchmark/Flight Stand",
            Format::Crazyflie => "Crazyflie system-id",
        }
    }
}

/// The unit of the `pwm` column.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PwmUnit {
    /// Pulse width in µs (ESC signal).
    Microseconds,
    /// The Crazyflie's 16-bit motor command, 0..65535.
    Counts,
}

impl PwmUnit {
    pub fn unit(self) -> &'static str {
        match self {
            PwmUnit::Microseconds => "µs",
            PwmUnit::Counts => "count",
        }
    }
}

/// One column of the file, converted to SI.
#[derive(Clone, Debug)]
pub struct Series {
    /// Canonical name (`thrust`, `w`, ...) or, for [`BenchData::others`],
    /// the name as written.
    pub name: String,
    /// The header cell as written, for messages.
    pub column: String,
    /// Column number in the file, from 1.
    pub col: usize,
    /// Values in SI; NaN where the cell was empty.
    pub values: Vec<f64>,
}

/// A bench file in SI units.
#[derive(Clone, Debug)]
pub struct BenchData {
    pub source: String,
    pub format: Format,
    pub meta: Vec<(String, String)>,
    /// The header as written.
    pub header: Vec<String>,
    /// Physical line of each row.
    pub lines: Vec<usize>,
    /// Rotors measured together by the load cell and current sensor.
    pub rotors: usize,
    pub pwm_unit: PwmUnit,
    /// Where `w` came from, in words.
    pub speed_source: Option<String>,
    /// Recognised quantities by canonical name.
    pub series: Vec<Series>,
    /// Per-rotor speeds (rad/s), `w1..`, in rotor order.
    pub w_rotors: Vec<Series>,
    /// Other numeric columns, by their names as written.
    pub others: Vec<Series>,
    /// What the reader decided, for the report.
    pub notes: Vec<String>,
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Q {
    Time,
    Pwm,
    Speed,
    SpeedOptical,
    SpeedElectrical,
    RotorSpeed(usize),
    Thrust,
    Torque,
    Voltage,
    Current,
    Power,
    Vbat,
    Duty,
    Angle(&'static str),
    Rate(&'static str),
    Moment(&'static str),
    Derived,
}

/// Split `Thrust (gf)` / `weight[g]` / `thrust` into normalised name and unit.
fn split_name_unit(cell: &str) -> (String, String) {
    let s = cell.trim();
    let (name, unit) = if let Some(open) = s.rfind('(').filter(|_| s.ends_with(')')) {
        (&s[..open], &s[open + 1..s.len() - 1])
    } else if let Some(open) = s.rfind('[').filter(|_| s.ends_with(']')) {
        (&s[..open], &s[open + 1..s.len() - 1])
    } else {
        (s, "")
    };
    let name = name
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
        .to_lowercase();
    let unit: String = unit
        .trim()
        .to_lowercase()
        .chars()
        .map(|c| match c {
            'µ' | 'μ' => 'u',
            '·' | '⋅' | '*' | '-' | ' ' | '×' => '.',
            c => c,
        })
        .collect();
    (name, unit)
}

fn classify(name: &str, unit: &str) -> Option<Q> {
    if name.contains("efficiency") || unit.contains("/w") {
        return Some(Q::Derived);
    }
    let rotor = |prefix: &str| -> Option<usize> {
        let rest = name.strip_prefix(prefix)?;
        let i: usize = rest.parse().ok()?;
        (1..=16).contains(&i).then_some(i)
    };
    if let Some(i) = rotor("rpm")
        .or_else(|| rotor("omega"))
        .or_else(|| rotor("w"))
    {
        return Some(Q::RotorSpeed(i));
    }
    Some(match name {
        "t" | "time" => Q::Time,
        "pwm" | "esc signal" | "esc" => Q::Pwm,
        "w" | "omega" | "rpm" | "speed" | "rotor speed" | "motor speed" | "rotation speed" => {
            Q::Speed
        }
        "motor optical speed" | "optical speed" => Q::SpeedOptical,
        "motor electrical speed" | "electrical speed" => Q::SpeedElectrical,
        "thrust" | "weight" => Q::Thrust,
        "torque" => Q::Torque,
        "voltage" | "v" => Q::Voltage,
        "current" | "i" => Q::Current,
        "power" | "electrical power" => Q::Power,
        "p" if unit == "w" => Q::Power,
        "vbat" | "battery voltage" => Q::Vbat,
        "duty" => Q::Duty,
        "angle" => Q::Angle("angle"),
        "roll" => Q::Angle("roll"),
        "pitch" => Q::Angle("pitch"),
        "yaw" => Q::Angle("yaw"),
        "rate" => Q::Rate("rate"),
        "p" => Q::Rate("p"),
        "q" => Q::Rate("q"),
        "r" => Q::Rate("r"),
        "moment" => Q::Moment("moment"),
        "mx" => Q::Moment("mx"),
        "my" => Q::Moment("my"),
        "mz" => Q::Moment("mz"),
        _ => return None,
    })
}

/// (canonical name, factor to SI, accepted units) of a quantity and unit.
fn convert(q: Q, name: &str, unit: &str) -> std::result::Result<(String, f64), &'static str> {
    use std::f64::consts::PI;
    let rpm = PI / 30.0;
    let speed = |u: &str| match u {
        "" if name.starts_with("rpm") => Ok(rpm),
        "" | "rad/s" => Ok(1.0),
        "rpm" | "1/min" => Ok(rpm),
        "hz" | "rps" => Ok(2.0 * PI),
        _ => Err("rad/s, RPM, Hz"),
    };
    let canon = |s: &str| s.to_string();
    Ok(match q {
        Q::Time => (
            canon("t"),
            match unit {
                "" | "s" => 1.0,
                "ms" => 1e-3,
                "us" => 1e-6,
                _ => return Err("s, ms, µs"),
            },
        ),
        Q::Pwm => (
            canon("pwm"),
            match unit {
                "" | "us" => 1.0,
                _ => return Err("µs"),
            },
        ),
        Q::Speed => (canon("w"), speed(unit)?),
        Q::SpeedOptical => (canon("w_optical"), speed(unit)?),
        Q::SpeedElectrical => (canon("w_electrical"), speed(unit)?),
        Q::RotorSpeed(i) => (format!("w{i}"), speed(unit)?),
        Q::Thrust => (
            canon("thrust"),
            match unit {
                "" if name == "thrust" => 1.0,
                // Bitcraze's system-id tools write the load cell's reading
                // as `weight` in grams (their logs say `weight[g]`; a bare
                // `weight` from the same tools is grams too).
                "" if name == "weight" => G0 / 1000.0,
                "n" => 1.0,
                "gf" | "g" => G0 / 1000.0,
                "kgf" | "kg" => G0,
                "lbf" => 4.448_221_615_260_5,
                "ozf" => 0.278_013_850_953_780_9,
                _ => return Err("N, gf, kgf, lbf, ozf"),
            },
        ),
        Q::Torque => (
            canon("torque"),
            match unit {
                "" | "n.m" | "nm" => 1.0,
                "n.mm" | "nmm" => 1e-3,
                "kgf.m" => G0,
                "kgf.cm" => G0 / 100.0,
                "gf.cm" => G0 * 1e-5,
                "ozf.in" => 0.278_013_850_953_780_9 * 0.0254,
                "lbf.in" => 4.448_221_615_260_5 * 0.0254,
                _ => return Err("N·m, N·mm, kgf·m, kgf·cm, gf·cm, ozf·in, lbf·in"),
            },
        ),
        Q::Voltage | Q::Vbat => (
            canon(if q == Q::Vbat { "vbat" } else { "voltage" }),
            match unit {
                "" | "v" => 1.0,
                "mv" => 1e-3,
                _ => return Err("V, mV"),
            },
        ),
        Q::Current => (
            canon("current"),
            match unit {
                "" | "a" => 1.0,
                "ma" => 1e-3,
                _ => return Err("A, mA"),
            },
        ),
        Q::Power => (
            canon("power"),
            match unit {
                "" | "w" => 1.0,
                "mw" => 1e-3,
                _ => return Err("W, mW"),
            },
        ),
        Q::Duty => (
            canon("duty"),
            match unit {
                "" => 1.0,
                "%" => 0.01,
                _ => return Err("a fraction or %"),
            },
        ),
        Q::Angle(n) => (
            canon(n),
            match unit {
                "" | "rad" => 1.0,
                "deg" | "°" => PI / 180.0,
                _ => return Err("rad, deg"),
            },
        ),
        Q::Rate(n) => (
            canon(n),
            match unit {
                "" | "rad/s" => 1.0,
                "deg/s" | "°/s" => PI / 180.0,
                _ => return Err("rad/s, deg/s"),
            },
        ),
        Q::Moment(n) => (
            canon(n),
            match unit {
                "" | "n.m" | "nm" => 1.0,
                _ => return Err("N·m"),
            },
        ),
        Q::Derived => (canon("derived"), 1.0),
    })
}

/// A short human name of a canonical quantity with its unit, for messages.
pub fn describe(name: &str) -> String {
    match name {
        "t" => "t (s)".into(),
        "pwm" => "pwm (µs)".into(),
        "w" => "w (rad/s, or RPM / rpm1..rpm4)".into(),
        "thrust" => "thrust (N, or gf/kgf)".into(),
        "torque" => "torque (N·m)".into(),
        "voltage" => "voltage (V)".into(),
        "current" => "current (A)".into(),
        "power" => "power (W)".into(),
        other => other.into(),
    }
}

impl BenchData {
    /// Read a bench file from its text; `source` names it in messages.
    pub fn parse(text: &str, source: &str) -> Result<BenchData> {
        let table = Table::parse(text, source)?;
        BenchData::from_table(&table)
    }

    /// Build from a parsed table.
    pub fn from_table(table: &Table) -> Result<BenchData> {
        let src = table.source.as_str();
        let lower: Vec<String> = table.header.iter().map(|h| h.to_lowercase()).collect();
        let format = if lower
            .iter()
            .any(|h| h.starts_with("weight[g]") || h == "weight")
            && lower.iter().any(|h| h.starts_with("rpm1"))
        {
            Format::Crazyflie
        } else if lower.iter().any(|h| {
            h.starts_with("esc signal")
                || h.starts_with("motor electrical speed")
                || h.starts_with("motor optical speed")
        }) {
            Format::RcBenchmark
        } else {
            Format::Canonical
        };
        let mut series: Vec<Series> = Vec::new();
        let mut w_rotors: Vec<(usize, Series)> = Vec::new();
        let mut others = Vec::new();
        let mut notes = Vec::new();
        for (j, cell) in table.header.iter().enumerate() {
            let (name, unit) = split_name_unit(cell);
            let q = classify(&name, &unit);
            let Some(q) = q else {
                // Unknown: kept by name if it holds numbers only.
                if !cell.is_empty() && table.is_numeric(j) {
                    if let Some(Ok(v)) = table.column_sparse(cell) {
                        others.push(Series {
                            name: cell.clone(),
                            column: cell.clone(),
                            col: j + 1,
                            values: v.to_vec(),
                        });
                    }
                }
                continue;
            };
            if q == Q::Derived {
                continue;
            }
            let (canon, factor) = convert(q, &name, &unit).map_err(|accepted| {
                Error::at(
                    src,
                    table.header_line,
                    j + 1,
                    format!("column '{cell}': unit '{unit}' not understood (accepted: {accepted})"),
                )
            })?;
            if name == "weight" && unit.is_empty() {
                notes.push(format!(
                    "'{cell}' has no unit: read as grams(-force), as Bitcraze's tools write it"
                ));
            }
            let raw = match table.column_sparse(cell) {
                Some(r) => r?,
                None => continue,
            };
            if raw.iter().all(|v| v.is_nan()) {
                notes.push(format!("column '{cell}' is empty: ignored"));
                continue;
            }
            let values: Vec<f64> = raw.iter().map(|v| v * factor).collect();
            // A finite cell whose conversion overflows (1e308 kgf): an error
            // at its place, not an inf for the fits.
            if let Some(i) = values.iter().position(|v| v.is_infinite()) {
                return Err(Error::at(
                    src,
                    table.row_lines[i],
                    j + 1,
                    format!(
                        "column '{cell}': {:e} is beyond floating point in SI units",
                        raw[i]
                    ),
                ));
            }
            let s = Series {
                name: canon.clone(),
                column: cell.clone(),
                col: j + 1,
                values,
            };
            if let Q::RotorSpeed(i) = q {
                if let Some((_, prev)) = w_rotors.iter().find(|(k, _)| *k == i) {
                    return Err(Error::at(
                        src,
                        table.header_line,
                        j + 1,
                        format!(
                            "columns '{}' and '{cell}' both give the speed of rotor {i}",
                            prev.column
                        ),
                    ));
                }
                w_rotors.push((i, s));
                continue;
            }
            if let Some(prev) = series.iter().find(|p| p.name == canon) {
                return Err(Error::at(
                    src,
                    table.header_line,
                    j + 1,
                    format!(
                        "columns '{}' and '{cell}' both give {}",
                        prev.column,
                        describe(&canon)
                    ),
                ));
            }
            series.push(s);
        }
        w_rotors.sort_by_key(|(i, _)| *i);
        let w_rotors: Vec<Series> = w_rotors.into_iter().map(|(_, s)| s).collect();

        // Time, when present, must increase.
        if let Some(t) = series.iter().find(|s| s.name == "t") {
            table.time(&t.column)?;
        }

        // Which speed is `w`.
        let mut speed_source = None;
        let optical = series.iter().position(|s| s.name == "w_optical");
        let electrical = series.iter().position(|s| s.name == "w_electrical");
        let has_w = series.iter().any(|s| s.name == "w");
        let optical_used =
            optical.filter(|&i| series[i].values.iter().any(|v| v.is_finite() && *v != 0.0));
        let chosen = if has_w {
            None
        } else if let Some(i) = optical_used {
            speed_source = Some(format!("'{}'", series[i].column));
            Some(i)
        } else if let Some(i) = electrical {
            speed_source = Some(match optical {
                Some(o) => format!(
                    "'{}' (mechanical RPM as RCbenchmark exports it; '{}' is zero throughout)",
                    series[i].column, series[o].column
                ),
                None => format!("'{}'", series[i].column),
            });
            Some(i)
        } else {
            if let Some(i) = optical {
                speed_source = Some(format!("'{}' (zero throughout)", series[i].column));
            }
            optical
        };
        if let Some(i) = chosen {
            series[i].name = "w".into();
        }
        series.retain(|s| s.name != "w_optical" && s.name != "w_electrical");
        if has_w {
            if let Some(s) = series.iter().find(|s| s.name == "w") {
                speed_source = Some(format!("'{}'", s.column));
            }
        }
        if !series.iter().any(|s| s.name == "w") && !w_rotors.is_empty() {
            let n = table.rows();
            let values = (0..n)
                .map(|r| {
                    let sum: f64 = w_rotors.iter().map(|s| s.values[r]).sum();
                    sum / w_rotors.len() as f64
                })
                .collect();
            let names: Vec<&str> = w_rotors.iter().map(|s| s.column.as_str()).collect();
            speed_source = Some(format!("mean of {}", names.join(", ")));
            series.push(Series {
                name: "w".into(),
                column: format!("mean of {}", names.join(", ")),
                col: w_rotors[0].col,
                values,
            });
        }

        // A thrust that is negative while the rotor turns: the load cell is
        // mounted the other way round, or the propeller pushes; the
        // magnitude is what the fits want.
        let spinning: Option<Vec<bool>> = series
            .iter()
            .find(|s| s.name == "w")
            .map(|w| w.values.iter().map(|v| *v > 0.0).collect());
        if let Some(th) = series.iter_mut().find(|s| s.name == "thrust") {
            let sum: f64 = th
                .values
                .iter()
                .enumerate()
                .filter(|(i, v)| v.is_finite() && spinning.as_ref().is_none_or(|sp| sp[*i]))
                .map(|(_, v)| v)
                .sum();
            if sum < 0.0 {
                for v in th.values.iter_mut() {
                    *v = -*v;
                }
                notes.push(format!(
                    "'{}' is negative while the rotor turns (load cell mounted the other way, or a pusher \
                     propeller): its sign is reversed",
                    th.column
                ));
            }
        }

        let mut rotors = match format {
            Format::Crazyflie => 4,
            _ if !w_rotors.is_empty() => w_rotors.len(),
            _ => 1,
        };
        if let Some(v) = table.meta("rotors") {
            rotors = v.parse::<usize>().ok().filter(|&r| r >= 1).ok_or_else(|| {
                Error::key(
                    src,
                    "# rotors",
                    format!("must be a whole number >= 1, found '{v}'"),
                )
            })?;
        }
        let pwm_unit = if format == Format::Crazyflie {
            PwmUnit::Counts
        } else {
            PwmUnit::Microseconds
        };
        if format == Format::Crazyflie {
            notes.push(
                "Crazyflie log: thrust is the weight of 4 rotors (divided by 4 per rotor), pwm is a 16-bit count, \
                 rows are evenly spaced (no time column)"
                    .into(),
            );
        }
        Ok(BenchData {
            source: table.source.clone(),
            format,
            meta: table.meta.clone(),
            header: table.header.clone(),
            lines: table.row_lines.clone(),
            rotors,
            pwm_unit,
            speed_source,
            series,
            w_rotors,
            others,
            notes,
        })
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.lines.len()
    }

    /// A quantity by canonical name, empty cells as NaN.
    pub fn get(&self, name: &str) -> Option<&Series> {
        self.series.iter().find(|s| s.name == name)
    }

    /// Whether the file has the quantity.
    pub fn has(&self, name: &str) -> bool {
        self.get(name).is_some()
    }

    /// Metadata value.
    pub fn meta(&self, key: &str) -> Option<&str> {
        self.meta
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }

    /// The header for a message (see [`Table::header_list`]).
    pub fn header_list(&self) -> String {
        let mut names: Vec<String> = self.header.iter().take(20).map(|h| shown(h, 40)).collect();
        if self.header.len() > 20 {
            names.push(format!("… {} more", self.header.len() - 20));
        }
        names.join(", ")
    }

    /// An error for a fit that needs quantities the file lacks: names what
    /// the file has and what the fit needs.
    pub fn missing(&self, what: &str, needs: &[&str]) -> Error {
        let missing: Vec<String> = needs
            .iter()
            .filter(|n| !self.has(n))
            .map(|n| describe(n))
            .collect();
        let recognised: Vec<String> = self
            .series
            .iter()
            .take(20)
            .map(|s| format!("'{}' as {}", shown(&s.column, 40), s.name))
            .collect();
        Error::in_file(
            &self.source,
            format!(
                "{what} needs {}; missing: {}\n  columns found: {}\n  recognised: {}",
                needs
                    .iter()
                    .map(|n| describe(n))
                    .collect::<Vec<_>>()
                    .join(", "),
                missing.join(", "),
                self.header_list(),
                if recognised.is_empty() {
                    "none".into()
                } else {
                    recognised.join(", ")
                },
            ),
        )
    }

    /// The values of `name` for a fit called `what`; every cell must be
    /// filled (an empty cell names its line and column).
    pub fn need(&self, name: &str, what: &str, all: &[&str]) -> Result<&[f64]> {
        let s = self.get(name).ok_or_else(|| self.missing(what, all))?;
        if let Some(i) = s.values.iter().position(|v| v.is_nan()) {
            return Err(Error::at(
                &self.source,
                self.lines.get(i).copied().unwrap_or(0),
                s.col,
                format!(
                    "column '{}': empty cell ({what} needs every row of it)",
                    s.column
                ),
            ));
        }
        Ok(&s.values)
    }

    /// Time in seconds if the file has it, else the row index (sample
    /// number), with a flag saying which.
    pub fn time_or_index(&self) -> (Vec<f64>, bool) {
        match self.get("t") {
            Some(t) if t.values.iter().all(|v| v.is_finite()) => (t.values.clone(), true),
            _ => ((0..self.rows()).map(|i| i as f64).collect(), false),
        }
    }

    /// Physical line of row `i`, for messages.
    pub fn line(&self, i: usize) -> usize {
        self.lines.get(i).copied().unwrap_or(0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    const RCB: &str =
        include_str!("../../../../tests/data/bench/rcbenchmark-strawson2018/a1_7.csv");
    const CF: &str =
        include_str!("../../../../tests/data/bench/crazyflie-bitcraze2021/cf21_stock2.csv");

    #[test]
    fn rcbenchmark_export_as_it_comes() {
        assert!(
            RCB.starts_with('\u{feff}'),
            "the copy keeps its byte-order mark"
        );
        let d = BenchData::parse(RCB, "a1_7.csv").unwrap();
        assert_eq!(d.format, Format::RcBenchmark);
        assert_eq!(d.rows(), 11);
        assert_eq!(d.rotors, 1);
        // Row 3 (line 4): 1240 µs, 29.266019431211134 gf, 5196 RPM.
        let thrust = d.get("thrust").unwrap();
        assert!((thrust.values[2] - 29.266019431211134e-3 * G0).abs() < 1e-12);
        assert_eq!(d.get("pwm").unwrap().values[2], 1240.0);
        let w = d.get("w").unwrap();
        assert!((w.values[2] - 5196.0 * std::f64::consts::PI / 30.0).abs() < 1e-9);
        assert!(d
            .speed_source
            .as_deref()
            .unwrap()
            .contains("Motor Electrical Speed"));
        assert!((d.get("t").unwrap().values[1] - 2.2185739714999744).abs() < 1e-15);
        assert!(d.has("voltage") && d.has("current") && d.has("power"));
        // Servo columns are empty, App message is text: neither is kept.
        assert!(
            d.others.is_empty(),
            "{:?}",
            d.others.iter().map(|s| &s.name).collect::<Vec<_>>()
        );
        assert_eq!(d.line(0), 2);
    }

    #[test]
    fn crazyflie_log() {
        let d = BenchData::parse(CF, "cf21_stock2.csv").unwrap();
        assert_eq!(d.format, Format::Crazyflie);
        assert_eq!(d.rotors, 4);
        assert_eq!(d.pwm_unit, PwmUnit::Counts);
        assert_eq!(d.w_rotors.len(), 4);
        assert!(!d.has("t"));
        let (t, is_time) = d.time_or_index();
        assert!(!is_time && t[3] == 3.0);
        // vbat is its own quantity; v[V], i[A], p[W] are voltage, current, power.
        assert!(d.has("vbat") && d.has("voltage") && d.has("current") && d.has("power"));
        // Line 6: rpm 2808, 0, ... → w = mean of the four in rad/s.
        let row: Vec<&str> = CF.lines().nth(5).unwrap().split(',').collect();
        let rpm: f64 = (3..7).map(|k| row[k].parse::<f64>().unwrap()).sum::<f64>() / 4.0;
        let w = d.get("w").unwrap().values[4];
        assert!(
            (w - rpm * std::f64::consts::PI / 30.0).abs() < 1e-9,
            "{w} {rpm}"
        );
        let g: f64 = row[0].parse().unwrap();
        assert!((d.get("thrust").unwrap().values[4] - g * 1e-3 * G0).abs() < 1e-12);
    }

    #[test]
    fn a_crazyflie_weight_without_a_unit_is_grams() {
        // The Crazyflie log with its header's units dropped, as some of
        // Bitcraze's scripts write it.
        let bare = CF.replacen("weight[g]", "weight", 1);
        let d = BenchData::parse(&bare, "cf.csv").unwrap();
        let with_unit = BenchData::parse(CF, "cf21_stock2.csv").unwrap();
        assert_eq!(d.format, Format::Crazyflie);
        assert_eq!(d.rotors, 4);
        assert_eq!(
            d.get("thrust").unwrap().values,
            with_unit.get("thrust").unwrap().values
        );
        assert!(
            d.notes.iter().any(|n| n.contains("read as grams")),
            "{:?}",
            d.notes
        );
        // `thrust` without a unit stays newtons.
        let d = BenchData::parse("pwm,thrust\n1100,0.5\n", "n.csv").unwrap();
        assert_eq!(d.get("thrust").unwrap().values, vec![0.5]);
    }

    #[test]
    fn canonical_with_separators_units_and_metadata() {
        let text = "# rotors: 2\n# moment: 0.125\nt;pwm;w;thrust (kgf);torque [N·mm];extra\n0;1100;100;0.1;5;7\n0.1;1200;200;0.2;6;8\n";
        let d = BenchData::parse(text, "c.csv").unwrap();
        assert_eq!(d.format, Format::Canonical);
        assert_eq!(d.rotors, 2);
        assert!((d.get("thrust").unwrap().values[1] - 0.2 * G0).abs() < 1e-12);
        assert!((d.get("torque").unwrap().values[0] - 0.005).abs() < 1e-15);
        assert_eq!(d.others.len(), 1);
        assert_eq!(d.others[0].name, "extra");
        assert_eq!(d.meta("moment"), Some("0.125"));
        let ws = BenchData::parse("pwm w thrust\n1000 0 0\n1500 300 1.5\n", "ws").unwrap();
        assert_eq!(ws.get("w").unwrap().values[1], 300.0);
    }

    #[test]
    fn bad_input_names_line_column_and_unit() {
        let e = BenchData::parse("pwm,thrust\n1000,1\n1100,abc\n", "b.csv")
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "b.csv:3:2: column 'thrust': 'abc' is not a finite number"
        );
        let e = BenchData::parse("pwm,Thrust (stone)\n1,2\n", "u.csv")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("u.csv:1:2: column 'Thrust (stone)': unit 'stone'") && e.contains("gf"),
            "{e}"
        );
        let e = BenchData::parse("t,pwm\n0,1\n0,2\n", "t.csv")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("t.csv:3:1:"), "{e}");
        let e = BenchData::parse("thrust,Thrust (gf)\n1,2\n", "d.csv")
            .unwrap_err()
            .to_string();
        assert!(e.contains("both give thrust"), "{e}");
        let d = BenchData::parse("pwm,thrust\n1000,1\n1100,\n", "e.csv").unwrap();
        let e = d
            .need("thrust", "thrust-pwm", &["pwm", "thrust"])
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("e.csv:3:2: column 'thrust': empty cell"),
            "{e}"
        );
        let e = d
            .missing("torque-thrust", &["thrust", "torque"])
            .to_string();
        assert!(
            e.contains("missing: torque (N·m)") && e.contains("columns found: pwm, thrust"),
            "{e}"
        );
        assert!(BenchData::parse("", "z").is_err());
        let e = BenchData::parse("# rotors: two\npwm\n1\n", "r.csv")
            .unwrap_err()
            .to_string();
        assert!(e.contains("'# rotors'"), "{e}");
    }

    #[test]
    fn conversions_beyond_floating_point_are_errors() {
        let e = BenchData::parse("pwm,thrust (kgf)\n1000,1\n1100,1e308\n", "k.csv")
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "k.csv:3:2: column 'thrust (kgf)': 1e308 is beyond floating point in SI units"
        );
    }

    #[test]
    fn negative_thrust_is_turned_round() {
        let d = BenchData::parse("w,thrust\n0,0.01\n100,-1\n200,-4\n", "neg").unwrap();
        assert_eq!(d.get("thrust").unwrap().values, vec![-0.01, 1.0, 4.0]);
        assert!(d.notes.iter().any(|n| n.contains("sign is reversed")));
    }

    #[test]
    fn optical_speed_preferred_when_it_reads() {
        let text = "ESC signal (µs),Motor Electrical Speed (RPM),Motor Optical Speed (RPM),Thrust (N)\n1100,1000,990,1\n1200,2000,1980,2\n";
        let d = BenchData::parse(text, "o").unwrap();
        assert!(
            (d.get("w").unwrap().values[1] - 1980.0 * std::f64::consts::PI / 30.0).abs() < 1e-9
        );
        assert!(d.speed_source.unwrap().contains("Optical"));
    }
}
