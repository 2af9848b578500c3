//! A diagnosis run in the page: quadlab-core's [`Job`] stepped a slice at a
//! time between frames (or between turns of the browser's event loop for
//! the hook), each slice paced by how long the page took on its own
//! ([`Pacer`]), so the page never freezes; and the example logs, one
//! per rig, made on demand by the core's synthetic logger.

use super::pace::Pacer;
use quadlab_core::control::{Controller, ControllerConfig, Setpoint};
use quadlab_core::diagnosis::log::Log;
use quadlab_core::diagnosis::synth::{self, Noise, SynthOptions};
use quadlab_core::diagnosis::{Job, Options, Report};
use quadlab_core::model::Command;
use quadlab_core::{Params, Rig};
use serde_json::json;

/// A diagnosis in progress: the job (which owns the log it reads) until
/// its report is ready, then the report.
pub struct DiagRun {
    job: Option<Job>,
    report: Option<Report>,
    pub source: String,
    pub steps: usize,
    /// The longest single stage (ms): how long the page may hold a frame.
    pub longest_ms: f64,
    /// The stages' time together (ms): the diagnosis's own work, without
    /// the frames the page drew between its slices.
    pub busy_ms: f64,
    /// How long the next slice may take ([`DiagRun::step_paced`]).
    pace: Pacer,
}

impl DiagRun {
    /// Read `csv` (a log, FORMATS §3.3) and prepare its diagnosis against
    /// `params`; `rig` overrides the file's `# rig:`.
    pub fn new(
        csv: &str,
        source: &str,
        params: &Params,
        rig: Option<Rig>,
    ) -> Result<DiagRun, String> {
        let log = Log::read_for(csv, source, rig, Some(params)).map_err(|e| e.to_string())?;
        let job = Job::new(log, params, Options::default()).map_err(|e| e.to_string())?;
        Ok(DiagRun {
            job: Some(job),
            report: None,
            source: source.to_string(),
            steps: 0,
            longest_ms: 0.0,
            busy_ms: 0.0,
            pace: Pacer::default(),
        })
    }

    /// Run one stage; true once the report is ready.
    pub fn step(&mut self) -> bool {
        if self.report.is_some() {
            return true;
        }
        let Some(job) = &mut self.job else {
            return true;
        };
        self.steps += 1;
        if job.step() {
            self.report = job.report().cloned();
            self.job = None;
            return true;
        }
        false
    }

    /// Run stages until done or `budget_ms` (by `now_ms`) is used.
    pub fn step_for(&mut self, budget_ms: f64, now_ms: &dyn Fn() -> f64) -> bool {
        let t0 = now_ms();
        loop {
            let ts = now_ms();
            let done = self.step();
            let took = now_ms() - ts;
            self.longest_ms = self.longest_ms.max(took);
            self.busy_ms += took;
            if done {
                return true;
            }
            if now_ms() - t0 >= budget_ms {
                return false;
            }
        }
    }

    /// Run one slice of stages, as long as the page's pace allows
    /// ([`Pacer`]); true once the report is ready.
    pub fn step_paced(&mut self, now_ms: &dyn Fn() -> f64) -> bool {
        let done = self.step_for(self.pace.budget(now_ms()), now_ms);
        self.pace.ended(now_ms());
        done
    }

    /// Fraction done and what is being done.
    pub fn progress(&self) -> (f64, String) {
        match (&self.job, &self.report) {
            (_, Some(_)) => (1.0, "done".into()),
            (Some(j), None) => j.progress(),
            (None, None) => (1.0, "done".into()),
        }
    }

    /// The report, once done.
    pub fn report(&self) -> Option<&Report> {
        self.report.as_ref()
    }
}

/// The `quadlab diagnose --json` document of a finished run (for the hook).
#[cfg(any(test, target_arch = "wasm32"))]
pub fn report_json(r: &Report) -> String {
    r.to_json().to_string()
}

/// What each rig's example log hides (the current model lacks it).
pub fn example_effect(rig: Rig) -> (&'static str, serde_json::Value) {
    match rig {
        Rig::Free => ("wind", json!({"F_w": [0.35, -0.25, 0.0]})),
        Rig::Gimbal => ("motor_lag", json!({"tau_m": 0.06})),
        Rig::HingeX => ("pendulum_offset", json!({"d": 0.03})),
        Rig::HingeY => ("bearing_friction", json!({"c": 0.004})),
    }
}

