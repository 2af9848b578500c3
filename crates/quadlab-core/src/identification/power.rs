//! Power: the power method for the drag coefficient, the motor constants,
//! and hover power and flight time from momentum theory.
//!
//! `drag-power` (survey eqs. 19–20): the shaft power of a rotor is
//! P_out = D·ω = k_D·ω³, and P_out = η·V·I with the electrical-to-shaft
//! efficiency η (the survey takes about 75 %). k_D is fitted through the
//! origin against ω³ on the rows where the rotor turns; it is the
//! contract's b (τ = b·ω²). Its standard error is conditional on η.
//!
//! `motor-constants`: the DC motor of the PID-simulation paper,
//! V = R·I + k_e·ω and τ = k_t·(I − I0), with k_t = k_e = 1/Kv in SI units
//! (Kv in (rad/s)/V; the hobby figure is Kv·30/π RPM/V). The first equation
//! is fitted by least squares in (R, k_e) on rows where the motor's own
//! voltage and current are known:
//! - with a `duty` column (fraction of the supply the controller applies):
//!   V_m = duty·V, I_m = I/duty (an ideal, lossless converter);
//! - without one, behind an ESC (a `pwm` column): only at full throttle,
//!   the rows at the file's largest signal, where V_m = V and I_m = I. One
//!   file gives one such operating point, so several files of the same motor
//!   (other propellers, other batteries) are fitted together;
//! - with no `pwm` column (or `# esc: none`): every row, the supply being
//!   wired to the motor.
//!
//! Battery current measured while the rotor is at rest (the ESC's own
//! draw) is subtracted first when an ESC is present. I0 then follows from
//! the torque balance k_t·(I_m − I0) = b·ω²: with R and k_e known, each
//! row's duty is the root of d²·V − k_e·ω·d − R·I = 0, I_m = I/d, and
//! I_m = I0 + c_f·ω² is fitted with one I0 shared by all files and one c_f
//! per file (b_f = c_f·k_t is that propeller's drag coefficient, a check on
//! `drag-power`). I0's standard error is conditional on R and Kv.
//!
//! `power` (momentum theory, PID-simulation paper): a rotor of disc area
//! A = π·D²/4 lifting f in hover induces v_h = sqrt(f/(2ρA)) and needs the
//! ideal power P_ideal = f·v_h = f^{3/2}/sqrt(2ρA). The electrical power is
//! fitted as P = c·f^{3/2} + P0 (P0: what the ESC and motor draw at no
//! lift); with a vehicle mass the report gives the hover thrust per rotor
//! f_h = m·g/n, v_h, P_ideal, the electrical power at hover (with its 95 %
//! interval), the overall figure of merit P_ideal/P_elec, the rotor speed at
//! hover sqrt(f_h/k) when the file has speeds, and with a battery energy E
//! the flight time usable·E/(n·P_elec).

use super::stats::t95;
use super::thrust::thrust_speed;
use super::{linear_report, lsq, sig, Base, Design, Estimate, FitReport, HoverOptions, Kind};
use crate::error::{Error, Result};
use crate::io::bench::BenchData;
use crate::json::num;
use serde_json::{Map, Value};

/// Electrical power per row (W): the `power` column, else voltage·current.
fn electrical_power(d: &BenchData, what: &str) -> Result<Vec<f64>> {
    if d.has("power") {
        return Ok(d.need("power", what, &["power"])?.to_vec());
    }
    if d.has("voltage") && d.has("current") {
        let v = d.need("voltage", what, &["voltage", "current"])?;
        let i = d.need("current", what, &["voltage", "current"])?;
        return Ok(v.iter().zip(i).map(|(v, i)| v * i).collect());
    }
    Err(d.missing(
        &format!("{what} (power, or voltage and current)"),
        &["power", "voltage", "current"],
    ))
}

