//! The bench workshop: load a bench CSV (FORMATS §3.4, the real exports as
//! they come), choose the fit, see estimate ± standard error, the data with
//! the fit and the residuals, what the fit misses, and apply the result to
//! the model. Everything is quadlab-core's identification.

use super::super::files::{self, Inbox, Purpose};
use super::super::lab::Lab;
use super::section;
use eframe::egui;
use egui_plot::{Legend, Line, Plot, PlotPoints, Points};
use quadlab_core::identification::misses::{self, Misses};
use quadlab_core::identification::{self, FitOptions, FitReport, Kind};
use quadlab_core::io::bench::BenchData;

/// Bundled examples: (label, file name, text).
pub const EXAMPLES: [(&str, &str, &str); 2] = [
    (
        "RCbenchmark 1520 export (one motor, 3S)",
        "rcbenchmark-a1_11.csv",
        include_str!("../../../web/examples/rcbenchmark-a1_11.csv"),
    ),
    (
        "Crazyflie 2.1 system-id log (4 rotors on one load cell)",
        "crazyflie-cf21_stock2.csv",
        include_str!("../../../web/examples/crazyflie-cf21_stock2.csv"),
    ),
];

/// The workshop's state.
pub struct BenchPanel {
    pub name: Option<String>,
    pub data: Option<BenchData>,
    pub kind: Kind,
    pub report: Option<FitReport>,
    pub misses: Option<Result<Misses, String>>,
    pub error: Option<String>,
    /// Runs of the Monte Carlo control.
    pub mc_runs: usize,
    /// The fit's standard errors are multiplied by this for the Monte Carlo
    /// (1: the fit as it is; 10: as if it had 1 % of its data).
    pub mc_scale: f64,
}

impl Default for BenchPanel {
    fn default() -> Self {
        BenchPanel {
            name: None,
            data: None,
            kind: Kind::ThrustPwm,
            report: None,
            misses: None,
            error: None,
            mc_runs: 50,
            mc_scale: 1.0,
        }
    }
}

impl BenchPanel {
    /// Load CSV text; a bad file keeps what was loaded before.
    pub fn load(&mut self, name: &str, text: &str, lab: &mut Lab) {
        match BenchData::parse(text, name) {
            Ok(d) => {
                self.name = Some(name.to_string());
                self.data = Some(d);
                self.error = None;
                self.fit(lab);
            }
            Err(e) => self.error = Some(format!("{e} (the file loaded before is kept)")),
        }
    }

    /// Fit the data; the page's `fit.json` is this fit (none when it fails).
    fn fit(&mut self, lab: &mut Lab) {
        self.report = None;
        self.misses = None;
        lab.fit = None;
        let Some(d) = &self.data else { return };
        match identification::fit(d, self.kind, &FitOptions::default()) {
            Ok(r) => {
                self.misses = Some(misses::explain(d, &r).map_err(|e| e.to_string()));
                lab.fit = Some(r.to_json());
                self.report = Some(r);
                self.error = None;
            }
            Err(e) => self.error = Some(e.to_string()),
        }
    }

