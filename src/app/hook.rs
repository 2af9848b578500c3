//! `window.quadlab`, the page's test hook (FORMATS §6), for end-to-end
//! tests and for scripting from the browser console.

use super::lab::Lab;
use super::lab::Shared;
use eframe::egui;
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;

fn err(msg: impl AsRef<str>) -> JsValue {
    js_sys::Error::new(msg.as_ref()).into()
}

fn with_lab<T>(
    lab: &Shared,
    ctx: &egui::Context,
    f: impl FnOnce(&mut Lab) -> Result<T, String>,
) -> Result<T, JsValue> {
    match lab.try_borrow_mut() {
        Ok(mut l) => {
            let r = f(&mut l).map_err(err);
            ctx.request_repaint();
            r
        }
        Err(_) => Err(err("quadlab is busy (called from inside a frame)")),
    }
}

fn set_fn(obj: &js_sys::Object, name: &str, f: &JsValue) {
    let _ = js_sys::Reflect::set(obj, &JsValue::from_str(name), f);
}

/// The page's URL without its fragment.
pub fn page_base() -> String {
    web_sys::window()
        .and_then(|w| w.location().href().ok())
        .map(|h| h.split('#').next().unwrap_or("").to_string())
        .unwrap_or_default()
}

/// Let the browser run its event loop once (a zero-delay timeout).
async fn yield_now() {
    let p = js_sys::Promise::new(&mut |resolve, _| {
        if let Some(w) = web_sys::window() {
            let _ = w.set_timeout_with_callback_and_timeout_and_arguments_0(&resolve, 0);
        }
    });
    let _ = wasm_bindgen_futures::JsFuture::from(p).await;
}

/// Wait `ms` milliseconds (a timeout), the browser's event loop running.
async fn sleep(ms: i32) {
    let p = js_sys::Promise::new(&mut |resolve, _| {
        if let Some(w) = web_sys::window() {
            let _ = w.set_timeout_with_callback_and_timeout_and_arguments_0(&resolve, ms);
        }
    });
    let _ = wasm_bindgen_futures::JsFuture::from(p).await;
}

/// The PNG data URL of image `id` once the page has taken it (a few
/// frames; at most 20 s).
async fn shot(lab: Shared, id: u64, name: String) -> Result<String, String> {
    for _ in 0..1000 {
        sleep(20).await;
        if let Ok(mut l) = lab.try_borrow_mut() {
            if let Some(r) = l.shots.take(id) {
                return r;
            }
        }
    }
    Err(format!(
        "export: {name} was not taken within 20 s (is the page drawing?)"
    ))
}

/// `export(name)`: the text of a file, or a Promise of an image's data URL.
fn export(lab: &Shared, ctx: &egui::Context, name: JsValue) -> Result<JsValue, JsValue> {
    use super::exports;
    let name = name
        .as_string()
        .ok_or_else(|| err("export: expected a name (see exports())"))?;
    let got = with_lab(lab, ctx, |l| {
        match exports::known(&name).filter(|n| exports::is_offered(l, n)) {
            Some(n) if exports::is_image(n) => Ok(Err(l.shots.ask(n, false))),
            _ => exports::text(l, &name).map(Ok),
        }
    })?;
    match got {
        Ok(text) => Ok(JsValue::from(text)),
        Err(id) => {
            let l = lab.clone();
            Ok(wasm_bindgen_futures::future_to_promise(async move {
                shot(l, id, name).await.map(JsValue::from).map_err(err)
            })
            .into())
        }
    }
}

/// `quadlab diagnose --json` on CSV text, a few milliseconds at a time
/// (and a share of it in a helper worker unless `alone`).
async fn diagnose(
    lab: Shared,
    csv: String,
    params_json: String,
    alone: bool,
) -> Result<String, String> {
    let p =
        quadlab_core::Params::from_json_str(&params_json, "params").map_err(|e| e.to_string())?;
    let now = super::panels::diagnosis::now_ms;
    let t0 = now();
    // Reading the log and preparing the job (smoothing, the horizon) is one
    // piece of work too, before the first slice.
    let mut run = super::diag_job::DiagRun::build(&csv, "log", &p, None, !alone)?;
    let prepared = now() - t0;
    while !run.step_paced(&now) {
        yield_now().await;
    }
    if let Ok(mut l) = lab.try_borrow_mut() {
        let longest = run.longest_ms.max(prepared);
        l.diag_stats = Some(super::lab::DiagStats {
            stages: run.steps,
            longest_ms: longest,
            busy_ms: prepared + run.busy_ms,
            total_ms: now() - t0,
            helper_started: run.helper_started(),
            helper_fitted: run.helper_fitted(),
            taken_back: run.taken_back,
            helper_failure: run.helper_failure().map(str::to_string),
        });
    }
    run.report()
        .map(super::diag_job::report_json)
        .ok_or_else(|| "diagnose: no report".to_string())
}