/// `drag-power`: k_D·ω³ = η·V·I.
pub fn drag_power(d: &BenchData, eta: f64) -> Result<FitReport> {
    let kind = Kind::DragPower;
    if !(eta > 0.0 && eta <= 1.0) {
        return Err(Error::msg(format!(
            "drag-power: η must be in (0, 1], found {eta}"
        )));
    }
    let w = d.need("w", kind.name(), &["w", "power"])?;
    let p = electrical_power(d, kind.name())?;
    let per = d.rotors as f64;
    let rows: Vec<usize> = (0..d.rows())
        .filter(|&i| w[i] > 0.0 && p[i] > 0.0)
        .collect();
    if rows.len() < 2 {
        return Err(Error::in_file(
            &d.source,
            format!(
                "drag-power: too few rows with the rotor turning and power > 0: {} of {}",
                rows.len(),
                d.rows()
            ),
        ));
    }
    let design = Design {
        base: Base::Cube,
        input_full: w.to_vec(),
        input_name: "w".into(),
        y: rows.iter().map(|&i| eta * p[i] / per).collect(),
        rows,
        y_name: "η·electrical power per rotor".into(),
        y_unit: "W".into(),
    };
    let mut r = linear_report(kind, d, design, &[("k_D", "N·m·s²".into())])?;
    r.extra.insert("eta".into(), num(eta));
    r.notes.push(format!(
        "η = {eta} assumed (survey: about 0.75); k_D scales as η and its standard error excludes η's uncertainty"
    ));
    Ok(r)
}

/// How a file's motor voltage and current are known.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Mode {
    Duty,
    FullThrottle,
    Direct,
}

struct MotorRows {
    file: usize,
    row: usize,
    v: f64,
    i: f64,
    w: f64,
}

/// How a file gives the motor's own voltage and current (module notes):
/// its mode, and the ESC's idle current subtracted (A, per rotor).
type FileMode = (Mode, f64);

/// The stage-1 rows of file `fi` (V_m, I_m, ω where the motor's own voltage
/// and current are known) pushed onto `rows`; returns the file's mode.
fn motor_rows(
    fi: usize,
    d: &BenchData,
    rows: &mut Vec<MotorRows>,
    notes: &mut Vec<String>,
) -> Result<FileMode> {
    let what = Kind::MotorConstants.name();
    let needs = ["voltage", "current", "w"];
    let v = d.need("voltage", what, &needs)?;
    let i = d.need("current", what, &needs)?;
    let w = d.need("w", what, &needs)?;
    let per = d.rotors as f64;
    let mode = if d.has("duty") {
        Mode::Duty
    } else if d.has("pwm") && d.meta("esc") != Some("none") {
        Mode::FullThrottle
    } else {
        Mode::Direct
    };
    let duty = if mode == Mode::Duty {
        Some(d.need("duty", what, &["duty"])?)
    } else {
        None
    };
    let idle: Vec<f64> = (0..d.rows())
        .filter(|&r| w[r] == 0.0 && i[r] > 0.0)
        .map(|r| i[r] / per)
        .collect();
    let i_idle = if mode == Mode::FullThrottle && !idle.is_empty() {
        idle.iter().sum::<f64>() / idle.len() as f64
    } else {
        0.0
    };
    let mut push = |row: usize, v: f64, i: f64| {
        rows.push(MotorRows {
            file: fi,
            row,
            v,
            i,
            w: w[row],
        })
    };
    match mode {
        Mode::Duty => {
            let duty = duty.unwrap_or(&[]);
            for r in 0..d.rows() {
                let du = duty.get(r).copied().unwrap_or(f64::NAN);
                if du > 0.05 && du <= 1.0 + 1e-9 && i[r] > 0.0 {
                    push(r, du * v[r], i[r] / per / du);
                }
            }
        }
        Mode::Direct => {
            for r in 0..d.rows() {
                if i[r] > 0.0 && w[r] >= 0.0 {
                    push(r, v[r], i[r] / per);
                }
            }
        }
        Mode::FullThrottle => {
            let pwm = d.need("pwm", what, &["pwm"])?;
            let top = pwm.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let mut taken = 0;
            for r in 0..d.rows() {
                if pwm[r] >= top - 1e-9 * top.abs() && w[r] > 0.0 && i[r] / per > i_idle {
                    push(r, v[r], i[r] / per - i_idle);
                    taken += 1;
                }
            }
            if taken > 0 {
                notes.push(format!(
                    "{}: behind an ESC, the motor's voltage is known at full throttle only: {taken} row(s) at {top} µs{}",
                    d.source,
                    if i_idle > 0.0 { format!(", ESC idle current {i_idle:.3} A subtracted") } else { String::new() }
                ));
            }
        }
    }
    Ok((mode, i_idle))
}

