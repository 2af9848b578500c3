//! Manual flight input: the keyboard, and in the page the browser's Gamepad
//! API, read once a frame into sticks in [−1, 1] (through the attitude
//! controller, as the VRML paper flies with a joystick).
//!
//! Sign conventions (FORMATS §1: z up, a positive pitch flies towards +x_b,
//! a positive roll towards −y_b): stick forward = pitch +, stick right =
//! roll +, yaw left (counter-clockwise from above) = yaw rate +.

use super::flight::Sticks;
use eframe::egui;

/// What the input asks for this frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Input {
    pub sticks: Sticks,
    /// Whether any stick is off centre.
    pub active: bool,
    pub toggle_run: bool,
    pub reset: bool,
    pub next_camera: bool,
    pub prev_camera: bool,
}

#[cfg(any(test, target_arch = "wasm32"))]
const DEAD: f64 = 0.08;

#[cfg(any(test, target_arch = "wasm32"))]
fn dead(x: f64) -> f64 {
    if !x.is_finite() || x.abs() < DEAD {
        0.0
    } else {
        (x - DEAD * x.signum()) / (1.0 - DEAD)
    }
}

/// Read the keyboard (unless a text field has it) and the gamepads.
pub fn read(ctx: &egui::Context) -> Input {
    let mut inp = Input::default();
    if !ctx.text_edit_focused() {
        ctx.input(|i| {
            let axis = |pos: egui::Key, neg: egui::Key| {
                (i.key_down(pos) as i32 - i.key_down(neg) as i32) as f64
            };
            inp.sticks.pitch = axis(egui::Key::W, egui::Key::S);
            inp.sticks.roll = axis(egui::Key::D, egui::Key::A);
            inp.sticks.yaw = axis(egui::Key::Q, egui::Key::E);
            inp.sticks.climb = axis(egui::Key::ArrowUp, egui::Key::ArrowDown);
            inp.toggle_run = i.key_pressed(egui::Key::Space);
            inp.reset = i.key_pressed(egui::Key::R);
            inp.next_camera = i.key_pressed(egui::Key::C);
        });
    }
    #[cfg(target_arch = "wasm32")]
    gamepad(&mut inp);
    let s = inp.sticks;
    inp.active = s.roll != 0.0 || s.pitch != 0.0 || s.yaw != 0.0 || s.climb != 0.0;
    inp
}

/// Add the first connected gamepad (standard mapping: left stick yaw and
/// climb, right stick roll and pitch; Start run/pause, Back reset, LB/RB
/// cameras). Button edges are detected against the previous frame.
#[cfg(target_arch = "wasm32")]
fn gamepad(inp: &mut Input) {
    use std::cell::Cell;
    use wasm_bindgen::JsCast;
    thread_local! {
        static PREV: Cell<[bool; 4]> = const { Cell::new([false; 4]) };
    }
    let Some(nav) = web_sys::window().map(|w| w.navigator()) else {
        return;
    };
    let Ok(pads) = nav.get_gamepads() else { return };
    for p in pads.iter() {
        if p.is_null() || p.is_undefined() {
            continue;
        }
        // Read structurally (not by class), so any object with the Gamepad
        // fields works (and tests can stand one in).
        let pad = p.unchecked_into::<web_sys::Gamepad>();
        if !pad.connected() {
            continue;
        }
        let axes: Vec<f64> = pad
            .axes()
            .iter()
            .map(|a| a.as_f64().unwrap_or(0.0))
            .collect();
        let ax = |i: usize| dead(axes.get(i).copied().unwrap_or(0.0));
        let s = &mut inp.sticks;
        if s.yaw == 0.0 {
            s.yaw = -ax(0);
        }
        if s.climb == 0.0 {
            s.climb = -ax(1);
        }
        if s.roll == 0.0 {
            s.roll = ax(2);
        }
        if s.pitch == 0.0 {
            s.pitch = -ax(3);
        }
        let buttons = pad.buttons();
        let pressed = |i: u32| {
            let b = buttons.get(i);
            !b.is_null()
                && !b.is_undefined()
                && b.unchecked_into::<web_sys::GamepadButton>().pressed()
        };
        let now = [pressed(9), pressed(8), pressed(5), pressed(4)];
        let prev = PREV.with(|c| c.replace(now));
        let edge = |k: usize| now[k] && !prev[k];
        inp.toggle_run |= edge(0);
        inp.reset |= edge(1);
        inp.next_camera |= edge(2);
        inp.prev_camera |= edge(3);
        break;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dead_zone() {
        assert_eq!(dead(0.05), 0.0);
        assert_eq!(dead(f64::NAN), 0.0);
        assert!((dead(1.0) - 1.0).abs() < 1e-12);
        assert!((dead(-1.0) + 1.0).abs() < 1e-12);
    }
}
