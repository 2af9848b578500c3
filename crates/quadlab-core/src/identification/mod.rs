//! Least-squares identification from bench data (issue 6): the fits of the
//! test-benches paper and of the survey, each with estimates, standard
//! errors, 95 % intervals (Student's t), residuals, RMSE, R², n, AIC and BIC.
//!
//! | kind | model | file |
//! | --- | --- | --- |
//! | `thrust-pwm` | f = kHa·pwm + kHb (test-benches paper eq. 18) | [`thrust`] |
//! | `thrust-pwm2` | f = c2·pwm² + c1·pwm + c0 (survey Fig. 3) | [`thrust`] |
//! | `thrust-speed` | f = k·ω² (test-benches eq. 17; the survey's k_T) | [`thrust`] |
//! | `torque-thrust` | τ = R_H·f (test-benches eq. 20) | [`torque`] |
//! | `torque-speed` | τ = b·ω² (test-benches eq. 19) | [`torque`] |
//! | `inertia-step` | angle = ½·(M/I)·t² (test-benches eqs. 21–23) | [`inertia_step`] |
//! | `motor-step` | ω(s)/u(s) = K/(T·s + 1) (survey eq. 21) | [`motor_step`] |
//! | `drag-power` | k_D·ω³ = η·V·I (survey eqs. 19–20) | [`power`] |
//! | `motor-constants` | V = R·I + ω/Kv, I = I0 + Kv·τ (DC motor) | [`power`] |
//! | `power` | P = c·f^{3/2} + P0 (momentum theory), hover and flight time | [`power`] |
//!
//! Thrust, torque, current and power are per rotor: a file whose load cell
//! carries several rotors (a Crazyflie log: four) has them divided by
//! [`BenchData::rotors`], and ω is the mean of the per-rotor speeds
//! (FORMATS §5).
//!
//! Entry points: [`fit`] (one file), [`fit_files`] (several files, for
//! `motor-constants`), [`fit_csv_json`] (CSV text in, the `--json` document
//! out, for the page); [`misses::explain`] for what a fit misses;
//! [`inertia_parts::compute`] for the inertia from parts.

pub mod inertia_parts;
pub mod inertia_step;
pub mod lsq;
pub mod misses;
pub mod motor_step;
pub mod nonlinear;
pub mod power;
pub mod stats;
pub mod thrust;
pub mod torque;
pub mod vehicle;

use crate::error::{Error, Result};
use crate::io::bench::BenchData;
use crate::json::{num, nums};
use serde_json::{Map, Value};

pub use vehicle::VehicleChange;

/// A fit kind (FORMATS §5 plus quadlab's extra kinds).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    ThrustPwm,
    ThrustPwm2,
    ThrustSpeed,
    TorqueThrust,
    TorqueSpeed,
    InertiaStep,
    MotorStep,
    DragPower,
    MotorConstants,
    Power,
}

