//! The eframe app: one [`App`] holding the shared [`Lab`] and the UI state
//! that eframe storage keeps across a reload; the panels are drawn in
//! [`eframe::App::ui`].

use super::files::{self, Inbox, Purpose};
use super::lab::{Lab, Shared};
use super::panels::{
    bench::BenchPanel, diagnosis::DiagPanel, flight::FlightPanel, model::ModelPanel,
};
use super::plots::{self, PlotPrefs};
use super::scene::{self, CameraMode, Mesh, Orbit, Pose, Room, VehicleLook};
use super::setup::Setup;
use super::view3d;
use eframe::egui;
use quadlab_core::Rig;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// The side panel's tabs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Tab {
    Model,
    Flight,
    Bench,
    Diagnosis,
    Help,
}

/// What survives a reload (eframe storage, key [`eframe::APP_KEY`]), kept
/// in [`App`] as eframe_template keeps its app: the view's settings live
/// here; the setup, the time scale and fly-through are the lab's, written in
/// at each save and handed to the lab at start.
#[derive(Serialize, Deserialize)]
#[serde(default)]
pub struct Saved {
    pub setup: Setup,
    pub time_scale: f64,
    pub camera: CameraMode,
    pub orbit: Orbit,
    pub show_axes: bool,
    pub show_thrust: bool,
    pub show_trail: bool,
    pub show_points: bool,
    pub tab: Tab,
    pub plots: PlotPrefs,
    pub fly_through: bool,
}

impl Default for Saved {
    fn default() -> Self {
        Saved {
            setup: Setup::default(),
            time_scale: 1.0,
            camera: CameraMode::Orbit,
            orbit: Orbit::default(),
            show_axes: true,
            show_thrust: true,
            show_trail: true,
            show_points: false,
            tab: Tab::Model,
            plots: PlotPrefs::default(),
            fly_through: false,
        }
    }
}

/// The page's one font, Ubuntu-Light, for text and monospace alike: the
/// page is built without egui's `default_fonts` (Hack, the monospace face, is
/// 0.31 MB of wasm). A glyph it lacks (✕, say) is drawn by the browser
/// (eframe's canvas glyph fallback).
#[cfg(target_arch = "wasm32")]
fn page_fonts() -> egui::FontDefinitions {
    let mut defs = egui::FontDefinitions::empty();
    defs.font_data.insert(
        "Ubuntu-Light".into(),
        Arc::new(egui::FontData::from_static(
            epaint_default_fonts::UBUNTU_LIGHT,
        )),
    );
    for family in [egui::FontFamily::Proportional, egui::FontFamily::Monospace] {
        defs.families.insert(family, vec!["Ubuntu-Light".into()]);
    }
    defs
}

/// The app.
pub struct App {
    pub lab: Shared,
    saved: Saved,
    model_panel: ModelPanel,
    flight_panel: FlightPanel,
    bench_panel: BenchPanel,
    diag_panel: DiagPanel,
    inbox: Inbox,
    /// Screen images arrived for downloads.
    arrived: super::download::Arrived,
    blade: [f32; 4],
    last_t: f64,
    mesh: Mesh,
    gpu: bool,
}

impl App {
    /// Build the app: restore the saved state, then apply `fragment` (a
    /// shared URL's, which wins over the saved state).
    pub fn new(cc: &eframe::CreationContext<'_>, lab: Shared, fragment: Option<String>) -> App {
        let mut saved: Saved = cc
            .storage
            .and_then(|s| eframe::get_value(s, eframe::APP_KEY))
            .unwrap_or_default();
        cc.egui_ctx.set_theme(egui::Theme::Dark);
        #[cfg(target_arch = "wasm32")]
        cc.egui_ctx.set_fonts(page_fonts());
        let gpu = match &cc.wgpu_render_state {
            Some(rs) => {
                view3d::init(rs);
                true
            }
            None => false,
        };
        {
            let mut l = lab.borrow_mut();
            l.apply_setup(std::mem::take(&mut saved.setup));
            l.flight.set_fly_through(saved.fly_through);
            l.time_scale = if saved.time_scale.is_finite() {
                saved.time_scale.clamp(0.05, 10.0)
            } else {
                1.0
            };
            if let Some(f) = fragment {
                l.restore_fragment(&f);
            }
            // Images of the screen are encoded by the browser.
            l.can_capture = cfg!(target_arch = "wasm32");
        }
        App {
            lab,
            saved,
            model_panel: ModelPanel::default(),
            flight_panel: FlightPanel::default(),
            bench_panel: BenchPanel::default(),
            diag_panel: DiagPanel::default(),
            inbox: Inbox::default(),
            arrived: Default::default(),
            blade: [0.0; 4],
            last_t: 0.0,
            mesh: Mesh::default(),
            gpu,
        }
    }