/// Stage 1: V_m = R·I_m + k_e·ω by least squares; an error with fewer than
/// three rows (with a hint behind an ESC).
fn voltage_fit(rows: &[MotorRows], modes: &[FileMode]) -> Result<lsq::LinFit> {
    let what = Kind::MotorConstants.name();
    let n1 = rows.len();
    if n1 < 3 {
        let hint = if modes.iter().any(|(m, _)| *m == Mode::FullThrottle) {
            "; behind an ESC only the rows at full throttle show the motor's own voltage, so give several \
             files of the same motor (other propellers or batteries), or a 'duty' column"
        } else {
            ""
        };
        return Err(Error::msg(format!(
            "{what}: too few rows with the motor's voltage and current known: {n1}, at least 3 needed{hint}"
        )));
    }
    let ci: Vec<f64> = rows.iter().map(|r| r.i).collect();
    let cw: Vec<f64> = rows.iter().map(|r| r.w).collect();
    let y: Vec<f64> = rows.iter().map(|r| r.v).collect();
    let f1 = lsq::lsq(&[ci, cw], &["current", "w"], &y)
        .map_err(|e| Error::msg(format!("{what}: {e}")))?;
    let ke = f1.beta[1];
    if !super::positive(ke) {
        return Err(Error::msg(format!(
            "{what}: the back-EMF constant comes out {ke:.4e} V·s/rad (not positive): the rows do not follow V = R·I + ω/Kv"
        )));
    }
    Ok(f1)
}

/// Kv = 1/k_e with its standard error se(k_e)/k_e² and the interval
/// mapped through 1/k_e.
fn kv_of(f1: &lsq::LinFit) -> Estimate {
    let ke = f1.beta[1];
    let kv = 1.0 / ke;
    let (ke_lo, ke_hi) = f1.ci95(1);
    Estimate {
        name: "Kv".into(),
        value: kv,
        stderr: f1.se[1] / (ke * ke),
        ci95: if ke_lo > 0.0 {
            (1.0 / ke_hi, 1.0 / ke_lo)
        } else {
            (1.0 / ke_hi, f64::INFINITY)
        },
        unit: "(rad/s)/V".into(),
    }
}