impl Kind {
    /// Every kind, in the order of the table above.
    pub const ALL: [Kind; 10] = [
        Kind::ThrustPwm,
        Kind::ThrustPwm2,
        Kind::ThrustSpeed,
        Kind::TorqueThrust,
        Kind::TorqueSpeed,
        Kind::InertiaStep,
        Kind::MotorStep,
        Kind::DragPower,
        Kind::MotorConstants,
        Kind::Power,
    ];

    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            Kind::ThrustPwm => "thrust-pwm",
            Kind::ThrustPwm2 => "thrust-pwm2",
            Kind::ThrustSpeed => "thrust-speed",
            Kind::TorqueThrust => "torque-thrust",
            Kind::TorqueSpeed => "torque-speed",
            Kind::InertiaStep => "inertia-step",
            Kind::MotorStep => "motor-step",
            Kind::DragPower => "drag-power",
            Kind::MotorConstants => "motor-constants",
            Kind::Power => "power",
        }
    }

    /// The model in words.
    pub fn model(self) -> &'static str {
        match self {
            Kind::ThrustPwm => "f = kHa·pwm + kHb (test-benches paper eq. 18), per rotor",
            Kind::ThrustPwm2 => "f = c2·pwm² + c1·pwm + c0 (survey Fig. 3), per rotor",
            Kind::ThrustSpeed => "f = k·ω² (test-benches eq. 17), per rotor",
            Kind::TorqueThrust => "τ = R_H·f (test-benches eq. 20), per rotor",
            Kind::TorqueSpeed => "τ = b·ω² (test-benches eq. 19), per rotor",
            Kind::InertiaStep => "constant moment M: angle = ½·(M/I)·t² (test-benches eqs. 21–23)",
            Kind::MotorStep => "ω(s)/pwm(s) = K/(T·s + 1) (survey eq. 21), per step",
            Kind::DragPower => "k_D·ω³ = η·V·I (survey eqs. 19–20), per rotor",
            Kind::MotorConstants => {
                "V = R·I + ω/Kv, I = I0 + Kv·τ (DC motor, PID-simulation paper)"
            }
            Kind::Power => {
                "P_elec = c·f^{3/2} + P0 (momentum theory: P_ideal = f^{3/2}/sqrt(2ρA)), per rotor"
            }
        }
    }

    /// Parse a command-line name.
    pub fn parse(s: &str) -> Result<Kind> {
        Kind::ALL
            .iter()
            .copied()
            .find(|k| k.name() == s)
            .ok_or_else(|| {
                Error::msg(format!(
                    "unknown fit kind '{s}' (kinds: {})",
                    Kind::ALL
                        .iter()
                        .map(|k| k.name())
                        .collect::<Vec<_>>()
                        .join(", ")
                ))
            })
    }
}

/// A body axis, for inertia.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Axis {
    X,
    Y,
    Z,
}

impl Axis {
    pub fn parse(s: &str) -> Result<Axis> {
        match s.trim().to_lowercase().as_str() {
            "x" | "roll" | "hinge-x" => Ok(Axis::X),
            "y" | "pitch" | "hinge-y" => Ok(Axis::Y),
            "z" | "yaw" => Ok(Axis::Z),
            _ => Err(Error::msg(format!("axis must be x, y or z, found '{s}'"))),
        }
    }
    pub fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }
    }
    pub fn name(self) -> &'static str {
        ["x", "y", "z"][self.index()]
    }
    /// The inertia component about the axis: `Ixx`, `Iyy` or `Izz`.
    pub fn component(self) -> &'static str {
        ["Ixx", "Iyy", "Izz"][self.index()]
    }
    /// The axis of a body index (0, 1, 2).
    pub fn from_index(i: usize) -> Option<Axis> {
        [Axis::X, Axis::Y, Axis::Z].get(i).copied()
    }
}

/// Options of the fits; the defaults suit every kind.
#[derive(Clone, Debug)]
pub struct FitOptions {
    /// inertia-step: the constant moment M (N·m), when the file gives none.
    pub moment: Option<f64>,
    /// inertia-step: the axis, when the file does not say.
    pub axis: Option<Axis>,
    /// drag-power: electrical-to-shaft efficiency η (survey: about 0.75).
    pub eta: f64,
    /// Sample period (s) for files without time (Crazyflie logs).
    pub dt: Option<f64>,
    /// power: the hover report.
    pub hover: HoverOptions,
}

impl Default for FitOptions {
    fn default() -> Self {
        FitOptions {
            moment: None,
            axis: None,
            eta: 0.75,
            dt: None,
            hover: HoverOptions::default(),
        }
    }
}

/// What the hover report of the `power` kind needs.
#[derive(Clone, Debug)]
pub struct HoverOptions {
    /// Vehicle mass, kg.
    pub mass: Option<f64>,
    /// Rotors lifting it.
    pub rotors: usize,
    /// Propeller diameter, m.
    pub prop_diameter: Option<f64>,
    /// Air density, kg/m³.
    pub rho: f64,
    /// g, m/s².
    pub g: f64,
    /// Battery energy, Wh.
    pub battery_wh: Option<f64>,
    /// Fraction of the battery's energy that may be used.
    pub usable: f64,
}

impl Default for HoverOptions {
    fn default() -> Self {
        HoverOptions {
            mass: None,
            rotors: 4,
            prop_diameter: None,
            rho: 1.225,
            g: 9.81,
            battery_wh: None,
            usable: 0.8,
        }
    }
}

