//! A helper for the page's diagnosis: a Web Worker that runs the page's own
//! module, builds a replica of the diagnosis job (the same log, baseline
//! and options) and does the share of the work that the page hands it
//! (quadlab-core's `diagnosis::Share`: part of a round of candidates, or of
//! the refinement of its best), while the page does the rest between its
//! frames. That work is three quarters of a diagnosis in one thread, so a
//! second core takes much of it off the page (BENCHMARKS.md, session 16),
//! and the report is the one the page would have made alone, bit for bit.
//!
//! Messages are JSON text, one answer per message, in order:
//! - page → helper: `{"init": {"csv", "source", "params", "rig"}}`, then
//!   `{"share": <Share::to_wire>}` per piece of shared work;
//! - helper → page: `{"ready": fingerprint}`, `{"fits": <fits_to_wire>}`,
//!   or `{"error": why}`, after which the page fits the rest itself.
//!
//! web/helper.js starts the module in the worker and passes each message to
//! [`helper_message`].

use quadlab_core::diagnosis::{fits_from_wire, Fitted, Share};
use quadlab_core::{Params, Rig};
use serde_json::{json, Value};
use std::collections::VecDeque;

/// The two ends of the channel to a helper, as the page sees it.
pub trait Channel {
    /// Post a message to the helper.
    fn send(&self, msg: String);
    /// The helper's next answer, if one has arrived.
    fn receive(&self) -> Option<String>;
    /// Done with it, with nothing in flight: it may serve the next
    /// diagnosis (a worker keeps its loaded module); by default it ends.
    fn recycle(self: Box<Self>) {}
}

/// The init message of a replica of the job [`crate::app::diag_job::DiagRun::new`] builds.
pub fn init_message(csv: &str, source: &str, params: &Params, rig: Option<Rig>) -> String {
    let init = json!({
        "csv": csv,
        "source": source,
        "params": params.to_json_pretty(),
        "rig": rig.map(Rig::name),
    });
    json!({ "init": init }).to_string()
}

#[cfg(any(test, target_arch = "wasm32"))]
pub use replica::Replica;

/// The helper's side.
#[cfg(any(test, target_arch = "wasm32"))]
mod replica {
    use quadlab_core::diagnosis::log::Log;
    use quadlab_core::diagnosis::{fits_to_wire, Job, Options, Share};
    use quadlab_core::{Params, Rig};
    use serde_json::{json, Value};

    /// The helper's side: the replica it answers with (the page's worker, or
    /// the tests' helper in the same thread; a desktop window has none).
    #[derive(Default)]
    pub struct Replica {
        job: Option<Job>,
    }

    impl Replica {
        /// The answer to one message.
        pub fn answer(&mut self, msg: &str) -> String {
            match self.try_answer(msg) {
                Ok(v) => v,
                Err(e) => json!({ "error": e }).to_string(),
            }
        }

        fn try_answer(&mut self, msg: &str) -> Result<String, String> {
            let v: Value = serde_json::from_str(msg).map_err(|e| format!("message: {e}"))?;
            if let Some(init) = v.get("init") {
                let job = replica_job(init)?;
                let fingerprint = job.fingerprint();
                self.job = Some(job);
                return Ok(json!({ "ready": fingerprint }).to_string());
            }
            let share = v
                .get("share")
                .and_then(Value::as_str)
                .ok_or("message: no init or share")?;
            let share = Share::from_wire(share)?;
            let job = self.job.as_mut().ok_or("a share before the init")?;
            let fits = job.fit_share(&share)?;
            Ok(json!({ "fits": fits_to_wire(&fits) }).to_string())
        }
    }

    /// The job an init message describes, built as the page builds its own.
    fn replica_job(init: &Value) -> Result<Job, String> {
        let text = |k: &str| {
            init.get(k)
                .and_then(Value::as_str)
                .ok_or(format!("init: no {k}"))
        };
        let params = Params::from_json_str(text("params")?, "params").map_err(|e| e.to_string())?;
        let rig = match init.get("rig").and_then(Value::as_str) {
            Some(r) => Some(Rig::parse(r).map_err(|e| e.to_string())?),
            None => None,
        };
        let log = Log::read_for(text("csv")?, text("source")?, rig, Some(&params))
            .map_err(|e| e.to_string())?;
        Job::new(log, &params, Options::default()).map_err(|e| e.to_string())
    }
}

