//! The page's working state and its actions, free of any UI: what the panels
//! change, what Share encodes, what eframe storage keeps across a reload and
//! what `window.quadlab` reads and writes. Unit-tested natively.

use super::flight::Flight;
use super::mc::{McJob, McResult};
use super::pace::Pacer;
pub use super::setup::Setup;
use quadlab_core::control::ControllerConfig;
use quadlab_core::{Params, Rig};
#[cfg(any(test, target_arch = "wasm32"))]
use serde_json::json;
use serde_json::Value;

/// The lab, shared between the app and `window.quadlab`.
pub type Shared = std::rc::Rc<std::cell::RefCell<Lab>>;

/// The diagnosis workshop's last finished diagnosis.
#[derive(Clone, Debug)]
pub struct Diagnosed {
    /// The log's name.
    pub source: String,
    pub report: quadlab_core::diagnosis::Report,
    /// How long it took in the page (ms).
    pub took_ms: Option<f64>,
    /// How many candidates a helper worker fitted, and why it failed if
    /// it did ([`crate::app::helper`]).
    pub helper: (usize, Option<String>),
}

/// A message for the user.
#[derive(Clone, Debug, PartialEq)]
pub struct Notice {
    pub text: String,
    pub error: bool,
}

/// A diagnosis run through the hook, as the page's status gives it.
#[cfg(any(test, target_arch = "wasm32"))]
#[derive(Clone, Debug)]
pub struct DiagStats {
    pub stages: usize,
    /// The longest stage (ms).
    pub longest_ms: f64,
    /// Its work (ms): reading and preparing the log, then the page's stages.
    pub busy_ms: f64,
    /// With the frames drawn between its slices and any wait for the helper (ms).
    pub total_ms: f64,
    /// Whether a helper worker built its replica of the job.
    pub helper_started: bool,
    /// Candidates the helper worker fitted.
    pub helper_fitted: usize,
    /// Pieces of its shares the page did itself, the helper behind.
    pub taken_back: usize,
    /// Why the helper failed, if it did.
    pub helper_failure: Option<String>,
}

/// The working state of the page.
pub struct Lab {
    pub setup: Setup,
    pub flight: Flight,
    pub running: bool,
    /// Simulated seconds per real second.
    pub time_scale: f64,
    /// The latest message (errors of loads, of shared links, of the run).
    pub notice: Option<Notice>,
    /// The last few messages, oldest first, for `window.quadlab.status()`:
    /// a script that waits for one is not fooled when the next replaces it.
    #[cfg(any(test, target_arch = "wasm32"))]
    pub recent_notices: std::collections::VecDeque<Notice>,
    /// Frames per second, smoothed.
    pub fps: f64,
    /// Frame time in ms, smoothed.
    pub frame_ms: f64,
    /// CPU time of a frame in ms (the app's own work), smoothed.
    pub cpu_ms: f64,
    pub frames: u64,
    /// Milliseconds from navigation start to the first frame (page only).
    #[cfg(any(test, target_arch = "wasm32"))]
    pub first_frame_ms: Option<f64>,
    /// Where the 3D view is on the screen (CSS px: x, y, w, h).
    pub view3d: Option<[f32; 4]>,
    /// A tab the page should show (asked by `window.quadlab.show`).
    pub show_request: Option<String>,
    /// A URL fragment the page was navigated to (a shared link pasted into
    /// the open page: `hashchange`), to restore at the next frame.
    pub pending_fragment: Option<String>,
    /// The fragment Share last wrote (its own `hashchange` is ignored).
    pub last_share: Option<String>,
    /// The setup the page's URL fragment stands for, while it still does
    /// (once the setup changes the fragment is dropped from the URL, so a
    /// reload keeps the working state rather than the old link).
    pub url_setup: Option<Setup>,
    /// Smoothed ms per frame spent in: simulation, side panel, plots, 3D
    /// scene (building it; the GPU work is not counted).
    pub timings: [f64; 4],
    /// The last diagnosis run through the hook.
    #[cfg(any(test, target_arch = "wasm32"))]
    pub diag_stats: Option<DiagStats>,
    /// A Monte Carlo being flown (a slice per frame: [`Lab::mc_step`]).
    pub mc: Option<McJob>,
    /// How long the Monte Carlo's next slice may take.
    mc_pace: Pacer,
    /// The bands of the last Monte Carlo (dropped when the model, the rig
    /// or the scenario change).
    pub mc_result: Option<McResult>,
    /// The bench workshop's fit, as `quadlab fit --json` (the download
    /// `fit.json`).
    pub fit: Option<Value>,
    /// The diagnosis workshop's last diagnosis (kept when a new log fails).
    pub diagnosis: Option<Diagnosed>,
    /// Where the plots are on the screen (CSS px: x, y, w, h).
    pub plots_rect: Option<[f32; 4]>,
    /// Whether the page can take images of its screen (in the browser).
    pub can_capture: bool,
    /// Images asked for and done (`plot.png`, `view.png`).
    pub shots: super::exports::Shots,
    /// The download buttons drawn in the last frame: (name, CSS px x, y,
    /// w, h), for the end-to-end test to click.
    pub download_buttons: Vec<(&'static str, [f32; 4])>,
}

impl Default for Lab {
    fn default() -> Self {
        Lab::new(Setup::default())
    }
}

impl Lab {
    /// A lab ready to fly `setup`.
    pub fn new(setup: Setup) -> Lab {
        let flight = Flight::new(&setup);
        Lab {
            setup,
            flight,
            running: true,
            time_scale: 1.0,
            notice: None,
            #[cfg(any(test, target_arch = "wasm32"))]
            recent_notices: std::collections::VecDeque::new(),
            fps: 0.0,
            frame_ms: 0.0,
            cpu_ms: 0.0,
            frames: 0,
            #[cfg(any(test, target_arch = "wasm32"))]
            first_frame_ms: None,
            view3d: None,
            show_request: None,
            pending_fragment: None,
            last_share: None,
            url_setup: None,
            timings: [0.0; 4],
            #[cfg(any(test, target_arch = "wasm32"))]
            diag_stats: None,
            mc: None,
            mc_pace: Pacer::default(),
            mc_result: None,
            fit: None,
            diagnosis: None,
            plots_rect: None,
            can_capture: false,
            shots: Default::default(),
            download_buttons: Vec::new(),
        }
    }