    /// Hand the files read to their panels.
    fn take_files(&mut self, lab: &mut Lab) {
        let got: Vec<_> = self.inbox.borrow_mut().drain(..).collect();
        for (purpose, name, text) in got {
            let text = match text {
                Ok(t) => t,
                Err(e) => {
                    lab.error(format!("{e} (nothing was changed)"));
                    continue;
                }
            };
            match purpose {
                Purpose::Bench => {
                    self.bench_panel.load(&name, &text, lab);
                    self.saved.tab = Tab::Bench;
                    if let Some(e) = &self.bench_panel.error {
                        lab.error(e.clone());
                    } else {
                        lab.info(format!("loaded {name}"));
                    }
                }
                Purpose::Params => match lab.set_params_json(&text, &name) {
                    Ok(()) => lab.info(format!("loaded the parameters of {name}")),
                    Err(e) => lab.error(format!("{e} (the model is kept)")),
                },
                Purpose::Log => {
                    self.saved.tab = Tab::Diagnosis;
                    self.diag_panel.load(&name, &text, lab);
                }
            }
        }
    }

    fn top_bar(&mut self, ui: &mut egui::Ui, lab: &mut Lab) {
        ui.horizontal_wrapped(|ui| {
            ui.heading("quadlab");
            ui.separator();
            let label = if lab.running { "Pause" } else { "Run" };
            if ui.button(label).on_hover_text("Space").clicked() {
                lab.toggle_run();
            }
            if ui.button("Reset").on_hover_text("Start the scenario again (R)").clicked() {
                lab.restart();
            }
            ui.add(egui::Slider::new(&mut lab.time_scale, 0.05..=10.0).logarithmic(true).text("× time"));
            ui.separator();
            if ui
                .button("Share")
                .on_hover_text("Put the model, the controller and the scenario into the page's URL (copied to the clipboard)")
                .clicked()
            {
                self.share(ui, lab);
            }
            ui.separator();
            ui.label(format!(
                "{}  ·  {}  ·  t = {:.2} s  ·  {:.0} fps",
                lab.setup.params.name.as_deref().unwrap_or("custom"),
                lab.setup.scenario.name,
                lab.flight.t(),
                lab.fps
            ));
        });
        if let Some(n) = &lab.notice {
            let color = if n.error {
                egui::Color32::from_rgb(240, 110, 100)
            } else {
                egui::Color32::from_rgb(130, 200, 130)
            };
            let mut close = false;
            ui.horizontal_wrapped(|ui| {
                ui.colored_label(color, &n.text);
                close = ui.small_button("✕").clicked();
            });
            if close {
                lab.notice = None;
            }
        }
    }

    #[allow(unused_variables)]
    fn share(&mut self, ui: &mut egui::Ui, lab: &mut Lab) {
        let frag = super::share::encode(&lab.setup);
        #[cfg(target_arch = "wasm32")]
        {
            let url = super::share::url(&super::hook::page_base(), &lab.setup);
            lab.last_share = Some(frag.clone());
            lab.url_setup = Some(lab.setup.clone());
            if let Some(w) = web_sys::window() {
                let _ = w.location().set_hash(&frag);
            }
            ui.ctx().copy_text(url.clone());
            lab.info(format!(
                "the link is in the address bar and on the clipboard ({} characters)",
                url.len()
            ));
        }
        #[cfg(not(target_arch = "wasm32"))]
        {
            ui.ctx().copy_text(format!("#{frag}"));
            lab.info("the link's fragment is on the clipboard");
        }
    }

