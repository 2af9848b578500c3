//! The inputs file of FORMATS §3.1: `t, w1..w4` (rad/s) and optional
//! `mx, my, mz` (N·m), held from one row's t to the next.
//!
//! Extension: with a parameters file that has the `pwm` line of the
//! test-benches paper, `pwm1..pwm4` (µs) may stand instead of `w1..w4`; each is
//! turned into a rotor speed through f = kHa·pwm + kHb, ω = sqrt(max(f, 0)/k).

use super::table::Table;
use crate::error::{Error, Result};
use crate::model::dynamics::Command;
use crate::model::params::Params;

/// Zero-order-hold inputs.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Inputs {
    /// Times, strictly increasing (s).
    pub t: Vec<f64>,
    /// Commanded rotor speeds (rad/s).
    pub w: Vec<[f64; 4]>,
    /// External body moments (N·m); zeros when the file has none.
    pub m: Vec<[f64; 3]>,
}

impl Inputs {
    /// The command held from row `i`.
    pub fn command(&self, i: usize) -> Command {
        Command {
            w: self.w[i],
            m: self.m.get(i).copied().unwrap_or([0.0; 3]),
        }
    }
    /// Number of rows.
    pub fn len(&self) -> usize {
        self.t.len()
    }
    /// Whether there are no rows.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
}

/// Rotor speeds (rad/s) from the `pwm1..pwm4` columns (µs) through the
/// parameters' pwm map f = kHa·pwm + kHb, ω = sqrt(max(f, 0)/k): the one
/// conversion `simulate`'s inputs and `diagnose`'s logs share. `what`
/// starts the message when the map is missing ("inputs give", "the log
/// gives").
pub fn pwm_speeds(table: &Table, params: Option<&Params>, what: &str) -> Result<Vec<[f64; 4]>> {
    let p = params.ok_or_else(|| {
        Error::in_file(
            &table.source,
            format!("{what} pwm1..pwm4, which need a parameters file"),
        )
    })?;
    let line = p.pwm.ok_or_else(|| {
        Error::in_file(
            &table.source,
            format!("{what} pwm1..pwm4 but the parameters have no 'pwm' line (kHa, kHb)"),
        )
    })?;
    let mut w = vec![[0.0; 4]; table.rows()];
    for i in 0..4 {
        let col = table.column(&format!("pwm{}", i + 1))?;
        for (r, &v) in col.iter().enumerate() {
            w[r][i] = (line.thrust(v) / p.k).sqrt();
        }
    }
    Ok(w)
}

/// Read an inputs file's text.
pub fn read_inputs(text: &str, source: &str, params: Option<&Params>) -> Result<Inputs> {
    let table = Table::parse(text, source)?;
    inputs_from_table(&table, params)
}

/// The inputs of a parsed table.
pub fn inputs_from_table(table: &Table, params: Option<&Params>) -> Result<Inputs> {
    table.require_rows(1)?;
    let t = table.time("t")?.to_vec();
    let n = t.len();
    let mut w = vec![[0.0; 4]; n];
    let has_w = (1..=4).any(|i| table.has(&format!("w{i}")));
    let has_pwm = (1..=4).any(|i| table.has(&format!("pwm{i}")));
    if has_w || !has_pwm {
        for i in 0..4 {
            let name = format!("w{}", i + 1);
            let col = table.column(&name)?;
            let j = table.index(&name).unwrap_or(0);
            for (r, &v) in col.iter().enumerate() {
                if v < 0.0 {
                    return Err(Error::at(
                        &table.source,
                        table.row_lines[r],
                        j + 1,
                        format!("column '{name}': negative rotor speed command {v}"),
                    ));
                }
                w[r][i] = v;
            }
        }
    } else {
        w = pwm_speeds(table, params, "inputs give")?;
    }
    let mut m = vec![[0.0; 3]; n];
    for (i, name) in ["mx", "my", "mz"].iter().enumerate() {
        if table.has(name) {
            for (r, &v) in table.column(name)?.iter().enumerate() {
                m[r][i] = v;
            }
        }
    }
    Ok(Inputs { t, w, m })
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn bad_inputs_name_line_and_column() {
        let e = read_inputs("t,w1,w2,w3,w4\n0,1,1,1,1\n0.1,1,-2,1,1\n", "u.csv", None)
            .unwrap_err()
            .to_string();
        assert_eq!(e, "u.csv:3:3: column 'w2': negative rotor speed command -2");
        let e = read_inputs("t,w1,w2,w3\n0,1,1,1\n", "u.csv", None)
            .unwrap_err()
            .to_string();
        assert!(e.contains("missing column 'w4'"), "{e}");
        let e = read_inputs("t,w1,w2,w3,w4\n", "u.csv", None)
            .unwrap_err()
            .to_string();
        assert!(e.contains("0 data rows"), "{e}");
    }

    #[test]
    fn pwm_inputs_through_the_papers_line() {
        let p = Params::preset("testbench-1200").unwrap();
        let u = read_inputs(
            "t,pwm1,pwm2,pwm3,pwm4,my\n0,1500,1500,1500,1000,0.125\n",
            "u",
            Some(&p),
        )
        .unwrap();
        let f = 0.0099 * 1500.0 - 10.8766;
        assert!((p.k * u.w[0][0] * u.w[0][0] - f).abs() < 1e-12);
        assert_eq!(u.w[0][3], 0.0, "below the line's zero the rotor stands");
        assert_eq!(u.m[0], [0.0, 0.125, 0.0]);
    }
}