/// Stage 2: I0 from I_m = I0 + c_f·ω² on every spinning row, one I0 shared
/// by all files and one c_f per file; each row's duty from R and k_e
/// behind an ESC. Returns the fit and the file of each c_f column.
fn no_load_fit(
    files: &[BenchData],
    modes: &[FileMode],
    (r_ohm, ke): (f64, f64),
) -> Result<(lsq::LinFit, Vec<usize>)> {
    let mut ones = Vec::new();
    let mut per_cols: Vec<Vec<f64>> = vec![Vec::new(); files.len()];
    let mut y2 = Vec::new();
    for (fi, d) in files.iter().enumerate() {
        let (mode, i_idle) = modes[fi];
        let (Some(v), Some(i), Some(w)) = (d.get("voltage"), d.get("current"), d.get("w")) else {
            continue;
        };
        let per = d.rotors as f64;
        let duty = d.get("duty").map(|s| &s.values);
        for r in 0..d.rows() {
            let (vv, ii, ww) = (v.values[r], i.values[r] / per - i_idle, w.values[r]);
            if !(ww > 0.0 && ii > 0.0 && vv > 0.0) {
                continue;
            }
            let im = match mode {
                Mode::Direct => ii,
                Mode::Duty => match duty.map(|d| d[r]) {
                    Some(du) if du > 0.05 => ii / du,
                    _ => continue,
                },
                Mode::FullThrottle => {
                    let disc = ke * ke * ww * ww + 4.0 * vv * r_ohm.max(0.0) * ii;
                    let du = ((ke * ww + disc.sqrt()) / (2.0 * vv)).min(1.0);
                    if !super::positive(du) {
                        continue;
                    }
                    ii / du
                }
            };
            ones.push(1.0);
            for (fj, col) in per_cols.iter_mut().enumerate() {
                col.push(if fj == fi { ww * ww } else { 0.0 });
            }
            y2.push(im);
        }
    }
    let mut cols = vec![ones];
    let mut names = vec!["1".to_string()];
    let mut file_of_col = Vec::new();
    for (fi, c) in per_cols.into_iter().enumerate() {
        if c.iter().any(|v| *v != 0.0) {
            cols.push(c);
            names.push(format!("w² of {}", files[fi].source));
            file_of_col.push(fi);
        }
    }
    let refs: Vec<&str> = names.iter().map(String::as_str).collect();
    let f2 = lsq::lsq(&cols, &refs, &y2).map_err(|e| {
        Error::msg(format!(
            "{}: no-load current: {e}",
            Kind::MotorConstants.name()
        ))
    })?;
    Ok((f2, file_of_col))
}

/// The JSON's extra keys and the table's extra lines of `motor-constants`:
/// Kv in RPM/V, k_e, the voltage rows (up to 500) and the no-load current
/// fit with each file's drag coefficient b_f = c_f·k_t.
fn motor_extra(
    files: &[BenchData],
    rows: &[MotorRows],
    (f1, kv): (&lsq::LinFit, &Estimate),
    (f2, file_of_col): (&lsq::LinFit, &[usize]),
) -> (Map<String, Value>, Vec<String>) {
    let ke = f1.beta[1];
    let mut b_files = Map::new();
    for (j, fi) in file_of_col.iter().enumerate() {
        b_files.insert(files[*fi].source.clone(), num(f2.beta[j + 1] * ke));
    }
    let rpm = 30.0 / std::f64::consts::PI;
    let (kv, kv_ci) = (kv.value, kv.ci95);
    let mut extra = Map::new();
    extra.insert("Kv_rpm_per_V".into(), num(kv * rpm));
    extra.insert(
        "Kv_rpm_per_V_ci95".into(),
        crate::json::nums(&[kv_ci.0 * rpm, kv_ci.1 * rpm]),
    );
    extra.insert("ke".into(), num(ke));
    extra.insert("files".into(), Value::from(files.len()));
    if rows.len() <= 500 {
        let list = rows
            .iter()
            .zip(&f1.residuals)
            .map(|(r, e)| {
                let mut o = Map::new();
                o.insert("file".into(), Value::String(files[r.file].source.clone()));
                o.insert("line".into(), Value::from(files[r.file].line(r.row)));
                o.insert("V".into(), num(r.v));
                o.insert("I".into(), num(r.i));
                o.insert("w".into(), num(r.w));
                o.insert("residual".into(), num(*e));
                Value::Object(o)
            })
            .collect();
        extra.insert("voltage_rows".into(), Value::Array(list));
    }
    let mut cur = Map::new();
    cur.insert("rmse".into(), num(f2.rmse()));
    cur.insert("n".into(), Value::from(f2.n));
    cur.insert("b_per_file".into(), Value::Object(b_files.clone()));
    extra.insert("current_fit".into(), Value::Object(cur));
    let mut text_extra = vec![format!(
        "Kv = {} RPM/V (95 % [{}, {}]); no-load current fit: RMSE {} A on {} rows",
        sig(kv * rpm),
        sig(kv_ci.0 * rpm),
        sig(kv_ci.1 * rpm),
        sig(f2.rmse()),
        f2.n
    )];
    for (f, b) in &b_files {
        text_extra.push(format!(
            "  drag from the motor model, {f}: b = {} N·m·s²",
            sig(b.as_f64().unwrap_or(f64::NAN))
        ));
    }
    (extra, text_extra)
}

