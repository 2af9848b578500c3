//! Benchmark workloads, shared by the criterion benches (natively) and the
//! wasm runner in Node (`examples/bench_wasm.rs`), so that both time exactly
//! the same work. Each returns a value that depends on the whole computation,
//! so the optimiser cannot drop it.

use crate::effects::*;
use crate::integrator::batch::{Batch, LANES};
use crate::integrator::{rk4, simulate, Init, Inputs, SimOptions};
use crate::lanes::Lanes;
use crate::model::dynamics::{AttitudeForm, Command, State, NX};
use crate::{Model, Params, Rig};

/// The 450-class vehicle with every free-flight effect of FORMATS §4 on.
pub fn full_model_params() -> Params {
    let mut p = Params::preset("luukkonen-450").expect("preset");
    let e = &mut p.effects;
    e.quadratic_drag = Some(QuadraticDrag {
        k: [0.02, 0.03, 0.05],
    });
    e.rotational_drag = Some(RotationalDrag {
        k_eta: [1e-4, 1e-4, 2e-4],
    });
    e.gyroscopic = Some(Gyroscopic { j_r: 3.357e-5 });
    e.motor_lag = Some(MotorLag { tau_m: 0.03 });
    e.ground_effect = Some(GroundEffect { r_p: 0.12 });
    e.battery_sag = Some(BatterySag { sigma: 0.001 });
    e.wind = Some(Wind {
        f_w: [0.1, -0.2, 0.0],
    });
    e.motor_imbalance = Some(MotorImbalance::one(3, -0.02));
    p
}

/// Steps per repetition of the RK4 workload.
pub const RK4_STEPS: usize = 10_000;

/// The RK4 workloads' vehicle near hover: its model, a command of nearly
/// the hover speeds, and the state at 1 m.
fn near_hover(p: &Params) -> (Model, Command, State) {
    let model = Model::new(p, Rig::Free);
    let wh = p.hover_speed();
    let u = Command {
        w: [wh * 1.001, wh, wh * 0.999, wh],
        m: [0.0; 3],
    };
    let mut init = Init::default();
    init.set("z", 1.0);
    let s = crate::integrator::initial_state(&model, &init, &u, AttitudeForm::Quaternion)
        .expect("state");
    (model, u, s)
}

/// `n` RK4 steps of 1 ms of the full model near hover; returns the final z.
pub fn rk4_steps(n: usize) -> f64 {
    let (model, u, s0) = near_hover(&full_model_params());
    let mut s = s0;
    for i in 0..n {
        rk4::step::<false>(&model, (i % 1000) as f64 * 1e-3, &mut s, &u, 1e-3);
        if i % 1000 == 999 {
            s = s0; // stay near hover: a bounded, representative state
        }
    }
    s[2]
}

/// `n` RK4 steps of 1 ms of the full model near hover as in [`rk4_steps`],
/// taken by [`LANES`] vehicles in lockstep ([`Batch`]): four vehicles with
/// every effect, each with its own mass, k and drag (as a Monte Carlo's
/// draws), `n / LANES` steps each; returns the sum of the final heights.
pub fn rk4_batch_steps(n: usize) -> f64 {
    rk4_batch_steps_on(n, false)
}

/// [`rk4_batch_steps`], with `baseline`: by the code for any processor of
/// the target ([`Batch::baseline`]; on x86-64 without AVX2).
pub fn rk4_batch_steps_on(n: usize, baseline: bool) -> f64 {
    let vehicles: Vec<(Model, Command, State)> = (0..LANES)
        .map(|i| {
            let mut p = full_model_params();
            p.mass *= 1.0 + 0.01 * i as f64;
            p.k *= 1.0 + 0.005 * i as f64;
            near_hover(&p)
        })
        .collect();
    let batch = Batch::<LANES>::new(std::array::from_fn(|i| &vehicles[i].0)).expect("same effects");
    let batch = if baseline { batch.baseline() } else { batch };
    let lanes = |f: &dyn Fn(usize) -> f64| Lanes::<LANES>::gather(f);
    let x0: [Lanes<LANES>; NX] = std::array::from_fn(|j| lanes(&|i| vehicles[i].2[j]));
    let w: [Lanes<LANES>; 4] = std::array::from_fn(|j| lanes(&|i| vehicles[i].1.w[j]));
    let m = [Lanes::<LANES>([0.0; LANES]); 3];
    let mut x = x0;
    for i in 0..n / LANES {
        batch.step_lanes((i % 1000) as f64 * 1e-3, &mut x, &w, &m, 1e-3);
        if i % 1000 == 999 {
            x = x0; // stay near hover: a bounded, representative state
        }
    }
    x[2].0.iter().sum()
}

