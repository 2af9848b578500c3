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
