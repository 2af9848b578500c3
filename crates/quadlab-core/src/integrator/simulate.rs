//! Simulation of an inputs file (FORMATS §3.1, §5): zero-order-hold commands,
//! fixed-step RK4 of step `dt` (the last step of an interval shortened so that
//! every input time is hit exactly), one output row per input row.
//!
//! Divergence is detected: a non-finite state or one beyond sane bounds stops
//! the run with a message naming the time and the state; the rows computed so
//! far are kept.

use super::batch::{step_split, Batch};
use super::delay::DelayLine;
use crate::error::{Error, Result};
use crate::io::inputs::Inputs;
use crate::io::trajectory::Trajectory;
use crate::model::dynamics::{ix, AttitudeForm, Command, Model, State, NX};
use crate::model::frames::{euler_from_rotation, quat_from_euler, unwrap_near};
use crate::num::MinMax;
use crate::rigs::Rig;

/// Keys an initial state may set: the trajectory columns and the rotor speeds.
pub const INIT_KEYS: [&str; 16] = [
    "x", "y", "z", "vx", "vy", "vz", "roll", "pitch", "yaw", "p", "q", "r", "w1", "w2", "w3", "w4",
];

/// An initial state: any subset of [`INIT_KEYS`]; the rest is zero (rotor
/// speeds default to the first command).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Init(pub [Option<f64>; 16]);

impl Init {
    /// Set a key.
    pub fn set(&mut self, key: &str, v: f64) -> bool {
        match INIT_KEYS.iter().position(|k| *k == key) {
            Some(i) => {
                self.0[i] = Some(v);
                true
            }
            None => false,
        }
    }
    /// Get a key.
    pub fn get(&self, key: &str) -> Option<f64> {
        INIT_KEYS
            .iter()
            .position(|k| *k == key)
            .and_then(|i| self.0[i])
    }

    /// Read `{"x": .., "roll": .., ...}`; unknown keys and non-numbers are
    /// errors naming the key.
    pub fn from_json_str(text: &str, source: &str) -> Result<Init> {
        let v = crate::json::parse_text(text, source)?;
        let o = crate::json::Obj::new(&v, source, "")?;
        o.only(&INIT_KEYS)?;
        let mut init = Init::default();
        for k in INIT_KEYS {
            if let Some(x) = o.opt_f64(k)? {
                if k.starts_with('w') && x < 0.0 {
                    return Err(o.err(k, format!("rotor speed must be >= 0, found {x}")));
                }
                init.set(k, x);
            }
        }
        Ok(init)
    }

    /// The state of a trajectory row (and rotor speeds).
    pub fn from_row(row: &[f64; 12], rotor: Option<[f64; 4]>) -> Init {
        let mut init = Init::default();
        for (i, v) in row.iter().enumerate() {
            init.0[i] = Some(*v);
        }
        if let Some(w) = rotor {
            for i in 0..4 {
                init.0[12 + i] = Some(w[i]);
            }
        }
        init
    }
}

/// The initial state vector; errors if a state the rig holds is set non-zero.
pub fn initial_state(
    model: &Model,
    init: &Init,
    first: &Command,
    form: AttitudeForm,
) -> Result<State> {
    let rig = model.rig;
    for (i, key) in INIT_KEYS.iter().enumerate().take(12) {
        if let Some(v) = init.0[i] {
            if v != 0.0 && !rig.allows(key) {
                return Err(Error::msg(format!(
                    "initial state: key '{key}' = {v} is not a degree of freedom of rig {}",
                    rig.name()
                )));
            }
        }
    }
    let g = |k: &str| init.get(k).unwrap_or(0.0);
    let mut s = [0.0; NX];
    s[ix::P] = g("x");
    s[ix::P + 1] = g("y");
    s[ix::P + 2] = g("z");
    s[ix::V] = g("vx");
    s[ix::V + 1] = g("vy");
    s[ix::V + 2] = g("vz");
    let (roll, pitch, yaw) = (g("roll"), g("pitch"), g("yaw"));
    match form {
        AttitudeForm::Quaternion => {
            let q = quat_from_euler(roll, pitch, yaw);
            s[ix::ATT..ix::ATT + 4].copy_from_slice(&[q.w, q.x, q.y, q.z]);
        }
        AttitudeForm::Euler => {
            s[ix::ATT..ix::ATT + 3].copy_from_slice(&[roll, pitch, yaw]);
        }
    }
    s[ix::NU] = g("p");
    s[ix::NU + 1] = g("q");
    s[ix::NU + 2] = g("r");
    for i in 0..4 {
        s[ix::ROTOR + i] = init.0[12 + i].unwrap_or(first.w[i]);
    }
    Ok(s)
}

