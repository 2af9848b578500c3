//! Where a flight is in its scenario's plan, and the setpoint that gives.

use super::Plan;
use crate::control::controller::Setpoint;

/// Where a flight is in its scenario's plan.
#[derive(Clone, Debug, PartialEq)]
pub struct Progress {
    /// Schedule entry or waypoint being followed.
    pub index: usize,
    /// Since when the current waypoint is within tolerance (s).
    pub reached_at: Option<f64>,
    /// Waypoints passed.
    pub reached: usize,
    /// Whether the plan is finished (all waypoints reached and held).
    pub done: bool,
}

impl Progress {
    /// Start.
    pub fn new() -> Progress {
        Progress {
            index: 0,
            reached_at: None,
            reached: 0,
            done: false,
        }
    }

    /// The setpoint at time `t` (s) for the measured state `row`.
    pub fn setpoint(&mut self, plan: &Plan, t: f64, row: &[f64; 12], hover: [f64; 4]) -> Setpoint {
        match plan {
            Plan::Schedule(entries) => {
                while self.index + 1 < entries.len() && entries[self.index + 1].0 <= t + 1e-9 {
                    self.index += 1;
                }
                entries[self.index].1.resolve(hover)
            }
            Plan::Waypoints { points, tolerance } => {
                let wp = points[self.index.min(points.len() - 1)];
                if !self.done {
                    let d = ((row[0] - wp.pos[0]).powi(2)
                        + (row[1] - wp.pos[1]).powi(2)
                        + (row[2] - wp.pos[2]).powi(2))
                    .sqrt();
                    if d <= *tolerance {
                        let since = *self.reached_at.get_or_insert(t);
                        if t - since >= wp.hold - 1e-9 {
                            self.reached += 1;
                            self.reached_at = None;
                            if self.index + 1 < points.len() {
                                self.index += 1;
                            } else {
                                self.done = true;
                            }
                        }
                    }
                }
                let wp = points[self.index];
                Setpoint::Position {
                    pos: wp.pos,
                    yaw: wp.yaw,
                }
            }
        }
    }
}

impl Default for Progress {
    fn default() -> Self {
        Progress::new()
    }
}

#[cfg(test)]
mod tests {
    use super::super::Scenario;
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;
    #[test]
    fn vrml_sequence_follows_the_paper_with_our_numbering() {
        let s = Scenario::builtin("vrml-sequence").unwrap();
        let Plan::Schedule(e) = &s.plan else { panic!() };
        let at = |t: f64| {
            let mut p = Progress::new();
            match p.setpoint(&s.plan, t, &[0.0; 12], [1.0; 4]) {
                Setpoint::Rotors { w } => w,
                other => panic!("{other:?}"),
            }
        };
        assert!(e.len() >= 10);
        let up = at(0.1);
        assert!(up.iter().all(|&w| w > 1.0));
        assert!(at(0.3).iter().all(|&w| w < 1.0));
        assert_eq!(at(0.45), [1.0; 4]);
        // Roll: positive first, rotor 2 up and 4 down (ERRATA: their 4 is our 2).
        let r = at(0.6);
        assert!(r[1] > 1.0 && r[3] < 1.0 && r[0] == 1.0 && r[2] == 1.0);
        let r = at(0.8);
        assert!(r[1] < 1.0 && r[3] > 1.0);
        // Pitch: rotor 3 up, rotor 1 down (ERRATA: the first rotor, not the second).
        let p = at(1.1);
        assert!(p[2] > 1.0 && p[0] < 1.0 && p[1] == 1.0 && p[3] == 1.0);
        let p = at(1.3);
        assert!(p[2] < 1.0 && p[0] > 1.0);
        // Yaw between 1.5 and 1.7 s: 1 and 3 up first, then reversed.
        let y = at(1.55);
        assert!(y[0] > 1.0 && y[2] > 1.0 && y[1] < 1.0 && y[3] < 1.0);
        let y = at(1.65);
        assert!(y[0] < 1.0 && y[2] < 1.0 && y[1] > 1.0 && y[3] > 1.0);
        assert_eq!(at(1.75), [1.0; 4]);
    }

    #[test]
    fn waypoints_advance_within_tolerance_after_the_hold() {
        let s = Scenario::from_json_str(
            r#"{"duration": 9, "waypoints": [{"x": 1, "hold": 0.5}, {"y": 1}], "tolerance": 0.2}"#,
            "s.json",
        )
        .unwrap();
        let mut p = Progress::new();
        let mut row = [0.0; 12];
        row[2] = 1.0;
        let sp = p.setpoint(&s.plan, 0.0, &row, [0.0; 4]);
        assert_eq!(
            sp,
            Setpoint::Position {
                pos: [1.0, 0.0, 1.0],
                yaw: 0.0
            }
        );
        row[0] = 0.9;
        p.setpoint(&s.plan, 1.0, &row, [0.0; 4]);
        assert_eq!((p.index, p.reached_at), (0, Some(1.0)));
        let sp = p.setpoint(&s.plan, 1.5, &row, [0.0; 4]);
        assert_eq!(
            sp,
            Setpoint::Position {
                pos: [1.0, 1.0, 1.0],
                yaw: 0.0
            }
        );
        row[1] = 1.0;
        row[0] = 1.0;
        p.setpoint(&s.plan, 2.0, &row, [0.0; 4]);
        assert!(p.done && p.reached == 2);
    }
}