/// One fitted parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct Estimate {
    pub name: String,
    pub value: f64,
    pub stderr: f64,
    /// 95 % interval.
    pub ci95: (f64, f64),
    pub unit: String,
}

/// How the regressors follow from the input, for the linear kinds; kept in
/// the report so that [`misses`] can refit with extensions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Base {
    /// y = a·x + b
    Line,
    /// y = c2·x² + c1·x + c0
    Quad,
    /// y = k·x²
    Square,
    /// y = k·x
    Through,
    /// y = k·x³
    Cube,
    /// y = c·x^{3/2} + P0
    Pow15Offset,
}

impl Base {
    /// Regressor columns and their names for input values `x`.
    pub fn columns(self, x: &[f64], xname: &str) -> (Vec<Vec<f64>>, Vec<String>) {
        let col = |f: &dyn Fn(f64) -> f64| x.iter().map(|&v| f(v)).collect::<Vec<f64>>();
        match self {
            Base::Line => (
                vec![col(&|v| v), col(&|_| 1.0)],
                vec![xname.into(), "1".into()],
            ),
            Base::Quad => (
                vec![col(&|v| v * v), col(&|v| v), col(&|_| 1.0)],
                vec![format!("{xname}²"), xname.into(), "1".into()],
            ),
            Base::Square => (vec![col(&|v| v * v)], vec![format!("{xname}²")]),
            Base::Through => (vec![col(&|v| v)], vec![xname.into()]),
            Base::Cube => (vec![col(&|v| v * v * v)], vec![format!("{xname}³")]),
            Base::Pow15Offset => (
                vec![col(&|v| v.max(0.0).powf(1.5)), col(&|_| 1.0)],
                vec![format!("{xname}^1.5"), "1".into()],
            ),
        }
    }

    /// Whether the model has a constant term.
    pub fn has_offset(self) -> bool {
        matches!(self, Base::Line | Base::Quad | Base::Pow15Offset)
    }

    /// The index of the column that carries the input's main effect.
    pub fn main_column(self) -> usize {
        0
    }
}

/// The data of a linear fit: input over all rows of the file (NaN where
/// unusable), the rows used and the response on them.
#[derive(Clone, Debug)]
pub struct Design {
    pub base: Base,
    pub input_full: Vec<f64>,
    pub input_name: String,
    pub rows: Vec<usize>,
    pub y: Vec<f64>,
    pub y_name: String,
    pub y_unit: String,
}

impl Design {
    /// The input on the rows used.
    pub fn input(&self) -> Vec<f64> {
        self.rows.iter().map(|&r| self.input_full[r]).collect()
    }
}

/// The result of a fit.
#[derive(Clone, Debug)]
pub struct FitReport {
    pub kind: Kind,
    pub source: String,
    pub format: String,
    pub model: String,
    pub params: Vec<Estimate>,
    pub rmse: f64,
    pub r2: f64,
    pub n: usize,
    pub dof: usize,
    pub aic: f64,
    pub bic: f64,
    /// Measured − fitted, one per row used.
    pub residuals: Vec<f64>,
    pub fitted: Vec<f64>,
    /// Index (into the file's rows) of each residual.
    pub rows: Vec<usize>,
    /// What the residuals are of, and their unit.
    pub y_name: String,
    pub y_unit: String,
    pub notes: Vec<String>,
    /// `inertia-step`: the body axis the fit is about (the JSON's `axis`
    /// and `component`).
    pub axis: Option<Axis>,
    /// The estimates' covariance, in the order of `params` (the JSON's
    /// `covariance`), where the fit keeps one.
    pub covariance: Option<Vec<Vec<f64>>>,
    /// Kind-specific keys added to the JSON document, read by no caller.
    pub extra: Map<String, Value>,
    /// Kind-specific lines added to the readable table.
    pub text_extra: Vec<String>,
    /// For the linear kinds: what [`misses`] refits.
    pub design: Option<Design>,
}

impl FitReport {
    /// An estimate by name.
    pub fn get(&self, name: &str) -> Option<&Estimate> {
        self.params.iter().find(|e| e.name == name)
    }

