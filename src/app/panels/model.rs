//! The model panel: preset, rig, the base parameters and every effect, each
//! slider with its unit and its equation in the tooltip; the parameters file
//! as text (load, edit, copy).

use super::super::catalog::{self, BASE};
use super::super::lab::Lab;
use super::{knob_slider, section};
use eframe::egui;
use quadlab_core::{Params, Rig};

/// UI state of the panel (not the model itself).
#[derive(Default)]
pub struct ModelPanel {
    /// The parameters file being edited as text.
    pub text: String,
    pub text_error: Option<String>,
}

/// Validate an edited model; on error keep the old one and say why.
fn commit(lab: &mut Lab, p: Params) {
    match Params::from_value(&p.to_value(), "model") {
        Ok(p) => {
            lab.setup.params = p;
            lab.model_edited();
        }
        Err(e) => lab.error(e.to_string()),
    }
}

impl ModelPanel {
    pub fn ui(&mut self, ui: &mut egui::Ui, lab: &mut Lab) {
        ui.horizontal(|ui| {
            ui.label("Preset");
            let p = &lab.setup.params;
            let current = match &p.name {
                Some(n) if Params::preset(n).is_ok_and(|q| q == *p) => n.clone(),
                Some(n) => format!("{n} (edited)"),
                None => "(custom)".into(),
            };
            let mut pick: Option<&str> = None;
            egui::ComboBox::from_id_salt("preset")
                .selected_text(current)
                .show_ui(ui, |ui| {
                    for n in quadlab_core::model::presets::names() {
                        if ui.selectable_label(false, n).clicked() {
                            pick = Some(n);
                        }
                    }
                });
            if let Some(n) = pick {
                if let Err(e) = lab.load_preset(n) {
                    lab.error(e);
                } else {
                    lab.info(format!("loaded preset {n}"));
                }
            }
        });
        ui.horizontal(|ui| {
            ui.label("Rig").on_hover_text(
                "How the vehicle is held:\nfree: 6 DOF in the room\ngimbal: position fixed, rotation free (3-DOF bench)\nhinge-x / hinge-y: roll or pitch only (1-DOF bench)",
            );
            let mut rig = lab.setup.rig;
            for r in Rig::ALL {
                ui.selectable_value(&mut rig, r, r.name());
            }
            if rig != lab.setup.rig {
                lab.set_rig(rig);
            }
        });

        section(ui, "Vehicle", true, |ui| {
            let mut p = lab.setup.params.clone();
            let mut changed = false;
            for b in BASE {
                let k = b.knob;
                match k.key {
                    "mass" => changed |= knob_slider(ui, &k, "m", &mut p.mass, b.help),
                    "arm" => changed |= knob_slider(ui, &k, "L", &mut p.arm, b.help),
                    "k" => changed |= knob_slider(ui, &k, "k", &mut p.k, b.help),
                    "b" => changed |= knob_slider(ui, &k, "b", &mut p.b, b.help),
                    "g" => changed |= knob_slider(ui, &k, "g", &mut p.g, b.help),
                    "inertia" => {
                        for (i, l) in ["Ixx", "Iyy", "Izz"].iter().enumerate() {
                            changed |= knob_slider(ui, &k, l, &mut p.inertia[i], b.help);
                        }
                    }
                    _ => {}
                }
            }
            ui.horizontal(|ui| {
                ui.label("Layout").on_hover_text(
                    "plus: rotor i at (i−1)·90° from x_b\nx: rotor i at 45° + (i−1)·90°",
                );
                for l in [
                    quadlab_core::model::Layout::Plus,
                    quadlab_core::model::Layout::X,
                ] {
                    if ui.selectable_label(p.layout == l, l.name()).clicked() && p.layout != l {
                        p.layout = l;
                        changed = true;
                    }
                }
            });
            ui.label(format!(
                "hover: ω = √(m·g/4k) = {:.1} rad/s,  ω_max = {:.1} rad/s",
                p.hover_speed(),
                p.max_speed()
            ))
            .on_hover_text("The rotor speed at which four rotors carry the weight, and the largest speed the controller may command (w_max, or twice the weight).");
            if changed {
                commit(lab, p);
            }
        });

        section(ui, "Effects", true, |ui| {
            ui.label(egui::RichText::new("FORMATS §4: each adds a term to the model").weak());
            for e in &catalog::effects() {
                self.effect_ui(ui, lab, e);
            }
        });

        section(ui, "Parameters file (JSON)", false, |ui| {
            ui.horizontal(|ui| {
                if ui.button("Show current").clicked() {
                    self.text = lab.params_json();
                    self.text_error = None;
                }
                if ui
                    .button("Apply")
                    .on_hover_text(
                        "Load the text below as the model (kept if it does not validate)",
                    )
                    .clicked()
                {
                    match lab.set_params_json(&self.text, "params") {
                        Ok(()) => {
                            self.text_error = None;
                            lab.info("parameters loaded");
                        }
                        Err(e) => self.text_error = Some(e),
                    }
                }
                if ui.button("Copy").clicked() {
                    ui.ctx().copy_text(lab.params_json());
                }
            });
            if let Some(e) = &self.text_error {
                ui.colored_label(egui::Color32::from_rgb(230, 90, 80), e);
            }
            if self.text.is_empty() {
                self.text = lab.params_json();
            }
            ui.add(
                egui::TextEdit::multiline(&mut self.text)
                    .code_editor()
                    .desired_rows(10)
                    .desired_width(f32::INFINITY),
            );
        });
    }