/// The trajectory row of a state; roll and yaw are unwrapped next to `prev`.
/// On a hinge the one angle is read straight from the quaternion (a rotation
/// about one axis by α has q = (cos α/2, sin α/2·axis)), so it stays
/// continuous beyond ±90° as the Euler equations of a hinge (θ̇ = q) give it.
pub fn state_to_row(
    s: &State,
    form: AttitudeForm,
    rig: Rig,
    prev: Option<&[f64; 12]>,
) -> [f64; 12] {
    let [mut roll, mut pitch, mut yaw] = match form {
        AttitudeForm::Euler => [s[ix::ATT], s[ix::ATT + 1], s[ix::ATT + 2]],
        AttitudeForm::Quaternion => match rig {
            Rig::HingeX => [2.0 * s[ix::ATT + 1].atan2(s[ix::ATT]), 0.0, 0.0],
            Rig::HingeY => [0.0, 2.0 * s[ix::ATT + 2].atan2(s[ix::ATT]), 0.0],
            _ => euler_from_rotation(&Model::rotation::<false>(s)),
        },
    };
    if let (AttitudeForm::Quaternion, Some(p)) = (form, prev) {
        roll = unwrap_near(roll, p[6]);
        yaw = unwrap_near(yaw, p[8]);
        if rig == Rig::HingeY {
            pitch = unwrap_near(pitch, p[7]);
        }
    }
    // `+ 0.0` turns a negative zero (from asin(−0)) into 0 for the files.
    [
        s[ix::P] + 0.0,
        s[ix::P + 1] + 0.0,
        s[ix::P + 2] + 0.0,
        s[ix::V] + 0.0,
        s[ix::V + 1] + 0.0,
        s[ix::V + 2] + 0.0,
        roll + 0.0,
        pitch + 0.0,
        yaw + 0.0,
        s[ix::NU] + 0.0,
        s[ix::NU + 1] + 0.0,
        s[ix::NU + 2] + 0.0,
    ]
}

/// How to integrate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimOptions {
    /// The RK4 step (s); FORMATS §5's default is 0.001.
    pub dt: f64,
    pub form: AttitudeForm,
}

impl Default for SimOptions {
    fn default() -> Self {
        SimOptions {
            dt: 1e-3,
            form: AttitudeForm::Quaternion,
        }
    }
}

/// A run that stopped because the state diverged.
#[derive(Clone, Debug, PartialEq)]
pub struct Diverged {
    /// When (s, on the inputs' clock).
    pub t: f64,
    /// What, naming the state.
    pub message: String,
    /// The rows computed before.
    pub partial: Trajectory,
}

impl std::fmt::Display for Diverged {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

/// Bounds beyond which a state is taken as diverged (a vehicle 1000 km away,
/// faster than 10 km/s, or spinning faster than 10⁵ rad/s has left physics).
const BOUNDS: [(&str, usize, usize, f64, &str); 4] = [
    ("position", ix::P, 3, 1e6, "m"),
    ("velocity", ix::V, 3, 1e4, "m/s"),
    ("body rate", ix::NU, 3, 1e5, "rad/s"),
    ("rotor speed", ix::ROTOR, 4, 1e6, "rad/s"),
];

/// Why a state is not sane, if it is not.
pub fn check_state(s: &State, t: f64) -> Option<String> {
    // The common case in one pass: every component within its bound (a NaN
    // fails the comparison, so it takes the slow path with its message).
    const LIMIT: [f64; NX] = {
        let mut l = [f64::MAX; NX];
        let mut b = 0;
        while b < BOUNDS.len() {
            let (_, start, n, bound, _) = BOUNDS[b];
            let mut i = start;
            while i < start + n {
                l[i] = bound;
                i += 1;
            }
            b += 1;
        }
        l
    };
    if s.iter().zip(LIMIT).all(|(v, l)| v.abs() <= l) {
        return None;
    }
    const NAMES: [&str; NX] = [
        "x", "y", "z", "vx", "vy", "vz", "q0", "q1", "q2", "q3", "p", "q", "r", "w1", "w2", "w3",
        "w4",
    ];
    for (i, v) in s.iter().enumerate() {
        if !v.is_finite() {
            return Some(format!(
                "simulation diverged at t = {t:.6} s: state '{}' is {v}",
                NAMES[i]
            ));
        }
    }
    for (what, start, n, bound, unit) in BOUNDS {
        for i in start..start + n {
            if s[i].abs() > bound {
                return Some(format!(
                    "simulation diverged at t = {t:.6} s: {what} '{}' = {:.4e} {unit} is beyond sane bounds (|{}| <= {bound:e})",
                    NAMES[i], s[i], NAMES[i]
                ));
            }
        }
    }
    None
}

/// A running simulation, advanced interval by interval (used by `simulate`,
/// by the flight loop and by the page).
#[derive(Clone, Debug)]
pub struct Simulator {
    pub model: Model,
    pub state: State,
    /// Time since the start (s): what time-dependent effects see.
    pub t: f64,
    /// The clock at the start (the first input row's t), for messages.
    pub t0: f64,
    pub opts: SimOptions,
    /// The commands given so far, with `input_delay`.
    delay: Option<DelayLine>,
}

impl Simulator {
    /// Start at `state`.
    pub fn new(model: Model, state: State, opts: SimOptions) -> Simulator {
        let delay = delay_line(&model);
        Simulator {
            model,
            state,
            t: 0.0,
            t0: 0.0,
            opts,
            delay,
        }
    }

