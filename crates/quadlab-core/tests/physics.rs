//! Physics of the model, tested against first principles: equilibria,
//! analytic solutions, conservation laws, symmetry and signs (FORMATS §1, §4),
//! never against the simulator's own earlier output.

#[cfg(target_arch = "wasm32")]
use wasm_bindgen_test::wasm_bindgen_test as test;

use glam::DVec3;
use quadlab_core::effects::*;
use quadlab_core::integrator::reference;
use quadlab_core::integrator::{simulate, Init, Inputs, SimOptions};
use quadlab_core::model::dynamics::{ix, AttitudeForm, Command, State, NX};
use quadlab_core::model::frames::rotation_from_quat;
use quadlab_core::model::linear::linearize_hover;
use quadlab_core::{Model, Params, Rig};

fn bare() -> Params {
    Params::preset("luukkonen-450-nodrag").unwrap()
}

/// Inputs at 1 kHz for `secs` from a command function.
fn inputs(secs: f64, rate: f64, f: impl Fn(f64) -> [f64; 4]) -> Inputs {
    let n = (secs * rate).round() as usize + 1;
    let t: Vec<f64> = (0..n).map(|i| i as f64 / rate).collect();
    let w = t.iter().map(|&t| f(t)).collect();
    Inputs {
        m: vec![[0.0; 3]; n],
        t,
        w,
    }
}

fn state_at(model: &Model, init: &Init, w: [f64; 4]) -> State {
    quadlab_core::integrator::initial_state(
        model,
        init,
        &Command { w, m: [0.0; 3] },
        AttitudeForm::Quaternion,
    )
    .unwrap()
}

#[test]
fn hover_is_an_equilibrium() {
    for layout in [
        quadlab_core::model::Layout::Plus,
        quadlab_core::model::Layout::X,
    ] {
        let mut p = Params::preset("luukkonen-450").unwrap();
        p.layout = layout;
        let wh = p.hover_speed();
        let tr = simulate(
            &Model::new(&p, Rig::Free),
            &inputs(10.0, 100.0, |_| [wh; 4]),
            &Init::default(),
            SimOptions::default(),
        )
        .unwrap();
        for row in &tr.x {
            for v in row {
                assert!(v.abs() < 1e-9, "hover drifted: {row:?}");
            }
        }
    }
}

#[test]
fn free_fall_is_a_parabola() {
    let p = bare();
    let tr = simulate(
        &Model::new(&p, Rig::Free),
        &inputs(3.0, 100.0, |_| [0.0; 4]),
        &Init::default(),
        SimOptions::default(),
    )
    .unwrap();
    for (t, row) in tr.t.iter().zip(&tr.x) {
        assert!((row[2] + 0.5 * p.g * t * t).abs() < 1e-9);
        assert!((row[5] + p.g * t).abs() < 1e-9);
    }
}

/// Inertial angular momentum R·(I·ν + J_r·Ω·ẑ) and rotational energy ½·νᵀIν.
fn momentum_energy(model: &Model, s: &State, p: &Params, omega: f64) -> (DVec3, f64) {
    let i = DVec3::from_array(p.inertia);
    let nu = DVec3::new(s[ix::NU], s[ix::NU + 1], s[ix::NU + 2]);
    let r = rotation_from_quat([s[ix::ATT], s[ix::ATT + 1], s[ix::ATT + 2], s[ix::ATT + 3]]);
    let j_r = model
        .params
        .effects
        .gyroscopic
        .as_ref()
        .map_or(0.0, |g| g.j_r);
    let h = r * (i * nu + DVec3::new(0.0, 0.0, j_r * omega));
    (h, 0.5 * nu.dot(i * nu))
}

