//! The eframe app: one [`App`] holding the shared [`Lab`] and the UI state
//! that eframe storage keeps across a reload.

use super::lab::{Lab, Setup};
use super::scene::{self, CameraMode, Mesh, Orbit, Pose, Room, VehicleLook};
use super::view3d;
use eframe::egui;
use serde::{Deserialize, Serialize};
use std::cell::RefCell;
use std::rc::Rc;
use std::sync::Arc;

/// The lab, shared between the app and `window.quadlab`.
pub type Shared = Rc<RefCell<Lab>>;

/// What survives a reload (eframe storage, key [`eframe::APP_KEY`]).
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
        }
    }
}

/// The app.
pub struct App {
    pub lab: Shared,
    camera: CameraMode,
    orbit: Orbit,
    show_axes: bool,
    show_thrust: bool,
    show_trail: bool,
    room: Room,
    blade: [f32; 4],
    last_t: f64,
    mesh: Mesh,
    gpu: bool,
}

impl App {
    /// Build the app: restore the saved state, then apply `fragment` (a
    /// shared URL's, which wins over the saved state).
    pub fn new(cc: &eframe::CreationContext<'_>, lab: Shared, fragment: Option<String>) -> App {
        let saved: Saved = cc
            .storage
            .and_then(|s| eframe::get_value(s, eframe::APP_KEY))
            .unwrap_or_default();
        cc.egui_ctx.set_theme(egui::Theme::Dark);
        let gpu = match &cc.wgpu_render_state {
            Some(rs) => {
                view3d::init(rs);
                true
            }
            None => false,
        };
        {
            let mut l = lab.borrow_mut();
            l.apply_setup(saved.setup.clone());
            l.time_scale = saved.time_scale.clamp(0.05, 20.0);
            if let Some(f) = fragment {
                match super::share::decode(&f) {
                    Ok(super::share::Restore::Setup(s)) => {
                        l.apply_setup(*s);
                        l.info("restored the shared model, controller and scenario");
                    }
                    Ok(super::share::Restore::Nothing) => {}
                    Err(e) => {
                        l.apply_setup(Setup::default());
                        l.error(format!("{e}; the defaults are loaded instead"));
                    }
                }
            }
        }
        App {
            lab,
            camera: saved.camera,
            orbit: saved.orbit,
            show_axes: saved.show_axes,
            show_thrust: saved.show_thrust,
            show_trail: saved.show_trail,
            room: Room::default(),
            blade: [0.0; 4],
            last_t: 0.0,
            mesh: Mesh::default(),
            gpu,
        }
    }

    fn saved(&self) -> Saved {
        let l = self.lab.borrow();
        Saved {
            setup: l.setup.clone(),
            time_scale: l.time_scale,
            camera: self.camera,
            orbit: self.orbit,
            show_axes: self.show_axes,
            show_thrust: self.show_thrust,
            show_trail: self.show_trail,
        }
    }

    fn top_bar(&mut self, ui: &mut egui::Ui, lab: &mut Lab) {
        ui.horizontal_wrapped(|ui| {
            ui.heading("quadlab");
            ui.separator();
            let label = if lab.running { "Pause" } else { "Run" };
            if ui.button(label).clicked() {
                lab.running = !lab.running;
            }
            if ui.button("Reset").clicked() {
                lab.restart();
            }
            ui.add(
                egui::Slider::new(&mut lab.time_scale, 0.05..=10.0)
                    .logarithmic(true)
                    .text("× time"),
            );
            ui.separator();
            ui.label(format!("t = {:.2} s   {:.0} fps", lab.flight.t(), lab.fps));
        });
        if let Some(n) = &lab.notice {
            let color = if n.error {
                egui::Color32::from_rgb(230, 90, 80)
            } else {
                egui::Color32::from_rgb(120, 190, 120)
            };
            let mut close = false;
            ui.horizontal(|ui| {
                ui.colored_label(color, &n.text);
                close = ui.small_button("✕").clicked();
            });
            if close {
                lab.notice = None;
            }
        }
    }

