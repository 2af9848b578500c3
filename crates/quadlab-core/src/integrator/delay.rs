//! The commands of a run with `input_delay`: each acts `delay` seconds after
//! it was given (FORMATS §4), the first one before that.
//!
//! A [`DelayLine`] keeps the commands given so far with their times and
//! cuts an advance into the pieces over which one of them acts
//! ([`crate::effects::input_delay::schedule`]), so the simulator, the
//! closed loop and the Monte Carlo delay their commands the same way.

use crate::effects::input_delay::schedule;
use crate::model::dynamics::Command;

/// Commands given at known times, acting `delay` later.
#[derive(Clone, Debug, PartialEq)]
pub struct DelayLine {
    delay: f64,
    t: Vec<f64>,
    u: Vec<Command>,
}

impl DelayLine {
    /// An empty line of `delay` seconds.
    pub fn new(delay: f64) -> DelayLine {
        DelayLine {
            delay,
            t: Vec::new(),
            u: Vec::new(),
        }
    }

    /// The delay (s).
    pub fn delay(&self) -> f64 {
        self.delay
    }

    /// Give command `u` at time `t` (not before the last one; at the same
    /// time it replaces it).
    pub fn push(&mut self, t: f64, u: Command) {
        if self.t.last() == Some(&t) {
            if let Some(last) = self.u.last_mut() {
                *last = u;
            }
            return;
        }
        self.t.push(t);
        self.u.push(u);
    }

    /// The pieces of [a, b] and the index of the command acting over each
    /// ([`DelayLine::command`]), in order.
    pub fn pieces(&self, a: f64, b: f64) -> Vec<(f64, f64, usize)> {
        let mut out = Vec::with_capacity(2);
        schedule(&self.t, self.delay, a, b, |s, e, j| out.push((s, e, j)));
        out
    }

    /// Command `j` of the line.
    pub fn command(&self, j: usize) -> Command {
        self.u[j]
    }

    /// Forget the commands that can no longer act after time `t` (all but
    /// the last one acting by then), keeping the line short.
    pub fn forget_before(&mut self, t: f64) {
        let acting = self.t.partition_point(|&tj| tj + self.delay <= t);
        let drop = acting.saturating_sub(1);
        if drop > 64 {
            self.t.drain(..drop);
            self.u.drain(..drop);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    fn cmd(w: f64) -> Command {
        Command {
            w: [w; 4],
            m: [0.0; 3],
        }
    }

    #[test]
    fn a_command_acts_a_delay_after_it_was_given() {
        let mut line = DelayLine::new(0.015);
        line.push(0.0, cmd(1.0));
        assert_eq!(line.pieces(0.0, 0.01), vec![(0.0, 0.01, 0)]);
        line.push(0.01, cmd(2.0));
        assert_eq!(line.pieces(0.01, 0.02), vec![(0.01, 0.02, 0)]);
        line.push(0.02, cmd(3.0));
        let p = line.pieces(0.02, 0.03);
        assert_eq!(p.len(), 2);
        assert_eq!((p[0].0, p[0].2, p[1].1, p[1].2), (0.02, 0, 0.03, 1));
        assert!((p[0].1 - 0.025).abs() < 1e-15 && p[1].0 == p[0].1);
        assert_eq!(line.command(p[1].2), cmd(2.0));
    }

    #[test]
    fn forgetting_keeps_the_command_that_still_acts() {
        let mut line = DelayLine::new(0.05);
        for i in 0..200 {
            line.push(i as f64 * 0.01, cmd(i as f64));
        }
        line.forget_before(1.995);
        let p = line.pieces(1.995, 2.0);
        assert_eq!(line.command(p[0].2), cmd(194.0));
    }
}
