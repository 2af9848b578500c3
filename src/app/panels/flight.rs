//! The flight panel: scenario, run/pause/reset/time scale, the controller's
//! gains and limits, your own setpoint, manual flight, collisions.

use super::super::catalog::{self, Knob};
use super::super::lab::Lab;
use super::{knob_slider, section, sig};
use eframe::egui;
use quadlab_core::control::{ControllerConfig, Setpoint};
use serde_json::Value;

/// UI state of the panel.
pub struct FlightPanel {
    /// The setpoint being edited: x, y, z (m), yaw (rad).
    pub sp: [f64; 4],
}

impl Default for FlightPanel {
    fn default() -> Self {
        FlightPanel {
            sp: [0.0, 0.0, 1.0, 0.0],
        }
    }
}

/// Sliders for every number of one loop's object of the controller file,
/// in the catalog's order: fixed ranges, the unit in the label, the loop's
/// law in the tooltip.
fn loop_ui(
    ui: &mut egui::Ui,
    info: &catalog::Loop,
    obj: &mut serde_json::Map<String, Value>,
) -> bool {
    let mut changed = false;
    ui.label(egui::RichText::new(info.name).strong())
        .on_hover_text(info.law);
    for g in info.gains {
        let key = g.knob.key;
        let Some(v) = obj.get_mut(key) else { continue };
        let Some(mut x) = v.as_f64() else { continue };
        let help = format!("{}\n\n{}", g.help, info.law);
        if knob_slider(ui, &g.knob, key, &mut x, &help) {
            *v = quadlab_core::json::num(x);
            changed = true;
        }
    }
    changed
}

impl FlightPanel {
    pub fn ui(&mut self, ui: &mut egui::Ui, lab: &mut Lab) {
        ui.horizontal(|ui| {
            ui.label("Scenario");
            let mut pick: Option<&str> = None;
            egui::ComboBox::from_id_salt("scenario")
                .selected_text(lab.setup.scenario.name.clone())
                .show_ui(ui, |ui| {
                    for n in quadlab_core::control::scenario::names() {
                        if ui
                            .selectable_label(lab.setup.scenario.name == n, n)
                            .clicked()
                        {
                            pick = Some(n);
                        }
                    }
                });
            if let Some(n) = pick {
                if let Err(e) = lab.set_scenario(n) {
                    lab.error(e);
                }
            }
        });
        if let Some(sc) = &lab.flight.scenario {
            ui.label(egui::RichText::new(&sc.description).weak().small());
        }
        ui.horizontal(|ui| {
            let label = if lab.running { "Pause" } else { "Run" };
            if ui.button(label).on_hover_text("Space").clicked() {
                lab.toggle_run();
            }
            if ui
                .button("Reset")
                .on_hover_text("Start the scenario again (R)")
                .clicked()
            {
                lab.restart();
            }
            ui.add(
                egui::Slider::new(&mut lab.time_scale, 0.05..=10.0)
                    .logarithmic(true)
                    .text("× real time"),
            );
        });
        ui.label(format!(
            "t = {:.2} s   following: {}",
            lab.flight.t(),
            if lab.flight.manual {
                "the sticks (manual)".to_string()
            } else if lab.flight.follows_plan() {
                "the scenario's plan".to_string()
            } else {
                "your setpoint".to_string()
            }
        ));
        if let Some(why) = lab.flight.stopped() {
            ui.colored_label(
                egui::Color32::from_rgb(230, 160, 80),
                format!("stopped: {why}"),
            );
        }
        let mut through = lab.flight.fly_through;
        if ui
            .checkbox(&mut through, "fly on through contacts")
            .on_hover_text("The 26 collision points of the VRML paper are checked against the room, its walls and obstacles. Off: the flight stops at the first contact (Run resumes it). On: contacts are recorded and the flight goes on.")
            .changed()
        {
            lab.flight.set_fly_through(through);
        }

        section(ui, "Setpoint", true, |ui| {
            if let Some(Setpoint::Position { pos, yaw }) = lab.flight.setpoint() {
                if lab.flight.follows_plan() {
                    self.sp = [pos[0], pos[1], pos[2], yaw];
                }
            }
            let labels = [
                ("x", "m", -2.5, 2.5),
                ("y", "m", -2.5, 2.5),
                ("z", "m", 0.0, 2.0),
                ("yaw", "rad", -3.2, 3.2),
            ];
            let mut changed = false;
            for (i, (l, unit, min, max)) in labels.iter().enumerate() {
                let k = Knob {
                    key: l,
                    label: l,
                    unit,
                    min: *min,
                    max: *max,
                    log: false,
                    vec3: false,
                    integer: false,
                };
                changed |= knob_slider(ui, &k, l, &mut self.sp[i], "The position and heading the position controller holds (the room is x, y ∈ [−2.5, 2.5] m, z ∈ [0, 2] m)");
            }
            if changed {
                let sp = Setpoint::Position {
                    pos: [self.sp[0], self.sp[1], self.sp[2]],
                    yaw: self.sp[3],
                };
                lab.flight.manual = false;
                lab.flight.user_setpoint = Some(sp);
                lab.flight.apply_setpoint(sp);
            }
            ui.horizontal(|ui| {
                let mut manual = lab.flight.manual;
                if ui
                    .checkbox(&mut manual, "manual sticks")
                    .on_hover_text("Fly by keyboard or gamepad through the attitude controller (as the VRML paper's joystick): see Help.")
                    .changed()
                {
                    lab.flight.manual = manual;
                    if !manual {
                        lab.flight.sticks = Default::default();
                    }
                }
                let s = lab.flight.sticks;
                ui.label(format!("roll {:+.2} pitch {:+.2} yaw {:+.2} climb {:+.2}", s.roll, s.pitch, s.yaw, s.climb));
            });
        });

        section(ui, "Step response (this run)", true, |ui| {
            step_table(ui, lab)
        });

        section(ui, "Controller", false, |ui| {
            let Ok(mut c) = lab.setup.gains() else {
                ui.label("the controller settings do not validate");
                return;
            };
            ui.label(format!(
                "rate {} Hz (period {} ms)",
                sig(c.rate_hz),
                sig(1000.0 / c.rate_hz)
            ));
            // Edited as the controller file, so every key the core reads is
            // offered and validated by the core.
            let mut v = c.to_value();
            let mut changed = false;
            for info in &catalog::LOOPS {
                let obj = match info.name {
                    "roll" | "pitch" | "yaw" => {
                        v.get_mut("attitude").and_then(|a| a.get_mut(info.name))
                    }
                    name => v.get_mut(name),
                };
                if let Some(o) = obj.and_then(Value::as_object_mut) {
                    changed |= loop_ui(ui, info, o);
                }
            }
            if changed {
                match ControllerConfig::from_value(&v, "controller", &c) {
                    Ok(new) => {
                        c = new;
                        if let Err(e) = lab.set_controller(&c) {
                            lab.error(e);
                        }
                    }
                    Err(e) => lab.error(e.to_string()),
                }
            }
            ui.horizontal(|ui| {
                if ui
                    .button("Defaults for this vehicle")
                    .on_hover_text(
                        "Gains placed from the vehicle's authority (ControllerConfig::for_vehicle)",
                    )
                    .clicked()
                {
                    lab.default_controller();
                }
                if ui
                    .button("Copy controller JSON")
                    .on_hover_text("The file `quadlab fly --controller C.json` reads")
                    .clicked()
                {
                    ui.ctx()
                        .copy_text(serde_json::to_string_pretty(&c.to_value()).unwrap_or_default());
                }
            });
        });

        if let Some(c) = lab.flight.collision() {
            ui.separator();
            ui.colored_label(
                egui::Color32::from_rgb(230, 90, 80),
                format!("first contact: {}", c.what),
            );
        }
    }
}