    /// Restore a shared link's fragment (the defaults and a message when it
    /// is broken); the page's own Share fragment is left alone.
    pub fn restore_fragment(&mut self, fragment: &str) {
        let f = fragment.strip_prefix('#').unwrap_or(fragment);
        if self.last_share.as_deref() == Some(f) {
            return;
        }
        match super::share::decode(f) {
            Ok(super::share::Restore::Setup(s)) => {
                self.apply_setup(*s);
                self.url_setup = Some(self.setup.clone());
                self.info("restored the shared model, controller and scenario");
            }
            Ok(super::share::Restore::Nothing) => {}
            Err(e) => {
                self.apply_setup(Setup::default());
                self.url_setup = None;
                self.error(format!("{e}; the defaults are loaded instead"));
            }
        }
    }

    /// Whether the URL's fragment no longer matches the setup (and should be
    /// dropped from the URL); forgets it when so.
    pub fn url_outdated(&mut self) -> bool {
        match &self.url_setup {
            Some(s) if *s != self.setup => {
                self.url_setup = None;
                true
            }
            _ => false,
        }
    }

    /// Add a measured section time (ms) to the smoothed timings.
    pub fn time(&mut self, section: usize, ms: f64) {
        if let Some(t) = self.timings.get_mut(section) {
            *t += 0.05 * (ms - *t);
        }
    }

    /// Show an error.
    pub fn error(&mut self, text: impl Into<String>) {
        self.show(Notice {
            text: text.into(),
            error: true,
        });
    }

    /// Show an information.
    pub fn info(&mut self, text: impl Into<String>) {
        self.show(Notice {
            text: text.into(),
            error: false,
        });
    }

    /// Make `n` the notice, and keep it among the recent ones.
    fn show(&mut self, n: Notice) {
        #[cfg(any(test, target_arch = "wasm32"))]
        {
            const KEPT: usize = 8;
            if self.recent_notices.len() == KEPT {
                self.recent_notices.pop_front();
            }
            self.recent_notices.push_back(n.clone());
        }
        self.notice = Some(n);
    }

    /// The current parameters file as JSON text.
    pub fn params_json(&self) -> String {
        self.setup.params.to_json_pretty()
    }

    /// Load a parameters file; on error the model is kept and the message is
    /// the CLI's (`quadlab: ` aside).
    pub fn set_params_json(&mut self, text: &str, source: &str) -> Result<(), String> {
        let p = Params::from_json_str(text, source).map_err(|e| e.to_string())?;
        self.set_params(p);
        Ok(())
    }