    /// Replace the model (the same vehicle with other numbers: the state,
    /// the time and the commands given so far are kept).
    pub fn set_model(&mut self, model: Model) {
        let same =
            self.delay.as_ref().map(DelayLine::delay) == delay_line(&model).map(|l| l.delay());
        if !same {
            self.delay = delay_line(&model);
        }
        self.model = model;
    }

    /// Integrate `duration` seconds under the command `u` given now: held
    /// over the advance, or, with `input_delay`, acting `delay` later (the
    /// commands given before act until then).
    pub fn advance(&mut self, u: &Command, duration: f64) -> std::result::Result<(), String> {
        if duration <= 0.0 {
            return Ok(());
        }
        let Some(line) = self.delay.as_mut() else {
            return self.advance_held(u, duration);
        };
        line.push(self.t, *u);
        let (t_start, end) = (self.t, self.t + duration);
        let pieces = line.pieces(t_start, end);
        for (a, b, j) in pieces {
            let cmd = self.delay.as_ref().map_or(*u, |l| l.command(j));
            self.t = a;
            self.advance_held(&cmd, b - a)?;
        }
        self.t = end;
        if let Some(line) = self.delay.as_mut() {
            line.forget_before(end);
        }
        Ok(())
    }

    /// Integrate `duration` seconds under a command held over them.
    fn advance_held(&mut self, u: &Command, duration: f64) -> std::result::Result<(), String> {
        if duration <= 0.0 {
            return Ok(());
        }
        let (n, h) = self.pieces(duration);
        for i in 0..n {
            let t = self.t + i as f64 * h;
            // A step much longer than the fastest time scale is cut
            // (Model::split: 1 in ordinary flight).
            step_split(&self.model, self.opts.form, t, &mut self.state, u, h);
            self.check_piece(i, n, t + h)?;
        }
        self.finish(duration)
    }

    /// How an advance of `duration` is cut into steps of at most `dt`:
    /// their number and length.
    fn pieces(&self, duration: f64) -> (usize, f64) {
        let n = ((duration / self.opts.dt) - 1e-9).ceil().fmax(1.0) as usize;
        (n, duration / n as f64)
    }

    /// The state after step `i` of `n`, ending at time `t_end`, checked at
    /// every step but the last ([`Simulator::finish`] checks that one), so
    /// that the time named is when the state left physics, not the end of
    /// a long input interval; the time stops there on an error.
    fn check_piece(&mut self, i: usize, n: usize, t_end: f64) -> std::result::Result<(), String> {
        if i + 1 < n {
            if let Some(m) = check_state(&self.state, self.t0 + t_end) {
                self.t = t_end;
                return Err(m);
            }
        }
        Ok(())
    }

    /// The end of an advance of `duration`: the time moved on and the state
    /// checked.
    fn finish(&mut self, duration: f64) -> std::result::Result<(), String> {
        self.t += duration;
        match check_state(&self.state, self.t0 + self.t) {
            Some(m) => Err(m),
            None => Ok(()),
        }
    }