/// Install `window.quadlab`.
pub fn install(lab: Shared, ctx: egui::Context) {
    let obj = js_sys::Object::new();

    let l = lab.clone();
    let c = ctx.clone();
    let params = Closure::<dyn Fn() -> Result<String, JsValue>>::new(move || {
        with_lab(&l, &c, |lab| Ok(lab.params_json()))
    });
    set_fn(&obj, "params", params.as_ref());
    params.forget();

    let l = lab.clone();
    let c = ctx.clone();
    let set_params = Closure::<dyn Fn(JsValue) -> Result<(), JsValue>>::new(move |v: JsValue| {
        let text = v
            .as_string()
            .ok_or_else(|| err("set_params: expected a JSON string"))?;
        with_lab(&l, &c, |lab| lab.set_params_json(&text, "params"))
    });
    set_fn(&obj, "set_params", set_params.as_ref());
    set_params.forget();

    let l = lab.clone();
    let c = ctx.clone();
    let share = Closure::<dyn Fn() -> Result<String, JsValue>>::new(move || {
        with_lab(&l, &c, |lab| {
            Ok(super::share::url(&page_base(), &lab.setup))
        })
    });
    set_fn(&obj, "share", share.as_ref());
    share.forget();

    let l = lab.clone();
    let c = ctx.clone();
    let status = Closure::<dyn Fn() -> Result<String, JsValue>>::new(move || {
        with_lab(&l, &c, |lab| Ok(lab.status_json()))
    });
    set_fn(&obj, "status", status.as_ref());
    status.forget();

    let l = lab.clone();
    let c = ctx.clone();
    let fit = Closure::<dyn Fn(JsValue, JsValue) -> Result<String, JsValue>>::new(
        move |csv: JsValue, kind: JsValue| {
            let csv = csv
                .as_string()
                .ok_or_else(|| err("fit: expected CSV text"))?;
            let kind = kind
                .as_string()
                .ok_or_else(|| err("fit: expected a kind"))?;
            with_lab(&l, &c, |lab| lab.fit_json(&csv, &kind))
        },
    );
    set_fn(&obj, "fit", fit.as_ref());
    fit.forget();

    let l = lab.clone();
    let diagnose = Closure::<dyn Fn(JsValue, JsValue, JsValue) -> js_sys::Promise>::new(
        move |csv: JsValue, params: JsValue, alone: JsValue| {
            let l = l.clone();
            wasm_bindgen_futures::future_to_promise(async move {
                let csv = csv
                    .as_string()
                    .ok_or_else(|| err("diagnose: expected CSV text"))?;
                let params = params
                    .as_string()
                    .ok_or_else(|| err("diagnose: expected parameters JSON text"))?;
                diagnose(l, csv, params, alone.as_bool() == Some(true))
                    .await
                    .map(JsValue::from)
                    .map_err(err)
            })
        },
    );
    set_fn(&obj, "diagnose", diagnose.as_ref());
    diagnose.forget();

    let l = lab.clone();
    let c = ctx.clone();
    let exports = Closure::<dyn Fn() -> Result<String, JsValue>>::new(move || {
        with_lab(&l, &c, |lab| {
            Ok(serde_json::Value::from(super::exports::offered(lab)).to_string())
        })
    });
    set_fn(&obj, "exports", exports.as_ref());
    exports.forget();

    let l = lab.clone();
    let c = ctx.clone();
    let export = Closure::<dyn Fn(JsValue) -> Result<JsValue, JsValue>>::new(move |v: JsValue| {
        export(&l, &c, v)
    });
    set_fn(&obj, "export", export.as_ref());
    export.forget();

    // Beyond FORMATS §6, for scripting: the scenario, run/pause, and the
    // example logs of the diagnosis workshop (`example_log(rig)`), and which
    // tab the side panel shows (`show(tab)`).
    let l = lab.clone();
    let c = ctx.clone();
    let set_scenario = Closure::<dyn Fn(JsValue) -> Result<(), JsValue>>::new(move |v: JsValue| {
        let name = v
            .as_string()
            .ok_or_else(|| err("set_scenario: expected a name"))?;
        with_lab(&l, &c, |lab| lab.set_scenario(&name))
    });
    set_fn(&obj, "set_scenario", set_scenario.as_ref());
    set_scenario.forget();

    let l = lab.clone();
    let c = ctx.clone();
    let run = Closure::<dyn Fn(JsValue) -> Result<(), JsValue>>::new(move |v: JsValue| {
        let on = v.as_bool().unwrap_or(true);
        with_lab(&l, &c, |lab| {
            if on != lab.running {
                lab.toggle_run();
            }
            Ok(())
        })
    });
    set_fn(&obj, "run", run.as_ref());
    run.forget();

    let l = lab.clone();
    let c = ctx.clone();
    let show = Closure::<dyn Fn(JsValue) -> Result<(), JsValue>>::new(move |v: JsValue| {
        let tab = v.as_string().unwrap_or_default();
        with_lab(&l, &c, |lab| {
            if !["model", "flight", "bench", "diagnosis", "help"].contains(&tab.as_str()) {
                return Err(format!(
                    "show: unknown tab '{tab}' (model, flight, bench, diagnosis, help)"
                ));
            }
            lab.show_request = Some(tab);
            Ok(())
        })
    });
    set_fn(&obj, "show", show.as_ref());
    show.forget();

    let l = lab.clone();
    let c = ctx.clone();
    let example = Closure::<dyn Fn(JsValue) -> Result<String, JsValue>>::new(move |v: JsValue| {
        let name = v.as_string().unwrap_or_else(|| "gimbal".into());
        with_lab(&l, &c, |lab| {
            let rig = quadlab_core::Rig::parse(&name).map_err(|e| e.to_string())?;
            super::diag_job::example_log(&lab.setup.params, rig).map(|(_, text)| text)
        })
    });
    set_fn(&obj, "example_log", example.as_ref());
    example.forget();

    // Monte Carlo (issue 8): `monte_carlo(fitJson, n)` starts N flights of
    // the scenario with the fit's estimates drawn from its covariance (the
    // page flies a few per frame: watch `status().monte_carlo`);
    // `bands()` gives the last bands (t, and p05/p50/p95/nominal per
    // channel).
    let l = lab.clone();
    let c = ctx.clone();
    let mc = Closure::<dyn Fn(JsValue, JsValue) -> Result<(), JsValue>>::new(
        move |fit: JsValue, n: JsValue| {
            let fit = fit
                .as_string()
                .ok_or_else(|| err("monte_carlo: expected the fit's JSON text"))?;
            let n = n
                .as_f64()
                .filter(|n| n.is_finite() && *n >= 1.0)
                .ok_or_else(|| err("monte_carlo: expected a number of runs >= 1"))?;
            with_lab(&l, &c, |lab| {
                let u = quadlab_core::montecarlo::Uncertainty::from_fit_json(&fit, "fit")
                    .map_err(|e| e.to_string())?;
                lab.start_monte_carlo(&u, n.min(1e6) as usize)
            })
        },
    );
    set_fn(&obj, "monte_carlo", mc.as_ref());
    mc.forget();

    let l = lab.clone();
    let c = ctx.clone();
    let bands = Closure::<dyn Fn() -> Result<String, JsValue>>::new(move || {
        with_lab(&l, &c, |lab| {
            lab.mc_result
                .as_ref()
                .map(|r| r.summary(true).to_string())
                .ok_or_else(|| "bands: no Monte Carlo has finished".to_string())
        })
    });
    set_fn(&obj, "bands", bands.as_ref());
    bands.forget();

    // `fast_forward(seconds)`: fly that much simulated time at once (the
    // memory test flies ten minutes); returns the flight's time.
    let l = lab.clone();
    let c = ctx.clone();
    let ff = Closure::<dyn Fn(JsValue) -> Result<f64, JsValue>>::new(move |v: JsValue| {
        let s = v
            .as_f64()
            .ok_or_else(|| err("fast_forward: expected seconds"))?;
        with_lab(&l, &c, |lab| Ok(lab.fast_forward(s)))
    });
    set_fn(&obj, "fast_forward", ff.as_ref());
    ff.forget();

    if let Some(w) = web_sys::window() {
        let _ = js_sys::Reflect::set(&w, &JsValue::from_str("quadlab"), &obj);
    }
}

/// Restore a shared link pasted into the open page (only its fragment
/// changes, so the page is not reloaded).
pub fn on_hash_change(lab: Shared, ctx: egui::Context) {
    let Some(w) = web_sys::window() else { return };
    let cb = Closure::<dyn Fn()>::new(move || {
        let hash = web_sys::window()
            .and_then(|w| w.location().hash().ok())
            .unwrap_or_default();
        if let Ok(mut l) = lab.try_borrow_mut() {
            l.pending_fragment = Some(hash);
        }
        ctx.request_repaint();
    });
    let _ = w.add_event_listener_with_callback("hashchange", cb.as_ref().unchecked_ref());
    cb.forget();
}
