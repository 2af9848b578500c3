//! Prediction windows simulated four at a time: one window per lane of an
//! [`integrator::batch`](crate::integrator::batch) step.
//!
//! Every window of a diagnosis is the same model started from its own
//! smoothed state and driven by its own logged inputs, which is what a batch
//! steps together: the lanes share the model's effects and its numbers, and
//! each has its own state, command, time and step length. A lane goes
//! through the operations of the single step in the same order
//! ([`crate::lanes`]), so a window's predicted rows are, bit for bit, those
//! of [`Engine::simulate_span`]; the work of four windows is done in packed
//! instructions (three times as fast per step with AVX2, BENCHMARKS.md).
//!
//! A lane's step that meets a kink of the laws (the ground-effect clamp, the
//! end of `battery_sag`) is stepped again alone from where it was, as
//! [`rk4::step_kinks`] does there.

use super::{delay_of, pieces_of, Engine};
use crate::effects::input_delay::Cursor;
use crate::integrator::batch::{Batch, LANES};
use crate::integrator::{rk4, state_to_row};
use crate::lanes::{Lanes, Real};
use crate::model::dynamics::{ix, AttitudeForm, Command, State, NX};
use crate::num::MinMax;
use crate::Model;

/// What a window's simulation does next: one RK4 step, or hand over the
/// predicted row of a sample.
#[derive(Clone, Copy, Debug)]
enum Op {
    /// Step from `t` (s since the log's start) by `h` under row `j`'s
    /// inputs.
    Step { t: f64, h: f64, j: usize },
    /// The state is the prediction at sample `k`.
    Row(usize),
}

/// One lane: its window's schedule, where it is in it, its state and its
/// rows so far.
#[derive(Default)]
struct Lane {
    ops: Vec<Op>,
    next: usize,
    last: usize,
    prev: [f64; 12],
    rows: Vec<(usize, [f64; 12])>,
    done: bool,
}

impl Engine {
    /// Simulate each of `spans` (first, last sample) as
    /// [`Engine::simulate_span`] does, four at a time in lockstep, and call
    /// `each(i, rows)` for span i, in order, with its rows `(sample, row)`
    /// after its first sample.
    pub fn simulate_spans(
        &self,
        model: &Model,
        rotors: &[[f64; 4]],
        spans: &[(usize, usize)],
        each: impl FnMut(usize, &[(usize, [f64; 12])]),
    ) {
        self.simulate_spans_driven(model, rotors, None, spans, each);
    }

    /// [`Engine::simulate_spans`] with the rotor speeds of `inputs` in
    /// place of the log's where given (the measured speeds with more noise:
    /// `speed_noise.rs`), as the commands each step takes.
    pub fn simulate_spans_driven(
        &self,
        model: &Model,
        rotors: &[[f64; 4]],
        inputs: Option<&[[f64; 4]]>,
        spans: &[(usize, usize)],
        mut each: impl FnMut(usize, &[(usize, [f64; 12])]),
    ) {
        let batch = Batch::<LANES>::of(model);
        let mut lanes: [Lane; LANES] = Default::default();
        for (g, group) in spans.chunks(LANES).enumerate() {
            let mut x = [Lanes::splat(0.0); NX];
            for (l, &span) in group.iter().enumerate() {
                let s = self.start_lane(model, rotors, span, &mut lanes[l]);
                Lanes::set_lane(&mut x, l, &s);
            }
            for lane in lanes.iter_mut().skip(group.len()) {
                lane.done = true;
            }
            self.run_lanes(model, &batch, inputs, &mut lanes, &mut x);
            for (l, lane) in lanes.iter().take(group.len()).enumerate() {
                each(g * LANES + l, &lane.rows);
            }
        }
    }

    /// Set `lane` up for `(a, b)`: its schedule (the pieces and RK4 steps of
    /// [`Engine::simulate_span`]) and its first row; returns its first state.
    fn start_lane(
        &self,
        model: &Model,
        rotors: &[[f64; 4]],
        (a, b): (usize, usize),
        lane: &mut Lane,
    ) -> State {
        let t = &self.log.t;
        let t0 = t[0];
        let s = self.state_at(a, rotors);
        let dt_max = model
            .params
            .effects
            .motor_lag
            .as_ref()
            .map_or(self.dt_max, |l| MinMax::fmin(self.dt_max, 0.5 * l.tau_m));
        lane.prev = state_to_row(&s, AttitudeForm::Quaternion, self.log.rig, None);
        for ax in 0..3 {
            lane.prev[6 + ax] = self.series.eta[a][ax];
        }
        lane.ops.clear();
        lane.rows.clear();
        // A step and a row a sample, as a rule.
        lane.ops.reserve(2 * (b - a));
        lane.rows.reserve(b - a);
        lane.next = 0;
        lane.last = b;
        lane.done = false;
        let delay = delay_of(&model.params);
        let mut cursor = Cursor::at(a);
        for j in a..b {
            pieces_of(t, &mut cursor, delay, j, |pa, pb, jj| {
                let dur = pb - pa;
                let n = MinMax::fmax((dur / dt_max - 1e-9).ceil(), 1.0) as usize;
                let h = dur / n as f64;
                for i in 0..n {
                    let ti = pa - t0 + i as f64 * h;
                    lane.ops.push(Op::Step { t: ti, h, j: jj });
                }
            });
            lane.ops.push(Op::Row(j + 1));
        }
        s
    }

