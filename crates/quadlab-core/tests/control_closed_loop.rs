//! Closed-loop flights with the default gains (issue 3, item 6): step-z on
//! the 450-class and 1.2 kg presets, hover in a side wind, recovery from a
//! 30° tilt, the room tour, the VRML open-loop sequence, and a plant that
//! differs from the controller's model.

use quadlab_core::control::room::Surface;
use quadlab_core::control::{
    fly, ControllerConfig, FlightResult, FlyOptions, Scenario, StepMetrics, StopReason,
};
use quadlab_core::Params;
#[cfg(target_arch = "wasm32")]
use wasm_bindgen_test::wasm_bindgen_test as test;

fn preset(name: &str) -> Params {
    Params::preset(name).unwrap()
}

fn fly_default(p: &Params, sc: &Scenario) -> FlightResult {
    fly(
        p,
        p,
        &ControllerConfig::for_params(p).unwrap(),
        sc,
        &FlyOptions::default(),
    )
    .unwrap()
}

fn step_z(name: &str) -> StepMetrics {
    let p = preset(name);
    let sc = Scenario::builtin("step-z").unwrap();
    let r = fly_default(&p, &sc);
    assert_eq!(r.stop, StopReason::Duration, "{name}");
    let m = r.step_metrics(&sc);
    assert_eq!(m.len(), 1);
    let (spec, m) = &m[0];
    assert_eq!(
        (spec.channel.as_str(), spec.t_step, spec.from, spec.to),
        ("z", 1.0, 1.0, 2.0)
    );
    let m = m.clone().unwrap();
    eprintln!("step-z {name}: {m}");
    m
}

#[test]
fn step_z_450_settles_within_3_s_with_overshoot_under_10_percent() {
    let m = step_z("luukkonen-450");
    assert!(m.settling_time.unwrap() < 3.0, "{m:?}");
    assert!(m.overshoot < 0.10, "{m:?}");
    assert!(
        m.rise_time.unwrap() > 0.3,
        "a 1 m climb at ≤ 1 m/s cannot rise faster: {m:?}"
    );
    assert!(m.steady_state_error.abs() < 0.01, "{m:?}");
}

#[test]
fn step_z_testbench_1200_settles_too() {
    let m = step_z("testbench-1200");
    assert!(m.settling_time.unwrap() < 3.0, "{m:?}");
    assert!(m.overshoot < 0.10, "{m:?}");
    assert!(m.steady_state_error.abs() < 0.01, "{m:?}");
}

#[test]
fn hover_holds_on_both_presets() {
    for name in ["luukkonen-450", "testbench-1200"] {
        let p = preset(name);
        let r = fly_default(&p, &Scenario::builtin("hover").unwrap());
        assert!(r.completed(), "{name}: {:?}", r.stop);
        assert!((r.duration() - 10.0).abs() < 1e-9);
        for row in &r.log.trajectory.x {
            let e = (row[0].powi(2) + row[1].powi(2) + (row[2] - 1.0).powi(2)).sqrt();
            assert!(e < 1e-6, "{name}: {row:?}");
        }
    }
}

/// Largest distance from (0, 0, 1) after `t0`, under a constant force.
fn hover_in_wind(name: &str, wind: [f64; 3], t0: f64) -> (f64, f64) {
    let p = preset(name);
    let mut sc = Scenario::builtin("hover").unwrap();
    sc.wind = Some(wind);
    let r = fly_default(&p, &sc);
    assert!(r.completed(), "{:?}", r.stop);
    let tr = &r.log.trajectory;
    let dist = |row: &[f64; 12]| (row[0].powi(2) + row[1].powi(2) + (row[2] - 1.0).powi(2)).sqrt();
    let peak = tr.x.iter().map(dist).fold(0.0, f64::max);
    let after =
        tr.t.iter()
            .zip(&tr.x)
            .filter(|(t, _)| **t >= t0)
            .map(|(_, r)| dist(r))
            .fold(0.0, f64::max);
    (peak, after)
}

#[test]
fn hover_in_a_side_wind_holds_within_2_cm_after_5_s() {
    for wind in [[0.0, 0.3, 0.0], [0.3, 0.0, 0.0], [-0.21, 0.21, 0.0]] {
        let (peak, after) = hover_in_wind("luukkonen-450", wind, 5.0);
        eprintln!("hover 450 in wind {wind:?} N: peak {peak:.4} m, max after 5 s {after:.4} m");
        assert!(after < 0.02, "{wind:?}: {after}");
        assert!(peak > after, "the wind did push it");
    }
    let (peak, after) = hover_in_wind("testbench-1200", [0.0, 0.3, 0.0], 5.0);
    eprintln!("hover 1200 in wind 0.3 N: peak {peak:.4} m, max after 5 s {after:.4} m");
    assert!(after < 0.02);
}