/// The step-response metrics of the current run.
pub fn step_table(ui: &mut egui::Ui, lab: &Lab) {
    let m = lab.flight.step_metrics();
    if m.is_empty() {
        ui.label(egui::RichText::new("No step of the scenario yet (step-z, step-xy, step-roll, step-pitch, step-yaw have steps; a setpoint of yours ends them).").weak());
        return;
    }
    let opt = |x: Option<f64>| x.map_or("—".to_string(), |v| format!("{v:.2} s"));
    egui::Grid::new("steps").striped(true).show(ui, |ui| {
        for h in ["step", "rise 10–90 %", "overshoot", "settling 2 %", "ss error"] {
            ui.strong(h);
        }
        ui.end_row();
        for (spec, r) in &m {
            ui.monospace(format!("{} {}→{} @{}s", spec.channel, short(spec.from), short(spec.to), short(spec.t_step)))
                .on_hover_text("rise: 10 % to 90 % of the step; overshoot: beyond the new value, as a fraction of the step; settling: until it stays within 2 % of the step; ss error: to − mean of the last 10 % of the window");
            match r {
                Ok(r) => {
                    ui.monospace(opt(r.rise_time));
                    ui.monospace(format!("{:.1} %", 100.0 * r.overshoot));
                    ui.monospace(opt(r.settling_time));
                    ui.monospace(format!("{:.1e}", r.steady_state_error));
                }
                Err(e) => {
                    ui.label(e);
                }
            }
            ui.end_row();
        }
    });
}

/// A number in at most 3 significant digits, without trailing zeros.
fn short(x: f64) -> String {
    let s = format!("{:.3}", x);
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s.is_empty() || s == "-" {
        "0".into()
    } else {
        s.to_string()
    }
}