    fn effect_ui(&mut self, ui: &mut egui::Ui, lab: &mut Lab, e: &catalog::EffectInfo) {
        let on_rig = lab.setup.rig != Rig::Free;
        let mut on = lab.setup.params.effects.get_vec(e.name).is_some();
        let inert = (e.rig_only && !on_rig) || (e.free_only && on_rig);
        ui.horizontal(|ui| {
            let r = ui.checkbox(&mut on, e.name).on_hover_text(e.help);
            if inert {
                ui.label(
                    egui::RichText::new(if e.rig_only {
                        "(rigs only)"
                    } else {
                        "(free flight only)"
                    })
                    .weak(),
                );
            }
            if r.changed() {
                let mut p = lab.setup.params.clone();
                if on {
                    let d = catalog::default_effect(e.name, &p).unwrap_or_default();
                    if let Err(err) = p.effects.set_json(e.name, &d) {
                        lab.error(err.to_string());
                        return;
                    }
                } else {
                    p.effects.remove(e.name);
                }
                commit(lab, p);
            }
        });
        if !on {
            return;
        }
        // Typed edits: the core's numbers of the effect, no JSON per frame.
        let effects = &lab.setup.params.effects;
        let mut edits: Vec<(&'static str, usize, f64)> = Vec::new();
        ui.indent(e.name, |ui| {
            for (k, kh) in e.knobs.iter().zip(&e.knob_help) {
                let help = format!("{kh}\n{}", e.help);
                let axes: &[&str] = if k.vec3 { &["x", "y", "z"] } else { &[""] };
                for (i, axis) in axes.iter().enumerate() {
                    let Some(mut v) = effects.value(e.name, k.key, i) else {
                        break;
                    };
                    let label = if axis.is_empty() {
                        k.label.to_string()
                    } else {
                        format!("{} {axis}", k.label)
                    };
                    if knob_slider(ui, k, &label, &mut v, &help) {
                        edits.push((k.key, i, if k.integer { v.round() } else { v }));
                    }
                }
            }
        });
        if edits.is_empty() {
            return;
        }
        let mut p = lab.setup.params.clone();
        for (key, i, v) in edits {
            if let Err(err) = p.effects.set_value(e.name, key, i, v) {
                lab.error(err.to_string());
                return;
            }
        }
        commit(lab, p);
    }
}