    /// Replace the model and restart the flight.
    pub fn set_params(&mut self, p: Params) {
        self.setup.params = p;
        self.drop_monte_carlo();
        self.restart();
    }

    /// Load a built-in preset.
    pub fn load_preset(&mut self, name: &str) -> Result<(), String> {
        let p = Params::preset(name).map_err(|e| e.to_string())?;
        self.set_params(p);
        Ok(())
    }

    /// Replace the whole setup (from a shared URL or storage).
    pub fn apply_setup(&mut self, setup: Setup) {
        self.setup = setup;
        self.drop_monte_carlo();
        self.restart();
    }

    /// Change the rig.
    pub fn set_rig(&mut self, rig: Rig) {
        self.setup.rig = rig;
        self.drop_monte_carlo();
        self.restart();
    }

    /// The sticks take over: manual flight from where the vehicle is (a
    /// finished or stopped flight goes on from its last state).
    pub fn take_over_manual(&mut self) {
        self.flight.manual = true;
        if self.flight.stopped().is_some() {
            if self
                .flight
                .stopped()
                .is_some_and(|s| s.contains("collision"))
            {
                self.flight.resume();
            } else {
                self.flight.set_model(&self.setup);
            }
        }
        self.running = true;
        self.info("manual flight: the sticks fly the vehicle through the attitude controller (Reset returns to the scenario)");
    }

    /// Stop or go on.
    pub fn toggle_run(&mut self) {
        if self.running {
            self.running = false;
        } else if self.flight.stopped().is_some() {
            if self.flight.collision().is_some()
                && self
                    .flight
                    .stopped()
                    .is_some_and(|s| s.contains("collision"))
            {
                self.flight.resume();
                self.running = true;
            } else {
                self.restart();
            }
        } else {
            self.running = true;
        }
    }

    /// Change the scenario.
    pub fn set_scenario(&mut self, name: &str) -> Result<(), String> {
        if !quadlab_core::control::scenario::names().contains(&name) {
            return Err(format!("unknown scenario '{name}'"));
        }
        self.setup = self.setup.clone().with_scenario(name)?;
        self.drop_monte_carlo();
        self.restart();
        Ok(())
    }

    /// Forget the Monte Carlo (running or done).
    pub fn drop_monte_carlo(&mut self) {
        self.mc = None;
        self.mc_result = None;
    }

    /// Start a Monte Carlo of the current scenario: `runs` flights with the
    /// fit's estimates drawn from its covariance (free flight only). The
    /// flight restarts, so the vehicle flies with its cloud.
    pub fn start_monte_carlo(
        &mut self,
        unc: &quadlab_core::montecarlo::Uncertainty,
        runs: usize,
    ) -> Result<(), String> {
        if self.setup.rig != Rig::Free {
            return Err(format!(
                "Monte Carlo flies free flight: the rig is {} (choose 'free' in the model panel)",
                self.setup.rig.name()
            ));
        }
        let gains = self.setup.gains()?;
        let job = McJob::new(
            &self.setup.params,
            unc,
            &gains,
            &self.setup.scenario,
            runs,
            1,
        )?;
        self.mc = Some(job);
        self.mc_pace = Pacer::default();
        self.mc_result = None;
        self.restart();
        Ok(())
    }

    /// Where the Monte Carlo's runs are at the flight's time (free flight).
    pub fn ghosts(&self) -> Vec<[f32; 3]> {
        match &self.mc_result {
            Some(r) if self.setup.rig == Rig::Free => r.ghosts_at(self.flight.t()),
            _ => Vec::new(),
        }
    }

    #[cfg(test)]
    fn ghosts_len(&self) -> usize {
        self.ghosts().len()
    }

    /// Fly the Monte Carlo for a slice as long as the page's pace allows
    /// ([`Pacer`]).
    pub fn mc_step_paced(&mut self, now: &dyn Fn() -> f64) {
        if self.mc.is_none() {
            return;
        }
        self.mc_step(self.mc_pace.budget(now()), now);
        self.mc_pace.ended(now());
    }

    /// Fly the Monte Carlo for about `budget_ms`; its end or its error is
    /// told in the notice.
    pub fn mc_step(&mut self, budget_ms: f64, now: &dyn Fn() -> f64) {
        let Some(job) = &mut self.mc else { return };
        match job.step_for(budget_ms, now) {
            Ok(false) => {}
            Ok(true) => {
                let r = job.result();
                self.mc = None;
                if let Some(r) = r {
                    self.info(format!(
                        "Monte Carlo: {} runs of {} with {}: 5–95 % bands on the plots, the runs as ghosts in the 3D view",
                        r.bands.runs, self.setup.scenario.name, r.what
                    ));
                    self.mc_result = Some(r);
                }
            }
            Err(e) => {
                self.mc = None;
                self.error(e);
            }
        }
    }

