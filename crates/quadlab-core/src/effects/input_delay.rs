//! `input_delay` (v2): every command acts a fixed time after it was logged.
//!
//! Radio, ESC and filter latency (2–30 ms on real vehicles): the command of
//! a row at t_j (rotor speeds, pwm, external moments) acts from t_j + delay
//! on; before t₀ + delay the first row's command holds (FORMATS §4). With
//! `motor_lag` the delayed command drives the lag.
//!
//! The derivative has no term for it: the integrators hold each command over
//! the shifted intervals ([`schedule`]), so a delayed step is the
//! undelayed step moved by `delay`, exactly.

use super::effect::*;
use crate::error::Result;
use crate::json::{num, Obj};
use crate::rigs::Rig;
use serde_json::{Map, Value};

/// Parameters of `input_delay`.
#[derive(Clone, Debug, PartialEq)]
pub struct InputDelay {
    /// `delay`: s.
    pub delay: f64,
}

/// The pieces of [t_a, t_b] over which one delayed command holds: calls
/// `piece(start, end, j)` in order, j the index of the row (of times `t`)
/// whose command acts, with commands acting from t_j + delay on (the first
/// before that). Without a delay it is the one piece of the row at or
/// before t_a.
pub fn schedule(t: &[f64], delay: f64, t_a: f64, t_b: f64, piece: impl FnMut(f64, f64, usize)) {
    let mut cursor = Cursor::default();
    cursor.pieces(t, delay, t_a, t_b, piece);
}

/// [`schedule`] for a caller that walks forward through the rows: it keeps
/// the row acting at the end of the last interval, so finding the next one
/// is a step or two instead of a search over the whole log (the diagnosis
/// asks once per sample of every window it simulates). Any position gives
/// the same pieces; a near one is just faster.
#[derive(Clone, Copy, Debug, Default)]
pub struct Cursor {
    j: usize,
}

impl Cursor {
    /// A cursor that starts its search at row `j`.
    pub fn at(j: usize) -> Cursor {
        Cursor { j }
    }

    /// The row acting at time s: the last j with t_j + delay <= s (0 before
    /// any). Walks from the last answer when it is within a few rows, else
    /// bisects.
    pub fn acting(&mut self, t: &[f64], delay: f64, s: f64) -> usize {
        if t.is_empty() {
            return 0;
        }
        const NEAR: usize = 8;
        let mut j = self.j.min(t.len() - 1);
        let mut steps = 0;
        while j > 0 && t[j] + delay > s && steps < NEAR {
            j -= 1;
            steps += 1;
        }
        while j + 1 < t.len() && t[j + 1] + delay <= s && steps < NEAR {
            j += 1;
            steps += 1;
        }
        let settled = (j == 0 || t[j] + delay <= s) && t.get(j + 1).is_none_or(|&n| n + delay > s);
        if !settled {
            j = t.partition_point(|&tj| tj + delay <= s).saturating_sub(1);
        }
        self.j = j;
        j
    }

    /// The pieces of [t_a, t_b], as [`schedule`] gives them.
    pub fn pieces(
        &mut self,
        t: &[f64],
        delay: f64,
        t_a: f64,
        t_b: f64,
        mut piece: impl FnMut(f64, f64, usize),
    ) {
        if t.is_empty() || t_b <= t_a {
            return;
        }
        let mut j = self.acting(t, delay, t_a);
        let mut start = t_a;
        loop {
            let next = t.get(j + 1).map(|&tn| tn + delay);
            match next {
                Some(switch) if switch < t_b => {
                    if switch > start {
                        piece(start, switch, j);
                        start = switch;
                    }
                    j += 1;
                }
                _ => {
                    piece(start, t_b, j);
                    self.j = j;
                    return;
                }
            }
        }
    }
}

