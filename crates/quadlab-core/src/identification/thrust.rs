//! Thrust fits, per rotor.
//!
//! - `thrust-pwm`: f = kHa·T_pw + kHb, the straight line of the test-benches
//!   paper (eq. 18; kHa = 0.0099 N/µs, kHb = −10.8766 N on its vehicle). The
//!   line holds only where the rotor produces thrust, so rows with f ≤ 0,
//!   pwm ≤ 0, or a measured speed of 0 (motor not yet turning: the ESC's dead
//!   band, the load cell's zero) are left out.
//! - `thrust-pwm2`: f = c2·T_pw² + c1·T_pw + c0, the survey's quadratic
//!   alternative (Fig. 3), on the same rows; both reports carry the AIC/BIC
//!   comparison of the two.
//! - `thrust-speed`: f = k·ω² (test-benches eq. 17, the survey's k_T), on
//!   the rows where the rotor turns (ω > 0: a row at rest carries no
//!   information on k, only the load cell's zero). The variant with a linear
//!   term, f = k·ω² + k1·ω, is reported under `with_linear`.

use super::{linear_report, lsq, Base, Design, FitReport, Kind};
use crate::error::{Error, Result};
use crate::io::bench::BenchData;
use crate::json::num;
use serde_json::{Map, Value};

fn pwm_design(d: &BenchData, kind: Kind, base: Base) -> Result<Design> {
    let needs = ["pwm", "thrust"];
    let pwm = d.need("pwm", kind.name(), &needs)?;
    let thrust = d.need("thrust", kind.name(), &needs)?;
    let w = d.get("w").map(|s| &s.values);
    let per = d.rotors as f64;
    let rows: Vec<usize> = (0..d.rows())
        .filter(|&i| {
            thrust[i] > 0.0 && pwm[i] > 0.0 && w.is_none_or(|w| !(w[i].is_finite() && w[i] <= 0.0))
        })
        .collect();
    if rows.len() < base.columns(&[], "").0.len() + 1 {
        return Err(Error::in_file(
            &d.source,
            format!(
                "{}: too few rows with thrust > 0 and pwm > 0 (and the rotor turning): {} of {}, at least {} needed",
                kind.name(),
                rows.len(),
                d.rows(),
                base.columns(&[], "").0.len() + 1
            ),
        ));
    }
    Ok(Design {
        base,
        input_full: pwm.to_vec(),
        input_name: "pwm".into(),
        y: rows.iter().map(|&i| thrust[i] / per).collect(),
        rows,
        y_name: "thrust per rotor".into(),
        y_unit: "N".into(),
    })
}

fn pwm_units(d: &BenchData) -> (String, String, String) {
    let u = d.pwm_unit.unit();
    (format!("N/{u}"), format!("N/{u}²"), "N".into())
}

/// AIC/BIC of the line and the quadratic on the same rows.
fn compare(d: &BenchData) -> Option<(Value, String)> {
    let a = pwm_design(d, Kind::ThrustPwm, Base::Line).ok()?;
    let x = a.input();
    let mut m = Map::new();
    let mut text = String::from("compare on the same rows:");
    let mut best: Option<(&str, f64, f64)> = None;
    for (name, base) in [("thrust-pwm", Base::Line), ("thrust-pwm2", Base::Quad)] {
        let (cols, names) = base.columns(&x, "pwm");
        let refs: Vec<&str> = names.iter().map(String::as_str).collect();
        let Ok(f) = lsq::lsq(&cols, &refs, &a.y) else {
            continue;
        };
        let (aic, bic) = f.aic_bic();
        let mut e = Map::new();
        e.insert("aic".into(), num(aic));
        e.insert("bic".into(), num(bic));
        e.insert("rmse".into(), num(f.rmse()));
        m.insert(name.into(), Value::Object(e));
        text.push_str(&format!(
            "  {name}: AIC {:.2}, BIC {:.2}, RMSE {:.4e} N;",
            aic,
            bic,
            f.rmse()
        ));
        best = match best {
            Some((n, ba, bb)) => Some(if aic < ba {
                (name, aic, bic)
            } else {
                (n, ba, bb)
            }),
            None => Some((name, aic, bic)),
        };
        if let Some((bn, _, _)) = best {
            m.insert("preferred_by_aic".into(), Value::String(bn.into()));
        }
    }
    if m.len() < 3 {
        return None;
    }
    // BIC preference separately.
    let bic_of = |k: &str| {
        m.get(k)
            .and_then(|v| v["bic"].as_f64())
            .unwrap_or(f64::INFINITY)
    };
    let by_bic = if bic_of("thrust-pwm2") < bic_of("thrust-pwm") {
        "thrust-pwm2"
    } else {
        "thrust-pwm"
    };
    m.insert("preferred_by_bic".into(), Value::String(by_bic.into()));
    text.push_str(&format!(
        " preferred: {} by AIC, {by_bic} by BIC",
        m["preferred_by_aic"].as_str().unwrap_or("?")
    ));
    Some((Value::Object(m), text))
}

