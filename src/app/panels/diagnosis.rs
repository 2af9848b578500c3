//! The diagnosis workshop: load a flight or bench log (or an example, one
//! per rig), diagnose it against the current model a little each frame
//! (progress shown, the page stays responsive), see the residuals, the
//! ranked causes with their explanation and gain, and adopt the extended
//! model.

use super::super::diag_job::{self, DiagRun};
use super::super::files::{self, Inbox, Purpose};
use super::super::lab::Lab;
use super::{section, sig};
use eframe::egui;
use egui_plot::{Legend, Line, Plot, PlotPoints};
use quadlab_core::diagnosis::Report;
use quadlab_core::Rig;

/// The workshop's state.
#[derive(Default)]
pub struct DiagPanel {
    pub name: Option<String>,
    pub text: Option<String>,
    pub run: Option<DiagRun>,
    pub report: Option<Report>,
    pub error: Option<String>,
    /// Overrides the log's `# rig:`.
    pub rig: Option<Rig>,
    /// Residual channel shown.
    pub channel: usize,
    started_ms: f64,
    pub took_ms: Option<f64>,
}

/// Milliseconds on a monotonic clock.
pub fn now_ms() -> f64 {
    #[cfg(target_arch = "wasm32")]
    {
        web_sys::window()
            .and_then(|w| w.performance())
            .map_or(0.0, |p| p.now())
    }
    #[cfg(not(target_arch = "wasm32"))]
    {
        use std::sync::OnceLock;
        static T0: OnceLock<std::time::Instant> = OnceLock::new();
        T0.get_or_init(std::time::Instant::now)
            .elapsed()
            .as_secs_f64()
            * 1000.0
    }
}

impl DiagPanel {
    /// Take a log; a bad one keeps what was loaded before. Starts the
    /// diagnosis against the current model.
    pub fn load(&mut self, name: &str, text: &str, lab: &mut Lab) {
        match quadlab_core::diagnosis::log::Log::read_for(
            text,
            name,
            self.rig,
            Some(&lab.setup.params),
        ) {
            Ok(_) => {
                self.name = Some(name.to_string());
                self.text = Some(text.to_string());
                self.error = None;
                self.start(lab);
            }
            Err(e) => {
                let msg = format!("{e} (the log loaded before is kept)");
                lab.error(msg.clone());
                self.error = Some(msg);
            }
        }
    }

    /// Diagnose the loaded log against the current model.
    pub fn start(&mut self, lab: &mut Lab) {
        let (Some(name), Some(text)) = (&self.name, &self.text) else {
            return;
        };
        self.report = None;
        self.run = None;
        self.took_ms = None;
        match DiagRun::new(text, name, &lab.setup.params, self.rig) {
            Ok(r) => {
                self.run = Some(r);
                self.started_ms = now_ms();
                self.error = None;
            }
            Err(e) => self.error = Some(e),
        }
    }

    /// Work on the diagnosis for at most `budget_ms` (called every frame).
    /// Returns whether it is still running.
    pub fn tick(&mut self, budget_ms: f64) -> bool {
        let Some(run) = &mut self.run else {
            return false;
        };
        if run.step_for(budget_ms, &now_ms) {
            self.report = run.report().cloned();
            self.took_ms = Some(now_ms() - self.started_ms);
            self.run = None;
            self.channel = 0;
            return false;
        }
        true
    }