#[test]
fn torque_free_body_conserves_momentum_and_energy() {
    let mut p = bare();
    p.inertia = [0.01, 0.02, 0.03]; // asymmetric: the intermediate axis tumbles
    for gyro in [false, true] {
        // With rotors spinning and gyroscopic coupling, the total momentum
        // (body plus rotors) is conserved; the rotor torques cancel when
        // opposite rotors spin equally and the yaw drag torque balances.
        let (w, omega) = if gyro {
            p.effects.gyroscopic = Some(Gyroscopic { j_r: 3.357e-4 });
            p.b = 0.0;
            ([500.0, 300.0, 500.0, 300.0], 400.0)
        } else {
            ([0.0; 4], 0.0)
        };
        let model = Model::new(&p, Rig::Free);
        let mut init = Init::default();
        init.set("p", 1.0);
        init.set("q", 2.0e-3);
        init.set("r", -0.5);
        init.set("roll", 0.3);
        let mut s = state_at(&model, &init, w);
        let (h0, e0) = momentum_energy(&model, &s, &p, omega);
        let u = Command { w, m: [0.0; 3] };
        for i in 0..10_000 {
            quadlab_core::integrator::rk4::step::<false>(&model, i as f64 * 1e-3, &mut s, &u, 1e-3);
        }
        let (h1, e1) = momentum_energy(&model, &s, &p, omega);
        assert!(
            (h1 - h0).length() < 1e-9 * h0.length(),
            "momentum: {h0} → {h1}"
        );
        assert!((e1 - e0).abs() < 1e-9 * e0, "energy: {e0} → {e1}");
    }
}

#[test]
fn fast_spins_and_stiff_gyroscopic_coupling_keep_their_physics() {
    use quadlab_core::integrator::Simulator;
    // A symmetric body spinning at r about its axis of symmetry: ν stays
    // (0, 0, r) and the yaw grows as r·t exactly. At 2000 rad/s a whole
    // 1 ms step turns the quaternion by 1 rad, where RK4's phase error is
    // 8e-3 rad a step; the simulator cuts such steps (Model::split). (The
    // rows, 2 rad apart, still unwrap.)
    let mut p = bare();
    p.inertia = [0.01, 0.01, 0.02];
    let model = Model::new(&p, Rig::Free);
    let r = 2000.0;
    let mut init = Init::default();
    init.set("z", 100.0);
    init.set("r", r);
    let tr = simulate(
        &model,
        &inputs(0.2, 1000.0, |_| [0.0; 4]),
        &init,
        SimOptions::default(),
    )
    .unwrap();
    let last = tr.x.last().unwrap();
    let t = *tr.t.last().unwrap();
    assert!(
        (last[8] - r * t).abs() < 1e-3,
        "yaw {} against {}",
        last[8],
        r * t
    );
    assert!(last[6].abs() < 1e-9 && last[7].abs() < 1e-9, "{last:?}");
    assert!((last[11] - r).abs() < 1e-9 * r);

    // A rotor inertia near the body's: the gyroscopic moment J_r·Ω·(ν × e_z)
    // precesses ν at J_r·Ω/I = 2000 rad/s and does no work (τ·ν = 0), so
    // the body's kinetic energy ½·νᵀIν stays.
    let mut p = bare();
    p.b = 0.0;
    p.inertia = [0.01, 0.01, 0.02];
    p.effects.gyroscopic = Some(Gyroscopic { j_r: 5e-3 });
    let model = Model::new(&p, Rig::Free);
    let w = [2000.0, 0.0, 2000.0, 0.0];
    let mut init = Init::default();
    init.set("z", 100.0);
    init.set("p", 3.0);
    init.set("q", -1.0);
    let s0 = state_at(&model, &init, w);
    let energy = |s: &State| {
        (0..3)
            .map(|i| 0.5 * p.inertia[i] * s[ix::NU + i] * s[ix::NU + i])
            .sum::<f64>()
    };
    let mut sim = Simulator::new(model.clone(), s0, SimOptions::default());
    let u = Command { w, m: [0.0; 3] };
    assert!(model.split(&s0, &u, 1e-3) >= 20);
    for _ in 0..1000 {
        sim.advance(&u, 1e-3).unwrap();
    }
    let (e0, e1) = (energy(&s0), energy(&sim.state));
    assert!((e1 - e0).abs() < 1e-3 * e0, "energy {e0} → {e1}");
    // Ordinary flight is not cut: hover of the 450-class vehicle with its
    // gyroscopic and motor-lag effects on.
    let mut p = Params::preset("luukkonen-450").unwrap();
    p.effects.gyroscopic = Some(Gyroscopic { j_r: 3.357e-5 });
    p.effects.motor_lag = Some(MotorLag { tau_m: 0.03 });
    let model = Model::new(&p, Rig::Free);
    let wh = p.hover_speed();
    let u = Command {
        w: [wh * 1.1, wh, wh * 0.9, wh],
        m: [0.0; 3],
    };
    let mut init = Init::default();
    init.set("p", 2.0);
    init.set("r", 1.0);
    assert_eq!(model.split(&state_at(&model, &init, u.w), &u, 1e-3), 1);
}