#[test]
fn without_integral_action_the_wind_pushes_it_off() {
    // The same flight with ki = 0 on the position loop keeps a steady offset
    // F/(m·kp): the integral is what holds within 2 cm.
    let p = preset("luukkonen-450");
    let mut c = ControllerConfig::for_params(&p).unwrap();
    c.position.ki = 0.0;
    let mut sc = Scenario::builtin("hover").unwrap();
    sc.wind = Some([0.0, 0.3, 0.0]);
    let r = fly(&p, &p, &c, &sc, &FlyOptions::default()).unwrap();
    let y = r.log.trajectory.x.last().unwrap()[1];
    let want = 0.3 / (p.mass * c.position.kp);
    eprintln!("hover 450 in 0.3 N wind without integral: y = {y:.4} m (F/(m kp) = {want:.4})");
    assert!((y - want).abs() < 0.1 * want, "{y} vs {want}");
}

/// Recovery from an initial tilt: (a) with a level attitude setpoint and the
/// height held (the attitude loop alone), the time until roll and pitch stay
/// within 1° of level; (b) holding the position (the whole cascade), the
/// distance from the start after 5 s.
fn tilt_recovery(name: &str, roll: f64, pitch: f64) -> f64 {
    let p = preset(name);
    let text = format!(
        r#"{{"duration": 3, "init": {{"z": 1, "roll": {roll}, "pitch": {pitch}}}, "room": false,
            "setpoints": [{{"t": 0, "mode": "attitude", "roll": 0, "pitch": 0, "yaw": 0, "z": 1}}]}}"#
    );
    let sc = Scenario::from_json_str(&text, "tilt.json").unwrap();
    let r = fly_default(&p, &sc);
    assert!(r.completed(), "{:?}", r.stop);
    let tr = &r.log.trajectory;
    let tilt = |row: &[f64; 12]| row[6].abs().max(row[7].abs());
    let i =
        tr.x.iter()
            .rposition(|row| tilt(row) > 1f64.to_radians())
            .unwrap();
    let t_rec = tr.t[i + 1];
    let overshoot = tr.x[i..]
        .iter()
        .map(|row| row[6].abs().max(row[7].abs()))
        .fold(0.0, f64::max);
    let max_drop = tr.x.iter().map(|r| 1.0 - r[2]).fold(0.0, f64::max);
    // (b) the same start holding the position.
    let mut sc = Scenario::builtin("hover").unwrap();
    sc.init.set("roll", roll);
    sc.init.set("pitch", pitch);
    sc.room = None;
    sc.duration = 5.0;
    let r = fly_default(&p, &sc);
    assert!(r.completed(), "{:?}", r.stop);
    let last = r.log.trajectory.x.last().unwrap();
    let e = (last[0].powi(2) + last[1].powi(2) + (last[2] - 1.0).powi(2)).sqrt();
    let away = r
        .log
        .trajectory
        .x
        .iter()
        .map(|r| (r[0].powi(2) + r[1].powi(2)).sqrt())
        .fold(0.0, f64::max);
    eprintln!(
        "tilt recovery {name} from roll {:.1}°, pitch {:.1}°: within 1° of level after {t_rec:.3} s (largest tilt after that {:.2}°), height lost {max_drop:.3} m; holding position: drifted {away:.3} m, back within {e:.4} m at 5 s",
        roll.to_degrees(), pitch.to_degrees(), overshoot.to_degrees()
    );
    assert!(e < 0.02, "returns to its position: {e}");
    assert!(
        max_drop < 0.05,
        "the tilt-compensated thrust holds the height: {max_drop}"
    );
    t_rec
}

#[test]
fn recovers_from_a_30_degree_tilt() {
    let a = 30f64.to_radians();
    let t = tilt_recovery("luukkonen-450", a, 0.0);
    assert!(t < 1.0, "{t}");
    let t = tilt_recovery("luukkonen-450", -0.6 * a, 0.8 * a);
    assert!(t < 1.0, "{t}");
    let t = tilt_recovery("testbench-1200", 0.0, -a);
    assert!(t < 1.0, "{t}");
}