/// Where the helper is.
#[derive(Debug, PartialEq)]
enum State {
    /// Building its replica.
    Starting,
    Ready,
    /// Doing a share.
    Busy,
    /// It failed (or its job differs): the page does the rest alone.
    Failed(String),
}

/// What the helper has for the share it was handed.
pub enum Answer {
    Fits(Vec<(String, Option<Fitted>)>),
    Pending,
    /// It failed: its share is the page's to do.
    Failed,
}

/// The page's side of a helper.
pub struct Helper {
    /// None once recycled.
    chan: Option<Box<dyn Channel>>,
    state: State,
    /// The page's job's, once it is built: the helper's must be the same.
    fingerprint: Option<u64>,
    labels: Vec<String>,
    /// Candidates the helper fitted, over the whole diagnosis.
    pub fitted: usize,
    /// Whether it built its replica of the page's job.
    pub started: bool,
}

impl Helper {
    /// A helper behind `chan`, sent `init` (it builds its replica while
    /// the page builds its job).
    pub fn start(chan: Box<dyn Channel>, init: String) -> Helper {
        chan.send(init);
        Helper {
            chan: Some(chan),
            state: State::Starting,
            fingerprint: None,
            labels: Vec::new(),
            fitted: 0,
            started: false,
        }
    }

    /// The page's job is built, with this fingerprint.
    pub fn expect(&mut self, fingerprint: u64) {
        self.fingerprint = Some(fingerprint);
    }

    /// Whether it can take a share now (for the job [`Helper::expect`] gave).
    pub fn ready(&mut self) -> bool {
        let Some(fingerprint) = self.fingerprint else {
            return false;
        };
        if self.state == State::Starting {
            if let Some(msg) = self.receive() {
                self.state = match parse(&msg).and_then(|v| ready_as(&v, fingerprint)) {
                    Ok(()) => {
                        self.started = true;
                        State::Ready
                    }
                    Err(e) => State::Failed(e),
                };
            }
        }
        self.state == State::Ready
    }

    /// Hand it `share`.
    pub fn send(&mut self, share: &Share) {
        let msg = json!({ "share": share.to_wire() }).to_string();
        if let Some(c) = &self.chan {
            c.send(msg);
        }
        self.labels = share.labels.clone();
        self.state = State::Busy;
    }

    /// Its fits of the share it was handed, once they are here.
    pub fn answer(&mut self) -> Answer {
        if self.state != State::Busy {
            return Answer::Failed;
        }
        let Some(msg) = self.receive() else {
            return Answer::Pending;
        };
        let fits = parse(&msg).and_then(|v| fits_as(&v, self.labels.len()));
        match fits {
            Ok(fits) => {
                self.state = State::Ready;
                self.fitted += fits.len();
                Answer::Fits(
                    std::mem::take(&mut self.labels)
                        .into_iter()
                        .zip(fits)
                        .collect(),
                )
            }
            Err(e) => {
                self.state = State::Failed(e);
                Answer::Failed
            }
        }
    }

    /// Set it aside (`why`) while it is still busy with a share: it gets no
    /// more, and it ends with the diagnosis.
    pub fn give_up(&mut self, why: String) {
        if self.state == State::Busy {
            self.state = State::Failed(why);
        }
    }

    /// Why it failed, if it did.
    pub fn failure(&self) -> Option<&str> {
        match &self.state {
            State::Failed(e) => Some(e),
            _ => None,
        }
    }

    fn receive(&self) -> Option<String> {
        self.chan.as_ref()?.receive()
    }
}

impl Drop for Helper {
    /// A helper with nothing in flight serves the next diagnosis; one
    /// still starting or fitting ends (its answers would be stale).
    fn drop(&mut self) {
        if let (State::Ready, Some(chan)) = (&self.state, self.chan.take()) {
            chan.recycle();
        }
    }
}

fn parse(msg: &str) -> Result<Value, String> {
    let v: Value = serde_json::from_str(msg).map_err(|e| format!("helper: {e}"))?;
    match v.get("error").and_then(Value::as_str) {
        Some(e) => Err(format!("helper: {e}")),
        None => Ok(v),
    }
}

/// A `ready` answer for the job of `fingerprint`.
fn ready_as(v: &Value, fingerprint: u64) -> Result<(), String> {
    match v.get("ready").and_then(Value::as_u64) {
        Some(f) if f == fingerprint => Ok(()),
        Some(_) => Err("helper: its job differs from the page's".into()),
        None => Err("helper: no ready".into()),
    }
}