/// An example log for `rig`: the vehicle `nominal` with one hidden effect
/// (see [`example_effect`]), flown or held on the bench, with a logger's
/// noise. Returns (file name, CSV text).
pub fn example_log(nominal: &Params, rig: Rig) -> Result<(String, String), String> {
    let (effect, value) = example_effect(rig);
    let mut base = nominal.clone();
    base.effects.remove(effect);
    let mut plant = base.clone();
    plant
        .effects
        .set_json(effect, &value)
        .map_err(|e| e.to_string())?;
    let name = format!("example-{}-{effect}.csv", rig.name());
    let text = match rig {
        Rig::Free => {
            let o = SynthOptions::new(100.0, 24.0, Noise::TYPICAL, 7);
            let mut cfg = ControllerConfig::for_vehicle(&base);
            cfg.rate_hz = o.rate_hz;
            let mut ctrl = Controller::new(&base, &cfg).map_err(|e| e.to_string())?;
            let duration = o.duration;
            synth::flight_log(&plant, &o, move |s| {
                let (pos, yaw) = synth::flight_path(s.t, duration);
                let out = ctrl.update(&Setpoint::Position { pos, yaw }, s.x);
                Command {
                    w: out.mix.w,
                    m: [0.0; 3],
                }
            })
        }
        _ => {
            let o = SynthOptions::new(100.0, 20.0, Noise::TYPICAL, 11);
            synth::bench_log(&plant, &base, rig, &o)
        }
    };
    Ok((name, text))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The slices and steps of a paced diagnosis of the free rig's example
    /// log on a clock that each read moves on by 1 ms (a step reads it
    /// three times), with `frame_ms` more between slices (the page drawing).
    fn paced(frame_ms: f64) -> (usize, usize) {
        use std::cell::Cell;
        let p = Params::default();
        let (name, text) = example_log(&p, Rig::Free).unwrap();
        let clock = Cell::new(0.0);
        let now = || {
            clock.set(clock.get() + 1.0);
            clock.get()
        };
        let mut run = DiagRun::new(&text, &name, &p, None).unwrap();
        let mut slices = 1;
        while !run.step_paced(&now) {
            clock.set(clock.get() + frame_ms);
            slices += 1;
        }
        (slices, run.steps)
    }

    #[test]
    fn a_paced_run_works_longer_slices_when_the_page_is_slow_to_draw() {
        // Frames of 1 ms: slices of 10 ms, about three steps each.
        let (slices, steps) = paced(0.0);
        assert!(steps >= 8, "{steps} steps");
        assert!(slices >= steps / 4, "{steps} steps in {slices} slices");
        // Frames of 100 ms: after the first slice of 10 ms, slices of
        // 250 ms, about 83 steps each.
        let (slow, steps) = paced(100.0);
        assert_eq!(slow, 1 + (steps - 3).div_ceil(83), "{steps} steps");
        assert!(slow < slices);
    }

    #[test]
    fn a_bad_log_is_a_message() {
        let p = Params::default();
        let e = DiagRun::new("t,roll\n0,0\n", "log.csv", &p, None)
            .err()
            .unwrap();
        assert!(e.starts_with("log.csv"), "{e}");
        assert!(DiagRun::new("", "log.csv", &p, None).is_err());
        assert!(DiagRun::new("t,x\n0,nan\n", "log.csv", &p, None).is_err());
    }

    #[test]
    fn example_logs_read_on_every_rig() {
        let p = Params::default();
        for rig in Rig::ALL {
            let (name, text) = example_log(&p, rig).unwrap();
            let log = Log::read(&text, &name, None).unwrap();
            assert_eq!(log.rig, rig, "{name}");
            assert!(log.len() > 500, "{name}");
        }
    }

    #[test]
    fn every_example_names_its_hidden_effect() {
        let p = Params::default();
        for rig in Rig::ALL {
            let (name, text) = example_log(&p, rig).unwrap();
            let mut run = DiagRun::new(&text, &name, &p, None).unwrap();
            while !run.step() {}
            let r = run.report().unwrap();
            assert_eq!(r.verdict, example_effect(rig).0, "{name}: {}", r.to_text());
        }
    }

    #[test]
    fn the_gimbal_example_names_its_hidden_effect_in_steps() {
        let p = Params::default();
        let (name, text) = example_log(&p, Rig::Gimbal).unwrap();
        let mut run = DiagRun::new(&text, &name, &p, None).unwrap();
        let mut n = 0;
        while !run.step() {
            n += 1;
            assert!(n < 10_000);
        }
        assert!(run.steps > 3, "it runs in several steps");
        let r = run.report().unwrap();
        assert_eq!(r.verdict, "motor_lag", "{}", r.to_text());
        let v: serde_json::Value = serde_json::from_str(&report_json(r)).unwrap();
        assert_eq!(v["verdict"], "motor_lag");
    }
}