    /// Step the lanes together until every one has reached the end of its
    /// schedule (or diverged).
    fn run_lanes(
        &self,
        model: &Model,
        batch: &Batch<LANES>,
        inputs: Option<&[[f64; 4]]>,
        lanes: &mut [Lane; LANES],
        x: &mut [Lanes<LANES>; NX],
    ) {
        let kinked = model.kinks() != (None, None);
        loop {
            let mut t = Lanes::splat(0.0);
            let mut h = Lanes::splat(0.0);
            let mut w = [Lanes::splat(0.0); 4];
            let mut m = [Lanes::splat(0.0); 3];
            let mut stepping = [false; LANES];
            for (l, lane) in lanes.iter_mut().enumerate() {
                self.hand_over_rows(lane, x, l);
                if lane.done {
                    continue;
                }
                if let Some(&Op::Step { t: tl, h: hl, j }) = lane.ops.get(lane.next) {
                    (t.0[l], h.0[l]) = (tl, hl);
                    let u = self.command(j);
                    let uw = inputs.map_or(u.w, |w| w[j]);
                    for i in 0..4 {
                        w[i].0[l] = uw[i];
                    }
                    for i in 0..3 {
                        m[i].0[l] = u.m[i];
                    }
                    stepping[l] = true;
                }
            }
            if !stepping.contains(&true) {
                return;
            }
            // Where the laws have kinks, a lane may have to step again alone.
            let start = kinked.then_some(*x);
            batch.step_lanes_each(t, x, &w, &m, h);
            for (l, lane) in lanes.iter_mut().enumerate() {
                if !stepping[l] {
                    continue;
                }
                lane.next += 1;
                let Some(start) = &start else {
                    continue;
                };
                let (tl, hl) = (t.0[l], h.0[l]);
                if meets_kink(model, tl, hl, start[ix::P + 2].0[l], x[ix::P + 2].0[l]) {
                    let mut s: State = Lanes::lane(start, l);
                    let u = Command {
                        w: Lanes::lane(&w, l),
                        m: Lanes::lane(&m, l),
                    };
                    rk4::step_kinks::<false>(model, tl, &mut s, &u, hl);
                    Lanes::set_lane(x, l, &s);
                }
            }
        }
    }

    /// Hand over the rows `lane` has reached: at each, a diverged state
    /// counts as a large error to the end of the window, which ends the
    /// lane, as in [`Engine::simulate_span`].
    fn hand_over_rows(&self, lane: &mut Lane, x: &[Lanes<LANES>; NX], l: usize) {
        if lane.done {
            return;
        }
        while let Some(&Op::Row(k)) = lane.ops.get(lane.next) {
            let s: State = Lanes::lane(x, l);
            if s.iter().any(|v| !v.is_finite()) {
                let bad = [1e6; 12];
                lane.rows.extend((k..=lane.last).map(|k| (k, bad)));
                lane.done = true;
                lane.ops.clear();
                return;
            }
            let row = state_to_row(&s, AttitudeForm::Quaternion, self.log.rig, Some(&lane.prev));
            lane.rows.push((k, row));
            lane.prev = row;
            lane.next += 1;
        }
    }
}