#[test]
fn torque_signs_follow_the_contract() {
    let p = bare();
    let model = Model::new(&p, Rig::Free);
    let s = state_at(&model, &Init::default(), [0.0; 4]);
    let wh = p.hover_speed();
    let acc = |w: [f64; 4]| {
        let d = model.derivative::<false>(0.0, &s, &Command { w, m: [0.0; 3] });
        [d[ix::NU], d[ix::NU + 1], d[ix::NU + 2]]
    };
    let up = 1.05 * wh;
    let r2 = acc([wh, up, wh, wh]);
    assert!(
        r2[0] > 0.0 && r2[1].abs() < 1e-12,
        "rotor 2 faster → positive roll: {r2:?}"
    );
    let r3 = acc([wh, wh, up, wh]);
    assert!(
        r3[1] > 0.0 && r3[0].abs() < 1e-12,
        "rotor 3 faster → positive pitch: {r3:?}"
    );
    let r24 = acc([wh, up, wh, up]);
    assert!(
        r24[2] > 0.0 && r24[0].abs() < 1e-12,
        "rotors 2, 4 faster → positive yaw: {r24:?}"
    );
    // Positive roll moves towards −y, positive pitch towards +x (ERRATA.md).
    let mut init = Init::default();
    init.set("roll", 0.1);
    let d = model.derivative::<false>(
        0.0,
        &state_at(&model, &init, [wh; 4]),
        &Command {
            w: [wh; 4],
            m: [0.0; 3],
        },
    );
    assert!(d[ix::V + 1] < 0.0);
    let mut init = Init::default();
    init.set("pitch", 0.1);
    let d = model.derivative::<false>(
        0.0,
        &state_at(&model, &init, [wh; 4]),
        &Command {
            w: [wh; 4],
            m: [0.0; 3],
        },
    );
    assert!(d[ix::V] > 0.0);
}

#[test]
fn motor_lag_step_reaches_63_percent_at_tau() {
    let mut p = bare();
    let tau = 0.05;
    p.effects.motor_lag = Some(MotorLag { tau_m: tau });
    let model = Model::new(&p, Rig::HingeX);
    let u = inputs(
        0.2,
        1000.0,
        |t| if t < 0.01 { [100.0; 4] } else { [300.0; 4] },
    );
    let tr = simulate(&model, &u, &Init::default(), SimOptions::default()).unwrap();
    let i =
        tr.t.iter()
            .position(|&t| (t - (0.01 + tau)).abs() < 1e-9)
            .unwrap();
    let frac = (tr.rotor[i][0] - 100.0) / 200.0;
    assert!((frac - (1.0 - (-1.0f64).exp())).abs() < 1e-9, "{frac}");
}

#[test]
fn ground_effect_lifts_by_a_third_at_half_radius() {
    let mut p = bare();
    let rp = 0.12;
    p.effects.ground_effect = Some(GroundEffect { r_p: rp });
    let model = Model::new(&p, Rig::Free);
    let wh = p.hover_speed();
    let mut init = Init::default();
    init.set("z", rp / 2.0);
    let s = state_at(&model, &init, [wh; 4]);
    let d = model.derivative::<false>(
        0.0,
        &s,
        &Command {
            w: [wh; 4],
            m: [0.0; 3],
        },
    );
    assert!((d[ix::V + 2] - p.g / 3.0).abs() < 1e-12, "{}", d[ix::V + 2]);
    // On a rig the height is fixed: no ground effect.
    let rig = Model::new(&p, Rig::Gimbal);
    let d = rig.derivative::<false>(
        0.0,
        &s,
        &Command {
            w: [wh; 4],
            m: [0.0; 3],
        },
    );
    assert_eq!(d[ix::V + 2], 0.0);
}