    fn side_panel(&mut self, ui: &mut egui::Ui, lab: &mut Lab) {
        ui.horizontal_wrapped(|ui| {
            for (t, l) in [
                (Tab::Model, "Model"),
                (Tab::Flight, "Flight"),
                (Tab::Bench, "Bench"),
                (Tab::Diagnosis, "Diagnosis"),
                (Tab::Help, "Help"),
            ] {
                ui.selectable_value(&mut self.saved.tab, t, l);
            }
        });
        let name = match self.saved.tab {
            Tab::Model => "model",
            Tab::Flight => "flight",
            Tab::Bench => "bench",
            Tab::Diagnosis => "diagnosis",
            Tab::Help => "help",
        };
        super::download::buttons(ui, lab, name);
        ui.separator();
        egui::ScrollArea::vertical()
            .auto_shrink([false, false])
            .show(ui, |ui| match self.saved.tab {
                Tab::Model => self.model_panel.ui(ui, lab),
                Tab::Flight => self.flight_panel.ui(ui, lab),
                Tab::Bench => self.bench_panel.ui(ui, lab, &self.inbox),
                Tab::Diagnosis => self.diag_panel.ui(ui, lab, &self.inbox),
                Tab::Help => super::panels::help(ui),
            });
    }

    fn view_options(&mut self, ui: &mut egui::Ui) {
        egui::ComboBox::from_id_salt("camera")
            .selected_text(format!("camera: {}", self.saved.camera.label()))
            .show_ui(ui, |ui| {
                for m in CameraMode::ALL {
                    ui.selectable_value(&mut self.saved.camera, m, m.label());
                }
            });
        ui.checkbox(&mut self.saved.show_axes, "axes")
            .on_hover_text("Body axes x_b (red), y_b (green), z_b (blue)");
        ui.checkbox(&mut self.saved.show_thrust, "thrust")
            .on_hover_text("Thrust arrows, length ∝ f_i = k·ω_i²");
        ui.checkbox(&mut self.saved.show_trail, "trail");
        ui.checkbox(&mut self.saved.show_points, "collision points")
            .on_hover_text(
                "The 26 points around the body checked against the room (the VRML paper's)",
            );
    }

