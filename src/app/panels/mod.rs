//! The side panel's tabs and the widgets they share.

pub mod bench;
pub mod diagnosis;
pub mod flight;
pub mod model;

use super::catalog::Knob;
use eframe::egui;

/// Four significant digits, scientific when small or large.
pub fn sig(x: f64) -> String {
    if x == 0.0 {
        return "0".into();
    }
    let a = x.abs();
    if !(1e-3..1e5).contains(&a) {
        format!("{x:.3e}")
    } else {
        let digits = (3 - a.log10().floor() as i32).clamp(0, 6) as usize;
        format!("{x:.digits$}")
    }
}

/// A slider for one knob; the tooltip shows `help` (the equation). Returns
/// whether the value changed.
pub fn knob_slider(ui: &mut egui::Ui, k: &Knob, label: &str, v: &mut f64, help: &str) -> bool {
    let mut changed = false;
    ui.horizontal(|ui| {
        let text = if k.unit.is_empty() {
            label.to_string()
        } else {
            format!("{label}  [{}]", k.unit)
        };
        let mut s = egui::Slider::new(v, k.min..=k.max)
            .logarithmic(k.log)
            .clamping(egui::SliderClamping::Never)
            .custom_formatter(|x, _| sig(x))
            .text(text);
        if k.integer {
            s = s.integer();
        }
        if k.log && k.min > 0.0 {
            s = s.smallest_positive(k.min);
        }
        let r = ui.add(s).on_hover_text(help);
        changed = r.changed();
    });
    changed
}

/// A collapsible section title with a tooltip.
pub fn section(ui: &mut egui::Ui, title: &str, open: bool, add: impl FnOnce(&mut egui::Ui)) {
    egui::CollapsingHeader::new(egui::RichText::new(title).strong())
        .default_open(open)
        .show(ui, add);
}

/// The help tab.
pub fn help(ui: &mut egui::Ui) {
    ui.heading("quadlab");
    ui.label("A quadcopter lab: the 6-DOF model of FORMATS §1 with its effects, quadlab's controller, bench fits and the diagnosis of flight logs. Everything runs in this page; nothing is sent anywhere.");
    ui.add_space(6.0);
    ui.label(egui::RichText::new("Keys").strong());
    for (k, what) in [
        ("Space", "run / pause"),
        ("R", "reset the scenario"),
        ("W / S", "pitch forward / back (manual)"),
        ("A / D", "roll left / right (manual)"),
        ("Q / E", "yaw left / right (manual)"),
        ("↑ / ↓", "climb / sink (manual)"),
        ("C", "next camera"),
    ] {
        ui.horizontal(|ui| {
            ui.monospace(format!("{k:>6}"));
            ui.label(what);
        });
    }
    ui.label("A gamepad (the browser's Gamepad API) flies too: left stick yaw and climb, right stick roll and pitch.");
    ui.add_space(6.0);
    ui.label(egui::RichText::new("Frames").strong());
    ui.label("z up, ground z = 0; the room is x, y ∈ [−2.5, 2.5] m, z ∈ [0, 2] m. Rotor i sits at (i−1)·90° from x_b (plus layout); rotors 1 and 3 spin counter-clockwise seen from above.");
    ui.add_space(6.0);
    ui.label(egui::RichText::new("Cameras").strong());
    ui.label("orbit (drag to turn, scroll to zoom), the four room corners, and three fixed to the body: behind rotor 3, and perspectives from the rotor 1–2 and rotor 3–4 sides (the VRML paper's viewpoints).");
    ui.add_space(6.0);
    ui.label(egui::RichText::new("Links and files").strong());
    ui.label("Share puts the model, the controller and the scenario into the page's URL; opening it restores them. #preset=NAME opens a built-in preset. The working state is kept in the browser's storage across reloads. Files are read in the page: drop a bench CSV, a log or a parameters JSON anywhere.");
    ui.add_space(6.0);
    ui.label(egui::RichText::new("Scripting").strong());
    ui.label("The browser console has window.quadlab: params(), set_params(json), share(), fit(csv, kind), diagnose(csv, params_json) (a Promise), status(), exports(), export(name) (a Promise for the images); and set_scenario(name), run(bool), show(tab), example_log(rig).");
    ui.add_space(6.0);
    ui.label(egui::RichText::new("Downloads").strong());
    ui.label("Each tab has buttons for what it can give back: the model (params.json), the flight (trajectory.csv, as quadlab fly --out writes it, which quadlab simulate --inputs replays), a fit (fit.json, as fit --json), the diagnosis (diagnosis.json) and its extended model (extended.json), the Monte Carlo bands (bands.csv), the plots and the 3D view (PNG).");
}