/// `motor-constants`: Kv, R and I0 from one or several files of one motor.
pub fn motor_constants(files: &[BenchData]) -> Result<FitReport> {
    let kind = Kind::MotorConstants;
    let mut stage1: Vec<MotorRows> = Vec::new();
    let mut notes = Vec::new();
    let modes = files
        .iter()
        .enumerate()
        .map(|(fi, d)| motor_rows(fi, d, &mut stage1, &mut notes))
        .collect::<Result<Vec<FileMode>>>()?;
    let f1 = voltage_fit(&stage1, &modes)?;
    let (r_ohm, ke) = (f1.beta[0], f1.beta[1]);
    let kv = kv_of(&f1);
    let (f2, file_of_col) = no_load_fit(files, &modes, (r_ohm, ke))?;
    let (extra, text_extra) = motor_extra(files, &stage1, (&f1, &kv), (&f2, &file_of_col));
    let (aic, bic) = f1.aic_bic();
    let params = vec![
        kv,
        Estimate {
            name: "R".into(),
            value: r_ohm,
            stderr: f1.se[0],
            ci95: f1.ci95(0),
            unit: "Ω".into(),
        },
        Estimate {
            name: "I0".into(),
            value: f2.beta[0],
            stderr: f2.se[0],
            ci95: f2.ci95(0),
            unit: "A".into(),
        },
    ];
    notes.push(format!(
        "I0's interval is conditional on R and Kv (t = {:.3} with {} degrees of freedom for Kv and R)",
        t95(f1.dof()),
        f1.dof()
    ));
    Ok(FitReport {
        kind,
        source: files
            .iter()
            .map(|d| d.source.as_str())
            .collect::<Vec<_>>()
            .join(", "),
        format: files.first().map_or("", |d| d.format.name()).into(),
        model: kind.model().into(),
        params,
        rmse: f1.rmse(),
        r2: f1.r2(),
        n: f1.n,
        dof: f1.dof(),
        aic,
        bic,
        residuals: f1.residuals.clone(),
        fitted: f1.fitted.clone(),
        rows: stage1.iter().map(|r| r.row).collect(),
        y_name: "motor voltage".into(),
        y_unit: "V".into(),
        notes,
        axis: None,
        covariance: None,
        extra,
        text_extra,
        design: None,
    })
}