/// Inputs of a 10 s open-loop manoeuvre at 1 kHz (a gentle multisine).
pub fn multisine_inputs(p: &Params, secs: f64, rate: f64) -> Inputs {
    let wh = p.hover_speed();
    let n = (secs * rate) as usize + 1;
    let t: Vec<f64> = (0..n).map(|i| i as f64 / rate).collect();
    let w = t
        .iter()
        .map(|&t| {
            let mut w = [wh; 4];
            for (i, wi) in w.iter_mut().enumerate() {
                *wi *= 1.0 + 0.002 * ((1.0 + i as f64) * t).sin();
            }
            w
        })
        .collect();
    Inputs {
        m: vec![[0.0; 3]; n],
        t,
        w,
    }
}

/// A 10 s simulation at 1 kHz of the full model; returns the final x.
pub fn simulate_10s() -> f64 {
    let p = full_model_params();
    let model = Model::new(&p, Rig::Free);
    let u = multisine_inputs(&p, 10.0, 1000.0);
    let mut init = Init::default();
    init.set("z", 1.0);
    match simulate(&model, &u, &init, SimOptions::default()) {
        Ok(tr) => tr.x.last().map_or(0.0, |r| r[0]),
        Err(d) => d.t,
    }
}

/// A 10 s closed-loop hover at 1 kHz (controller and RK4 step both 1 ms) of
/// the full model, the controller knowing the full model too; returns the
/// final z.
pub fn fly_10s() -> f64 {
    use crate::control::controller::ControllerConfig;
    use crate::control::fly::{fly, FlyOptions};
    use crate::control::scenario::Scenario;
    let p = full_model_params();
    let mut cfg = ControllerConfig::for_params(&p).expect("controller");
    cfg.rate_hz = 1000.0;
    let sc = Scenario::builtin("hover").expect("scenario");
    let opts = FlyOptions {
        duration: Some(10.0),
        ..Default::default()
    };
    match fly(&p, &p, &cfg, &sc, &opts) {
        Ok(r) => r.log.trajectory.x.last().map_or(0.0, |x| x[2]),
        Err(_) => f64::NAN,
    }
}

/// Rows of the bench-fit workload.
pub const FIT_ROWS: usize = 1_000_000;

/// A synthetic thrust-stand log of `rows` rows: `t,pwm,w,thrust` (µs,
/// rad/s, N), f = 1.18e-5·ω² plus 0.02 N of noise (seeded). The same file
/// `benches/fit.rs` fits and `scripts/bench.sh` hands to `quadlab fit`.
pub fn bench_csv(rows: usize) -> String {
    use rand::SeedableRng;
    use rand_distr::{Distribution, Normal};
    use std::fmt::Write;
    let mut rng = crate::montecarlo::Draws::seed_from_u64(1);
    let noise = Normal::new(0.0, 0.02).expect("sigma > 0");
    let mut s = String::with_capacity(rows * 40);
    s.push_str("t,pwm,w,thrust\n");
    for i in 0..rows {
        let t = i as f64 * 1e-3;
        let pwm = 1150.0 + (i % 850) as f64;
        let w = 0.9 * (pwm - 1000.0);
        let f = 1.18e-5 * w * w + noise.sample(&mut rng);
        let _ = writeln!(s, "{t:.3},{pwm},{w:.3},{f:.5}");
    }
    s
}

/// Parse a bench CSV (the first half of the fit workload).
pub fn parse_bench(text: &str) -> crate::io::bench::BenchData {
    crate::io::bench::BenchData::parse(text, "bench.csv").expect("bench file parses")
}

