//! Plots of the flight (egui_plot): states, rotor speeds, setpoints, with a
//! hover readout; over the recent window (full rate) or the whole run
//! (decimated).

use super::flight::{Flight, Sample};
use super::mc::McResult;
use eframe::egui;
use egui_plot::{FilledArea, Legend, Line, LineStyle, Plot, PlotPoints};
use serde::{Deserialize, Serialize};

/// A group of signals drawn in one plot.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Group {
    Position,
    Velocity,
    Attitude,
    Rates,
    Rotors,
}

impl Group {
    pub const ALL: [Group; 5] = [
        Group::Position,
        Group::Velocity,
        Group::Attitude,
        Group::Rates,
        Group::Rotors,
    ];
    pub fn label(self) -> &'static str {
        match self {
            Group::Position => "position [m]",
            Group::Velocity => "velocity [m/s]",
            Group::Attitude => "attitude [rad]",
            Group::Rates => "body rates [rad/s]",
            Group::Rotors => "rotor speeds [rad/s]",
        }
    }
    fn unit(self) -> &'static str {
        match self {
            Group::Position => "m",
            Group::Velocity => "m/s",
            Group::Attitude => "rad",
            Group::Rates | Group::Rotors => "rad/s",
        }
    }
}

/// What the plots show (kept across a reload).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct PlotPrefs {
    pub left: Group,
    pub right: Group,
    /// The whole run (decimated) instead of the recent window.
    pub whole_run: bool,
    pub show_setpoints: bool,
    /// The Monte Carlo's 5–95 % bands and 50 % line, when there are some.
    pub show_bands: bool,
}

impl Default for PlotPrefs {
    fn default() -> Self {
        PlotPrefs {
            left: Group::Position,
            right: Group::Attitude,
            whole_run: false,
            show_setpoints: true,
            show_bands: true,
        }
    }
}

const COLORS: [egui::Color32; 4] = [
    egui::Color32::from_rgb(235, 90, 80),
    egui::Color32::from_rgb(90, 200, 100),
    egui::Color32::from_rgb(90, 150, 255),
    egui::Color32::from_rgb(230, 190, 60),
];

/// (name, value, setpoint) series of a group.
type Signal = (&'static str, fn(&Sample) -> f32, Option<fn(&Sample) -> f32>);

fn signals(g: Group) -> Vec<Signal> {
    match g {
        Group::Position => vec![
            ("x", |s| s.x[0], Some(|s| s.sp[0])),
            ("y", |s| s.x[1], Some(|s| s.sp[1])),
            ("z", |s| s.x[2], Some(|s| s.sp[2])),
        ],
        Group::Velocity => vec![
            ("vx", |s| s.x[3], None),
            ("vy", |s| s.x[4], None),
            ("vz", |s| s.x[5], None),
        ],
        Group::Attitude => vec![
            ("roll", |s| s.x[6], Some(|s| s.att_sp[0])),
            ("pitch", |s| s.x[7], Some(|s| s.att_sp[1])),
            ("yaw", |s| s.x[8], Some(|s| s.att_sp[2])),
        ],
        Group::Rates => vec![
            ("p", |s| s.x[9], None),
            ("q", |s| s.x[10], None),
            ("r", |s| s.x[11], None),
        ],
        Group::Rotors => vec![
            ("ω1", |s| s.w[0], Some(|s| s.wc[0])),
            ("ω2", |s| s.w[1], Some(|s| s.wc[1])),
            ("ω3", |s| s.w[2], Some(|s| s.wc[2])),
            ("ω4", |s| s.w[3], Some(|s| s.wc[3])),
        ],
    }
}

/// The Monte Carlo channel of a plotted signal (rotors: the commands).
fn band_channel(name: &str) -> &str {
    match name {
        "ω1" => "w1",
        "ω2" => "w2",
        "ω3" => "w3",
        "ω4" => "w4",
        n => n,
    }
}

/// Points drawn per line at most (min/max decimated beyond).
const MAX_POINTS: usize = 700;

fn series<'a>(
    samples: impl Iterator<Item = &'a Sample>,
    f: fn(&Sample) -> f32,
) -> PlotPoints<'static> {
    let pts: Vec<[f64; 2]> = samples
        .filter_map(|s| {
            let y = f(s);
            y.is_finite().then_some([s.t, y as f64])
        })
        .collect();
    PlotPoints::new(super::ring::min_max_decimate(&pts, MAX_POINTS))
}