    pub fn ui(&mut self, ui: &mut egui::Ui, lab: &mut Lab, inbox: &Inbox) {
        ui.label("Fit a thrust stand's or a flight log's bench data (RCbenchmark / Flight Stand exports, Crazyflie system-id logs, or the canonical columns pwm, w, thrust, torque, voltage, current, t). Drop a CSV on the page or:");
        ui.horizontal_wrapped(|ui| {
            if files::HAS_PICKER && ui.button("Open CSV…").clicked() {
                files::pick(
                    Purpose::Bench,
                    ".csv,.txt,.gz,text/csv,application/gzip",
                    inbox,
                    ui.ctx(),
                );
            }
            for (label, name, text) in EXAMPLES {
                if ui
                    .button(format!("Example: {name}"))
                    .on_hover_text(label)
                    .clicked()
                {
                    self.load(name, text, lab);
                }
            }
        });
        if let Some(e) = &self.error {
            ui.colored_label(egui::Color32::from_rgb(240, 110, 100), e);
        }
        let Some(d) = &self.data else {
            return;
        };
        ui.label(format!(
            "{}: {} ({} rows{}{})",
            self.name.as_deref().unwrap_or(""),
            d.format.name(),
            d.rows(),
            if d.rotors > 1 {
                format!(", {} rotors per load cell", d.rotors)
            } else {
                String::new()
            },
            d.speed_source
                .as_ref()
                .map(|s| format!(", speed from {s}"))
                .unwrap_or_default()
        ));
        let mut kind = self.kind;
        egui::ComboBox::from_id_salt("fit-kind")
            .selected_text(kind.name())
            .width(200.0)
            .show_ui(ui, |ui| {
                for k in Kind::ALL {
                    ui.selectable_value(&mut kind, k, k.name())
                        .on_hover_text(k.model());
                }
            });
        if kind != self.kind {
            self.kind = kind;
            self.fit(lab);
        }
        ui.label(egui::RichText::new(self.kind.model()).italics());
        let Some(r) = &self.report else { return };
        estimates_ui(ui, r);
        apply_ui(ui, r, lab, self.name.as_deref());
        monte_carlo_ui(ui, r, lab, &mut self.mc_runs, &mut self.mc_scale);
        plots(ui, r);
        section(ui, "What the fit misses", true, |ui| match &self.misses {
            Some(Ok(m)) => {
                ui.label(
                    egui::RichText::new(format!(
                        "verdict: {}   held-out gain {:.1} %",
                        m.verdict,
                        100.0 * m.gain
                    ))
                    .strong(),
                );
                ui.label(&m.explanation);
                egui::Grid::new("misses").striped(true).show(ui, |ui| {
                    ui.strong("candidate");
                    ui.strong("gain");
                    ui.strong("p");
                    ui.end_row();
                    for c in &m.candidates {
                        ui.label(&c.name).on_hover_text(&c.description);
                        ui.monospace(format!("{:.1} %", 100.0 * c.gain));
                        ui.monospace(format!("{:.1e}", c.p_value));
                        ui.end_row();
                    }
                });
                ui.label(egui::RichText::new(&m.metric).weak().small());
            }
            Some(Err(e)) => {
                ui.label(e);
            }
            None => {}
        });
    }
}

/// The estimates ± standard errors with their 95 % intervals, the fit's
/// RMSE, R² and n, and its notes.
fn estimates_ui(ui: &mut egui::Ui, r: &FitReport) {
    egui::Grid::new("estimates").striped(true).show(ui, |ui| {
        ui.strong("param");
        ui.strong("estimate ± stderr");
        ui.strong("95 % interval");
        ui.end_row();
        for e in &r.params {
            ui.monospace(&e.name);
            ui.monospace(format!(
                "{} ± {} {}",
                identification::sig(e.value),
                identification::sig(e.stderr),
                e.unit
            ));
            ui.monospace(format!(
                "[{}, {}]",
                identification::sig(e.ci95.0),
                identification::sig(e.ci95.1)
            ));
            ui.end_row();
        }
    });
    ui.label(format!(
        "RMSE {} {}   R² {}   n {}",
        identification::sig(r.rmse),
        r.y_unit,
        if r.r2.is_finite() {
            format!("{:.5}", r.r2)
        } else {
            "-".into()
        },
        r.n
    ));
    for n in &r.notes {
        ui.label(egui::RichText::new(format!("note: {n}")).weak());
    }
}

/// "Apply to the model": the fit's estimates in place of the model's own
/// parameters ([`FitReport::apply_to`]), when the fit has a parameter of the
/// model; `name` is the bench file's.
fn apply_ui(ui: &mut egui::Ui, r: &FitReport, lab: &mut Lab, name: Option<&str>) {
    if let Ok(change) = r.to_vehicle() {
        let what = change.describe();
        if ui.button(format!("Apply to the model: {what}")).clicked() {
            let mut p = lab.setup.params.clone();
            let applied = r
                .apply_to(&mut p)
                .and_then(|_| quadlab_core::Params::from_value(&p.to_value(), "fit"));
            match applied {
                Ok(p) => {
                    lab.setup.params = p;
                    lab.model_edited();
                    lab.info(format!("applied {what} from {}", name.unwrap_or("the fit")));
                }
                Err(e) => lab.error(format!("the fitted value does not make a valid model: {e}")),
            }
        }
    } else {
        ui.label(egui::RichText::new("(this fit has no parameter of the model to apply)").weak());
    }
}