    fn view_3d(&mut self, ui: &mut egui::Ui, lab: &mut Lab) {
        let (rect, resp) =
            ui.allocate_exact_size(ui.available_size(), egui::Sense::click_and_drag());
        lab.view3d = Some([rect.min.x, rect.min.y, rect.width(), rect.height()]);
        if self.saved.camera == CameraMode::Orbit {
            if resp.dragged() {
                let d = resp.drag_delta();
                self.saved.orbit.drag(d.x, d.y);
            }
            if resp.hovered() {
                let s = ui.input(|i| i.smooth_scroll_delta.y);
                if s != 0.0 {
                    self.saved.orbit.zoom(s);
                }
            }
        }
        if resp.clicked() || resp.drag_started() {
            // Keys go to the flight, not to a focused button.
            ui.memory_mut(|m| {
                if let Some(id) = m.focused() {
                    m.surrender_focus(id);
                }
            });
        }
        ui.painter()
            .rect_filled(rect, 0.0, egui::Color32::from_rgb(28, 32, 40));
        let row = lab.flight.row();
        let pose = Pose::from_row(&row);
        let p = &lab.setup.params;
        let arm = p.arm as f32;
        let rotors = quadlab_core::model::rotor::positions(p.layout, p.arm)
            .map(|r| [r[0] as f32, r[1] as f32]);
        let w = lab.flight.rotor();
        let t = lab.flight.t();
        let dt = (t - self.last_t).clamp(0.0, 0.2) as f32;
        self.last_t = t;
        let hover_w = p.hover_speed().max(1e-6);
        let spin = [1.0f32, -1.0, 1.0, -1.0];
        let mut thrust_ratio = [0f32; 4];
        for i in 0..4 {
            // Drawn at 1/50 of the true speed so the blades are seen to turn.
            self.blade[i] =
                (self.blade[i] + spin[i] * w[i] as f32 * dt * 0.02) % std::f32::consts::TAU;
            thrust_ratio[i] = ((w[i] / hover_w).powi(2)) as f32;
        }
        let room = Room::from_core(lab.flight.room());
        self.mesh.clear();
        scene::room(&mut self.mesh, &room);
        match lab.setup.rig {
            Rig::Free => {}
            Rig::Gimbal => scene::stand(&mut self.mesh, pose.pos, None, arm),
            Rig::HingeX => scene::stand(&mut self.mesh, pose.pos, Some(glam::Vec3::X), arm),
            Rig::HingeY => scene::stand(&mut self.mesh, pose.pos, Some(glam::Vec3::Y), arm),
        }
        scene::vehicle(
            &mut self.mesh,
            &pose,
            &VehicleLook {
                arm,
                rotors,
                blade: self.blade,
                thrust_ratio,
                show_axes: self.saved.show_axes,
                show_thrust: self.saved.show_thrust,
            },
        );
        if self.saved.show_trail {
            scene::trail(&mut self.mesh, lab.flight.trail.iter());
        }
        let ghosts = lab.ghosts();
        if !ghosts.is_empty() {
            scene::ghosts(&mut self.mesh, &ghosts, arm);
        }
        if self.saved.show_points {
            if let Some(pts) = lab.flight.body_points() {
                scene::body_points(&mut self.mesh, &pts);
            }
        }
        if let Some(c) = lab.flight.collision() {
            scene::collision(
                &mut self.mesh,
                glam::Vec3::new(c.at[0] as f32, c.at[1] as f32, c.at[2] as f32),
            );
        }
        let eye = scene::camera(self.saved.camera, &self.saved.orbit, &pose, arm, &room);
        let vp = eye.view_proj(rect.width() / rect.height().max(1.0));
        if self.gpu {
            view3d::paint(ui, rect, Arc::new(self.mesh.clone()), vp);
        } else {
            ui.painter().text(
                rect.center(),
                egui::Align2::CENTER_CENTER,
                "no wgpu renderer",
                egui::FontId::proportional(16.0),
                egui::Color32::WHITE,
            );
        }
        let mut child = ui.new_child(egui::UiBuilder::new().max_rect(rect.shrink(6.0)));
        child.horizontal(|ui| self.view_options(ui));
        if let Some(c) = lab.flight.collision() {
            child.colored_label(
                egui::Color32::from_rgb(255, 120, 110),
                format!("collision: {}", c.what),
            );
        }
    }
}