/// One plot of a group.
fn plot(
    ui: &mut egui::Ui,
    id: &str,
    g: Group,
    flight: &Flight,
    mc: Option<&McResult>,
    prefs: &PlotPrefs,
    height: f32,
) {
    let unit = g.unit();
    let link = egui::Id::unique("quadlab-plots");
    Plot::new(id)
        .height(height)
        .legend(
            Legend::default()
                .position(egui_plot::Corner::LeftTop)
                .background_alpha(0.6),
        )
        .link_cursor(link, [true, false])
        .x_axis_label("t [s]")
        .y_axis_label(g.label())
        .allow_scroll(false)
        .label_formatter(move |hover| match hover {
            egui_plot::HoverPosition::NearDataPoint {
                plot_name,
                position,
                ..
            } => Some(format!(
                "{plot_name}\nt = {:.3} s\n{:.4} {unit}",
                position.x, position.y
            )),
            egui_plot::HoverPosition::Elsewhere { position } => {
                Some(format!("t = {:.3} s\n{:.4} {unit}", position.x, position.y))
            }
        })
        .show(ui, |pui| {
            for (i, (name, f, sp)) in signals(g).into_iter().enumerate() {
                let color = COLORS[i % COLORS.len()];
                if let Some(b) = mc
                    .filter(|_| prefs.show_bands)
                    .and_then(|r| r.band(band_channel(name)))
                    .filter(|b| !b.t.is_empty())
                {
                    // The signal's name: one legend entry shows or hides
                    // the line, its band and its 50 % line.
                    pui.add(
                        FilledArea::new(name, &b.t, &b.lo, &b.hi)
                            .fill_color(color.gamma_multiply(0.22))
                            .allow_hover(false),
                    );
                    let mid: Vec<[f64; 2]> =
                        b.t.iter().zip(&b.mid).map(|(&t, &m)| [t, m]).collect();
                    pui.line(
                        Line::new(name, PlotPoints::new(mid))
                            .color(color.gamma_multiply(0.8))
                            .style(LineStyle::dotted_dense())
                            .width(1.0),
                    );
                }
                let pts = if prefs.whole_run {
                    series(flight.run_record.as_slice().iter(), f)
                } else {
                    series(flight.recent.iter(), f)
                };
                pui.line(Line::new(name, pts).color(color).width(1.5));
                if prefs.show_setpoints {
                    if let Some(spf) = sp {
                        let pts = if prefs.whole_run {
                            series(flight.run_record.as_slice().iter(), spf)
                        } else {
                            series(flight.recent.iter(), spf)
                        };
                        // Same name: one legend entry shows or hides both.
                        pui.line(
                            Line::new(name, pts)
                                .color(color.gamma_multiply(0.7))
                                .style(LineStyle::dashed_loose())
                                .width(1.0),
                        );
                    }
                }
            }
        });
}

/// The plots area: pickers and two plots side by side.
pub fn ui(ui: &mut egui::Ui, flight: &Flight, mc: Option<&McResult>, prefs: &mut PlotPrefs) {
    ui.horizontal(|ui| {
        for (id, g) in [("left", &mut prefs.left), ("right", &mut prefs.right)] {
            egui::ComboBox::from_id_salt(format!("plot-{id}"))
                .selected_text(g.label())
                .show_ui(ui, |ui| {
                    for x in Group::ALL {
                        ui.selectable_value(g, x, x.label());
                    }
                });
        }
        ui.checkbox(&mut prefs.show_setpoints, "setpoints")
            .on_hover_text("Dashed: the setpoint followed (rotors: the commands sent)");
        for (spec, r) in flight.step_metrics().iter().take(2) {
            if let Ok(r) = r {
                ui.separator();
                ui.label(format!(
                    "{} step: rise {}  overshoot {:.1} %  settling {}",
                    spec.channel,
                    r.rise_time.map_or("—".into(), |t| format!("{t:.2} s")),
                    100.0 * r.overshoot,
                    r.settling_time.map_or("—".into(), |t| format!("{t:.2} s"))
                ));
            }
        }
        if let Some(r) = mc {
            ui.checkbox(&mut prefs.show_bands, "MC bands").on_hover_text(format!(
                "Shaded: 5–95 % of {} Monte Carlo runs ({}); dotted: their 50 %",
                r.bands.runs, r.what
            ));
        }
        ui.checkbox(&mut prefs.whole_run, "whole run").on_hover_text(format!(
            "Off: the last {:.0} s at full rate. On: the whole run, decimated (1 sample in {} kept)",
            super::flight::WINDOW_S,
            flight.run_record.stride()
        ));
    });
    let h = (ui.available_height() - 4.0).max(150.0);
    ui.columns(2, |cols| {
        plot(&mut cols[0], "plot-left", prefs.left, flight, mc, prefs, h);
        plot(
            &mut cols[1],
            "plot-right",
            prefs.right,
            flight,
            mc,
            prefs,
            h,
        );
    });
}