    /// The value of an estimate by name (NaN if absent).
    pub fn value(&self, name: &str) -> f64 {
        self.get(name).map_or(f64::NAN, |e| e.value)
    }

    /// The `--json` document: `{"kind", "params", "stderr", "rmse", "n"}`
    /// (FORMATS §5) followed by `ci95`, `units`, `r2`, `dof`, `aic`,
    /// `bic`, `model`, `source`, `format`, `notes`, `residuals` and the
    /// kind's extra keys.
    pub fn to_json(&self) -> Value {
        let mut m = Map::new();
        m.insert("kind".into(), Value::String(self.kind.name().into()));
        let mut params = Map::new();
        let mut se = Map::new();
        let mut ci = Map::new();
        let mut units = Map::new();
        for e in &self.params {
            params.insert(e.name.clone(), num(e.value));
            se.insert(e.name.clone(), num(e.stderr));
            ci.insert(e.name.clone(), nums(&[e.ci95.0, e.ci95.1]));
            units.insert(e.name.clone(), Value::String(e.unit.clone()));
        }
        m.insert("params".into(), Value::Object(params));
        m.insert("stderr".into(), Value::Object(se));
        m.insert("rmse".into(), num(self.rmse));
        m.insert("n".into(), Value::from(self.n));
        m.insert("ci95".into(), Value::Object(ci));
        m.insert("units".into(), Value::Object(units));
        m.insert("r2".into(), num(self.r2));
        m.insert("dof".into(), Value::from(self.dof));
        m.insert("aic".into(), num(self.aic));
        m.insert("bic".into(), num(self.bic));
        m.insert("model".into(), Value::String(self.model.clone()));
        m.insert("source".into(), Value::String(self.source.clone()));
        m.insert("format".into(), Value::String(self.format.clone()));
        m.insert(
            "residual_of".into(),
            Value::String(format!("{} ({})", self.y_name, self.y_unit)),
        );
        m.insert(
            "notes".into(),
            Value::Array(
                self.notes
                    .iter()
                    .map(|s| Value::String(s.clone()))
                    .collect(),
            ),
        );
        m.insert("residuals".into(), nums(&self.residuals));
        for (k, v) in &self.extra {
            m.insert(k.clone(), v.clone());
        }
        if let Some(a) = self.axis {
            m.insert("axis".into(), Value::String(a.name().into()));
            m.insert("component".into(), Value::String(a.component().into()));
        }
        // The estimates' covariance (what a Monte Carlo run samples from), in
        // the order of `param_order`: the fit's own matrix where it keeps
        // one, σ² alone for a single estimate.
        let cov = match &self.covariance {
            Some(c) => Some(Value::Array(c.iter().map(|row| nums(row)).collect())),
            None if self.params.len() == 1 => {
                Some(Value::Array(vec![nums(&[self.params[0].stderr.powi(2)])]))
            }
            None => None,
        };
        if let Some(c) = cov {
            m.insert("covariance".into(), c);
            m.insert(
                "param_order".into(),
                Value::Array(
                    self.params
                        .iter()
                        .map(|e| Value::String(e.name.clone()))
                        .collect(),
                ),
            );
        }
        Value::Object(m)
    }

    /// The readable table: estimate ± standard error, unit, 95 % interval,
    /// then RMSE, R², n.
    pub fn to_text(&self) -> String {
        let mut s = String::new();
        s.push_str(&format!("{}: {}\n", self.kind.name(), self.model));
        let files: Vec<&str> = self.source.split(", ").collect();
        let shown = match files.as_slice() {
            [a, .., b] if files.len() > 3 => format!("{} files ({a} … {b})", files.len()),
            _ => self.source.clone(),
        };
        s.push_str(&format!(
            "file {shown} ({}), {} rows used\n",
            self.format, self.n
        ));
        let w = self
            .params
            .iter()
            .map(|e| e.name.chars().count())
            .max()
            .unwrap_or(1)
            .max(5);
        s.push_str(&format!(
            "  {:<w$}  {:>12}   {:>10}  {:<14} 95 % interval\n",
            "param", "estimate", "± stderr", "unit"
        ));
        for e in &self.params {
            s.push_str(&format!(
                "  {:<w$}  {:>12} ± {:>10}  {:<14} [{}, {}]\n",
                e.name,
                sig(e.value),
                sig(e.stderr),
                e.unit,
                sig(e.ci95.0),
                sig(e.ci95.1)
            ));
        }
        s.push_str(&format!(
            "RMSE {} {}   R² {}   n {}   AIC {}   BIC {}\n",
            sig(self.rmse),
            self.y_unit,
            if self.r2.is_finite() {
                format!("{:.5}", self.r2)
            } else {
                "-".into()
            },
            self.n,
            sig(self.aic),
            sig(self.bic)
        ));
        for l in &self.text_extra {
            s.push_str(l);
            s.push('\n');
        }
        for n in &self.notes {
            s.push_str(&format!("note: {n}\n"));
        }
        s
    }
}

