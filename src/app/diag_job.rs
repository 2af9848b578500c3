//! A diagnosis run in the page: quadlab-core's [`Job`] stepped a slice at a
//! time between frames (or between turns of the browser's event loop for
//! the hook), each slice paced by how long the page took on its own
//! ([`Pacer`]), so the page never freezes; and the example logs, one
//! per rig, made on demand by the core's synthetic logger.

#[cfg(test)]
use super::helper::Channel;
use super::helper::{self, Answer, Helper};
use super::pace::Pacer;
use quadlab_core::control::{Controller, ControllerConfig, Setpoint};
use quadlab_core::diagnosis::log::Log;
use quadlab_core::diagnosis::synth::{self, Noise, SynthOptions};
use quadlab_core::diagnosis::{Fitted, Job, Options, Report};
use quadlab_core::model::Command;
use quadlab_core::{Params, Rig};
use serde_json::json;
use std::collections::VecDeque;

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
    /// A helper worker that does a share of the diagnosis's work
    /// ([`helper`]).
    helper: Option<Helper>,
    /// The work shared with the helper, while it lasts.
    split: Option<Split>,
    /// Pieces of the helper's shares that the page did itself, the helper
    /// having fallen behind.
    pub taken_back: usize,
}

/// Work shared with the helper (a round of candidates, or the refinement
/// of its best): the page's pieces still to do, the helper's that the page
/// has not taken back, the fits made so far, and whether the helper's are
/// among them.
#[derive(Default)]
struct Split {
    mine: VecDeque<String>,
    theirs: Vec<String>,
    fits: Vec<(String, Option<Fitted>)>,
    helper_done: bool,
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
        DiagRun::build(csv, source, params, rig, true)
    }

    /// [`DiagRun::new`], with a helper worker where the page can have one
    /// and `helped` asks for it.
    pub fn build(
        csv: &str,
        source: &str,
        params: &Params,
        rig: Option<Rig>,
        helped: bool,
    ) -> Result<DiagRun, String> {
        // The helper starts first: it builds its replica while the page
        // builds the job.
        #[cfg(target_arch = "wasm32")]
        let chan = helped.then(helper::spawn).flatten();
        // Natively the core spreads the same work over the cores itself.
        #[cfg(not(target_arch = "wasm32"))]
        let chan: Option<Box<dyn helper::Channel>> = {
            let _ = helped;
            None
        };
        let init = chan.map(|c| Helper::start(c, helper::init_message(csv, source, params, rig)));
        let log = Log::read_for(csv, source, rig, Some(params)).map_err(|e| e.to_string())?;
        let job = Job::new(log, params, Options::default()).map_err(|e| e.to_string())?;
        let helper = init.map(|mut h| {
            h.expect(job.fingerprint());
            h
        });
        Ok(DiagRun {
            job: Some(job),
            report: None,
            source: source.to_string(),
            steps: 0,
            longest_ms: 0.0,
            busy_ms: 0.0,
            pace: Pacer::default(),
            helper,
            split: None,
            taken_back: 0,
        })
    }

    /// [`DiagRun::new`] with the helper behind `chan`.
    #[cfg(test)]
    pub fn with_helper(
        csv: &str,
        source: &str,
        params: &Params,
        chan: Box<dyn Channel>,
    ) -> Result<DiagRun, String> {
        let mut run = DiagRun::new(csv, source, params, None)?;
        let mut helper = Helper::start(chan, helper::init_message(csv, source, params, None));
        helper.expect(run.job.as_ref().map_or(0, Job::fingerprint));
        run.helper = Some(helper);
        Ok(run)
    }

    /// Candidates the helper fitted.
    pub fn helper_fitted(&self) -> usize {
        self.helper.as_ref().map_or(0, |h| h.fitted)
    }

    /// Whether the helper built its replica of the job.
    #[cfg(any(test, target_arch = "wasm32"))]
    pub fn helper_started(&self) -> bool {
        self.helper.as_ref().is_some_and(|h| h.started)
    }

    /// Why the helper failed, if it did.
    pub fn helper_failure(&self) -> Option<&str> {
        self.helper.as_ref().and_then(Helper::failure)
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
        if self.split.is_none() {
            self.split = share_work(job, self.helper.as_mut());
        }
        if let Some(split) = &mut self.split {
            self.taken_back += step_split(job, split, self.helper.as_mut());
            if split.helper_done && split.mine.is_empty() {
                let split = self.split.take().unwrap_or_default();
                job.close_work(split.fits);
            }
            return false;
        }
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
        if let (Some(job), Some(split)) = (&self.job, &self.split) {
            let (f, _) = job.progress();
            let what = match split.mine.len() {
                0 => "the helper worker's share".to_string(),
                n => format!("{n} candidates to do here, the rest in a helper worker"),
            };
            return (f, what);
        }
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

/// Share the job's open work with the helper, if it is ready for some.
fn share_work(job: &Job, helper: Option<&mut Helper>) -> Option<Split> {
    let helper = helper?;
    if !helper.ready() {
        return None;
    }
    let open = job.open_work().filter(|o| o.len() >= 2)?;
    let (mine, theirs) = helper::split_work(&open);
    helper.send(&job.share(theirs.clone()));
    Some(Split {
        mine,
        theirs,
        ..Split::default()
    })
}

/// One step of shared work: take the helper's fits if they are here (a
/// failed helper's pieces become the page's), then do one of the page's
/// pieces, or else take back the last of the helper's not done yet: the
/// page never waits, and a helper that falls behind so far that the page
/// has done its whole share is set aside for the rest of the diagnosis.
/// Returns how many pieces it took back (0 or 1).
fn step_split(job: &Job, split: &mut Split, mut helper: Option<&mut Helper>) -> usize {
    if !split.helper_done {
        match helper.as_deref_mut().map_or(Answer::Failed, Helper::answer) {
            Answer::Fits(fits) => {
                let done: Vec<String> = split.fits.iter().map(|(l, _)| l.clone()).collect();
                split
                    .fits
                    .extend(fits.into_iter().filter(|(l, _)| !done.contains(l)));
                split.theirs.clear();
                split.helper_done = true;
            }
            Answer::Failed => {
                split.mine.extend(split.theirs.drain(..));
                split.helper_done = true;
            }
            Answer::Pending => {}
        }
    }
    let taking_back = split.mine.is_empty() && !split.helper_done;
    let Some(label) = split.mine.pop_front().or_else(|| split.theirs.pop()) else {
        if let (false, Some(h)) = (split.helper_done, helper) {
            h.give_up("it fell behind: the page did its whole share itself".into());
        }
        split.helper_done = true;
        return 0;
    };
    if let Some(fit) = job.fit_label(&label) {
        split.fits.push((label, fit));
    }
    usize::from(taking_back)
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
    use crate::app::helper::tests::InThread;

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
        // about 400 ms (4/5 of the wall time), about 133 steps each.
        let (slow, steps) = paced(100.0);
        assert_eq!(slow, 1 + (steps - 3).div_ceil(133), "{steps} steps");
        assert!(slow < slices);
    }

    /// The report of the free rig's example log, run step by step by
    /// `run` (and the run, for what it says of its helper).
    fn run_to_report(mut run: DiagRun) -> (String, DiagRun) {
        while !run.step() {}
        (report_json(run.report().unwrap()), run)
    }

    fn example() -> (String, String, Params) {
        let p = Params::default();
        let (name, text) = example_log(&p, Rig::Free).unwrap();
        (name, text, p)
    }

    #[test]
    fn a_run_with_a_helper_shares_its_rounds_and_reports_what_it_reports_alone() {
        let (name, text, p) = example();
        let (alone, _) = run_to_report(DiagRun::new(&text, &name, &p, None).unwrap());
        let chan = Box::new(InThread::default());
        let (shared, run) = run_to_report(DiagRun::with_helper(&text, &name, &p, chan).unwrap());
        assert_eq!(run.helper_failure(), None);
        assert!(run.helper_started());
        assert!(run.helper_fitted() >= 8, "{} fitted", run.helper_fitted());
        assert_eq!(run.taken_back, 0);
        assert_eq!(shared, alone);
    }

    #[test]
    fn a_run_whose_helper_fails_fits_its_share_itself() {
        /// A helper that starts, then answers its first share with an error.
        #[derive(Default)]
        struct Failing(InThread, std::cell::Cell<bool>);
        impl Channel for Failing {
            fn send(&self, msg: String) {
                if msg.starts_with("{\"share\"") {
                    self.1.set(true);
                } else {
                    self.0.send(msg);
                }
            }
            fn receive(&self) -> Option<String> {
                if self.1.get() {
                    return Some(r#"{"error": "out of memory"}"#.into());
                }
                self.0.receive()
            }
        }
        let (name, text, p) = example();
        let (alone, _) = run_to_report(DiagRun::new(&text, &name, &p, None).unwrap());
        let chan = Box::new(Failing::default());
        let (shared, run) = run_to_report(DiagRun::with_helper(&text, &name, &p, chan).unwrap());
        assert_eq!(run.helper_failure(), Some("helper: out of memory"));
        assert_eq!(run.helper_fitted(), 0);
        assert_eq!(shared, alone);
    }

    /// A helper in this thread whose answer to a share arrives only after
    /// the page has looked for it `delay` times (None: never).
    struct Late {
        inner: InThread,
        delay: Option<usize>,
        /// Looks since the last share was sent, if one is pending.
        looks: std::cell::Cell<Option<usize>>,
    }

    impl Late {
        fn by(delay: Option<usize>) -> Box<Late> {
            let looks = std::cell::Cell::new(None);
            Box::new(Late {
                inner: InThread::default(),
                delay,
                looks,
            })
        }
    }

    impl Channel for Late {
        fn send(&self, msg: String) {
            if msg.starts_with("{\"share\"") {
                self.looks.set(Some(0));
            }
            self.inner.send(msg);
        }
        fn receive(&self) -> Option<String> {
            let Some(n) = self.looks.get() else {
                return self.inner.receive();
            };
            self.looks.set(Some(n + 1));
            if self.delay.is_some_and(|d| n >= d) {
                self.looks.set(None);
                return self.inner.receive();
            }
            None
        }
    }

    #[test]
    fn a_run_whose_helper_is_late_takes_back_what_it_has_not_done_and_merges_the_rest() {
        let (name, text, p) = example();
        let (alone, _) = run_to_report(DiagRun::new(&text, &name, &p, None).unwrap());
        // The first round's answer comes a dozen steps after its share: the
        // page has done its own part and taken back some of the helper's.
        let chan = Late::by(Some(12));
        let (shared, run) = run_to_report(DiagRun::with_helper(&text, &name, &p, chan).unwrap());
        assert!(run.taken_back >= 3, "{} taken back", run.taken_back);
        assert!(run.helper_fitted() >= 8, "{} fitted", run.helper_fitted());
        assert_eq!(shared, alone);
    }

    #[test]
    fn a_run_whose_helper_goes_silent_does_its_share_itself() {
        let (name, text, p) = example();
        let (alone, _) = run_to_report(DiagRun::new(&text, &name, &p, None).unwrap());
        let chan = Late::by(None);
        let (shared, run) = run_to_report(DiagRun::with_helper(&text, &name, &p, chan).unwrap());
        let why = run.helper_failure().unwrap_or_default();
        assert!(why.contains("fell behind"), "{why}");
        assert_eq!(run.helper_fitted(), 0);
        assert_eq!(shared, alone);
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
