//! Synthetic logs: what a bench or a flight would have recorded if the
//! vehicle obeyed `plant` (with whatever hidden effect it holds), with the
//! noise, sampling and gaps of real loggers. Used by the tests (an effect is
//! hidden in the data and must be found) and by the page's example logs.
//!
//! A log is made by simulating the plant at 1 ms steps under a feedback law
//! that updates its commands at the log's sample times (so the logged
//! commands are exactly the zero-order-hold inputs), then adding white noise
//! to the measured channels and wrapping angles into (−π, π].

use super::log::CHANNELS;
use crate::integrator::{initial_state, Init, SimOptions, Simulator};
use crate::model::dynamics::{AttitudeForm, Command};
use crate::model::rotor::map_matrix;
use crate::{Model, Params, Rig};
use rand::{Rng, SeedableRng};
use std::fmt::Write;

/// Noise standard deviations of the measured channels.
#[derive(Clone, Copy, Debug)]
pub struct Noise {
    pub pos: f64,
    pub vel: f64,
    pub ang: f64,
    pub rate: f64,
}

impl Noise {
    /// Typical of a motion-capture flight log.
    pub const TYPICAL: Noise = Noise {
        pos: 0.002,
        vel: 0.01,
        ang: 0.004,
        rate: 0.02,
    };
    /// Motion capture of positions and angles alone (0.5 mm, 0.004 rad),
    /// as a lab logs a vehicle whose rotor speeds it also measures.
    pub const MOCAP: Noise = Noise {
        pos: 0.0005,
        vel: 0.0,
        ang: 0.004,
        rate: 0.0,
    };
    /// No noise.
    pub const NONE: Noise = Noise {
        pos: 0.0,
        vel: 0.0,
        ang: 0.0,
        rate: 0.0,
    };

    /// This noise scaled by `f`.
    pub fn scaled(self, f: f64) -> Noise {
        Noise {
            pos: self.pos * f,
            vel: self.vel * f,
            ang: self.ang * f,
            rate: self.rate * f,
        }
    }

    fn of(&self, c: usize) -> f64 {
        match c {
            0..=2 => self.pos,
            3..=5 => self.vel,
            6..=8 => self.ang,
            _ => self.rate,
        }
    }
}

/// How a synthetic log is sampled and what it records.
#[derive(Clone, Debug)]
pub struct SynthOptions {
    pub rate_hz: f64,
    pub duration: f64,
    pub noise: Noise,
    pub seed: u64,
    /// Jitter the sample times by up to ±30 % of the interval.
    pub uneven: bool,
    /// Which channels the log records (by name).
    pub channels: Vec<&'static str>,
    /// Record the actual rotor speeds as `wm1..wm4` (FORMATS v2 §3.3), with
    /// this relative noise (σ as a fraction of the speed); None: not recorded.
    pub measured_speeds: Option<f64>,
}

impl SynthOptions {
    /// Every channel, at `rate_hz` for `duration` s.
    pub fn new(rate_hz: f64, duration: f64, noise: Noise, seed: u64) -> SynthOptions {
        SynthOptions {
            rate_hz,
            duration,
            noise,
            seed,
            uneven: false,
            channels: CHANNELS.to_vec(),
            measured_speeds: None,
        }
    }
}

/// Sample times of a log.
fn sample_times(o: &SynthOptions, rng: &mut impl Rng) -> Vec<f64> {
    let dt = 1.0 / o.rate_hz;
    let n = (o.duration * o.rate_hz).round() as usize + 1;
    (0..n)
        .map(|i| {
            let j = if o.uneven && i > 0 && i + 1 < n {
                rng.gen_range(-0.3..0.3) * dt
            } else {
                0.0
            };
            // Round to the microsecond, as a logger's clock would.
            ((i as f64 * dt + j) * 1e6).round() / 1e6
        })
        .collect()
}

/// What a feedback law sees and returns at a sample.
pub struct Sample<'a> {
    pub t: f64,
    /// True state x, y, z, vx, vy, vz, roll, pitch, yaw, p, q, r.
    pub x: &'a [f64; 12],
}