    pub fn ui(&mut self, ui: &mut egui::Ui, lab: &mut Lab, inbox: &Inbox) {
        ui.label("Compare the current model with a measured log (CONTRACT §3.3: t, w1..w4 and/or mx, my, mz, and any measured states), find what it gets wrong, name the cause and extend the model. Drop a log on the page or:");
        ui.horizontal_wrapped(|ui| {
            if files::HAS_PICKER && ui.button("Open log…").clicked() {
                files::pick(
                    Purpose::Log,
                    ".csv,.txt,.gz,text/csv,application/gzip",
                    inbox,
                    ui.ctx(),
                );
            }
            ui.label("examples:");
            for rig in Rig::ALL {
                let (effect, _) = diag_job::example_effect(rig);
                if ui
                    .button(rig.name())
                    .on_hover_text(format!(
                        "A synthetic {} log of the current model with {effect} hidden in it",
                        rig.name()
                    ))
                    .clicked()
                {
                    match diag_job::example_log(&lab.setup.params, rig) {
                        Ok((name, text)) => self.load(&name, &text, lab),
                        Err(e) => lab.error(e),
                    }
                }
            }
        });
        ui.horizontal(|ui| {
            ui.label("rig");
            let mut r = self.rig;
            egui::ComboBox::from_id_salt("diag-rig")
                .selected_text(r.map_or("as the log says", |r| r.name()))
                .show_ui(ui, |ui| {
                    ui.selectable_value(&mut r, None, "as the log says");
                    for x in Rig::ALL {
                        ui.selectable_value(&mut r, Some(x), x.name());
                    }
                });
            if r != self.rig {
                self.rig = r;
            }
            if self.text.is_some()
                && self.run.is_none()
                && ui.button("Diagnose against the current model").clicked()
            {
                self.start(lab);
            }
        });
        if let Some(e) = &self.error {
            ui.colored_label(egui::Color32::from_rgb(240, 110, 100), e);
        }
        if let Some(run) = &self.run {
            let (f, what) = run.progress();
            ui.add(
                egui::ProgressBar::new(f as f32)
                    .show_percentage()
                    .text(format!("{}: {what}", run.source)),
            );
            if ui.button("Cancel").clicked() {
                self.run = None;
            }
            return;
        }
        let Some(r) = &self.report else { return };
        ui.separator();
        ui.label(
            egui::RichText::new(format!(
                "{}: verdict {}   gain {:.1} %",
                self.name.as_deref().unwrap_or("log"),
                r.verdict,
                100.0 * r.gain
            ))
            .strong()
            .size(15.0),
        );
        ui.label(format!(
            "held-out error {} → {}  ({} samples, {} windows, rig {}{})",
            sig(r.baseline_error),
            sig(r.extended_error),
            r.samples,
            r.windows,
            r.rig,
            self.took_ms
                .map(|t| format!(", {:.1} s", t / 1000.0))
                .unwrap_or_default()
        ));
        ui.label(&r.explanation);
        if r.verdict != "none"
            && ui
                .button("Adopt the extended model")
                .on_hover_text(format!("effects: {}", r.extended_effects.join(", ")))
                .clicked()
        {
            let p = r.extended_params.clone();
            let rig = Rig::parse(&r.rig).ok();
            lab.set_params(p);
            if let Some(rig) = rig {
                if rig != lab.setup.rig {
                    lab.set_rig(rig);
                }
            }
            lab.info(format!(
                "adopted the extended model ({})",
                r.extended_effects.join(" + ")
            ));
        }
        section(ui, "Causes, best first", true, |ui| {
            egui::Grid::new("causes").striped(true).show(ui, |ui| {
                ui.strong("effect");
                ui.strong("gain");
                ui.strong("score");
                ui.strong("params");
                ui.end_row();
                for e in &r.effects {
                    let chosen = r.extended_effects.contains(&e.name);
                    let label = if chosen {
                        egui::RichText::new(&e.label).strong()
                    } else {
                        egui::RichText::new(&e.label)
                    };
                    ui.label(label);
                    ui.monospace(format!("{:.1} %", 100.0 * e.gain));
                    ui.monospace(sig(e.score.min(1e9)));
                    ui.monospace(fmt_params(&e.params));
                    ui.end_row();
                }
            });
            ui.label(egui::RichText::new(&r.metric).weak().small());
        });
        section(ui, "Where the model is wrong", true, |ui| {
            egui::Grid::new("channels").striped(true).show(ui, |ui| {
                ui.strong("channel");
                ui.strong("baseline");
                ui.strong("extended");
                ui.end_row();
                for c in &r.channels {
                    ui.monospace(c.name);
                    ui.monospace(format!("{} {}", sig(c.baseline_rmse), c.unit));
                    ui.monospace(format!("{} {}", sig(c.extended_rmse), c.unit));
                    ui.end_row();
                }
            });
            if r.residuals.is_empty() {
                return;
            }
            self.channel = self.channel.min(r.residuals.len() - 1);
            egui::ComboBox::from_id_salt("diag-channel")
                .selected_text(format!("residual: {}", r.residuals[self.channel].0))
                .show_ui(ui, |ui| {
                    for (i, (name, _, _)) in r.residuals.iter().enumerate() {
                        ui.selectable_value(&mut self.channel, i, *name);
                    }
                });
            let (name, base, ext) = &r.residuals[self.channel];
            let pts = |v: &Vec<f64>| -> Vec<[f64; 2]> {
                r.residual_t
                    .iter()
                    .zip(v)
                    .filter(|(t, y)| t.is_finite() && y.is_finite())
                    .map(|(t, y)| [*t, *y])
                    .collect()
            };
            Plot::new("diag-residuals")
                .height(170.0)
                .legend(Legend::default())
                .x_axis_label("t [s]")
                .y_axis_label(format!("{name} residual"))
                .show(ui, |p| {
                    p.line(Line::new("baseline model", PlotPoints::new(pts(base))).width(1.2));
                    p.line(Line::new("extended model", PlotPoints::new(pts(ext))).width(1.2));
                });
        });
        if !r.skipped.is_empty() {
            section(ui, "Not tried", false, |ui| {
                for (n, why) in &r.skipped {
                    ui.label(format!("{n}: {why}"));
                }
            });
        }
    }
}

/// `key = value` with four significant digits.
fn fmt_params(p: &serde_json::Map<String, serde_json::Value>) -> String {
    let one = |v: &serde_json::Value| match v {
        serde_json::Value::Number(n) => n.as_f64().map_or(n.to_string(), sig),
        serde_json::Value::Array(a) => format!(
            "[{}]",
            a.iter()
                .map(|x| x.as_f64().map_or(x.to_string(), sig))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        other => other.to_string(),
    };
    p.iter()
        .map(|(k, v)| format!("{k} = {}", one(v)))
        .collect::<Vec<_>>()
        .join(", ")
}