    fn view_3d(&mut self, ui: &mut egui::Ui, lab: &mut Lab) {
        let (rect, resp) = ui.allocate_exact_size(ui.available_size(), egui::Sense::click_and_drag());
        lab.view3d = Some([rect.min.x, rect.min.y, rect.width(), rect.height()]);
        if self.camera == CameraMode::Orbit {
            if resp.dragged() {
                let d = resp.drag_delta();
                self.orbit.drag(d.x, d.y);
            }
            if resp.hovered() {
                let s = ui.input(|i| i.smooth_scroll_delta.y);
                if s != 0.0 {
                    self.orbit.zoom(s);
                }
            }
        }
        ui.painter().rect_filled(rect, 0.0, egui::Color32::from_rgb(28, 32, 40));
        let row = *lab.flight.row();
        let pose = Pose::from_row(&row);
        let p = &lab.setup.params;
        let arm = p.arm as f32;
        let rotors = quadlab_core::model::rotor::positions(p.layout, p.arm).map(|r| [r[0] as f32, r[1] as f32]);
        let w = lab.flight.rotor();
        let t = lab.flight.t();
        let dt = (t - self.last_t).clamp(0.0, 0.2) as f32;
        self.last_t = t;
        let hover_w = p.hover_speed().max(1e-6);
        let spin = [1.0f32, -1.0, 1.0, -1.0];
        let mut thrust_ratio = [0f32; 4];
        for i in 0..4 {
            // Drawn at 1/50 of the true speed so the blades are seen to turn.
            self.blade[i] = (self.blade[i] + spin[i] * w[i] as f32 * dt * 0.02) % std::f32::consts::TAU;
            thrust_ratio[i] = ((w[i] / hover_w).powi(2)) as f32;
        }
        self.mesh.clear();
        scene::room(&mut self.mesh, &self.room);
        scene::vehicle(
            &mut self.mesh,
            &pose,
            &VehicleLook {
                arm,
                rotors,
                blade: self.blade,
                thrust_ratio,
                show_axes: self.show_axes,
                show_thrust: self.show_thrust,
            },
        );
        if self.show_trail {
            scene::trail(&mut self.mesh, lab.flight.trail.iter());
        }
        if let Some(c) = lab.flight.collision() {
            scene::collision(&mut self.mesh, glam::Vec3::new(c.at[0] as f32, c.at[1] as f32, c.at[2] as f32));
        }
        let eye = scene::camera(self.camera, &self.orbit, &pose, arm, &self.room);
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
        // Camera picker over the view.
        let mut child = ui.new_child(egui::UiBuilder::new().max_rect(rect.shrink(6.0)));
        egui::ComboBox::from_id_salt("camera")
            .selected_text(format!("camera: {}", self.camera.label()))
            .show_ui(&mut child, |ui| {
                for m in CameraMode::ALL {
                    ui.selectable_value(&mut self.camera, m, m.label());
                }
            });
    }
}

impl eframe::App for App {
    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        let lab_rc = self.lab.clone();
        let Ok(mut lab) = lab_rc.try_borrow_mut() else {
            return;
        };
        #[cfg(target_arch = "wasm32")]
        if lab.first_frame_ms.is_none() {
            lab.first_frame_ms = web_sys::window()
                .and_then(|w| w.performance())
                .map(|p| (p.now() * 10.0).round() / 10.0);
        }
        let dt = ui.input(|i| i.stable_dt) as f64;
        lab.frame(dt);
        if let Some(cpu) = frame.info().cpu_usage {
            lab.cpu_ms = lab.cpu_ms + 0.05 * (cpu as f64 * 1000.0 - lab.cpu_ms);
        }
        egui::Panel::top("top").show(ui, |ui| self.top_bar(ui, &mut lab));
        egui::CentralPanel::default().show(ui, |ui| self.view_3d(ui, &mut lab));
        if lab.running {
            ui.ctx().request_repaint();
        }
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        eframe::set_value(storage, eframe::APP_KEY, &self.saved());
    }

    fn auto_save_interval(&self) -> std::time::Duration {
        std::time::Duration::from_secs(1)
    }
}