/// `power`: P_elec = c·f^{3/2} + P0 per rotor, with the hover report.
pub fn power(d: &BenchData, hover: &HoverOptions) -> Result<FitReport> {
    let kind = Kind::Power;
    let f = d.need("thrust", kind.name(), &["thrust", "power"])?;
    let p = electrical_power(d, kind.name())?;
    let w = d.get("w").map(|s| &s.values);
    let per = d.rotors as f64;
    let rows: Vec<usize> = (0..d.rows())
        .filter(|&i| {
            f[i] > 0.0 && p[i] > 0.0 && w.is_none_or(|w| !(w[i].is_finite() && w[i] <= 0.0))
        })
        .collect();
    if rows.len() < 3 {
        return Err(Error::in_file(
            &d.source,
            format!(
                "power: too few rows with thrust > 0 and power > 0: {} of {}, at least 3 needed",
                rows.len(),
                d.rows()
            ),
        ));
    }
    let design = Design {
        base: Base::Pow15Offset,
        input_full: f.iter().map(|v| v / per).collect(),
        input_name: "f".into(),
        y: rows.iter().map(|&i| p[i] / per).collect(),
        rows: rows.clone(),
        y_name: "electrical power per rotor".into(),
        y_unit: "W".into(),
    };
    let fmax = rows.iter().map(|&i| f[i] / per).fold(0.0, f64::max);
    let vmean = d.get("voltage").map(|v| {
        let s: Vec<f64> = rows
            .iter()
            .map(|&i| v.values[i])
            .filter(|x| x.is_finite())
            .collect();
        s.iter().sum::<f64>() / s.len().max(1) as f64
    });
    let mut r = linear_report(
        kind,
        d,
        design.clone(),
        &[("c", "W/N^1.5".into()), ("P0", "W".into())],
    )?;
    // Covariance for the hover interval: refit (cheap) to get it.
    let x = design.input();
    let (cols, names) = design.base.columns(&x, "f");
    let refs: Vec<&str> = names.iter().map(String::as_str).collect();
    let fit = lsq::lsq(&cols, &refs, &design.y)?;
    if let Some(d_prop) = hover.prop_diameter {
        let area = std::f64::consts::PI * d_prop * d_prop / 4.0;
        let fm = 1.0 / (fit.beta[0] * (2.0 * hover.rho * area).sqrt());
        r.extra.insert("figure_of_merit_asymptotic".into(), num(fm));
        r.text_extra.push(format!(
            "overall figure of merit at high thrust (ideal/electrical) 1/(c·sqrt(2ρA)) = {:.3} (D = {d_prop} m, ρ = {})",
            fm, hover.rho
        ));
    }
    match hover.mass {
        Some(mass) => hover_report(d, hover, mass, (&fit, fmax, vmean), &mut r)?,
        None => r.text_extra.push(
            "(give the vehicle's mass, and its propeller diameter and battery, for the hover report)"
                .into(),
        ),
    }
    Ok(r)
}