    /// [`Simulator::advance`] of `L` simulators in lockstep, their steps
    /// taken together ([`Batch::advance`], whose lanes are `sims`' models
    /// in order): the same states, times and errors as an advance of each.
    /// Simulators that are not alike (time, step, attitude form) advance
    /// one by one.
    pub fn advance_batch<const L: usize>(
        sims: &mut [&mut Simulator; L],
        batch: &Batch<L>,
        u: &[Command; L],
        duration: f64,
    ) -> [std::result::Result<(), String>; L] {
        let s0 = &sims[0];
        // With `input_delay` each lane's commands act over pieces of the
        // advance: stepped one by one.
        let alike = sims.iter().all(|s| {
            s.t == s0.t
                && s.opts.dt == s0.opts.dt
                && s.opts.form == AttitudeForm::Quaternion
                && s.delay.is_none()
        });
        if !alike || duration <= 0.0 {
            return std::array::from_fn(|i| sims[i].advance(&u[i], duration));
        }
        let t0 = s0.t;
        let (n, h) = s0.pieces(duration);
        let mut states: [State; L] = std::array::from_fn(|i| sims[i].state);
        let mut result: [Option<std::result::Result<(), String>>; L] =
            std::array::from_fn(|_| None);
        for i in 0..n {
            let t = t0 + i as f64 * h;
            {
                let models: [&Model; L] = std::array::from_fn(|l| &sims[l].model);
                batch.advance(models, t, &mut states, u, h);
            }
            for (l, sim) in sims.iter_mut().enumerate() {
                if result[l].is_some() {
                    continue;
                }
                sim.state = states[l];
                if let Err(m) = sim.check_piece(i, n, t + h) {
                    result[l] = Some(Err(m));
                }
            }
            if result.iter().all(Option::is_some) {
                break;
            }
        }
        std::array::from_fn(|l| result[l].take().unwrap_or_else(|| sims[l].finish(duration)))
    }

    /// The trajectory row of the current state.
    pub fn row(&self, prev: Option<&[f64; 12]>) -> [f64; 12] {
        state_to_row(&self.state, self.opts.form, self.model.rig, prev)
    }

    /// Actual rotor speeds under command `u`.
    pub fn rotor(&self, u: &Command) -> [f64; 4] {
        self.model.rotor_speeds(&self.state, u)
    }
}

/// The delay line of a model with `input_delay`.
fn delay_line(model: &Model) -> Option<DelayLine> {
    model
        .params
        .effects
        .input_delay
        .as_ref()
        .filter(|d| d.delay > 0.0)
        .map(|d| DelayLine::new(d.delay))
}

/// Simulate `inputs` from `init` on `model` (whose rig is `model.rig`).
pub fn simulate(
    model: &Model,
    inputs: &Inputs,
    init: &Init,
    opts: SimOptions,
) -> std::result::Result<Trajectory, Diverged> {
    let mut out = Trajectory::default();
    if inputs.is_empty() {
        return Ok(out);
    }
    let first = inputs.command(0);
    let s0 = initial_state(model, init, &first, opts.form).map_err(|e| Diverged {
        t: inputs.t[0],
        message: e.to_string(),
        partial: Trajectory::default(),
    })?;
    let t0 = inputs.t[0];
    let mut sim = Simulator::new(model.clone(), s0, opts);
    sim.t0 = t0;
    let n = inputs.len();
    out.t.reserve(n);
    out.x.reserve(n);
    out.rotor.reserve(n);
    for i in 0..n {
        let u = inputs.command(i);
        let row = sim.row(out.x.last());
        out.t.push(inputs.t[i]);
        out.x.push(row);
        out.rotor.push(sim.rotor(&u));
        if i + 1 < n {
            let dur = inputs.t[i + 1] - inputs.t[i];
            if let Err(message) = sim.advance(&u, dur) {
                return Err(Diverged {
                    t: t0 + sim.t,
                    message,
                    partial: out,
                });
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::params::Params;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn divergence_names_the_step_it_happened_at() {
        // A 1 mg vehicle under full thrust leaves the bounds within
        // microseconds: inside the first 1 s input interval, not at its end.
        let p = Params {
            mass: 1e-6,
            ..Params::default()
        };
        let w = 2000.0;
        let inputs = Inputs {
            t: vec![0.0, 1.0, 2.0],
            w: vec![[w; 4]; 3],
            m: vec![[0.0; 3]; 3],
        };
        let model = Model::new(&p, Rig::Free);
        let d = simulate(&model, &inputs, &Init::default(), SimOptions::default()).unwrap_err();
        assert!(d.t > 0.0 && d.t <= 0.002, "{}", d.t);
        let want = format!("simulation diverged at t = {:.6} s: velocity 'vz' = ", d.t);
        assert!(d.message.starts_with(&want), "{}", d.message);
        assert_eq!(d.partial.t, vec![0.0]);
    }
}
