//! Checking a scenario built in code (files are checked as they are read).

use super::{Plan, Scenario, Target, MAX_DURATION};
use crate::control::controller::Setpoint;
use crate::error::{Error, Result};

impl Scenario {
    /// Check a scenario built in code (files are checked as they are read):
    /// a finite positive duration, a non-empty plan with increasing times
    /// from 0, finite targets, a positive tolerance.
    pub fn validate(&self) -> Result<()> {
        let bad = |m: String| Err(Error::msg(format!("scenario {}: {m}", self.name)));
        if !(self.duration > 0.0 && self.duration <= MAX_DURATION) {
            return bad(format!(
                "duration must be in (0, {MAX_DURATION}] s, found {}",
                self.duration
            ));
        }
        let finite = |xs: &[f64]| xs.iter().all(|x| x.is_finite());
        match &self.plan {
            Plan::Schedule(e) => {
                if e.is_empty() || e[0].0 != 0.0 {
                    return bad("the schedule must start at t = 0".into());
                }
                for (i, (t, target)) in e.iter().enumerate() {
                    if i > 0 && t.partial_cmp(&e[i - 1].0) != Some(std::cmp::Ordering::Greater) {
                        return bad(format!("schedule times must increase (entry {i}: {t} s)"));
                    }
                    let ok = match target {
                        Target::RotorsRelative(f) => finite(f) && f.iter().all(|x| *x >= 0.0),
                        Target::Fixed(Setpoint::Position { pos, yaw }) => {
                            finite(pos) && yaw.is_finite()
                        }
                        Target::Fixed(Setpoint::Attitude {
                            roll,
                            pitch,
                            yaw,
                            z,
                        }) => finite(&[*roll, *pitch, *yaw, *z]),
                        Target::Fixed(Setpoint::Manual {
                            roll,
                            pitch,
                            yaw_rate,
                            climb_rate,
                        }) => finite(&[*roll, *pitch, *yaw_rate, *climb_rate]),
                        Target::Fixed(Setpoint::Rotors { w }) => {
                            finite(w) && w.iter().all(|x| *x >= 0.0)
                        }
                    };
                    if !ok {
                        return bad(format!(
                            "entry {i} at {t} s has a non-finite or negative value"
                        ));
                    }
                }
            }
            Plan::Waypoints { points, tolerance } => {
                if points.is_empty() {
                    return bad("a tour needs at least one waypoint".into());
                }
                if !(*tolerance > 0.0 && tolerance.is_finite()) {
                    return bad(format!("tolerance must be > 0, found {tolerance}"));
                }
                for (i, w) in points.iter().enumerate() {
                    if !(finite(&w.pos) && w.yaw.is_finite() && w.hold >= 0.0 && w.hold.is_finite())
                    {
                        return bad(format!("waypoint {i} has a non-finite or negative value"));
                    }
                }
            }
        }
        if let Some(w) = self.wind {
            if !finite(&w) {
                return bad("wind must be finite".into());
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::super::names;
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;
    #[test]
    fn scenarios_built_in_code_are_checked() {
        for n in names() {
            Scenario::builtin(n).unwrap().validate().unwrap();
        }
        let mut s = Scenario::hold([0.0, 0.0, 1.0], 5.0, false);
        s.validate().unwrap();
        s.plan = Plan::Waypoints {
            points: vec![],
            tolerance: 0.1,
        };
        assert!(s
            .validate()
            .unwrap_err()
            .to_string()
            .contains("at least one waypoint"));
        s.plan = Plan::Schedule(vec![]);
        assert!(s.validate().is_err());
        s.plan = Plan::Schedule(vec![(
            0.0,
            Target::Fixed(Setpoint::Position {
                pos: [f64::NAN, 0.0, 1.0],
                yaw: 0.0,
            }),
        )]);
        assert!(s.validate().unwrap_err().to_string().contains("non-finite"));
        let mut s = Scenario::hold([0.0, 0.0, 1.0], f64::INFINITY, false);
        assert!(s.validate().is_err());
        s.duration = 1.0;
        s.wind = Some([0.0, f64::NAN, 0.0]);
        assert!(s.validate().is_err());
    }
}