/// The `thrust-speed` fit (f = k·ω², QR least squares) of parsed bench data;
/// returns k.
pub fn fit_thrust_speed(data: &crate::io::bench::BenchData) -> f64 {
    use crate::identification::{fit, FitOptions, Kind};
    fit(data, Kind::ThrustSpeed, &FitOptions::default()).map_or(f64::NAN, |r| r.value("k"))
}

/// The preset of the diagnosis workload's baseline.
pub const DIAGNOSIS_PRESET: &str = "luukkonen-450-nodrag";

/// The baseline of the diagnosis workload: the 450 without drag.
pub fn diagnosis_nominal() -> Params {
    Params::preset(DIAGNOSIS_PRESET).expect("preset")
}

/// A free-flight log of the nominal vehicle with a hidden `motor_lag`
/// (tau_m = 40 ms), typical motion-capture noise, flown by quadlab's
/// controller along the synthetic path: `rate_hz` for `secs` seconds.
pub fn diagnosis_log_of(rate_hz: f64, secs: f64, seed: u64) -> String {
    use crate::diagnosis::synth::{controlled_flight_log, Noise, SynthOptions};
    let nominal = diagnosis_nominal();
    let mut plant = nominal.clone();
    plant.effects.motor_lag = Some(MotorLag { tau_m: 0.04 });
    controlled_flight_log(
        &plant,
        &nominal,
        &SynthOptions::new(rate_hz, secs, Noise::TYPICAL, seed),
    )
    .expect("synthetic log")
}

/// The log of the diagnosis workload: 30 s at 250 Hz.
pub fn diagnosis_log() -> String {
    diagnosis_log_of(250.0, 30.0, 1)
}

/// Read and diagnose a log against [`diagnosis_nominal`]; returns the gain
/// (the verdict is checked by the caller, e.g. the bench runner).
pub fn diagnose_log(text: &str) -> (String, f64) {
    use crate::diagnosis::{diagnose, log::Log, Options};
    let log = Log::read(text, "bench.csv", None).expect("log parses");
    match diagnose(&log, &diagnosis_nominal(), Options::default()) {
        Ok(r) => (r.verdict, r.gain),
        Err(e) => (format!("error: {e}"), f64::NAN),
    }
}

/// The Monte Carlo workload: 1000 closed-loop flights of 5 s at 1 kHz
/// (controller and RK4 step both 1 ms; `step-z`, in open space) of the 450
/// with its thrust coefficient drawn from a `thrust-speed` fit with a 2 %
/// standard error, and the 5/50/95 % bands of the 12 trajectory channels.
/// Natively the runs are spread over the cores. Returns the largest width
/// of the z band (m).
pub fn montecarlo_1000() -> f64 {
    montecarlo_1000_on(0)
}

/// [`montecarlo_1000`] on `threads` threads (0: one per core; wasm has one):
/// one thread natively is what wasm is compared with.
pub fn montecarlo_1000_on(threads: usize) -> f64 {
    use crate::control::controller::ControllerConfig;
    use crate::control::fly::FlyOptions;
    use crate::control::scenario::Scenario;
    use crate::montecarlo::{fly_bands, McOptions, Uncertainty};
    let p = Params::preset("luukkonen-450").expect("preset");
    let unc = Uncertainty::new(
        "thrust-speed",
        &["k"],
        &[p.k],
        vec![vec![(0.02 * p.k).powi(2)]],
    )
    .expect("covariance");
    let mut cfg = ControllerConfig::for_params(&p).expect("controller");
    cfg.rate_hz = 1000.0;
    let sc = Scenario::builtin("step-z").expect("scenario");
    let fly = FlyOptions {
        duration: Some(5.0),
        ..Default::default()
    };
    let mc = McOptions {
        runs: 1000,
        threads,
        ..Default::default()
    };
    match fly_bands(&p, &unc, &cfg, &sc, &fly, &mc) {
        Ok(r) => {
            let z = r.bands.channel("z").unwrap_or(0);
            (0..r.bands.t.len())
                .map(|i| r.bands.p95[z][i] - r.bands.p05[z][i])
                .fold(0.0, f64::max)
        }
        Err(_) => f64::NAN,
    }
}
