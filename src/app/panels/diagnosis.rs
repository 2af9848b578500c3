//! The diagnosis workshop: load a flight or bench log (dropped or picked,
//! `.csv.gz` too, or an example, one per rig), diagnose it against the
//! current model a little each frame (progress shown, the page stays
//! responsive), see the verdict (`unexplained` said as such, with where
//! the error sits), the prediction horizon chosen and why, the ranked
//! causes with their gain and plausibility, the dropped ones with their
//! reason, the residuals, and adopt the extended model. A log that fails
//! keeps the diagnosis before.

use super::super::diag_job::{self, DiagRun};
use super::super::files::{self, Inbox, Purpose};
use super::super::lab::{Diagnosed, Lab};
use super::{section, sig};
use eframe::egui;
use egui_plot::{Legend, Line, Plot, PlotPoints};
use quadlab_core::diagnosis::residual::Residual;
use quadlab_core::diagnosis::{fmt_params, Report};
use quadlab_core::Rig;

/// The workshop's state. The finished diagnosis is the lab's
/// ([`Lab::diagnosis`], the page's `diagnosis.json`), kept until a new one
/// finishes.
#[derive(Default)]
pub struct DiagPanel {
    /// The log diagnosed (or being diagnosed): its name and text.
    pub name: Option<String>,
    pub text: Option<String>,
    pub run: Option<DiagRun>,
    pub error: Option<String>,
    /// Overrides the log's `# rig:`.
    pub rig: Option<Rig>,
    /// Residual channel shown.
    pub channel: usize,
    started_ms: f64,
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

const RED: egui::Color32 = egui::Color32::from_rgb(240, 110, 100);
const AMBER: egui::Color32 = egui::Color32::from_rgb(230, 170, 80);

impl DiagPanel {
    /// Take a log and start its diagnosis against the current model. A log
    /// that cannot be diagnosed changes nothing: the log and the diagnosis
    /// before are kept.
    pub fn load(&mut self, name: &str, text: &str, lab: &mut Lab) {
        match DiagRun::new(text, name, &lab.setup.params, self.rig) {
            Ok(run) => {
                self.name = Some(name.to_string());
                self.text = Some(text.to_string());
                self.error = None;
                self.run = Some(run);
                self.started_ms = now_ms();
            }
            Err(e) => {
                let kept = if lab.diagnosis.is_some() {
                    "the log and the diagnosis before are kept"
                } else {
                    "the log before is kept"
                };
                let msg = format!("{e} ({kept})");
                lab.error(msg.clone());
                self.error = Some(msg);
            }
        }
    }

    /// Diagnose the loaded log again against the current model.
    pub fn start(&mut self, lab: &mut Lab) {
        if let (Some(name), Some(text)) = (self.name.clone(), self.text.clone()) {
            self.load(&name, &text, lab);
        }
    }

    /// Work on the diagnosis for a slice of the frame (called every frame;
    /// the slice grows when the page is slow to draw,
    /// [`crate::app::diag_job::slice_ms`]); a finished one becomes the
    /// lab's. Returns whether it is still running.
    pub fn tick(&mut self, lab: &mut Lab) -> bool {
        let Some(run) = &mut self.run else {
            return false;
        };
        if !run.step_paced(&now_ms) {
            return true;
        }
        match run.report() {
            Some(r) => {
                lab.diagnosis = Some(Diagnosed {
                    source: self.name.clone().unwrap_or_else(|| run.source.clone()),
                    report: r.clone(),
                    took_ms: Some(now_ms() - self.started_ms),
                    helper: (
                        run.helper_fitted(),
                        run.helper_failure().map(str::to_string),
                    ),
                });
                self.channel = 0;
            }
            None => self.error = Some(format!("{}: the diagnosis gave no report", run.source)),
        }
        self.run = None;
        false
    }

    pub fn ui(&mut self, ui: &mut egui::Ui, lab: &mut Lab, inbox: &Inbox) {
        ui.label("Compare the current model with a measured log (docs/FORMATS.md §3.3: t, w1..w4, pwm1..pwm4 or wm1..wm4, and any measured states; a .csv.gz is read as its content), find what it gets wrong, name the cause and extend the model. Drop a log on the page or:");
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
            ui.colored_label(RED, e);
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
            if lab.diagnosis.is_some() {
                ui.label(
                    egui::RichText::new("(the diagnosis before is shown until this one is done)")
                        .weak(),
                );
            }
        }
        let Some(d) = lab.diagnosis.take() else {
            return;
        };
        self.report_ui(ui, lab, &d);
        lab.diagnosis = Some(d);
    }