impl Effect for InputDelay {
    const NAME: &'static str = "input_delay";
    const KEYS: &'static [Key] = &[Key {
        name: "delay",
        symbol: "Δt",
        unit: "s",
        shape: Shape::Scalar,
        slider: (0.001, 0.2),
        log: true,
        valid: Valid::NonNegative,
        help: "Time from a logged command to when it acts (radio, ESC and filter latency).",
    }];
    const APPLIES: Applies = Applies::Both;
    const SUMMARY: &'static str = "Every command acts a fixed time after its row (radio, ESC and filter latency).\nu_acting(t) = u(t − Δt);  before t₀ + Δt the first command";
    const CAUSE: &'static str = "The commands act later than they were logged (input delay)";
    fn read(o: &Obj) -> Result<Self> {
        Ok(InputDelay {
            delay: Self::KEYS[0].read_f64(o)?,
        })
    }
    fn write(&self) -> Map<String, Value> {
        let mut m = Map::new();
        m.insert("delay".into(), num(self.delay));
        m
    }
    fn to_vec(&self) -> Vec<f64> {
        vec![self.delay]
    }
    fn from_vec(v: &[f64]) -> Self {
        InputDelay { delay: v[0] }
    }
    fn check(&self, _v: &Vehicle) -> Option<(&'static str, String)> {
        None
    }
    fn typical(_v: &Vehicle) -> Self {
        InputDelay { delay: 0.02 }
    }
    /// 0 ≤ delay ≤ 0.2 s: a radio link and an ESC take milliseconds, not a
    /// large part of a second. A grid of starts, chosen among by prediction
    /// error: at the samples the equation error sees the delayed command
    /// switch only when the delay crosses a sample, so it gives no slope to
    /// follow between the starts.
    fn search(_v: &Vehicle, s: &Sight) -> Search {
        if !s.commands_vary {
            return Err("the commands do not change".into());
        }
        if s.measured_rotors {
            return Err(
                "the log measures the rotor speeds (wm1..wm4): they drive the model".into(),
            );
        }
        let starts = [
            0.003, 0.006, 0.01, 0.015, 0.02, 0.03, 0.045, 0.07, 0.1, 0.15,
        ];
        Ok(vec![Spec::scalar(0.005, 0.0, 0.2, &starts)])
    }
    /// No term: the delay is in the input schedule ([`schedule`]).
    fn pack(&self, _v: &Vehicle, _rig: Rig) -> Option<Pack<f64>> {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    fn pieces(t: &[f64], delay: f64, a: f64, b: f64) -> Vec<(f64, f64, usize)> {
        let mut v = Vec::new();
        schedule(t, delay, a, b, |s, e, j| v.push((s, e, j)));
        v
    }

    #[test]
    fn without_a_delay_the_interval_is_one_piece_of_its_row() {
        let t = [0.0, 0.1, 0.2, 0.3];
        assert_eq!(pieces(&t, 0.0, 0.1, 0.2), vec![(0.1, 0.2, 1)]);
        assert_eq!(pieces(&t, 0.0, 0.3, 0.4), vec![(0.3, 0.4, 3)]);
    }

    #[test]
    fn a_delay_shifts_every_switch_and_the_first_command_holds_before() {
        let t = [0.0, 0.1, 0.2, 0.3];
        // Commands switch at 0.13, 0.23, 0.33.
        assert_eq!(pieces(&t, 0.03, 0.0, 0.1), vec![(0.0, 0.1, 0)]);
        let p = pieces(&t, 0.03, 0.1, 0.2);
        assert_eq!(p.len(), 2);
        assert_eq!((p[0].0, p[0].2, p[1].2), (0.1, 0, 1));
        assert!((p[0].1 - 0.13).abs() < 1e-15 && p[1].1 == 0.2);
        // A delay of several rows.
        let p = pieces(&t, 0.25, 0.3, 0.5);
        assert_eq!(p.iter().map(|x| x.2).collect::<Vec<_>>(), vec![0, 1, 2]);
    }

    #[test]
    fn a_cursor_from_any_row_gives_the_pieces_a_fresh_search_gives() {
        // Uneven times with a repeated one, delays of none, a fraction of a
        // row and many rows, cursors left anywhere.
        let t = [0.0, 0.01, 0.013, 0.013, 0.05, 0.06, 0.2, 0.21, 0.3, 0.45];
        for delay in [0.0, 0.004, 0.07, 0.33] {
            for start in 0..t.len() {
                let mut cursor = Cursor::at(start);
                for w in t.windows(2) {
                    let mut got = Vec::new();
                    cursor.pieces(&t, delay, w[0], w[1], |s, e, j| got.push((s, e, j)));
                    assert_eq!(
                        got,
                        pieces(&t, delay, w[0], w[1]),
                        "delay {delay}, from row {start}"
                    );
                    if let Some(first) = got.first() {
                        assert_eq!(Cursor::at(start).acting(&t, delay, w[0]), first.2);
                    }
                }
            }
        }
    }
}