/// Simulate `plant` on `rig` from `init`, calling `law` at every sample for
/// the commands held until the next one; returns the CSV text of the log.
pub fn make_log(
    plant: &Params,
    rig: Rig,
    init: &Init,
    o: &SynthOptions,
    mut law: impl FnMut(&Sample) -> Command,
) -> String {
    let mut rng = rand::rngs::StdRng::seed_from_u64(o.seed);
    let times = sample_times(o, &mut rng);
    let model = Model::new(plant, rig);
    let first = law(&Sample {
        t: 0.0,
        x: &[0.0; 12],
    });
    let s0 = initial_state(&model, init, &first, AttitudeForm::Quaternion).unwrap_or([0.0; 17]);
    let mut sim = Simulator::new(model, s0, SimOptions::default());
    let mut rows: Vec<[f64; 12]> = Vec::with_capacity(times.len());
    let mut cmds: Vec<Command> = Vec::with_capacity(times.len());
    let mut speeds: Vec<[f64; 4]> = Vec::with_capacity(times.len());
    let mut prev: Option<[f64; 12]> = None;
    for (i, &t) in times.iter().enumerate() {
        let x = sim.row(prev.as_ref());
        let u = law(&Sample { t, x: &x });
        rows.push(x);
        speeds.push(sim.rotor(&u));
        cmds.push(u);
        prev = Some(x);
        if i + 1 < times.len() && sim.advance(&u, times[i + 1] - t).is_err() {
            break;
        }
    }
    let n = rows.len();
    let has_m = cmds.iter().any(|c| c.m != [0.0; 3]);
    let chans: Vec<usize> = o
        .channels
        .iter()
        .filter_map(|name| CHANNELS.iter().position(|c| c == name))
        .collect();
    let mut s = String::with_capacity(n * 160);
    let _ = writeln!(s, "# rig: {}", rig.name());
    let _ = writeln!(s, "# synthetic: quadlab diagnosis::synth, seed {}", o.seed);
    s.push_str("t,w1,w2,w3,w4");
    if has_m {
        s.push_str(",mx,my,mz");
    }
    if o.measured_speeds.is_some() {
        s.push_str(",wm1,wm2,wm3,wm4");
    }
    for &c in &chans {
        s.push(',');
        s.push_str(CHANNELS[c]);
    }
    s.push('\n');
    let normal = rand_distr::StandardNormal;
    let pi = std::f64::consts::PI;
    for i in 0..n {
        let u = &cmds[i];
        let _ = write!(
            s,
            "{},{},{},{},{}",
            times[i], u.w[0], u.w[1], u.w[2], u.w[3]
        );
        if has_m {
            let _ = write!(s, ",{},{},{}", u.m[0], u.m[1], u.m[2]);
        }
        if let Some(rel) = o.measured_speeds {
            for w in speeds[i] {
                let _ = write!(s, ",{}", w * (1.0 + rel * rng.sample::<f64, _>(normal)));
            }
        }
        for &c in &chans {
            let mut v = rows[i][c] + o.noise.of(c) * rng.sample::<f64, _>(normal);
            if (6..9).contains(&c) {
                v = (v + pi).rem_euclid(2.0 * pi) - pi;
            }
            let _ = write!(s, ",{v}");
        }
        s.push('\n');
    }
    s
}

/// Rotor speeds that give thrust `thrust` and moments `tau` (least squares
/// through the rotor map of the *nominal* parameters, clamped to [0, ω_max]).
pub fn mix(nominal: &Params, thrust: f64, tau: [f64; 3]) -> [f64; 4] {
    let m = map_matrix(nominal);
    let a = nalgebra::Matrix4::from_fn(|r, c| m[r][c]);
    let rhs = nalgebra::Vector4::new(thrust, tau[0], tau[1], tau[2]);
    let w2 = a
        .svd(true, true)
        .solve(&rhs, 1e-15)
        .unwrap_or_else(|_| nalgebra::Vector4::zeros());
    let w_max = nominal.max_speed();
    [0, 1, 2, 3].map(|i| w2[i].max(0.0).sqrt().min(w_max))
}

/// A bench run: rotors near hover thrust, a PD law on the rig's free angles
/// tracking a square wave, external moment pulses, and a slow change of the
/// collective (so that every bench effect shows).
pub fn bench_log(plant: &Params, nominal: &Params, rig: Rig, o: &SynthOptions) -> String {
    let free = rig.free_rates();
    let inertia = nominal.inertia;
    let wn = 6.0;
    let zeta = 0.5;
    let hover_t = nominal.mass * nominal.g;
    let mut init = Init::default();
    for (ax, name) in ["roll", "pitch", "yaw"].iter().enumerate() {
        if free[ax] {
            init.set(name, 0.1);
        }
    }
    make_log(plant, rig, &init, o, |s| {
        let t = s.t;
        let mut tau = [0.0; 3];
        let mut m = [0.0; 3];
        for ax in 0..3 {
            if !free[ax] {
                continue;
            }
            let phase = ax as f64 * 0.7;
            let i = inertia[ax];
            if ax == 2 {
                // Yaw: the rotors' drag moments are weak, so the bench turns
                // the vehicle with a known external moment (mz) tracking a
                // slower square wave; the rotors only damp.
                let reference = 0.4
                    * if (t * 0.3 + 0.25).fract() < 0.5 {
                        1.0
                    } else {
                        -1.0
                    };
                m[2] = i * (25.0 * (reference - s.x[8]) - 6.0 * s.x[11]);
                tau[2] = -i * 0.5 * s.x[11];
                continue;
            }
            let reference =
                0.25 * if ((t + phase) * 0.4).fract() < 0.5 {
                    1.0
                } else {
                    -1.0
                } + 0.1 * (1.7 * t + phase).sin();
            tau[ax] = i * (wn * wn * (reference - s.x[6 + ax]) - 2.0 * zeta * wn * s.x[9 + ax]);
            // Known moment pulses (a mass hung on the bench).
            if ax < 2 && ((t + 0.3 * ax as f64) * 0.25).fract() < 0.15 {
                m[ax] = 0.3 * i * wn * wn;
            }
        }
        let collective = hover_t * (0.8 + 0.3 * (0.3 * t).sin());
        Command {
            w: mix(nominal, collective, tau),
            m,
        }
    })
}