/// Whether a step from `t` by `h`, from height `z0` to `z1`, crosses a kink
/// of `model`'s laws, where [`rk4::step_kinks`] would not take it as one
/// plain step (its tests, in its order).
fn meets_kink(model: &Model, t: f64, h: f64, z0: f64, z1: f64) -> bool {
    let (z_kink, t_kink) = model.kinks();
    let at_t = t_kink.is_some_and(|tk| t < tk && tk < t + h && tk - t > 1e-12 * h);
    let at_z = z_kink.is_some_and(|zc| {
        let (a, b) = (z0 - zc, z1 - zc);
        !(a * b >= 0.0 || a == 0.0)
    });
    at_t || at_z
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnosis::log::Log;
    use crate::diagnosis::synth::{controlled_flight_log, Noise, SynthOptions};
    use crate::effects::{BatterySag, GroundEffect, InputDelay, MotorLag};
    use crate::Params;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    /// The battery of [`kinked`] runs out here (s after the log's start).
    const EMPTY_AT: f64 = 5.0013;

    /// An engine on a 12 s free flight at 200 Hz with jittered sample times.
    fn engine() -> (Engine, Params) {
        let p = Params::preset("luukkonen-450").unwrap();
        let mut o = SynthOptions::new(200.0, 12.0, Noise::TYPICAL, 3);
        o.uneven = true;
        let text = controlled_flight_log(&p, &p, &o).unwrap();
        let log = Log::read(&text, "f.csv", None).unwrap();
        (Engine::new(log, &p, Some(0.3), 3), p)
    }

    /// `p` with every law that changes how a window is stepped: the
    /// ground-effect clamp at 1 m (the flight's heights swing through it),
    /// a battery that runs out mid-log, a delay (pieces within a sample)
    /// and a lag fast enough to split each sample into RK4 steps.
    fn kinked(p: &Params) -> Params {
        let mut q = p.clone();
        let e = &mut q.effects;
        e.ground_effect = Some(GroundEffect { r_p: 2.0 });
        e.battery_sag = Some(BatterySag {
            sigma: 1.0 / EMPTY_AT,
        });
        e.input_delay = Some(InputDelay { delay: 0.0131 });
        e.motor_lag = Some(MotorLag { tau_m: 0.006 });
        q
    }

    /// Each span's rows, simulated alone and four at a time, as bits.
    fn both_ways(eng: &Engine, q: &Params, spans: &[(usize, usize)]) -> [Vec<Vec<u64>>; 2] {
        let (model, rotors) = (eng.model_of(q), eng.rotors(q));
        let bits = |k: usize, row: &[f64; 12]| {
            let mut v = vec![k as u64];
            v.extend(row.iter().map(|x| x.to_bits()));
            v
        };
        let mut alone = Vec::new();
        for &span in spans {
            eng.simulate_span(&model, &rotors, span, |k, row| alone.push(bits(k, row)));
        }
        let mut together = Vec::new();
        let mut order = Vec::new();
        eng.simulate_spans(&model, &rotors, spans, |i, rows| {
            order.push(i);
            together.extend(rows.iter().map(|(k, row)| bits(*k, row)));
        });
        assert_eq!(order, (0..spans.len()).collect::<Vec<_>>());
        [alone, together]
    }

    #[test]
    fn windows_stepped_four_at_a_time_give_the_rows_of_each_alone_bit_for_bit() {
        let (eng, p) = engine();
        let q = kinked(&p);
        let t = &eng.log.t;
        let at = |s: f64| t.partition_point(|&x| x - t[0] < s);
        // Nine windows (two batches and one lane), and spans of unequal
        // lengths across the battery's end and the clamp height.
        let mut spans: Vec<(usize, usize)> = eng.windows.iter().take(9).copied().collect();
        let k = at(EMPTY_AT);
        spans.extend([(k - 7, k + 3), (k - 2, k + 60), (k + 1, k + 2)]);
        let z = &eng.series.p;
        let crosses =
            |&(a, b): &(usize, usize)| (a..b).any(|i| (z[i].z - 1.0) * (z[i + 1].z - 1.0) < 0.0);
        spans.extend(eng.windows.iter().filter(|w| crosses(w)));
        let [alone, together] = both_ways(&eng, &q, &spans);
        // The cases the spans were chosen for did occur: a predicted height
        // through the clamp between two rows of a window.
        let z = |r: &Vec<u64>| f64::from_bits(r[3]) - 1.0;
        let through = alone
            .windows(2)
            .any(|r| r[1][0] == r[0][0] + 1 && z(&r[0]) * z(&r[1]) < 0.0);
        assert!(through, "a prediction crosses the clamp height");
        assert_eq!(alone, together);
    }

    #[test]
    fn a_window_that_diverges_in_a_batch_ends_with_the_large_error_as_alone() {
        let (eng, p) = engine();
        let mut q = p.clone();
        // A thrust beyond the largest number: the predictions leave physics.
        q.k = 1e306;
        let spans: Vec<(usize, usize)> = eng.windows.iter().take(6).copied().collect();
        let [alone, together] = both_ways(&eng, &q, &spans);
        let bad = 1e6_f64.to_bits();
        assert!(alone.iter().any(|r| r[1] == bad), "the prediction diverged");
        assert_eq!(alone, together);
    }
}