/// A number with five significant digits, fixed or scientific as fits.
pub fn sig(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    let a = x.abs();
    if a == 0.0 {
        "0".into()
    } else if (1e-3..1e5).contains(&a) {
        let digits = (4 - a.log10().floor() as i32).max(0) as usize;
        format!("{x:.digits$}")
    } else {
        format!("{x:.4e}")
    }
}

/// x > 0, false for NaN (a NaN must never pass a positivity check).
pub(crate) fn positive(x: f64) -> bool {
    x > 0.0
}

/// Lag-1 autocorrelation of a sequence (rows in file order).
pub fn lag1_autocorrelation(e: &[f64]) -> f64 {
    if e.len() < 3 {
        return 0.0;
    }
    let m = e.iter().sum::<f64>() / e.len() as f64;
    let den: f64 = e.iter().map(|v| (v - m) * (v - m)).sum();
    if !positive(den) {
        return 0.0;
    }
    let num: f64 = e.windows(2).map(|w| (w[0] - m) * (w[1] - m)).sum();
    num / den
}

/// Fit a linear [`Design`] and build the report; `params` gives the name and
/// unit of each regressor's coefficient in the order of [`Base::columns`].
pub(crate) fn linear_report(
    kind: Kind,
    d: &BenchData,
    design: Design,
    params: &[(&str, String)],
) -> Result<FitReport> {
    let x = design.input();
    let (cols, names) = design.base.columns(&x, &design.input_name);
    let name_refs: Vec<&str> = names.iter().map(String::as_str).collect();
    let f = lsq::lsq(&cols, &name_refs, &design.y)
        .map_err(|e| Error::in_file(&d.source, format!("{}: {e}", kind.name())))?;
    let (aic, bic) = f.aic_bic();
    let estimates = params
        .iter()
        .enumerate()
        .map(|(j, (name, unit))| Estimate {
            name: (*name).into(),
            value: f.beta[j],
            stderr: f.se[j],
            ci95: f.ci95(j),
            unit: unit.clone(),
        })
        .collect();
    let notes = d.notes.clone();
    let mut extra = Map::new();
    if let Some(s) = &d.speed_source {
        extra.insert("speed_column".into(), Value::String(s.clone()));
    }
    extra.insert("rotors_per_cell".into(), Value::from(d.rotors));
    Ok(FitReport {
        kind,
        source: d.source.clone(),
        format: d.format.name().into(),
        model: kind.model().into(),
        params: estimates,
        rmse: f.rmse(),
        r2: f.r2(),
        n: f.n,
        dof: f.dof(),
        aic,
        bic,
        residuals: f.residuals,
        fitted: f.fitted,
        rows: design.rows.clone(),
        y_name: design.y_name.clone(),
        y_unit: design.y_unit.clone(),
        notes,
        axis: None,
        covariance: Some(covariance_rows(&f.cov, params.len())),
        extra,
        text_extra: Vec::new(),
        design: Some(design),
    })
}

/// The leading `k` × `k` block of a covariance matrix as rows (the
/// `covariance` key of the `--json` document).
pub(crate) fn covariance_rows(cov: &nalgebra::DMatrix<f64>, k: usize) -> Vec<Vec<f64>> {
    let k = k.min(cov.nrows()).min(cov.ncols());
    (0..k)
        .map(|i| (0..k).map(|j| cov[(i, j)]).collect())
        .collect()
}