impl eframe::App for App {
    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        let lab_rc = self.lab.clone();
        let Ok(mut lab) = lab_rc.try_borrow_mut() else {
            return;
        };
        lab.download_buttons.clear();
        #[cfg(target_arch = "wasm32")]
        if lab.first_frame_ms.is_none() {
            lab.first_frame_ms = web_sys::window()
                .and_then(|w| w.performance())
                .map(|p| (p.now() * 10.0).round() / 10.0);
        }
        if let Some(f) = lab.pending_fragment.take() {
            lab.restore_fragment(&f);
        }
        if lab.url_outdated() {
            // The link in the address bar is not the working state any more:
            // drop it (no reload, no hashchange) so a reload keeps the work.
            #[cfg(target_arch = "wasm32")]
            if let Some(h) = web_sys::window().and_then(|w| w.history().ok()) {
                let _ = h.replace_state_with_url(
                    &wasm_bindgen::JsValue::NULL,
                    "",
                    Some(&super::hook::page_base()),
                );
            }
        }
        if let Some(t) = lab.show_request.take() {
            self.saved.tab = match t.as_str() {
                "flight" => Tab::Flight,
                "bench" => Tab::Bench,
                "diagnosis" => Tab::Diagnosis,
                "help" => Tab::Help,
                _ => Tab::Model,
            };
        }
        let purpose = if self.saved.tab == Tab::Diagnosis {
            Purpose::Log
        } else {
            Purpose::Bench
        };
        files::take_dropped(ui.ctx(), purpose, &self.inbox);
        self.take_files(&mut lab);
        let inp = super::input::read(ui.ctx());
        if inp.toggle_run {
            lab.toggle_run();
        }
        if inp.reset {
            lab.restart();
        }
        if inp.next_camera {
            self.saved.camera = self.saved.camera.cycle(1);
        }
        if inp.prev_camera {
            self.saved.camera = self.saved.camera.cycle(-1);
        }
        if inp.active && (!lab.flight.manual || !lab.running) {
            lab.take_over_manual();
        }
        if lab.flight.manual {
            lab.flight.sticks = inp.sticks;
        }
        let now = super::panels::diagnosis::now_ms;
        let dt = ui.input(|i| i.stable_dt) as f64;
        let t0 = now();
        lab.frame(dt);
        let t1 = now();
        lab.time(0, t1 - t0);
        // A diagnosis and a Monte Carlo run a slice of each frame: the
        // page stays live.
        let diagnosing = self.diag_panel.tick(&mut lab);
        let flying_mc = lab.mc.is_some();
        lab.mc_step_paced(&now);
        if let Some(cpu) = frame.info().cpu_usage {
            lab.cpu_ms += 0.05 * (cpu as f64 * 1000.0 - lab.cpu_ms);
        }
        egui::Panel::top("top").show(ui, |ui| self.top_bar(ui, &mut lab));
        egui::Panel::left("side")
            .resizable(true)
            .default_size(370.0)
            .size_range(260.0..=560.0)
            .show(ui, |ui| {
                let t0 = now();
                self.side_panel(ui, &mut lab);
                lab.time(1, now() - t0);
            });
        let plots = egui::Panel::bottom("plots")
            .resizable(true)
            .default_size(260.0)
            .size_range(160.0..=600.0)
            .show(ui, |ui| {
                let t0 = now();
                plots::ui(
                    ui,
                    &lab.flight,
                    lab.mc_result.as_ref(),
                    &mut self.saved.plots,
                );
                lab.time(2, now() - t0);
            });
        let r = plots.response.rect;
        lab.plots_rect = Some([r.min.x, r.min.y, r.width(), r.height()]);
        egui::CentralPanel::default().show(ui, |ui| {
            let t0 = now();
            self.view_3d(ui, &mut lab);
            lab.time(3, now() - t0);
        });
        super::download::frame(ui.ctx(), &mut lab, &self.arrived);
        if files::hovering(ui.ctx()) {
            let rect = ui.ctx().content_rect();
            let painter = ui.ctx().layer_painter(egui::LayerId::new(
                egui::Order::Foreground,
                egui::Id::unique("drop"),
            ));
            painter.rect_filled(rect, 0.0, egui::Color32::from_black_alpha(160));
            painter.text(
                rect.center(),
                egui::Align2::CENTER_CENTER,
                "Drop a bench CSV (Bench), a flight log (Diagnosis) or a parameters JSON",
                egui::FontId::proportional(22.0),
                egui::Color32::WHITE,
            );
        }
        if lab.running || diagnosing || flying_mc {
            ui.ctx().request_repaint();
        } else {
            // Keep polling the gamepad and keep the status fresh.
            ui.ctx()
                .request_repaint_after(std::time::Duration::from_millis(150));
        }
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        if let Ok(l) = self.lab.try_borrow() {
            self.saved.setup = l.setup.clone();
            self.saved.time_scale = l.time_scale;
            self.saved.fly_through = l.flight.fly_through;
            eframe::set_value(storage, eframe::APP_KEY, &self.saved);
        }
    }

    fn auto_save_interval(&self) -> std::time::Duration {
        std::time::Duration::from_secs(1)
    }
}
