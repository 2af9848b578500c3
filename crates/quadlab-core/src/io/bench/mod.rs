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

mod columns;
mod read;

pub use columns::describe;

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

impl BenchData {
    /// Read a bench file from its text; `source` names it in messages.
    pub fn parse(text: &str, source: &str) -> Result<BenchData> {
        let table = Table::parse(text, source)?;
        BenchData::from_table(&table)
    }

    /// Build from a parsed table: the exporter, the columns in SI, the
    /// speed that is `w`, a thrust turned round, the rotors per load cell.
    pub fn from_table(table: &Table) -> Result<BenchData> {
        let format = read::format_of(table);
        let mut notes = Vec::new();
        let read::Columns {
            mut series,
            w_rotors,
            others,
        } = read::columns(table, &mut notes)?;
        // Time, when present, must increase.
        if let Some(t) = series.iter().find(|s| s.name == "t") {
            table.time(&t.column)?;
        }
        let speed_source = read::choose_speed(&mut series, &w_rotors, table.rows());
        read::turn_thrust_round(&mut series, &mut notes);
        let rotors = read::rotors_of(table, format, w_rotors.len())?;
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
        include_str!("../../../../../tests/data/bench/rcbenchmark-strawson2018/a1_7.csv");
    const CF: &str =
        include_str!("../../../../../tests/data/bench/crazyflie-bitcraze2021/cf21_stock2.csv");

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