/// The residuals' lag-1 autocorrelation, with a warning when it is large.
fn annotate(mut r: FitReport) -> FitReport {
    let rho = lag1_autocorrelation(&r.residuals);
    r.extra
        .insert("residual_lag1_autocorrelation".into(), num(rho));
    if rho > 0.5 {
        r.notes.push(format!(
            "residuals are serially correlated (lag-1 autocorrelation {rho:.2}): neighbouring rows are not \
             independent, so the standard errors are smaller than they should be (see --diagnose)"
        ));
    }
    r
}

/// Fit one file.
pub fn fit(data: &BenchData, kind: Kind, opts: &FitOptions) -> Result<FitReport> {
    fit_one(data, kind, opts).map(annotate)
}

fn fit_one(data: &BenchData, kind: Kind, opts: &FitOptions) -> Result<FitReport> {
    match kind {
        Kind::ThrustPwm => thrust::thrust_pwm(data),
        Kind::ThrustPwm2 => thrust::thrust_pwm2(data),
        Kind::ThrustSpeed => thrust::thrust_speed(data),
        Kind::TorqueThrust => torque::torque_thrust(data),
        Kind::TorqueSpeed => torque::torque_speed(data),
        Kind::InertiaStep => inertia_step::inertia_step(data, opts),
        Kind::MotorStep => motor_step::motor_step(data, opts),
        Kind::DragPower => power::drag_power(data, opts.eta),
        Kind::MotorConstants => power::motor_constants(std::slice::from_ref(data)),
        Kind::Power => power::power(data, &opts.hover),
    }
}

/// Fit several files together (`motor-constants`: one motor on several
/// propellers or batteries); every other kind takes exactly one file.
pub fn fit_files(data: &[BenchData], kind: Kind, opts: &FitOptions) -> Result<FitReport> {
    match (kind, data) {
        (_, []) => Err(Error::msg("fit: no file given")),
        (Kind::MotorConstants, files) => power::motor_constants(files).map(annotate),
        (_, [one]) => fit(one, kind, opts),
        (_, _) => Err(Error::msg(format!(
            "fit --kind {}: takes one file (only motor-constants combines several)",
            kind.name()
        ))),
    }
}

/// CSV text in, the `quadlab fit --kind KIND --json` document out (the
/// page's `fit(csv, kind)` hook, FORMATS §6).
pub fn fit_csv_json(text: &str, source: &str, kind: &str) -> Result<String> {
    let kind = Kind::parse(kind)?;
    let data = BenchData::parse(text, source)?;
    let report = fit(&data, kind, &FitOptions::default())?;
    serde_json::to_string(&report.to_json()).map_err(|e| Error::msg(format!("fit: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn kinds_round_trip_and_unknown_kind_lists_them() {
        for k in Kind::ALL {
            assert_eq!(Kind::parse(k.name()).unwrap(), k);
        }
        let e = Kind::parse("thrust").unwrap_err().to_string();
        assert!(e.contains("thrust-pwm2") && e.contains("motor-step"), "{e}");
    }

    #[test]
    fn json_has_the_contract_keys() {
        let text = "pwm,thrust\n1100,1.0\n1200,2.1\n1300,2.9\n1400,4.05\n";
        let v: Value =
            serde_json::from_str(&fit_csv_json(text, "s.csv", "thrust-pwm").unwrap()).unwrap();
        for k in ["kind", "params", "stderr", "rmse", "n"] {
            assert!(v.get(k).is_some(), "{k}");
        }
        assert_eq!(v["kind"], "thrust-pwm");
        assert_eq!(v["n"], 4);
        assert!(v["params"]["kHa"].as_f64().unwrap() > 0.0);
        assert!(v["stderr"]["kHb"].as_f64().unwrap() > 0.0);
    }

    #[test]
    fn sig_formats() {
        assert_eq!(sig(0.0099), "0.0099000");
        assert_eq!(sig(-10.8766), "-10.877");
        assert_eq!(sig(1.18e-5), "1.1800e-5");
        assert_eq!(sig(12345.6), "12346");
    }
}