/// `n` fits from a `fits` answer.
fn fits_as(v: &Value, n: usize) -> Result<Vec<Option<Fitted>>, String> {
    let text = v
        .get("fits")
        .and_then(Value::as_str)
        .ok_or("helper: no fits")?;
    let fits = fits_from_wire(text)?;
    if fits.len() != n {
        return Err(format!("helper: {} fits for {n} candidates", fits.len()));
    }
    Ok(fits)
}

/// How fast the page does its pieces beside its helper: it works between
/// its frames, at most four fifths of the time ([`crate::app::pace`]).
/// (Measured instead, from the time each side took with its part, it left
/// the page most of the work and the diagnosis slower, in headless
/// Chromium: BENCHMARKS.md, session 16. The costs are the pieces' starts,
/// a rough measure of their time.)
const PAGE_SPEED: f64 = 0.8;

/// Split the open work's pieces (label, cost) between the page and its
/// helper, the costliest first, each to the side that would be done with it
/// sooner, the page working at [`PAGE_SPEED`] (ties to the helper): (the
/// page's pieces, the helper's).
pub fn split_work(open: &[(String, usize)]) -> (VecDeque<String>, Vec<String>) {
    let mut order: Vec<&(String, usize)> = open.iter().collect();
    order.sort_by_key(|(_, w)| std::cmp::Reverse(*w));
    let (mut mine, mut theirs) = (VecDeque::new(), Vec::new());
    let (mut load_mine, mut load_theirs) = (0.0, 0.0);
    for (label, w) in order {
        let w = *w as f64;
        if load_theirs + w <= (load_mine + w) / PAGE_SPEED {
            theirs.push(label.clone());
            load_theirs += w;
        } else {
            mine.push_back(label.clone());
            load_mine += w;
        }
    }
    (mine, theirs)
}

/// The helper worker's entry: the answer to one message (web/helper.js).
#[cfg(target_arch = "wasm32")]
#[wasm_bindgen::prelude::wasm_bindgen]
pub fn helper_message(msg: String) -> String {
    thread_local! {
        static REPLICA: std::cell::RefCell<Replica> = std::cell::RefCell::new(Replica::default());
    }
    REPLICA.with(|r| r.borrow_mut().answer(&msg))
}

#[cfg(target_arch = "wasm32")]
pub use worker::{spawn, warm};

/// The helper as a Web Worker.
#[cfg(target_arch = "wasm32")]
mod worker {
    use super::Channel;
    use std::cell::RefCell;
    use std::collections::VecDeque;
    use std::rc::Rc;
    use wasm_bindgen::prelude::*;
    use wasm_bindgen::JsCast;

    /// A worker and the answers it posted.
    struct WorkerChannel {
        worker: web_sys::Worker,
        inbox: Rc<RefCell<VecDeque<String>>>,
        _on_message: Closure<dyn FnMut(web_sys::MessageEvent)>,
        _on_error: Closure<dyn FnMut(web_sys::Event)>,
    }

    impl Channel for WorkerChannel {
        fn send(&self, msg: String) {
            let _ = self.worker.post_message(&JsValue::from(msg));
        }
        fn receive(&self) -> Option<String> {
            self.inbox.borrow_mut().pop_front()
        }
        fn recycle(self: Box<Self>) {
            IDLE.with(|i| i.borrow_mut().push(*self));
        }
    }

    impl Drop for WorkerChannel {
        fn drop(&mut self) {
            self.worker.terminate();
        }
    }

    thread_local! {
        /// Workers with their module loaded and nothing in flight.
        static IDLE: RefCell<Vec<WorkerChannel>> = const { RefCell::new(Vec::new()) };
    }

    /// Start a helper worker ahead of the first diagnosis, so that its
    /// module is loaded by then (a second instance of the page's module
    /// takes the browser a moment to fetch and compile).
    pub fn warm() {
        if IDLE.with(|i| i.borrow().is_empty()) {
            if let Some(w) = new_worker() {
                IDLE.with(|i| i.borrow_mut().push(w));
            }
        }
    }