#[test]
fn room_tour_completes_without_collision() {
    let p = preset("luukkonen-450");
    let sc = Scenario::builtin("room-tour").unwrap();
    let r = fly_default(&p, &sc);
    let c = r.min_clearance.clone().unwrap();
    eprintln!(
        "room-tour 450: {} after {:.2} s, {} waypoints, min clearance {:.3} m ({} at t = {:.2} s), saturated updates {}",
        r.stop, r.duration(), r.waypoints_reached, c.distance, c.surface, c.t, r.saturated_updates
    );
    assert_eq!(r.stop, StopReason::Completed);
    assert!(r.contacts.is_empty() && r.completed());
    let tour_len = match &sc.plan {
        quadlab_core::control::Plan::Waypoints { points, .. } => points.len(),
        _ => unreachable!(),
    };
    assert_eq!(r.waypoints_reached, tour_len);
    assert!(c.distance > 0.05, "{c:?}");
    // It did go around the room: through all four quadrants and over the crate.
    let tr = &r.log.trajectory;
    for (sx, sy) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
        assert!(
            tr.x.iter()
                .any(|row| row[0] * sx > 1.2 && row[1] * sy > 1.2),
            "quadrant {sx},{sy}"
        );
    }
    assert!(tr
        .x
        .iter()
        .any(|row| (0.9..1.7).contains(&row[0]) && (0.9..1.7).contains(&row[1])));
}

#[test]
fn room_tour_with_the_1200_preset() {
    let p = preset("testbench-1200");
    let r = fly_default(&p, &Scenario::builtin("room-tour").unwrap());
    let c = r.min_clearance.clone().unwrap();
    eprintln!(
        "room-tour 1200: {} after {:.2} s, min clearance {:.3} m ({})",
        r.stop,
        r.duration(),
        c.distance,
        c.surface
    );
    assert!(r.completed(), "{:?}", r.stop);
}

#[test]
fn step_xy_moves_one_metre_in_x() {
    for name in ["luukkonen-450", "testbench-1200"] {
        let p = preset(name);
        let sc = Scenario::builtin("step-xy").unwrap();
        let r = fly_default(&p, &sc);
        assert!(r.completed(), "{:?}", r.stop);
        let (spec, m) = &r.step_metrics(&sc)[0];
        let m = m.clone().unwrap();
        eprintln!("step-xy {name} ({}): {m}", spec.channel);
        assert!(
            m.settling_time.unwrap() < 5.0 && m.overshoot < 0.15,
            "{m:?}"
        );
        let z_dev = r
            .log
            .trajectory
            .x
            .iter()
            .map(|row| (row[2] - 1.0).abs())
            .fold(0.0, f64::max);
        assert!(z_dev < 0.05, "height kept while moving: {z_dev}");
    }
}

#[test]
fn vrml_sequence_rolls_towards_minus_y_and_pitches_towards_plus_x() {
    let p = preset("luukkonen-450");
    let sc = Scenario::builtin("vrml-sequence").unwrap();
    let r = fly_default(&p, &sc);
    let tr = &r.log.trajectory;
    let at = |t: f64| tr.x[tr.t.iter().position(|&s| s >= t - 1e-9).unwrap()];
    let hover = p.hover_speed();
    // Open loop: the commands are the hover speed times the sequence's factors.
    assert!((r.log.commands[10][0] - 1.02 * hover).abs() < 1e-9);
    let (z0, z_top, z_after) = (at(0.0)[2], at(0.2)[2], at(0.45)[2]);
    assert!(
        z_top > z0 && z_after > z0,
        "climbs, then stops: {z0} {z_top} {z_after}"
    );
    let s = at(0.95);
    assert!(s[6] > 0.05, "positive roll after the roll pulse: {s:?}");
    assert!(s[9].abs() < 0.02, "roll rate stopped: {}", s[9]);
    let s = at(1.45);
    assert!(s[7] > 0.05 && s[10].abs() < 0.02, "positive pitch: {s:?}");
    let s = at(1.75);
    assert!(
        s[8] < -0.005 && s[11].abs() < 0.01,
        "yawed, yaw rate stopped: {s:?}"
    );
    let end = tr.x.last().unwrap();
    eprintln!(
        "vrml-sequence 450: {} at t = {:.2} s; final x {:.3}, y {:.3}, z {:.3} m, roll {:.2}°, pitch {:.2}°, yaw {:.2}°",
        r.stop, r.duration(), end[0], end[1], end[2], end[6].to_degrees(), end[7].to_degrees(), end[8].to_degrees()
    );
    assert!(
        end[1] < -0.05 && end[0] > 0.02 && end[2] < z_top,
        "drifts to −y and +x and sinks: {end:?}"
    );
}

