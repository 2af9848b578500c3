//! Torque fits, per rotor.
//!
//! - `torque-thrust`: τ = R_H·f (test-benches paper eq. 20: τ ≈ (k_D/k_T)·F),
//!   a line through the origin on the rows with thrust > 0. The paper finds
//!   R_H = 0.0185 m.
//! - `torque-speed`: τ = b·ω² (test-benches eq. 19, the contract's b), on
//!   the rows where the rotor turns.
//!
//! A bench's torque sign follows the direction of rotation; a file whose
//! torque is negative overall is fitted by its magnitude, and says so.

use super::thrust::{speed_design, torque_sign};
use super::{linear_report, Base, Design, FitReport, Kind};
use crate::error::{Error, Result};
use crate::io::bench::BenchData;

fn sign_note(d: &BenchData, r: &mut FitReport, rows: &[usize]) {
    if let Some(t) = d.get("torque") {
        if torque_sign(&t.values, rows, "torque").1 {
            r.notes.push(format!(
                "'{}' is negative (the rotor turns the other way): its magnitude is fitted",
                t.column
            ));
        }
    }
}

/// `torque-thrust`: τ = R_H·f.
pub fn torque_thrust(d: &BenchData) -> Result<FitReport> {
    let kind = Kind::TorqueThrust;
    let needs = ["thrust", "torque"];
    let f = d.need("thrust", kind.name(), &needs)?;
    let tau = d.need("torque", kind.name(), &needs)?;
    let per = d.rotors as f64;
    let rows: Vec<usize> = (0..d.rows()).filter(|&i| f[i] > 0.0).collect();
    if rows.len() < 2 {
        return Err(Error::in_file(
            &d.source,
            format!(
                "torque-thrust: too few rows with thrust > 0: {} of {}, at least 2 needed",
                rows.len(),
                d.rows()
            ),
        ));
    }
    let (sign, _) = torque_sign(tau, &rows, "torque");
    let design = Design {
        base: Base::Through,
        input_full: f.iter().map(|v| v / per).collect(),
        input_name: "f".into(),
        y: rows.iter().map(|&i| sign * tau[i] / per).collect(),
        rows: rows.clone(),
        y_name: "torque per rotor".into(),
        y_unit: "N·m".into(),
    };
    let mut r = linear_report(kind, d, design, &[("R_H", "m".into())])?;
    sign_note(d, &mut r, &rows);
    Ok(r)
}

/// `torque-speed`: τ = b·ω².
pub fn torque_speed(d: &BenchData) -> Result<FitReport> {
    let design = speed_design(d, Kind::TorqueSpeed, "torque", Base::Square)?;
    let rows = design.rows.clone();
    let mut r = linear_report(Kind::TorqueSpeed, d, design, &[("b", "N·m·s²".into())])?;
    sign_note(d, &mut r, &rows);
    Ok(r)
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn paper_ratio_recovered_and_sign_handled() {
        // R_H = 0.0185 m (test-benches paper), thrust 0.5..8 N, CW rotor.
        let mut text = String::from("# rotors: 2\nthrust,torque,w\n");
        for i in 0..20 {
            let f = 0.5 + 0.4 * i as f64;
            let w = (f / 2.0 / 1.18e-5_f64).sqrt();
            text.push_str(&format!("{f},{},{w}\n", -0.0185 * f));
        }
        let d = BenchData::parse(&text, "rh.csv").unwrap();
        let r = torque_thrust(&d).unwrap();
        assert!(
            (r.value("R_H") - 0.0185).abs() < 1e-12,
            "{}",
            r.value("R_H")
        );
        assert!(r.notes.iter().any(|n| n.contains("magnitude")));
        // b = R_H·k per rotor; the file's two rotors share the cell.
        let s = torque_speed(&d).unwrap();
        assert!(
            (s.value("b") - 0.0185 * 1.18e-5).abs() < 1e-15,
            "{}",
            s.value("b")
        );
        let e = torque_thrust(&BenchData::parse("thrust\n1\n2\n", "n.csv").unwrap())
            .unwrap_err()
            .to_string();
        assert!(e.contains("missing: torque (N·m)"), "{e}");
    }
}