    /// Start the flight again from the scenario's initial state.
    pub fn restart(&mut self) {
        // What was said about the previous run no longer applies.
        self.notice = None;
        let fly_through = self.flight.fly_through;
        self.flight = Flight::new(&self.setup);
        self.flight.set_fly_through(fly_through);
        if let Some(e) = &self.flight.error {
            let e = e.clone();
            self.error(e);
        }
        self.running = self.flight.error.is_none();
    }

    /// New controller settings (validated; kept in the setup and applied in
    /// flight).
    pub fn set_controller(&mut self, c: &ControllerConfig) -> Result<(), String> {
        self.flight.set_gains(c)?;
        self.setup.controller = Some(c.clone());
        Ok(())
    }

    /// Back to the controller the vehicle's parameters give.
    pub fn default_controller(&mut self) {
        self.setup.controller = None;
        if let Ok(c) = self.setup.gains() {
            let _ = self.flight.set_gains(&c);
        }
    }

    /// The model changed in place (a slider): rebuild it, keep the state.
    pub fn model_edited(&mut self) {
        self.flight.set_model(&self.setup);
    }

    /// Advance by one frame of `frame_dt` real seconds.
    pub fn frame(&mut self, frame_dt: f64) {
        let dt = frame_dt.clamp(0.0, 0.5);
        if dt > 0.0 {
            let a = 0.05;
            let fps = 1.0 / frame_dt.max(1e-3);
            self.fps = if self.frames == 0 {
                fps
            } else {
                self.fps + a * (fps - self.fps)
            };
            self.frame_ms = 1000.0 / self.fps;
        }
        self.frames += 1;
        if self.running && !self.flight.advance(dt * self.time_scale) {
            self.running = false;
            match self.flight.stopped() {
                Some(why) if why.contains("finished") => self.info(why),
                Some(why) => self.error(why),
                None => {}
            }
        }
    }

    /// Fly `seconds` of simulated time now, in slices of the most a frame
    /// simulates (for tests and scripting: `window.quadlab.fast_forward`);
    /// stops where the flight stops. Returns the flight's time.
    #[cfg(target_arch = "wasm32")]
    pub fn fast_forward(&mut self, seconds: f64) -> f64 {
        let mut left = if seconds.is_finite() {
            seconds.clamp(0.0, 3600.0)
        } else {
            0.0
        };
        while left > 1e-9 && self.running {
            let d = left.min(super::flight::MAX_FRAME_SIM);
            if !self.flight.advance(d) {
                self.running = false;
                if let Some(why) = self.flight.stopped() {
                    self.info(why);
                }
            }
            left -= d;
        }
        self.flight.t()
    }

    /// Fit bench CSV text as `quadlab fit --kind KIND --json` does.
    #[cfg(any(test, target_arch = "wasm32"))]
    pub fn fit_json(&mut self, csv: &str, kind: &str) -> Result<String, String> {
        quadlab_core::identification::fit_csv_json(csv, "csv", kind).map_err(|e| e.to_string())
    }