#[test]
fn battery_sag_scales_thrust_linearly_in_time() {
    let mut p = bare();
    p.effects.battery_sag = Some(BatterySag { sigma: 0.01 });
    let model = Model::new(&p, Rig::Free);
    let wh = p.hover_speed();
    let s = state_at(&model, &Init::default(), [wh; 4]);
    let d = model.derivative::<false>(
        20.0,
        &s,
        &Command {
            w: [wh; 4],
            m: [0.0; 3],
        },
    );
    assert!((d[ix::V + 2] - (-0.2 * p.g)).abs() < 1e-12);
}

/// Period of a hinge swing measured from the upward zero crossings of roll.
fn hinge_period(p: &Params, rig: Rig, angle: &str) -> f64 {
    let model = Model::new(p, rig);
    let mut init = Init::default();
    init.set(angle, 0.01);
    let u = inputs(20.0, 1000.0, |_| [0.0; 4]);
    let tr = simulate(&model, &u, &init, SimOptions::default()).unwrap();
    let col = tr.column(angle).unwrap();
    let mut crossings = Vec::new();
    for i in 1..col.len() {
        if col[i - 1] < 0.0 && col[i] >= 0.0 {
            let f = col[i - 1] / (col[i - 1] - col[i]);
            crossings.push(tr.t[i - 1] + f * (tr.t[i] - tr.t[i - 1]));
        }
    }
    (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64
}

#[test]
fn hinge_with_pendulum_offset_swings_with_the_compound_pendulum_period() {
    let mut p = Params::preset("testbench-1200").unwrap();
    let d = 0.03;
    p.effects.pendulum_offset = Some(PendulumOffset { d });
    for (rig, angle, i) in [(Rig::HingeX, "roll", 0), (Rig::HingeY, "pitch", 1)] {
        let expect =
            std::f64::consts::TAU * ((p.inertia[i] + p.mass * d * d) / (p.mass * p.g * d)).sqrt();
        let got = hinge_period(&p, rig, angle);
        assert!(
            (got - expect).abs() < 1e-3 * expect,
            "{rig:?}: {got} vs {expect}"
        );
    }
    // On the free rig the effect is ignored.
    let free = Model::new(&p, Rig::Free);
    assert_eq!(free.inertia(), p.inertia);
}

#[test]
fn rigs_hold_what_they_hold() {
    let mut p = bare();
    p.effects.bearing_friction = Some(BearingFriction { c: 0.01 });
    let wh = p.hover_speed();
    let u = inputs(2.0, 500.0, |t| {
        [wh * 1.1, wh * (1.0 + 0.1 * t), wh * 0.9, wh]
    });
    let mut init = Init::default();
    init.set("z", 0.5);
    for rig in [Rig::Gimbal, Rig::HingeX, Rig::HingeY] {
        let tr = simulate(&Model::new(&p, rig), &u, &init, SimOptions::default()).unwrap();
        let last = tr.x.last().unwrap();
        assert_eq!(&last[0..6], &[0.0, 0.0, 0.5, 0.0, 0.0, 0.0], "{rig:?}");
        let [fp, fq, fr] = rig.free_rates();
        for (j, free) in [(6, fp), (7, fq), (8, fr), (9, fp), (10, fq), (11, fr)] {
            if !free {
                assert!(last[j].abs() < 1e-12, "{rig:?}: state {j} = {}", last[j]);
            }
        }
        assert!(last.iter().all(|v| v.is_finite()));
    }
    // Friction alone (no other moment) decays a hinge's rate as exp(−c·t/I).
    let model = Model::new(&p, Rig::HingeX);
    let mut init = Init::default();
    init.set("p", 1.0);
    let tr = simulate(
        &model,
        &inputs(1.0, 100.0, |_| [0.0; 4]),
        &init,
        SimOptions::default(),
    )
    .unwrap();
    let expect = (-0.01 * 1.0 / p.inertia[0]).exp();
    assert!((tr.x.last().unwrap()[9] - expect).abs() < 1e-9);
}

/// A random multisine around hover, the same for every run of a test.
fn multisine(p: &Params, amp: f64) -> impl Fn(f64) -> [f64; 4] {
    let wh = p.hover_speed();
    move |t: f64| {
        let mut w = [wh; 4];
        for (i, wi) in w.iter_mut().enumerate() {
            let fi = i as f64;
            *wi *= 1.0
                + amp * ((1.3 + 0.7 * fi) * t + fi).sin() * 0.5
                + amp * 0.5 * ((3.1 + 1.1 * fi) * t + 2.0 * fi).sin();
        }
        w
    }
}

fn all_effects(p: &mut Params) {
    let e = &mut p.effects;
    e.linear_drag = Some(LinearDrag {
        a: [0.25, 0.2, 0.3],
    });
    e.quadratic_drag = Some(QuadraticDrag {
        k: [0.02, 0.03, 0.05],
    });
    e.rotational_drag = Some(RotationalDrag {
        k_eta: [1e-4, 1e-4, 2e-4],
    });
    e.gyroscopic = Some(Gyroscopic { j_r: 3.357e-5 });
    e.motor_lag = Some(MotorLag { tau_m: 0.03 });
    e.ground_effect = Some(GroundEffect { r_p: 0.12 });
    e.battery_sag = Some(BatterySag { sigma: 0.005 });
    e.wind = Some(Wind {
        f_w: [0.1, -0.2, 0.0],
    });
    e.motor_imbalance = Some(MotorImbalance::one(3, -0.05));
    e.rotor_drag = Some(RotorDrag {
        k_d: 4e-5,
        k_z: 2e-5,
    });
    e.com_offset = Some(ComOffset {
        r_c: [0.004, -0.003],
    });
    e.input_delay = Some(InputDelay { delay: 0.012 });
}

#[test]
fn euler_and_quaternion_forms_agree_away_from_the_singularity() {
    let mut p = bare();
    all_effects(&mut p);
    let model = Model::new(&p, Rig::Free);
    let u = inputs(3.0, 1000.0, multisine(&p, 0.01));
    // A fine step, so that what remains is the difference of the two forms, not
    // RK4's truncation (which scales as dt⁴ and is ~1e-5 rad here at 1 ms).
    let dt = 2.5e-4;
    let q = simulate(
        &model,
        &u,
        &Init::default(),
        SimOptions {
            dt,
            ..Default::default()
        },
    )
    .unwrap();
    let e = simulate(
        &model,
        &u,
        &Init::default(),
        SimOptions {
            form: AttitudeForm::Euler,
            dt,
        },
    )
    .unwrap();
    let mut max_pitch: f64 = 0.0;
    for (a, b) in q.x.iter().zip(&e.x) {
        max_pitch = max_pitch.max(a[7].abs());
        for j in 0..12 {
            assert!(
                (a[j] - b[j]).abs() < 1e-6 * (1.0 + a[j].abs()),
                "state {j}: {} vs {}",
                a[j],
                b[j]
            );
        }
    }
    assert!(
        max_pitch > 0.05,
        "the test must actually tilt the vehicle: {max_pitch}"
    );
}

#[test]
fn quaternions_pass_through_90_degrees_pitch() {
    let p = bare();
    let model = Model::new(&p, Rig::Gimbal);
    let mut init = Init::default();
    init.set("q", 2.0); // a steady pitch rate through ±90°
    let u = inputs(4.0, 1000.0, |_| [0.0; 4]);
    let tr = simulate(&model, &u, &init, SimOptions::default()).unwrap();
    for (t, row) in tr.t.iter().zip(&tr.x) {
        assert!(row.iter().all(|v| v.is_finite()), "NaN at t = {t}");
        // The rotation is about y by 2t: recover it from the reported angles.
        let r = quadlab_core::model::frames::rotation_from_euler(row[6], row[7], row[8]);
        let expect = glam::DMat3::from_rotation_y(2.0 * t);
        let diff = (r - expect)
            .to_cols_array()
            .iter()
            .fold(0.0f64, |m, x| m.max(x.abs()));
        assert!(diff < 1e-9, "t = {t}: {diff}");
    }
    // The Euler form, integrated through the same motion, breaks down there.
    let e = simulate(
        &model,
        &u,
        &init,
        SimOptions {
            form: AttitudeForm::Euler,
            ..Default::default()
        },
    );
    let broke = match e {
        Err(_) => true,
        Ok(tr) => {
            tr.x.iter()
                .any(|r| (r[7] - tr.t[0]).is_nan() || r[7].abs() > 1.6)
        }
    };
    assert!(broke, "the Euler form should not survive θ = 90°");
}

fn max_position_error(model: &Model, u: &Inputs, init: &Init) -> f64 {
    let tr = simulate(model, u, init, SimOptions::default()).unwrap();
    let mut s = quadlab_core::integrator::initial_state(
        model,
        init,
        &u.command(0),
        AttitudeForm::Quaternion,
    )
    .unwrap();
    let mut worst: f64 = 0.0;
    let delay = model
        .params
        .effects
        .input_delay
        .as_ref()
        .map_or(0.0, |d| d.delay);
    for i in 0..u.len() {
        if i > 0 {
            // The same zero-order hold, each command acting `delay` later.
            quadlab_core::effects::input_delay::schedule(
                &u.t,
                delay,
                u.t[i - 1],
                u.t[i],
                |a, b, j| {
                    reference::integrate::<false>(
                        model,
                        a - u.t[0],
                        b - u.t[0],
                        &mut s,
                        &u.command(j),
                        1e-13,
                    );
                },
            );
        }
        for j in 0..3 {
            worst = worst.max((s[ix::P + j] - tr.x[i][j]).abs());
        }
    }
    worst
}

#[test]
fn rk4_at_1ms_meets_the_contracts_1e6_m_over_10_s() {
    let base = bare();
    let mut full = Params::preset("luukkonen-450").unwrap();
    all_effects(&mut full);
    let wh = base.hover_speed();
    let steps = move |t: f64| {
        // climb, roll, pitch and yaw steps (the VRML sequence, scaled)
        let mut w = [wh; 4];
        if t < 0.2 {
            w = [wh * 1.05; 4];
        } else if t < 0.4 {
            w = [wh * 0.95; 4];
        } else if (0.5..0.7).contains(&t) {
            w[1] *= 1.03;
            w[3] *= 0.97;
        } else if (0.7..0.9).contains(&t) {
            w[1] *= 0.97;
            w[3] *= 1.03;
        } else if (1.0..1.2).contains(&t) {
            w[2] *= 1.03;
            w[0] *= 0.97;
        } else if (1.2..1.4).contains(&t) {
            w[2] *= 0.97;
            w[0] *= 1.03;
        } else if (1.5..1.7).contains(&t) {
            w[1] *= 1.03;
            w[3] *= 1.03;
            w[0] *= 0.97;
            w[2] *= 0.97;
        }
        w
    };
    let mut init = Init::default();
    init.set("z", 1.0);
    let mut worst: f64 = 0.0;
    for p in [&base, &full] {
        let model = Model::new(p, Rig::Free);
        for u in [
            inputs(10.0, 100.0, |_| [wh; 4]),
            inputs(10.0, 100.0, steps),
            inputs(10.0, 250.0, multisine(p, 0.05)),
        ] {
            let e = max_position_error(&model, &u, &init);
            worst = worst.max(e);
            assert!(e < 1e-6, "{}: {e} m", p.name.as_deref().unwrap_or(""));
        }
    }
    println!("worst RK4 (dt = 1 ms) position error over 10 s: {worst:.3e} m");
}

#[test]
fn linear_model_departs_from_the_nonlinear_one_as_the_manoeuvre_grows() {
    let p = Params::preset("luukkonen-450").unwrap();
    let lm = linearize_hover(&p, 1.0).unwrap();
    let model = Model::new(&p, Rig::Free);
    let wh = lm.w_hover[0];
    let mut rel_errors = Vec::new();
    println!("roll-doublet amplitude | max position error (m) | relative to travel");
    for amp in [0.0005, 0.001, 0.002, 0.005, 0.01, 0.02, 0.04] {
        let doublet = move |t: f64| -> [f64; 4] {
            let d = if t < 0.3 {
                amp
            } else if t < 0.6 {
                -amp
            } else {
                0.0
            };
            [wh, wh * (1.0 + d), wh, wh * (1.0 - d)]
        };
        let u = inputs(2.0, 1000.0, doublet);
        let mut init = Init::default();
        init.set("z", 1.0);
        let tr = simulate(&model, &u, &init, SimOptions::default()).unwrap();
        let mut dx = [0.0; 12];
        let mut worst: f64 = 0.0;
        let mut travel: f64 = 0.0;
        for i in 0..u.len() {
            if i > 0 {
                let w = u.w[i - 1];
                let du = [w[0] - wh, w[1] - wh, w[2] - wh, w[3] - wh];
                lm.step(&mut dx, &du, u.t[i] - u.t[i - 1]);
            }
            let row = &tr.x[i];
            let e = ((row[0] - dx[0]).powi(2)
                + (row[1] - dx[1]).powi(2)
                + (row[2] - 1.0 - dx[2]).powi(2))
            .sqrt();
            worst = worst.max(e);
            travel = travel.max((row[0].powi(2) + row[1].powi(2)).sqrt());
        }
        println!("{amp:>22} | {worst:>22.3e} | {:.3e}", worst / travel);
        rel_errors.push(worst / travel);
    }
    assert!(rel_errors[0] < 0.01, "small manoeuvres: linear ≈ nonlinear");
    for w in rel_errors.windows(2) {
        assert!(
            w[1] > w[0],
            "the departure grows with the manoeuvre: {rel_errors:?}"
        );
    }
    assert!(rel_errors[6] > 20.0 * rel_errors[0]);
}

#[test]
fn divergence_is_reported_with_time_and_state() {
    let mut p = bare();
    p.inertia = [1e-9, 1e-9, 1e-9];
    let model = Model::new(&p, Rig::Free);
    let u = inputs(1.0, 100.0, |_| [0.0, 5000.0, 0.0, 0.0]);
    let err = simulate(&model, &u, &Init::default(), SimOptions::default()).unwrap_err();
    assert!(
        err.message.starts_with("simulation diverged at t = "),
        "{}",
        err.message
    );
    assert!(
        err.message.contains("'p'")
            || err.message.contains("'r'")
            || err.message.contains("body rate"),
        "{}",
        err.message
    );
    assert!(
        !err.partial.t.is_empty()
            && err
                .partial
                .x
                .iter()
                .all(|r| r.iter().all(|v| v.is_finite()))
    );
    let _ = NX;
}

#[test]
fn a_centre_of_mass_offset_hovers_level_on_the_thrust_split_that_centres_the_thrust() {
    // Static balance about the centre of mass (FORMATS §4, com_offset): the
    // thrusts f_i = m·g/4·(1 + 2(x_i·dx + y_i·dy)/L²) of the x layout put
    // the thrust centroid over r_c, keep the total m·g and the yaw balance.
    // Level, at rest, the vehicle must then stay so.
    let mut p = bare();
    p.layout = quadlab_core::model::Layout::X;
    let (dx, dy) = (0.006, -0.004);
    p.effects.com_offset = Some(ComOffset { r_c: [dx, dy] });
    let r = quadlab_core::model::rotor::positions(p.layout, p.arm);
    let w: [f64; 4] = std::array::from_fn(|i| {
        let f = 0.25 * p.mass * p.g * (1.0 + 2.0 * (r[i][0] * dx + r[i][1] * dy) / (p.arm * p.arm));
        (f / p.k).sqrt()
    });
    let model = Model::new(&p, Rig::Free);
    let s = state_at(&model, &Init::default(), w);
    let d = model.derivative::<false>(0.0, &s, &Command { w, m: [0.0; 3] });
    for (i, v) in d.iter().enumerate() {
        assert!(v.abs() < 1e-12, "state {i} moves: {v}");
    }
    // Centred thrust instead tips it about the axis the offset says.
    let wh = p.hover_speed();
    let d = model.derivative::<false>(
        0.0,
        &s,
        &Command {
            w: [wh; 4],
            m: [0.0; 3],
        },
    );
    let t = p.mass * p.g;
    assert!(
        (d[ix::NU] - (-dy * t) / p.inertia[0]).abs() < 1e-9,
        "{}",
        d[ix::NU]
    );
    assert!(
        (d[ix::NU + 1] - (dx * t) / p.inertia[1]).abs() < 1e-9,
        "{}",
        d[ix::NU + 1]
    );
}

#[test]
fn rotor_drag_at_constant_rotor_speed_is_linear_drag_of_four_omega_k_d() {
    // Level, not turning, equal rotor speeds ω: every hub moves with v, so
    // the model's acceleration is the hover's plus −4ω·(k_d·vx, k_d·vy,
    // k_z·vz)/m, the closed form of FORMATS §4's rotor_drag.
    let mut p = bare();
    let (k_d, k_z) = (6e-5, 2e-5);
    p.effects.rotor_drag = Some(RotorDrag { k_d, k_z });
    let wh = p.hover_speed();
    let model = Model::new(&p, Rig::Free);
    let mut init = Init::default();
    init.set("vx", 1.5);
    init.set("vy", -0.8);
    init.set("vz", 0.4);
    let s = state_at(&model, &init, [wh; 4]);
    let d = model.derivative::<false>(
        0.0,
        &s,
        &Command {
            w: [wh; 4],
            m: [0.0; 3],
        },
    );
    let c = -4.0 * wh / p.mass;
    let want = [c * k_d * 1.5, c * k_d * -0.8, c * k_z * 0.4];
    for ax in 0..3 {
        assert!(
            (d[ix::V + ax] - want[ax]).abs() < 1e-12,
            "axis {ax}: {} vs {}",
            d[ix::V + ax],
            want[ax]
        );
    }
    for ax in 0..3 {
        assert!(d[ix::NU + ax].abs() < 1e-12, "no moment from equal rotors");
    }
    // Yawed by 90°, the same inertial velocity drags through the body's
    // axes: the in-plane law is isotropic, so the force is the same.
    init.set("yaw", std::f64::consts::FRAC_PI_2);
    let s = state_at(&model, &init, [wh; 4]);
    let d2 = model.derivative::<false>(
        0.0,
        &s,
        &Command {
            w: [wh; 4],
            m: [0.0; 3],
        },
    );
    for ax in 0..3 {
        assert!((d2[ix::V + ax] - want[ax]).abs() < 1e-12);
    }
}

#[test]
fn a_delayed_step_is_the_undelayed_step_shifted_by_the_delay() {
    // input_delay (FORMATS §4): the command of a row acts `delay` after its
    // t. A step at t = 1 s with a 30 ms delay must give, at t + 0.03, the
    // state the undelayed step gives at t; with motor_lag too (the delayed
    // command drives the lag).
    for lag in [None, Some(MotorLag { tau_m: 0.04 })] {
        let mut p = bare();
        p.effects.motor_lag = lag.clone();
        let wh = p.hover_speed();
        let step = |t: f64| {
            if t < 1.0 - 1e-9 {
                [wh; 4]
            } else {
                [wh * 1.02, wh, wh * 1.01, wh]
            }
        };
        let u = inputs(2.0, 1000.0, step);
        let plain = simulate(
            &Model::new(&p, Rig::Free),
            &u,
            &Init::default(),
            SimOptions::default(),
        )
        .unwrap();
        p.effects.input_delay = Some(InputDelay { delay: 0.03 });
        let delayed = simulate(
            &Model::new(&p, Rig::Free),
            &u,
            &Init::default(),
            SimOptions::default(),
        )
        .unwrap();
        for k in 0..plain.t.len() - 30 {
            for c in 0..12 {
                let (a, b) = (plain.x[k][c], delayed.x[k + 30][c]);
                assert!(
                    (a - b).abs() < 1e-9,
                    "t = {}, channel {c}: {a} vs {b}",
                    plain.t[k]
                );
            }
        }
        // And the delay is real: before the shift the runs differ.
        let k = 1500;
        assert!((plain.x[k][6] - delayed.x[k][6]).abs() > 1e-4, "{lag:?}");
    }
}