/// `thrust-pwm`: f = kHa·pwm + kHb.
pub fn thrust_pwm(d: &BenchData) -> Result<FitReport> {
    let design = pwm_design(d, Kind::ThrustPwm, Base::Line)?;
    let (u1, _, u0) = pwm_units(d);
    let mut r = linear_report(Kind::ThrustPwm, d, design, &[("kHa", u1), ("kHb", u0)])?;
    finish_pwm(d, &mut r);
    let (a, b) = (r.value("kHa"), r.value("kHb"));
    if a > 0.0 {
        r.extra.insert("pwm_at_zero_thrust".into(), num(-b / a));
    }
    Ok(r)
}

/// `thrust-pwm2`: f = c2·pwm² + c1·pwm + c0.
pub fn thrust_pwm2(d: &BenchData) -> Result<FitReport> {
    let design = pwm_design(d, Kind::ThrustPwm2, Base::Quad)?;
    let (u1, u2, u0) = pwm_units(d);
    let mut r = linear_report(
        Kind::ThrustPwm2,
        d,
        design,
        &[("c2", u2), ("c1", u1), ("c0", u0)],
    )?;
    finish_pwm(d, &mut r);
    Ok(r)
}

fn finish_pwm(d: &BenchData, r: &mut FitReport) {
    if let Some((v, text)) = compare(d) {
        r.extra.insert("compare".into(), v);
        r.text_extra.push(text);
    }
    r.extra
        .insert("pwm_unit".into(), Value::String(d.pwm_unit.unit().into()));
    if d.pwm_unit == crate::io::bench::PwmUnit::Counts {
        r.notes.push(
            "pwm is the Crazyflie's 16-bit motor command (0..65535), not a pulse width: the coefficients are per count".into(),
        );
    }
}

/// The rows where the rotor turns and thrust is measured, per rotor.
pub(crate) fn speed_design(d: &BenchData, kind: Kind, yname: &str, base: Base) -> Result<Design> {
    let needs = ["w", yname];
    let w = d.need("w", kind.name(), &needs)?;
    let y = d.need(yname, kind.name(), &needs)?;
    let per = d.rotors as f64;
    let rows: Vec<usize> = (0..d.rows()).filter(|&i| w[i] > 0.0).collect();
    let p = base.columns(&[], "").0.len();
    if rows.len() < p + 1 {
        return Err(Error::in_file(
            &d.source,
            format!(
                "{}: too few rows with the rotor turning (w > 0): {} of {}, at least {} needed",
                kind.name(),
                rows.len(),
                d.rows(),
                p + 1
            ),
        ));
    }
    let (sign, _) = torque_sign(y, &rows, yname);
    Ok(Design {
        base,
        input_full: w.to_vec(),
        input_name: "w".into(),
        y: rows.iter().map(|&i| sign * y[i] / per).collect(),
        rows,
        y_name: format!("{yname} per rotor"),
        y_unit: if yname == "torque" {
            "N·m".into()
        } else {
            "N".into()
        },
    })
}

/// Torque is signed by the direction of rotation; a file whose torque is
/// negative overall is fitted by magnitude (factor −1). Thrust keeps its sign.
pub(crate) fn torque_sign(y: &[f64], rows: &[usize], name: &str) -> (f64, bool) {
    if name != "torque" {
        return (1.0, false);
    }
    let s: f64 = rows.iter().map(|&i| y[i]).sum();
    if s < 0.0 {
        (-1.0, true)
    } else {
        (1.0, false)
    }
}