/// "Monte Carlo: N runs": the current scenario flown with the fit's
/// estimates drawn from its covariance (fits that map onto the vehicle).
fn monte_carlo_ui(
    ui: &mut egui::Ui,
    r: &FitReport,
    lab: &mut Lab,
    runs: &mut usize,
    scale: &mut f64,
) {
    if !quadlab_core::montecarlo::KINDS.contains(&r.kind.name()) {
        return;
    }
    ui.horizontal_wrapped(|ui| {
        let busy = lab.mc.is_some();
        let clicked = ui
            .add_enabled(
                !busy,
                egui::Button::new(format!("Monte Carlo: {runs} runs")),
            )
            .on_hover_text(format!(
                "Fly the scenario '{}' {runs} times with the fitted parameters drawn from the fit's covariance: the 5–95 % bands on the plots, the runs as ghosts in the 3D view",
                lab.setup.scenario
            ))
            .clicked();
        ui.add(
            egui::Slider::new(runs, 10..=super::super::mc::MAX_RUNS)
                .logarithmic(true)
                .text("runs"),
        );
        ui.add(
            egui::Slider::new(scale, 1.0..=100.0)
                .logarithmic(true)
                .text("× standard errors"),
        )
        .on_hover_text(
            "Widen the fit's uncertainty: ×10 is what a fit of 1 % of these data would give (standard errors shrink as 1/√n)",
        );
        if clicked {
            let f = if scale.is_finite() && *scale >= 1.0 { *scale } else { 1.0 };
            let started = quadlab_core::montecarlo::Uncertainty::from_report(r)
                .map_err(|e| e.to_string())
                .and_then(|u| lab.start_monte_carlo(&u.scaled(f), *runs));
            if let Err(e) = started {
                lab.error(e);
            }
        }
    });
    if let Some(job) = &lab.mc {
        ui.add(
            egui::ProgressBar::new(job.done as f32 / job.runs().max(1) as f32).text(format!(
                "{} of {} runs",
                job.done,
                job.runs()
            )),
        );
    } else if let Some(m) = &lab.mc_result {
        ui.label(
            egui::RichText::new(format!(
                "bands of {} runs of {} ({}) on the plots",
                m.bands.runs, lab.setup.scenario, m.what
            ))
            .weak(),
        );
    }
}

/// The data with the fit, and the residuals, against the fit's input (or
/// the row number where the fit has no single input).
fn plots(ui: &mut egui::Ui, r: &FitReport) {
    let (x, xname): (Vec<f64>, String) = match &r.design {
        Some(d) if d.rows.len() == r.residuals.len() => (d.input(), d.input_name.clone()),
        _ => (
            r.rows.iter().map(|&i| i as f64 + 1.0).collect(),
            "row".into(),
        ),
    };
    let measured: Vec<[f64; 2]> = x
        .iter()
        .zip(r.fitted.iter().zip(&r.residuals))
        .map(|(&x, (&f, &e))| [x, f + e])
        .filter(|p| p[0].is_finite() && p[1].is_finite())
        .collect();
    let mut fitted: Vec<[f64; 2]> = x
        .iter()
        .zip(&r.fitted)
        .map(|(&x, &f)| [x, f])
        .filter(|p| p[0].is_finite() && p[1].is_finite())
        .collect();
    fitted.sort_by(|a, b| a[0].total_cmp(&b[0]));
    let resid: Vec<[f64; 2]> = x
        .iter()
        .zip(&r.residuals)
        .map(|(&x, &e)| [x, e])
        .filter(|p| p[0].is_finite() && p[1].is_finite())
        .collect();
    let yname = format!("{} [{}]", r.y_name, r.y_unit);
    Plot::new("bench-fit")
        .height(180.0)
        .legend(Legend::default())
        .x_axis_label(xname.clone())
        .y_axis_label(yname.clone())
        .show(ui, |p| {
            p.points(Points::new("measured", PlotPoints::new(measured)).radius(2.0));
            p.line(Line::new("fit", PlotPoints::new(fitted)).width(2.0));
        });
    Plot::new("bench-residuals")
        .height(120.0)
        .legend(Legend::default())
        .x_axis_label(xname)
        .y_axis_label(format!("residual [{}]", r.y_unit))
        .show(ui, |p| {
            p.points(Points::new("measured − fit", PlotPoints::new(resid)).radius(2.0));
        });
}
