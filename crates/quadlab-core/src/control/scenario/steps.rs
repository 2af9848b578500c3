//! The steps of a scenario's schedule whose response is measured.

use super::{Plan, Scenario, Target};
use crate::control::controller::Setpoint;
use crate::control::metrics::StepSpec;

impl Scenario {
    /// The steps of the position targets (x, y, z, yaw) of a schedule, each
    /// with its window up to the next change of that channel: what step
    /// metrics are printed for. Only changes between two position entries
    /// after t = 0 count.
    pub fn steps(&self) -> Vec<StepSpec> {
        let Plan::Schedule(entries) = &self.plan else {
            return vec![];
        };
        let chans = ["x", "y", "z", "yaw"];
        let val = |sp: &Target| match sp {
            Target::Fixed(Setpoint::Position { pos, yaw }) => Some([pos[0], pos[1], pos[2], *yaw]),
            _ => None,
        };
        let mut out: Vec<StepSpec> = Vec::new();
        for j in 0..4 {
            let mut open: Option<usize> = None;
            for w in entries.windows(2) {
                let ((_, a), (t1, b)) = (&w[0], &w[1]);
                match (val(a), val(b)) {
                    (Some(va), Some(vb)) if va[j] != vb[j] => {
                        if let Some(i) = open.take() {
                            out[i].t_end = *t1;
                        }
                        out.push(StepSpec {
                            channel: chans[j].into(),
                            t_step: *t1,
                            from: va[j],
                            to: vb[j],
                            t_end: self.duration,
                        });
                        open = Some(out.len() - 1);
                    }
                    (Some(_), Some(_)) => {}
                    _ => {
                        if let Some(i) = open.take() {
                            out[i].t_end = *t1;
                        }
                    }
                }
            }
        }
        out.sort_by(|a, b| a.t_step.total_cmp(&b.t_step));
        out
    }
}

/// The steps of `sc`'s schedule whose response is measured: the position
/// and heading steps of [`Scenario::steps`], then the attitude steps (a
/// change of roll, pitch or yaw between two `attitude` entries), each with
/// its window up to that channel's next attitude change. What the page
/// measures in any flight and `quadlab fly` on a bench rig.
pub fn step_specs(sc: &Scenario) -> Vec<StepSpec> {
    let mut out = sc.steps();
    let Plan::Schedule(entries) = &sc.plan else {
        return out;
    };
    let att = |t: &Target| match t {
        Target::Fixed(Setpoint::Attitude {
            roll, pitch, yaw, ..
        }) => Some([*roll, *pitch, *yaw]),
        _ => None,
    };
    for (j, ch) in ["roll", "pitch", "yaw"].iter().enumerate() {
        let mut open: Option<usize> = None;
        for w in entries.windows(2) {
            let ((_, a), (t1, b)) = (&w[0], &w[1]);
            if let (Some(va), Some(vb)) = (att(a), att(b)) {
                if va[j] != vb[j] {
                    if let Some(i) = open.take() {
                        out[i].t_end = *t1;
                    }
                    out.push(StepSpec {
                        channel: (*ch).into(),
                        t_step: *t1,
                        from: va[j],
                        to: vb[j],
                        t_end: sc.duration,
                    });
                    open = Some(out.len() - 1);
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn an_attitude_step_and_its_return_are_two_steps_each_until_the_next() {
        let sc = Scenario::builtin("step-roll").unwrap();
        let spec = |t_step: f64, from: f64, to: f64, t_end: f64| StepSpec {
            channel: "roll".into(),
            t_step,
            from,
            to,
            t_end,
        };
        assert!(sc.steps().is_empty(), "no position step");
        assert_eq!(
            step_specs(&sc),
            vec![spec(1.0, 0.0, 0.3, 4.0), spec(4.0, 0.3, 0.0, 8.0)]
        );
        let z = Scenario::builtin("step-z").unwrap();
        assert_eq!(step_specs(&z), z.steps(), "a position schedule");
    }
}