/// `thrust-speed`: f = k·ω², with the variant f = k·ω² + k1·ω in `with_linear`.
pub fn thrust_speed(d: &BenchData) -> Result<FitReport> {
    let design = speed_design(d, Kind::ThrustSpeed, "thrust", Base::Square)?;
    let x = design.input();
    let y = design.y.clone();
    let mut r = linear_report(Kind::ThrustSpeed, d, design, &[("k", "N·s²".into())])?;
    let w2: Vec<f64> = x.iter().map(|w| w * w).collect();
    if let Ok(f) = lsq::lsq(&[w2, x.clone()], &["w²", "w"], &y) {
        let (aic, bic) = f.aic_bic();
        let mut m = Map::new();
        let mut p = Map::new();
        let mut se = Map::new();
        let mut ci = Map::new();
        for (j, name) in ["k", "k1"].iter().enumerate() {
            p.insert((*name).into(), num(f.beta[j]));
            se.insert((*name).into(), num(f.se[j]));
            let (lo, hi) = f.ci95(j);
            ci.insert((*name).into(), crate::json::nums(&[lo, hi]));
        }
        m.insert("model".into(), Value::String("f = k·ω² + k1·ω".into()));
        m.insert("params".into(), Value::Object(p));
        m.insert("stderr".into(), Value::Object(se));
        m.insert("ci95".into(), Value::Object(ci));
        m.insert("rmse".into(), num(f.rmse()));
        m.insert("r2".into(), num(f.r2()));
        m.insert("aic".into(), num(aic));
        m.insert("bic".into(), num(bic));
        r.text_extra.push(format!(
            "with a linear term f = k·ω² + k1·ω: k = {} ± {} N·s², k1 = {} ± {} N·s, RMSE {} N, AIC {:.2} (vs {:.2}), BIC {:.2} (vs {:.2})",
            super::sig(f.beta[0]),
            super::sig(f.se[0]),
            super::sig(f.beta[1]),
            super::sig(f.se[1]),
            super::sig(f.rmse()),
            aic,
            r.aic,
            bic,
            r.bic
        ));
        r.extra.insert("with_linear".into(), Value::Object(m));
    }
    Ok(r)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::bench::{BenchData, G0};
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    fn rcb(name: &str) -> BenchData {
        let text = match name {
            "a1_7" => {
                include_str!("../../../../tests/data/bench/rcbenchmark-strawson2018/a1_7.csv")
            }
            _ => include_str!("../../../../tests/data/bench/rcbenchmark-strawson2018/a1_11.csv"),
        };
        BenchData::parse(text, name).unwrap()
    }

    #[test]
    fn paper_line_recovered_exactly_from_its_own_numbers() {
        // The test-benches paper's line, where it gives thrust (F > 0).
        let mut text = String::from("pwm,thrust\n");
        for i in 0..30 {
            let u = 1110.0 + 20.0 * i as f64;
            text.push_str(&format!("{u},{}\n", 0.0099 * u - 10.8766));
        }
        let d = BenchData::parse(&text, "paper").unwrap();
        let r = thrust_pwm(&d).unwrap();
        assert!((r.value("kHa") - 0.0099).abs() < 1e-12);
        assert!((r.value("kHb") + 10.8766).abs() < 1e-9);
        // The same numbers as a Flight Stand export in gf.
        let mut gf = String::from("ESC signal (µs),Thrust (gf)\n");
        for i in 0..30 {
            let u = 1110.0 + 20.0 * i as f64;
            gf.push_str(&format!("{u},{}\n", (0.0099 * u - 10.8766) / G0 * 1000.0));
        }
        let r = thrust_pwm(&BenchData::parse(&gf, "gf").unwrap()).unwrap();
        assert!(
            (r.value("kHa") - 0.0099).abs() < 1e-12,
            "{}",
            r.value("kHa")
        );
    }

    #[test]
    fn real_rcbenchmark_thrust_fits() {
        let d = rcb("a1_7");
        let r = thrust_speed(&d).unwrap();
        // 5-inch propellers: k of order 1e-6 N·s² (0.3e-6..5e-6).
        let k = r.value("k");
        assert!((3e-7..5e-6).contains(&k), "k = {k}");
        assert!(r.r2 > 0.99, "R² {}", r.r2);
        assert_eq!(r.n, 10, "the row at rest (0 RPM) is left out");
        let line = thrust_pwm(&d).unwrap();
        assert!(line.value("kHa") > 0.0 && line.value("kHb") < 0.0);
        let quad = thrust_pwm2(&d).unwrap();
        // Thrust grows faster than linearly with the signal: the quadratic
        // wins by AIC on this propeller.
        assert!(quad.value("c2") > 0.0);
        assert_eq!(quad.extra["compare"]["preferred_by_aic"], "thrust-pwm2");
        assert!(quad.aic < line.aic);
    }

    #[test]
    fn needs_thrust_says_what_it_found() {
        let d = BenchData::parse("pwm,w\n1000,1\n1100,2\n", "x.csv").unwrap();
        let e = thrust_pwm(&d).unwrap_err().to_string();
        assert!(
            e.contains("x.csv: thrust-pwm needs pwm (µs), thrust"),
            "{e}"
        );
        assert!(e.contains("columns found: pwm, w"), "{e}");
        let d = BenchData::parse("pwm,thrust\n1000,0\n1100,1\n", "y.csv").unwrap();
        let e = thrust_pwm(&d).unwrap_err().to_string();
        assert!(
            e.contains("too few rows with thrust > 0") && e.contains("1 of 2"),
            "{e}"
        );
        let _ = rcb("a1_11");
    }
}