    fn report_ui(&mut self, ui: &mut egui::Ui, lab: &mut Lab, d: &Diagnosed) {
        let r = &d.report;
        ui.separator();
        verdict_ui(ui, d);
        ui.label(format!(
            "held-out error {} → {}  ({} samples, {} windows, rig {}{})",
            sig(r.baseline_error),
            sig(r.extended_error),
            r.samples,
            r.windows,
            r.rig,
            d.took_ms
                .map(|t| format!(", {:.1} s", t / 1000.0))
                .unwrap_or_default()
        ));
        match &d.helper {
            (_, Some(why)) => ui.weak(format!(
                "The helper worker failed ({why}): the page fitted its candidates itself."
            )),
            (0, None) => ui.weak("Fitted in the page alone (no helper worker)."),
            (n, None) => ui.weak(format!(
                "A helper worker fitted {n} of the candidates on a second core."
            )),
        };
        ui.label(&r.explanation);
        if !matches!(r.verdict.as_str(), "none" | "unexplained")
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
        if let Some(res) = &r.residual {
            section(
                ui,
                "Where the error sits",
                r.verdict == "unexplained",
                |ui| residual_ui(ui, res),
            );
        }
        section(ui, "Prediction horizon", true, |ui| horizon_ui(ui, r));
        section(ui, "Causes, best first", true, |ui| causes_ui(ui, r));
        if !r.dropped.is_empty() {
            section(ui, "Dropped", true, |ui| {
                ui.label(egui::RichText::new("Tried, but their fits cannot be trusted:").weak());
                for (n, why) in &r.dropped {
                    ui.label(format!("{n}: {why}"));
                }
            });
        }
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

/// The verdict line: a cause, `none`, or `unexplained` said as such.
fn verdict_ui(ui: &mut egui::Ui, d: &Diagnosed) {
    let r = &d.report;
    let head = match r.verdict.as_str() {
        "unexplained" => egui::RichText::new(format!(
            "{}: unexplained: the model is wrong beyond the noise, and no candidate explains most of it",
            d.source
        ))
        .color(AMBER),
        "none" => egui::RichText::new(format!(
            "{}: verdict none: nothing beyond the noise",
            d.source
        )),
        v => egui::RichText::new(format!(
            "{}: verdict {v}   gain {:.1} %",
            d.source,
            100.0 * r.gain
        )),
    };
    ui.label(head.strong().size(15.0));
}

/// The channels, times and frequency where the baseline's error sits.
fn residual_ui(ui: &mut egui::Ui, res: &Residual) {
    if !res.channels.is_empty() {
        ui.label(format!(
            "channels (RMS error in noise units): {}",
            res.channels
                .iter()
                .take(6)
                .map(|(c, e)| format!("{c} {}", sig(*e)))
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    if !res.times.is_empty() {
        ui.label(format!(
            "worst times: {}",
            res.times
                .iter()
                .take(5)
                .map(|(a, b)| format!("{a:.2}–{b:.2} s"))
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    match &res.frequency {
        Some((ch, hz, amp, share)) => ui.label(format!(
            "dominant frequency: {} Hz in {ch} (amplitude {}, {:.0} % of that residual's variance)",
            sig(*hz),
            sig(*amp),
            100.0 * share
        )),
        None => ui.label(egui::RichText::new("no dominant frequency").weak()),
    };
}

/// The horizon chosen, why, and what each horizon tried gave.
fn horizon_ui(ui: &mut egui::Ui, r: &Report) {
    let h = &r.horizon;
    ui.label(format!(
        "{} s{}: {}",
        h.chosen,
        h.asked
            .map(|a| format!(" (asked at most {a} s)"))
            .unwrap_or_default(),
        h.why
    ));
    ui.label(format!("Fitted over {:.2} s: {}", h.fit, h.fit_why));
    if h.tried.is_empty() {
        return;
    }
    egui::Grid::new("horizons").striped(true).show(ui, |ui| {
        ui.strong("horizon");
        ui.strong("model error");
        ui.strong("holding the state");
        ui.end_row();
        for t in &h.tried {
            let chosen = (t.horizon - h.chosen).abs() < 1e-9;
            let row = |s: String| {
                if chosen {
                    egui::RichText::new(s).strong()
                } else {
                    egui::RichText::new(s)
                }
            };
            ui.monospace(row(format!("{} s", t.horizon)));
            ui.monospace(row(sig(t.model)));
            ui.monospace(row(sig(t.hold)));
            ui.end_row();
        }
    })
    .response
    .on_hover_text("Normalised RMS prediction error of the baseline model and of holding the measured state, per horizon: the chosen one is the longest at which the model beats holding the state");
}

/// A small note under a candidate's label, with its reason on hover.
fn flag(ui: &mut egui::Ui, text: &str, why: String) {
    ui.label(egui::RichText::new(text).weak().italics().small())
        .on_hover_text(why);
}

/// The candidates with their gain, score, values and plausibility.
fn causes_ui(ui: &mut egui::Ui, r: &Report) {
    egui::Grid::new("causes").striped(true).show(ui, |ui| {
        ui.strong("effect");
        ui.strong("gain");
        ui.strong("score")
            .on_hover_text("Held-out likelihood ratio of the predictions, n·ln(E_before/E_after) over the n held-out windows");
        ui.strong("eq score").on_hover_text("The same of the equation error on held-out data, by blocks, without the block it improves most: where the model it is added to predicts within three times the noise, a cause may pass on it instead (– where it does not judge)");
        ui.strong("params");
        ui.end_row();
        for e in &r.effects {
            let chosen = r.extended_effects.contains(&e.name)
                && !e.at_bound
                && !e.within_spread
                && !e.input_noise;
            let label = if chosen {
                egui::RichText::new(&e.label).strong()
            } else {
                egui::RichText::new(&e.label)
            };
            ui.vertical(|ui| {
                ui.label(label);
                if e.at_bound {
                    flag(ui, "at a bound of its plausible range", "The fitted value ended at a limit of what is plausible for this vehicle (its mass, inertia, hover thrust, rotor speed, size): it is never the verdict".into());
                }
                if e.input_noise {
                    flag(ui, "its gain is the noise of the measured rotor speeds", "The measured rotor speeds drive the model, noise and all: this law shrinks the rotors' moments and so answers less to that noise. Fitted again with as much noise added and extrapolated back to none (SIMEX), with the noise's share of the errors taken out, its gain is gone (see dropped): it is never the verdict".into());
                }
                if !e.alike.is_empty() {
                    let names: Vec<&str> = e.alike.iter().map(|a| a.label.as_str()).collect();
                    flag(ui, &format!("or {}: the log cannot tell", names.join(", ")), format!("These predict the held-out windows as well as {} (a paired t of their per-window errors under 2: {}): the simplest is named, and the log cannot tell them from it", e.label, e.alike.iter().map(|a| format!("{} t = {:.2}", a.label, a.t)).collect::<Vec<_>>().join(", ")));
                }
                if e.within_spread {
                    flag(ui, "within the spread of healthy rotors", format!("Where the log measures no roll or pitch, the hover balance decides the rotor, and it cannot tell a change within the spread of a healthy vehicle's rotors (±{} of their thrust) from a normal flight: it is never the verdict", quadlab_core::diagnosis::candidates::ROTOR_SPREAD));
                }
            });
            ui.monospace(format!("{:.1} %", 100.0 * e.gain));
            ui.monospace(sig(e.score.min(1e9)));
            ui.monospace(if e.eq_judges {
                sig(e.eq_robust_score)
            } else {
                "–".to_string()
            });
            ui.monospace(fmt_params(&e.params));
            ui.end_row();
        }
    });
    ui.label(egui::RichText::new(&r.metric).weak().small());
}

#[cfg(test)]
mod tests {
    use super::*;

    fn diagnose(panel: &mut DiagPanel, lab: &mut Lab) {
        let mut n = 0;
        while panel.tick(lab) {
            n += 1;
            assert!(n < 10_000);
        }
    }

    #[test]
    fn a_log_that_fails_keeps_the_log_and_the_diagnosis_before() {
        let mut lab = Lab::default();
        let mut panel = DiagPanel::default();
        let (name, text) = diag_job::example_log(&lab.setup.params, Rig::Gimbal).unwrap();
        panel.load(&name, &text, &mut lab);
        diagnose(&mut panel, &mut lab);
        let before = lab
            .diagnosis
            .as_ref()
            .expect("a diagnosis")
            .report
            .to_json();
        assert_eq!(before["verdict"], "motor_lag");
        for (bad, what) in [
            ("t,roll\n0,abc\n", "a cell"),
            ("t,roll\n0,0\n", "too short"),
        ] {
            panel.load("bad.csv", bad, &mut lab);
            assert!(panel.run.is_none(), "{what}");
            let e = panel.error.as_deref().unwrap();
            assert!(
                e.starts_with("bad.csv") && e.contains("the diagnosis before are kept"),
                "{e}"
            );
            assert_eq!(lab.diagnosis.as_ref().unwrap().report.to_json(), before);
            assert_eq!(
                panel.name.as_deref(),
                Some(name.as_str()),
                "the log before is kept"
            );
        }
        // Again against the current model: the log before, diagnosed anew.
        panel.start(&mut lab);
        assert!(panel.run.is_some() && panel.error.is_none());
        diagnose(&mut panel, &mut lab);
        assert_eq!(lab.diagnosis.as_ref().unwrap().source, name);
    }
}
