//! Benchmark workloads, shared by the criterion benches (natively) and the
//! wasm runner in Node (`examples/bench_wasm.rs`), so that both time exactly
//! the same work. Each returns a value that depends on the whole computation,
//! so the optimiser cannot drop it.

use crate::effects::*;
use crate::integrator::{rk4, simulate, Init, Inputs, SimOptions};
use crate::model::dynamics::{AttitudeForm, Command};
use crate::{Model, Params, Rig};

/// The 450-class vehicle with every free-flight effect of CONTRACT §4 on.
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
    e.motor_imbalance = Some(MotorImbalance {
        motor: 3,
        delta: -0.02,
    });
    p
}

/// `n` RK4 steps of 1 ms of the full model near hover; returns the final z.
pub fn rk4_steps(n: usize) -> f64 {
    let p = full_model_params();
    let model = Model::new(&p, Rig::Free);
    let wh = p.hover_speed();
    let u = Command {
        w: [wh * 1.001, wh, wh * 0.999, wh],
        m: [0.0; 3],
    };
    let mut init = Init::default();
    init.set("z", 1.0);
    let mut s = crate::integrator::initial_state(&model, &init, &u, AttitudeForm::Quaternion)
        .expect("state");
    let s0 = s;
    for i in 0..n {
        rk4::step::<false>(&model, (i % 1000) as f64 * 1e-3, &mut s, &u, 1e-3);
        if i % 1000 == 999 {
            s = s0; // stay near hover: a bounded, representative state
        }
    }
    s[2]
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