/// The hover report of `power` into `r`: the hover thrust per rotor
/// f_h = m·g/n, the electrical power there with its 95 % interval (from the
/// fit's covariance), momentum theory's induced velocity and ideal power
/// with the propeller's diameter, the rotor speed sqrt(f_h/k) when the file
/// has speeds, the battery current at the bench's mean voltage (`vmean`)
/// and the flight time with a battery; a note when f_h is beyond the
/// largest thrust measured (`fmax`).
fn hover_report(
    d: &BenchData,
    hover: &HoverOptions,
    mass: f64,
    (fit, fmax, vmean): (&lsq::LinFit, f64, Option<f64>),
    r: &mut FitReport,
) -> Result<()> {
    if !super::positive(mass) || hover.rotors == 0 {
        return Err(Error::msg(
            "power: the vehicle mass must be > 0 and rotors >= 1",
        ));
    }
    let mut hv = Map::new();
    let n_rot = hover.rotors as f64;
    let fh = mass * hover.g / n_rot;
    let g = [fh.powf(1.5), 1.0];
    let ph = fit.beta[0] * g[0] + fit.beta[1];
    let var = g[0] * g[0] * fit.cov[(0, 0)]
        + 2.0 * g[0] * g[1] * fit.cov[(0, 1)]
        + g[1] * g[1] * fit.cov[(1, 1)];
    let se = var.max(0.0).sqrt();
    let h = t95(fit.dof()) * se;
    hv.insert("thrust_per_rotor".into(), num(fh));
    hv.insert("electrical_power_per_rotor".into(), num(ph));
    hv.insert(
        "electrical_power_per_rotor_ci95".into(),
        crate::json::nums(&[ph - h, ph + h]),
    );
    hv.insert("electrical_power".into(), num(n_rot * ph));
    let mut lines = vec![format!(
        "hover of {mass} kg on {} rotors: f_h = {} N per rotor, electrical power {} W per rotor (95 % [{}, {}]), {} W in all",
        hover.rotors,
        sig(fh),
        sig(ph),
        sig(ph - h),
        sig(ph + h),
        sig(n_rot * ph)
    )];
    if fh > fmax {
        r.notes.push(format!(
            "hover thrust {} N per rotor is beyond the largest measured {} N: extrapolated",
            sig(fh),
            sig(fmax)
        ));
    }
    if let Some(d_prop) = hover.prop_diameter {
        let area = std::f64::consts::PI * d_prop * d_prop / 4.0;
        let vh = (fh / (2.0 * hover.rho * area)).sqrt();
        let pid = fh * vh;
        hv.insert("induced_velocity".into(), num(vh));
        hv.insert("ideal_power_per_rotor".into(), num(pid));
        hv.insert("ideal_power".into(), num(n_rot * pid));
        hv.insert("figure_of_merit_overall".into(), num(pid / ph));
        lines.push(format!(
            "  momentum theory: v_h = sqrt(f/(2ρA)) = {} m/s, ideal power {} W per rotor ({} W in all); ideal/electrical = {:.3}",
            sig(vh),
            sig(pid),
            sig(n_rot * pid),
            pid / ph
        ));
    }
    if d.has("w") {
        if let Ok(ts) = thrust_speed(d) {
            let k = ts.value("k");
            let wh = (fh / k).sqrt();
            hv.insert("w_hover".into(), num(wh));
            lines.push(format!(
                "  rotor speed at hover sqrt(f_h/k) = {} rad/s ({} RPM) with k = {} N·s²",
                sig(wh),
                sig(wh * 30.0 / std::f64::consts::PI),
                sig(k)
            ));
        }
    }
    if let Some(v) = vmean {
        let cur = n_rot * ph / v;
        hv.insert("battery_current".into(), num(cur));
        lines.push(format!(
            "  battery current at the bench's mean {:.2} V: {} A",
            v,
            sig(cur)
        ));
    }
    if let Some(e) = hover.battery_wh {
        lines.push(flight_time(hover, e, (n_rot, ph, h), &mut hv)?);
    }
    r.text_extra.extend(lines);
    r.extra.insert("hover".into(), Value::Object(hv));
    Ok(())
}

