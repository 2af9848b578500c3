//! A fit's estimates and their covariance ([`Uncertainty`]), checked, and
//! mapped onto the vehicle's parameters ([`Uncertainty::apply`]).

use super::KINDS;
use crate::error::{Error, Result};
use crate::identification::{Axis, Kind, VehicleChange};
use crate::num::MinMax;
use crate::Params;

/// A fit's estimates and their uncertainty.
#[derive(Clone, Debug, PartialEq)]
pub struct Uncertainty {
    /// The fit kind (`thrust-speed`, …): it decides what the estimates
    /// replace in the vehicle's parameters.
    pub kind: String,
    /// Estimate names, in the order of `mean` and `cov`.
    pub names: Vec<String>,
    pub mean: Vec<f64>,
    /// Covariance of the estimates (symmetric, positive semi-definite).
    pub cov: Vec<Vec<f64>>,
    /// `inertia-step`: the body axis the fit names.
    pub axis: Option<Axis>,
    /// Whether `cov` is the fit's own matrix (false: built from the
    /// standard errors alone, the estimates taken as independent).
    pub full_covariance: bool,
}

impl Uncertainty {
    /// Estimates with a covariance given directly (e.g. for a what-if).
    pub fn new(
        kind: &str,
        names: &[&str],
        mean: &[f64],
        cov: Vec<Vec<f64>>,
    ) -> Result<Uncertainty> {
        let u = Uncertainty {
            kind: kind.to_string(),
            names: names.iter().map(|s| s.to_string()).collect(),
            mean: mean.to_vec(),
            cov,
            axis: None,
            full_covariance: true,
        };
        u.check().map_err(Error::msg)?;
        Ok(u)
    }

    pub(super) fn check(&self) -> std::result::Result<(), String> {
        let n = self.names.len();
        if self.mean.len() != n || self.cov.len() != n || self.cov.iter().any(|r| r.len() != n) {
            return Err(format!("covariance: expected {n} × {n} for {n} estimates"));
        }
        if !KINDS.contains(&self.kind.as_str()) {
            return Err(format!(
                "fit kind '{}' does not map onto the flight model's parameters (Monte Carlo takes: {})",
                self.kind,
                KINDS.join(", ")
            ));
        }
        for i in 0..n {
            if !(self.cov[i][i] >= 0.0) {
                return Err(format!(
                    "covariance: the variance of '{}' is {} (must be >= 0)",
                    self.names[i], self.cov[i][i]
                ));
            }
            for j in 0..i {
                let (a, b) = (self.cov[i][j], self.cov[j][i]);
                let s = (self.cov[i][i] * self.cov[j][j]).sqrt();
                if (a - b).abs() > 1e-9 * s.fmax(f64::MIN_POSITIVE) {
                    return Err(format!(
                        "covariance: not symmetric at [{i}][{j}] ({a} vs {b})"
                    ));
                }
                if a.abs() > s * (1.0 + 1e-9) {
                    return Err(format!(
                        "covariance: |cov[{i}][{j}]| = {} exceeds sqrt(var·var) = {s}",
                        a.abs()
                    ));
                }
            }
        }
        Ok(())
    }

    /// Standard errors, sqrt of the covariance's diagonal.
    pub fn stderr(&self) -> Vec<f64> {
        (0..self.names.len())
            .map(|i| self.cov[i][i].sqrt())
            .collect()
    }

    /// The same estimates with every standard error multiplied by `f` (the
    /// covariance by f²): what a fit of less (f > 1) or more (f < 1) data
    /// would give.
    pub fn scaled(&self, f: f64) -> Uncertainty {
        let mut u = self.clone();
        for row in &mut u.cov {
            for c in row.iter_mut() {
                *c *= f * f;
            }
        }
        u
    }

    /// The vehicle `base` with the estimates `x` (in `names` order) in place
    /// of its own parameters, as the fit itself would change it
    /// ([`VehicleChange`]); an error if `x` leaves the parameter's domain
    /// (e.g. k <= 0).
    pub fn apply(&self, base: &Params, x: &[f64]) -> Result<Params> {
        let kind = Kind::parse(&self.kind)
            .ok()
            .filter(|_| KINDS.contains(&self.kind.as_str()));
        let Some(kind) = kind else {
            return Err(Error::msg(format!(
                "fit kind '{}' does not map onto the flight model (Monte Carlo takes: {})",
                self.kind,
                KINDS.join(", ")
            )));
        };
        let get = |name: &str| {
            self.names
                .iter()
                .position(|n| n == name)
                .and_then(|i| x.get(i).copied())
        };
        let change = VehicleChange::of(kind, self.axis, get, || self.names.join(", "))?;
        let mut p = base.clone();
        change.apply(&mut p);
        Ok(p)
    }

    /// A readable line: `k = 1.18e-5 ± 2.1e-9 (thrust-speed)`.
    pub fn describe(&self) -> String {
        let se = self.stderr();
        let parts: Vec<String> = self
            .names
            .iter()
            .zip(&self.mean)
            .zip(&se)
            .map(|((n, m), s)| format!("{n} = {m:.6e} ± {s:.2e}"))
            .collect();
        format!("{} ({})", parts.join(", "), self.kind)
    }
}
