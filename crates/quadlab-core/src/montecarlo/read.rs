//! A fit's uncertainty read from the `--json` document of `quadlab fit`
//! (keys `kind`, `params`, `stderr`, `covariance`, `param_order`, and
//! `axis`/`component`, `T_unit`) or from a [`FitReport`] directly.

use super::Uncertainty;
use crate::error::{Error, Result};
use crate::identification::{Axis, FitReport};
use crate::json::{parse_text, Obj};
use serde_json::Value;

impl Uncertainty {
    /// From the `--json` document of `quadlab fit` (FIT.json).
    pub fn from_fit_json(text: &str, source: &str) -> Result<Uncertainty> {
        let v = parse_text(text, source)?;
        Uncertainty::from_fit_value(&v, source)
    }

    /// From a fit report.
    pub fn from_report(r: &FitReport) -> Result<Uncertainty> {
        Uncertainty::from_fit_value(&r.to_json(), &r.source)
    }

    /// From the fit document as a JSON value.
    pub fn from_fit_value(v: &Value, source: &str) -> Result<Uncertainty> {
        let o = Obj::new(v, source, "")?;
        let kind = o
            .opt_str("kind")?
            .ok_or_else(|| o.err("kind", "missing required key"))?
            .to_string();
        let params = Obj::new(
            o.map
                .get("params")
                .ok_or_else(|| o.err("params", "missing required key"))?,
            source,
            "params",
        )?;
        let names: Vec<String> = match o.map.get("param_order") {
            Some(Value::Array(a)) => a
                .iter()
                .enumerate()
                .map(|(i, n)| {
                    n.as_str().map(str::to_string).ok_or_else(|| {
                        o.err(&format!("param_order[{i}]"), "expected a parameter name")
                    })
                })
                .collect::<Result<_>>()?,
            Some(_) => return Err(o.err("param_order", "expected an array of names")),
            None => params.map.keys().cloned().collect(),
        };
        if names.is_empty() {
            return Err(o.err("params", "no estimate to sample"));
        }
        let mean = names
            .iter()
            .map(|n| params.f64(n))
            .collect::<Result<Vec<f64>>>()?;
        let n = names.len();
        let (cov, full) = match o.map.get("covariance") {
            Some(c) => {
                let rows = c.as_array().filter(|r| r.len() == n).ok_or_else(|| {
                    o.err("covariance", format!("expected {n} rows of {n} numbers"))
                })?;
                let mut m = vec![vec![0.0; n]; n];
                for (i, row) in rows.iter().enumerate() {
                    let row = row.as_array().filter(|r| r.len() == n).ok_or_else(|| {
                        o.err(&format!("covariance[{i}]"), format!("expected {n} numbers"))
                    })?;
                    for (j, x) in row.iter().enumerate() {
                        m[i][j] = x.as_f64().filter(|x| x.is_finite()).ok_or_else(|| {
                            o.err(
                                &format!("covariance[{i}][{j}]"),
                                format!("expected a finite number, found {x}"),
                            )
                        })?;
                    }
                }
                (m, true)
            }
            None => {
                let se = Obj::new(
                    o.map.get("stderr").ok_or_else(|| {
                        o.err("stderr", "missing required key (and no 'covariance')")
                    })?,
                    source,
                    "stderr",
                )?;
                let mut m = vec![vec![0.0; n]; n];
                for (i, name) in names.iter().enumerate() {
                    let s = se.f64_where(name, "finite and >= 0", |x| x >= 0.0)?;
                    m[i][i] = s * s;
                }
                (m, false)
            }
        };
        let axis = match o.map.get("axis").and_then(Value::as_str) {
            Some("x") => Some(Axis::X),
            Some("y") => Some(Axis::Y),
            Some("z") => Some(Axis::Z),
            _ => match o.map.get("component").and_then(Value::as_str) {
                Some("Ixx") => Some(Axis::X),
                Some("Iyy") => Some(Axis::Y),
                Some("Izz") => Some(Axis::Z),
                _ => None,
            },
        };
        if kind == "motor-step" && o.map.get("T_unit").and_then(Value::as_str) == Some("samples") {
            return Err(o.err(
                "T_unit",
                "the motor's time constant is in samples: fit with a time column (or --dt) for seconds",
            ));
        }
        let u = Uncertainty {
            kind,
            names,
            mean,
            cov,
            axis,
            full_covariance: full,
        };
        u.check().map_err(|e| Error::in_file(source, e))?;
        Ok(u)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Params;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn fit_json_maps_onto_the_vehicle() {
        let text = r#"{"kind":"torque-thrust","params":{"R_H":0.01},"stderr":{"R_H":0.001},"rmse":0.1,"n":10}"#;
        let u = Uncertainty::from_fit_json(text, "fit.json").unwrap();
        assert!(!u.full_covariance);
        assert!((u.cov[0][0] - 1e-6).abs() < 1e-18);
        let p = Params::preset("luukkonen-450").unwrap();
        let q = u.apply(&p, &[0.02]).unwrap();
        assert_eq!(q.r_h, Some(0.02));
        assert!((q.b - 0.02 * p.k).abs() < 1e-20);
        let e = Uncertainty::from_fit_json(
            r#"{"kind":"thrust-pwm","params":{"kHa":1,"kHb":0},"stderr":{"kHa":0,"kHb":0}}"#,
            "f.json",
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("thrust-pwm") && e.contains("thrust-speed"),
            "{e}"
        );
        let e = Uncertainty::from_fit_json(
            r#"{"kind":"thrust-speed","params":{"k":1},"covariance":[[1,2]]}"#,
            "f.json",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("'covariance[0]'"), "{e}");
        assert!(u.apply(&p, &[-0.01]).is_err());
    }
}