/// The flight time in hover on a battery of `e` Wh, usable·E/(n·P_elec),
/// with its 95 % interval from the power's (`ph ± h` W per rotor, `n_rot`
/// rotors); its keys go into `hv`, its line is returned.
fn flight_time(
    hover: &HoverOptions,
    e: f64,
    (n_rot, ph, h): (f64, f64, f64),
    hv: &mut Map<String, Value>,
) -> Result<String> {
    if !(e > 0.0 && hover.usable > 0.0 && hover.usable <= 1.0) {
        return Err(Error::msg(
            "power: battery energy must be > 0 Wh and the usable fraction in (0, 1]",
        ));
    }
    let t = hover.usable * e * 3600.0 / (n_rot * ph);
    let t_lo = hover.usable * e * 3600.0 / (n_rot * (ph + h));
    let t_hi = if ph - h > 0.0 {
        hover.usable * e * 3600.0 / (n_rot * (ph - h))
    } else {
        f64::INFINITY
    };
    hv.insert("battery_wh".into(), num(e));
    hv.insert("usable_fraction".into(), num(hover.usable));
    hv.insert("flight_time_s".into(), num(t));
    hv.insert(
        "flight_time_s_ci95".into(),
        crate::json::nums(&[t_lo, t_hi]),
    );
    Ok(format!(
        "  flight time in hover with {e} Wh ({:.0} % usable): {:.1} min (95 % [{:.1}, {:.1}])",
        hover.usable * 100.0,
        t / 60.0,
        t_lo / 60.0,
        t_hi / 60.0
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn drag_power_is_b_for_an_ideal_motor() {
        // Shaft power b·ω³ with b = 1.14e-7, η = 0.75 → V·I = b·ω³/η.
        let mut text = String::from("w,voltage,current\n");
        for i in 1..30 {
            let w = 20.0 * i as f64;
            let p = 1.14e-7 * w * w * w / 0.75;
            text.push_str(&format!("{w},12,{}\n", p / 12.0));
        }
        let d = BenchData::parse(&text, "p").unwrap();
        let r = drag_power(&d, 0.75).unwrap();
        assert!((r.value("k_D") - 1.14e-7).abs() < 1e-18);
    }

    #[test]
    fn motor_constants_from_terminal_data_are_exact() {
        // Kv = 250 (rad/s)/V, R = 0.1 Ω, I0 = 0.8 A, b = 2e-8.
        let (kv, r, i0, b) = (250.0_f64, 0.1, 0.8, 2e-8);
        let mut text = String::from("voltage,current,w\n");
        for i in 1..40 {
            let w = 50.0 * i as f64;
            let cur = i0 + b * w * w * kv; // k_t = 1/Kv
            text.push_str(&format!("{},{cur},{w}\n", r * cur + w / kv));
        }
        let d = BenchData::parse(&text, "m").unwrap();
        let f = motor_constants(std::slice::from_ref(&d)).unwrap();
        assert!((f.value("Kv") - kv).abs() < 1e-8, "{}", f.value("Kv"));
        assert!((f.value("R") - r).abs() < 1e-10);
        assert!((f.value("I0") - i0).abs() < 1e-9, "{}", f.value("I0"));
        let bf = f.extra["current_fit"]["b_per_file"]["m"].as_f64().unwrap();
        assert!((bf - b).abs() < 1e-16, "{bf}");
    }

    #[test]
    fn motor_constants_behind_an_esc_needs_several_files() {
        let d = BenchData::parse(
            include_str!("../../../../tests/data/bench/rcbenchmark-strawson2018/a1_7.csv"),
            "a1_7.csv",
        )
        .unwrap();
        let e = motor_constants(std::slice::from_ref(&d))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("too few rows") && e.contains("several files"),
            "{e}"
        );
    }

    #[test]
    fn hover_report_from_momentum_theory() {
        // An ideal rotor: P = f^1.5/sqrt(2ρA)/FM with FM = 0.5, plus 2 W.
        let (rho, dia) = (1.225_f64, 0.254_f64);
        let area = std::f64::consts::PI * dia * dia / 4.0;
        let mut text = String::from("thrust,power\n");
        for i in 1..25 {
            let f = 0.5 * i as f64;
            text.push_str(&format!(
                "{f},{}\n",
                f.powf(1.5) / (2.0 * rho * area).sqrt() / 0.5 + 2.0
            ));
        }
        let d = BenchData::parse(&text, "h").unwrap();
        let opts = HoverOptions {
            mass: Some(1.2),
            prop_diameter: Some(dia),
            battery_wh: Some(50.0),
            ..Default::default()
        };
        let r = power(&d, &opts).unwrap();
        assert!((r.value("P0") - 2.0).abs() < 1e-9);
        let h = &r.extra["hover"];
        let fh = 1.2 * 9.81 / 4.0;
        let vh = (fh / (2.0 * rho * area)).sqrt();
        assert!((h["induced_velocity"].as_f64().unwrap() - vh).abs() < 1e-12);
        let pe = 2.0 * fh * vh + 2.0;
        assert!((h["electrical_power_per_rotor"].as_f64().unwrap() - pe).abs() < 1e-8);
        let t = 0.8 * 50.0 * 3600.0 / (4.0 * pe);
        assert!((h["flight_time_s"].as_f64().unwrap() - t).abs() < 1e-6);
        assert!((r.extra["figure_of_merit_asymptotic"].as_f64().unwrap() - 0.5).abs() < 1e-9);
    }
}