    /// `{"running", "t", "fps", ...}` for `window.quadlab.status()`.
    #[cfg(any(test, target_arch = "wasm32"))]
    pub fn status_json(&self) -> String {
        json!({
            "running": self.running,
            "t": self.flight.t(),
            "fps": (self.fps * 10.0).round() / 10.0,
            "frame_ms": (self.frame_ms * 100.0).round() / 100.0,
            "cpu_ms": (self.cpu_ms * 100.0).round() / 100.0,
            "last_diagnosis": self.diag_stats.as_ref().map(|d| json!({
                "stages": d.stages,
                "longest_stage_ms": d.longest_ms.round(),
                "busy_ms": d.busy_ms.round(),
                "total_ms": d.total_ms.round(),
                "helper_started": d.helper_started,
                "helper_candidates": d.helper_fitted,
                "taken_back": d.taken_back,
                "helper_failure": d.helper_failure,
            })),
            "timings_ms": {
                "simulation": (self.timings[0] * 100.0).round() / 100.0,
                "side_panel": (self.timings[1] * 100.0).round() / 100.0,
                "plots": (self.timings[2] * 100.0).round() / 100.0,
                "scene": (self.timings[3] * 100.0).round() / 100.0,
            },
            "frames": self.frames,
            "first_frame_ms": self.first_frame_ms,
            "view3d": self.view3d,
            "scenario": self.setup.scenario.name,
            "rig": self.setup.rig.name(),
            "collision": self.flight.collision().map(|c| json!({"t": c.t, "at": c.at, "what": c.what})),
            "state": self.flight.row().to_vec(),
            "stopped": self.flight.stopped(),
            "notice": self.notice.as_ref().map(|n| json!({"text": n.text, "error": n.error})),
            "recent_notices": self.recent_notices.iter().map(|n| json!({"text": n.text, "error": n.error})).collect::<Vec<_>>(),
            "monte_carlo": {
                "running": self.mc.is_some(),
                "done": self.mc.as_ref().map(|j| j.done),
                "runs": self.mc.as_ref().map(|j| j.runs()),
                "result": self.mc_result.as_ref().map(|r| r.summary(false)),
            },
            "wasm_memory_bytes": wasm_memory_bytes(),
            "exports": super::exports::offered(self),
            "download_buttons": self.download_buttons.iter().map(|(n, r)| json!({"name": n, "rect": r})).collect::<Vec<_>>(),
        })
        .to_string()
    }
}

/// The wasm memory's size in bytes (pages of 64 KiB; it only grows), or
/// null natively.
#[cfg(any(test, target_arch = "wasm32"))]
fn wasm_memory_bytes() -> Option<u64> {
    #[cfg(target_arch = "wasm32")]
    {
        Some(core::arch::wasm32::memory_size(0) as u64 * 65536)
    }
    #[cfg(not(target_arch = "wasm32"))]
    {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_params_keep_the_model_and_give_the_cli_message() {
        let mut lab = Lab::default();
        let before = lab.params_json();
        let e = lab
            .set_params_json(
                r#"{"mass": -1, "arm": 1, "k": 1, "b": 1, "inertia": [1,1,1]}"#,
                "params",
            )
            .unwrap_err();
        assert_eq!(e, "params: key 'mass': must be finite and > 0, found -1");
        assert_eq!(lab.params_json(), before);
        let e = lab.set_params_json("{", "params").unwrap_err();
        assert!(lab
            .fit_json("pwm,thrust\n1100,1\n1200,2\n1300,3.1\n", "thrust-pwm")
            .unwrap()
            .contains("kHa"));
        assert!(lab.fit_json("pwm\n1100\n", "thrust-pwm").is_err());
        assert!(e.starts_with("params:1:"), "{e}");
        assert_eq!(lab.params_json(), before);
    }

    #[test]
    fn good_params_replace_the_model_and_read_back() {
        let mut lab = Lab::default();
        let text = Params::preset("testbench-1200").unwrap().to_json_pretty();
        lab.set_params_json(&text, "params").unwrap();
        assert_eq!(lab.params_json(), text);
        assert_eq!(lab.setup.params.mass, 1.2);
    }

    #[test]
    fn fragments_restore_or_fall_back_with_a_message() {
        let mut lab = Lab::default();
        let mut s = Setup::default();
        s.params.mass = 0.7;
        let s = s.with_scenario("step-xy").unwrap();
        let f = super::super::share::encode(&s);
        lab.restore_fragment(&format!("#{f}"));
        assert_eq!(lab.setup, s);
        assert!(!lab.notice.as_ref().unwrap().error);
        // Its own Share fragment is not applied again (the flight goes on).
        lab.last_share = Some(f.clone());
        lab.frame(0.1);
        let t = lab.flight.t();
        lab.restore_fragment(&f);
        assert_eq!(lab.flight.t(), t);
        assert!(!lab.url_outdated());
        lab.setup.params.mass = 0.8;
        assert!(lab.url_outdated(), "an edit makes the link stale");
        assert!(!lab.url_outdated());
        lab.restore_fragment("#s=@@@");
        assert_eq!(lab.setup, Setup::default());
        assert!(lab.notice.as_ref().unwrap().error);
    }

    #[test]
    fn a_replaced_notice_stays_among_the_recent_ones_until_eight_newer_came() {
        let mut lab = Lab::default();
        lab.error("broken-log.csv:2:8: not a number (the diagnosis is kept)");
        lab.info("scenario finished at t = 10.00 s");
        assert_eq!(
            lab.notice.as_ref().unwrap().text,
            "scenario finished at t = 10.00 s"
        );
        assert!(lab.recent_notices[0].error && lab.recent_notices[0].text.contains("broken-log"));
        for i in 0..8 {
            lab.info(format!("notice {i}"));
        }
        assert_eq!(lab.recent_notices.len(), 8);
        assert_eq!(lab.recent_notices[0].text, "notice 0");
        assert_eq!(lab.recent_notices[7], *lab.notice.as_ref().unwrap());
    }

    #[test]
    fn an_unknown_scenario_is_an_error_and_keeps_the_one_flown() {
        let mut lab = Lab::default();
        assert!(lab.set_scenario("moon").is_err());
        assert_eq!(lab.setup.scenario.name, "hover");
    }

    /// k ± 2 %, as a thrust-speed fit gives it.
    fn k_within_2_percent(k: f64) -> quadlab_core::montecarlo::Uncertainty {
        quadlab_core::montecarlo::Uncertainty::new(
            "thrust-speed",
            &["k"],
            &[k],
            vec![vec![(0.02 * k).powi(2)]],
        )
        .unwrap()
    }

    /// A lab flying the step-z scenario that has started a Monte Carlo of
    /// `runs` runs with k ± 2 %.
    fn monte_carlo_of(runs: usize) -> Lab {
        let mut lab = Lab::default();
        lab.set_scenario("step-z").unwrap();
        let u = k_within_2_percent(lab.setup.params.k);
        lab.start_monte_carlo(&u, runs).unwrap();
        lab
    }

    #[test]
    fn a_paced_monte_carlo_flies_more_runs_a_slice_when_the_page_is_slow_to_draw() {
        let lanes = quadlab_core::integrator::batch::LANES;
        let runs = 6 * lanes;
        // A clock that each read (one per group of runs) moves on by 5 ms,
        // and by 100 ms between slices (a frame drawn in software): the
        // slices a Monte Carlo of six groups takes, paced or in fixed
        // slices of 10 ms.
        let slices = |paced: bool| {
            let mut lab = monte_carlo_of(runs);
            let clock = std::cell::Cell::new(0.0);
            let now = || {
                clock.set(clock.get() + 5.0);
                clock.get()
            };
            let mut n = 0;
            while lab.mc.is_some() && n < 100 {
                if paced {
                    lab.mc_step_paced(&now);
                } else {
                    lab.mc_step(10.0, &now);
                }
                clock.set(clock.get() + 100.0);
                n += 1;
            }
            assert!(lab.mc_result.is_some());
            n
        };
        // Fixed slices of 10 ms: two groups each. Paced: the first slice
        // of 10 ms, then one of 400 ms for the other four groups.
        assert_eq!(slices(false), 3);
        assert_eq!(slices(true), 2);
    }

    #[test]
    fn monte_carlo_runs_in_slices_and_is_dropped_with_the_model() {
        let mut lab = monte_carlo_of(6);
        let mut slices = 0;
        while lab.mc.is_some() && slices < 100 {
            lab.mc_step(0.0, &|| 0.0);
            slices += 1;
        }
        // One group of LANES runs (the last one shorter) per zero-budget
        // slice.
        let lanes = quadlab_core::integrator::batch::LANES;
        assert_eq!(slices, 6usize.div_ceil(lanes), "slices of {lanes} runs");
        let r = lab.mc_result.as_ref().expect("bands");
        assert_eq!(r.bands.runs, 6);
        assert_eq!(lab.ghosts_len(), 6);
        let st: Value = serde_json::from_str(&lab.status_json()).unwrap();
        assert_eq!(st["monte_carlo"]["result"]["runs"], 6);
        assert_eq!(st["monte_carlo"]["running"], false);
        lab.set_params(lab.setup.params.clone());
        assert!(lab.mc_result.is_none());
        // Not on a bench rig.
        lab.set_rig(Rig::Gimbal);
        let u = k_within_2_percent(lab.setup.params.k);
        assert!(lab.start_monte_carlo(&u, 6).unwrap_err().contains("free"));
    }

    #[test]
    fn frames_advance_time_when_running_only() {
        let mut lab = Lab::default();
        for _ in 0..60 {
            lab.frame(1.0 / 60.0);
        }
        let t = lab.flight.t();
        assert!((t - 1.0).abs() < 1e-3, "{t}");
        lab.running = false;
        lab.frame(1.0 / 60.0);
        assert_eq!(lab.flight.t(), t);
        let st: Value = serde_json::from_str(&lab.status_json()).unwrap();
        assert_eq!(st["running"], false);
        assert!(st["fps"].as_f64().unwrap() > 50.0);
    }
}
