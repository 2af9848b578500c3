//! `window.quadlab`, the page's test hook (CONTRACT §6), for end-to-end
//! tests and for scripting from the browser console.

use super::lab::Lab;
use super::ui::Shared;
use eframe::egui;
use wasm_bindgen::prelude::*;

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
        with_lab(&l, &c, |lab| Ok(super::share::url(&page_base(), &lab.setup)))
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
            let csv = csv.as_string().ok_or_else(|| err("fit: expected CSV text"))?;
            let kind = kind.as_string().ok_or_else(|| err("fit: expected a kind"))?;
            with_lab(&l, &c, |lab| lab.fit_json(&csv, &kind))
        },
    );
    set_fn(&obj, "fit", fit.as_ref());
    fit.forget();

    let l = lab.clone();
    let c = ctx.clone();
    let diagnose = Closure::<dyn Fn(JsValue, JsValue) -> js_sys::Promise>::new(
        move |csv: JsValue, params: JsValue| {
            let l = l.clone();
            let c = c.clone();
            wasm_bindgen_futures::future_to_promise(async move {
                let csv = csv.as_string().ok_or_else(|| err("diagnose: expected CSV text"))?;
                let params = params
                    .as_string()
                    .ok_or_else(|| err("diagnose: expected parameters JSON text"))?;
                super::diag_job::run_to_end(&l, &c, csv, params).await.map(JsValue::from).map_err(err)
            })
        },
    );
    set_fn(&obj, "diagnose", diagnose.as_ref());
    diagnose.forget();

    if let Some(w) = web_sys::window() {
        let _ = js_sys::Reflect::set(&w, &JsValue::from_str("quadlab"), &obj);
    }
}