#[test]
fn a_hidden_plant_effect_is_what_the_integral_absorbs() {
    // The diagnosis use: the plant has effects the controller's model lacks.
    let model = preset("luukkonen-450");
    let mut plant = model.clone();
    plant
        .effects
        .set_json(
            "motor_imbalance",
            &serde_json::json!({"motor": 2, "delta": -0.05}),
        )
        .unwrap();
    plant
        .effects
        .set_json("battery_sag", &serde_json::json!({"sigma": 0.005}))
        .unwrap();
    plant
        .effects
        .set_json("motor_lag", &serde_json::json!({"tau_m": 0.03}))
        .unwrap();
    let sc = Scenario::builtin("room-tour").unwrap();
    let r = fly(
        &plant,
        &model,
        &ControllerConfig::for_params(&model).unwrap(),
        &sc,
        &FlyOptions::default(),
    )
    .unwrap();
    eprintln!(
        "room-tour, plant with hidden imbalance, sag and lag: {} after {:.2} s",
        r.stop,
        r.duration()
    );
    assert!(r.completed(), "{:?}", r.stop);
    // The logged commands are the commands, not the lagging rotor speeds.
    let n = r.log.commands.len();
    assert_eq!(n, r.log.trajectory.rotor.len());
    assert!(r
        .log
        .commands
        .iter()
        .zip(&r.log.trajectory.rotor)
        .any(|(c, w)| (c[0] - w[0]).abs() > 1.0));
    assert!(r
        .log
        .commands
        .iter()
        .flatten()
        .all(|w| (0.0..=model.max_speed()).contains(w)));
    // The sagging battery needs ever faster rotors to hover.
    let w_start: f64 = r.log.commands[100].iter().sum();
    let w_end: f64 = r.log.commands[n - 1].iter().sum();
    assert!(w_end > w_start, "{w_start} -> {w_end}");
}

#[test]
fn hover_in_the_room_near_the_floor_reports_the_floor() {
    let p = preset("luukkonen-450");
    // Told to hold z = 0 from 1 m up: it descends onto the floor.
    let mut sc = Scenario::hold([0.0, 0.0, 0.0], 5.0, true);
    sc.init.set("z", 1.0);
    let r = fly_default(&p, &sc);
    match &r.stop {
        StopReason::Collision(c) => {
            assert_eq!(c.surface, Surface::Floor);
            assert!(c.t > 0.5 && c.position[2] <= 0.0, "{c:?}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn the_controller_flies_a_vehicle_with_rotor_drag_an_offset_centre_of_mass_and_a_delay() {
    // The three v2 effects in the plant, unknown to the controller: the
    // step-z flight still settles, the offset centre of mass is held level
    // by the integral (the rotors on its side work harder, in the
    // proportion the static balance needs), and the 15 ms delay shows as
    // the logged commands leading the rotor speeds.
    let model = preset("luukkonen-450");
    let mut plant = model.clone();
    let e = &mut plant.effects;
    e.set_json("rotor_drag", &serde_json::json!({"k_d": 8e-5, "k_z": 4e-5}))
        .unwrap();
    e.set_json("com_offset", &serde_json::json!({"r_c": [0.006, 0.0]}))
        .unwrap();
    e.set_json("input_delay", &serde_json::json!({"delay": 0.015}))
        .unwrap();
    let sc = Scenario::builtin("step-z").unwrap();
    let r = fly(
        &plant,
        &model,
        &ControllerConfig::for_params(&model).unwrap(),
        &sc,
        &FlyOptions::default(),
    )
    .unwrap();
    assert!(r.completed(), "{:?}", r.stop);
    let (_, m) = &r.step_metrics(&sc)[0];
    let m = m.clone().unwrap();
    eprintln!("step-z with rotor drag, offset centre of mass and delay: {m}");
    assert!(
        m.settling_time.unwrap() < 4.0 && m.steady_state_error.abs() < 0.01,
        "{m:?}"
    );
    // In the end, level hover: rotor 1 (at +x, where the mass sits) against
    // rotor 3, f1/f3 = (1 + 2·dx/L)/(1 − 2·dx/L) in the plus layout.
    let last = r.log.commands.last().unwrap();
    let ratio = (last[0] / last[2]).powi(2);
    let a = 2.0 * 0.006 / 0.225;
    let want = (1.0 + a) / (1.0 - a);
    assert!(
        (ratio - want).abs() < 0.01 * want,
        "f1/f3 = {ratio}, static balance {want}"
    );
}