    /// The URL of the page's module and of its wasm, as Trunk's preload
    /// links name them, as the helper's first message (web/helper.js).
    fn module_urls(document: &web_sys::Document) -> Option<String> {
        let base = document.base_uri().ok().flatten().unwrap_or_default();
        let href = |selector: &str| {
            let link = document.query_selector(selector).ok()??;
            let href = link.get_attribute("href")?;
            Some(web_sys::Url::new_with_base(&href, &base).map_or(href, |u| u.href()))
        };
        let module = href("link[rel=modulepreload]")?;
        let wasm = href("link[rel=preload][type='application/wasm']")?;
        Some(serde_json::json!({ "module": module, "wasm": wasm }).to_string())
    }

    /// A helper worker (web/helper.js) running the page's module, when the
    /// browser has a second core to give it: an idle one, or a new one.
    pub fn spawn() -> Option<Box<dyn Channel>> {
        let idle = IDLE.with(|i| i.borrow_mut().pop());
        Some(Box::new(idle.or_else(new_worker)?))
    }

    /// A new helper worker, told where the page's module is.
    fn new_worker() -> Option<WorkerChannel> {
        let window = web_sys::window()?;
        if window.navigator().hardware_concurrency() < 2.0 {
            return None;
        }
        let urls = module_urls(&window.document()?)?;
        let opts = web_sys::WorkerOptions::new();
        opts.set_type(web_sys::WorkerType::Module);
        let worker = web_sys::Worker::new_with_options("./helper.js", &opts).ok()?;
        let inbox = Rc::new(RefCell::new(VecDeque::new()));
        let i = inbox.clone();
        let on_message = Closure::<dyn FnMut(_)>::new(move |e: web_sys::MessageEvent| {
            if let Some(s) = e.data().as_string() {
                i.borrow_mut().push_back(s);
            }
        });
        let i = inbox.clone();
        let on_error = Closure::<dyn FnMut(_)>::new(move |_: web_sys::Event| {
            i.borrow_mut()
                .push_back(r#"{"error": "the helper worker stopped"}"#.to_string());
        });
        worker.set_onmessage(Some(on_message.as_ref().unchecked_ref()));
        worker.set_onerror(Some(on_error.as_ref().unchecked_ref()));
        worker.post_message(&JsValue::from(urls)).ok()?;
        Some(WorkerChannel {
            worker,
            inbox,
            _on_message: on_message,
            _on_error: on_error,
        })
    }
}

#[cfg(test)]
pub mod tests {
    use super::*;
    use std::cell::RefCell;

    /// A helper in this thread: it answers each message as it is sent.
    #[derive(Default)]
    pub struct InThread {
        replica: RefCell<Replica>,
        inbox: RefCell<VecDeque<String>>,
    }

    impl Channel for InThread {
        fn send(&self, msg: String) {
            let a = self.replica.borrow_mut().answer(&msg);
            self.inbox.borrow_mut().push_back(a);
        }
        fn receive(&self) -> Option<String> {
            self.inbox.borrow_mut().pop_front()
        }
    }

    #[test]
    fn work_is_split_by_cost_between_the_page_and_its_helper() {
        let open: Vec<(String, usize)> = [("a", 1), ("b", 6), ("c", 1), ("d", 5), ("e", 1)]
            .iter()
            .map(|(l, w)| (l.to_string(), *w))
            .collect();
        let (mine, theirs) = split_work(&open);
        // b (6) to the helper; d (5) would be done at 11 there, at 6.25 in
        // the page; a at 7 by the helper, 7.5 in the page; then c at 8
        // against 7.5, e at 8 against 8.75.
        assert_eq!(theirs, ["b", "a", "e"]);
        assert_eq!(Vec::from(mine), ["d", "c"]);
    }

    #[test]
    fn a_helper_that_answers_nonsense_fails_and_gives_its_labels_back() {
        struct Garbled;
        impl Channel for Garbled {
            fn send(&self, _: String) {}
            fn receive(&self) -> Option<String> {
                Some(r#"{"ready": 7}"#.into())
            }
        }
        let mut h = Helper::start(Box::new(Garbled), "{}".into());
        assert!(!h.ready(), "not before the page's job is built");
        assert!(h.failure().is_none());
        h.expect(8);
        assert!(!h.ready());
        assert!(
            h.failure().unwrap().contains("differs"),
            "{:?}",
            h.failure()
        );
        let mut r = Replica::default();
        assert!(r.answer("{\"share\": \"{}\"}").contains("error"));
        assert!(r.answer("not json").contains("error"));
    }
}