/// The excitation path of a synthetic free flight (position target and
/// heading at time `t` of a flight of `duration` s): a climb from just above
/// the floor, a Lissajous figure at up to about 1 m/s through heights of
/// 0.5–1.5 m with a slow heading swing, and a low hover at the end (so that
/// drag, wind, ground effect, gyroscopic and rotor effects all show).
pub fn flight_path(t: f64, duration: f64) -> ([f64; 3], f64) {
    let smooth = |x: f64| {
        let x = x.clamp(0.0, 1.0);
        x * x * (3.0 - 2.0 * x)
    };
    let climb = 2.0;
    let land = 0.85 * duration;
    let tau = (t - climb).max(0.0);
    let fade_in = smooth(tau / 2.0);
    let lx = fade_in * 1.2 * (0.7 * tau).sin();
    let ly = fade_in * 0.9 * (1.1 * tau).sin();
    let lz = 1.0 + fade_in * 0.5 * (0.5 * tau).sin();
    // Brisk heading swings: they spin the rotors apart (Ω = ω1 − ω2 + ω3 − ω4)
    // while the vehicle rolls and pitches, which the gyroscopic and
    // rotational-drag moments need to show.
    let yaw = fade_in * (1.2 * (0.9 * tau).sin() + 0.4 * (2.3 * tau).sin());
    let z_start = 0.05;
    let z_end = 0.1;
    let up = smooth(t / climb);
    let down = smooth((t - land) / 1.5);
    let z = if t < climb {
        z_start + (1.0 - z_start) * up
    } else {
        lz * (1.0 - down) + z_end * down
    };
    (
        [lx * (1.0 - down), ly * (1.0 - down), z],
        yaw * (1.0 - down),
    )
}

/// A free flight along [`flight_path`] flown by quadlab's own controller
/// (position cascade, default gains for `nominal`, updated at the log's
/// rate): the plant may hold effects the controller's model does not know.
pub fn controlled_flight_log(
    plant: &Params,
    nominal: &Params,
    o: &SynthOptions,
) -> crate::Result<String> {
    use crate::control::controller::{Controller, ControllerConfig, Setpoint};
    let mut cfg = ControllerConfig::for_params(nominal)?;
    cfg.rate_hz = o.rate_hz;
    let mut ctl = Controller::new(nominal, &cfg)?;
    let d = o.duration;
    Ok(flight_log(plant, o, move |s| {
        let (pos, yaw) = flight_path(s.t, d);
        let out = ctl.update(&Setpoint::Position { pos, yaw }, s.x);
        Command {
            w: out.w(),
            m: [0.0; 3],
        }
    }))
}

/// A free flight along [`flight_path`], starting at rest just above the
/// floor; `law` is the closed loop (it sees the true state at each sample).
pub fn flight_log(plant: &Params, o: &SynthOptions, law: impl FnMut(&Sample) -> Command) -> String {
    let mut init = Init::default();
    init.set("z", flight_path(0.0, o.duration).0[2]);
    make_log(plant, Rig::Free, &init, o, law)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnosis::log::Log;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn a_bench_log_reads_back_with_its_rig_and_noise_level() {
        let p = Params::preset("testbench-1200").unwrap();
        let o = SynthOptions::new(200.0, 5.0, Noise::TYPICAL, 3);
        let text = bench_log(&p, &p, Rig::HingeX, &o);
        let log = Log::read(&text, "synth.csv", None).unwrap();
        assert_eq!(log.rig, Rig::HingeX);
        assert_eq!(log.len(), 1001);
        let roll = log.meas[6].as_ref().unwrap();
        let sigma = crate::diagnosis::estimate::noise_sigma(&log.t, roll);
        assert!((sigma - 0.004).abs() < 0.001, "{sigma}");
        assert!(
            roll.iter().any(|&r| r > 0.15) && roll.iter().any(|&r| r < -0.15),
            "the law tracks its square wave"
        );
    }
}
